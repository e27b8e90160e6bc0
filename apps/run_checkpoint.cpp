// The checkpoint file of a run (apps/run_checkpoint.h). Layout (docs/output.md, "The
// checkpoint"): root attributes for people (format_version, agridem_version, scenario,
// time_s, step); `/simulation`, the Simulation's blob (its own magic, version and checksum);
// `/application`, the application's state as bytes (the run's options, the scenario's hashes,
// the writer's position, the measurements, the domain watch's tally), with its FNV-1a checksum
// (root attribute application_checksum) and one of the simulation blob (simulation_checksum).
// Bytes are written in this machine's byte order: a checkpoint is resumed where it was written.
#include "apps/run_checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <span>
#include <sstream>
#include <type_traits>

#include <H5Cpp.h>

#include "apps/output_folder.h"
#include "apps/run_stages.h"
#include "dem/dem.h"

namespace app {
namespace {

namespace fs = std::filesystem;

// Tag of the application state's bytes, before its fields.
constexpr uint64_t kApplicationMagic = 0x4147524943505431ull;  // "AGRICPT1"

uint64_t fnv1a(const void* data, size_t size, uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// The application's state as bytes.
class ByteWriter {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    m_bytes.insert(m_bytes.end(), p, p + sizeof(T));
  }
  void put(const std::string& s) {
    put(static_cast<uint64_t>(s.size()));
    m_bytes.insert(m_bytes.end(), s.begin(), s.end());
  }
  void put(const std::vector<double>& v) {
    put(static_cast<uint64_t>(v.size()));
    for (double x : v) put(x);
  }
  void put(const std::optional<double>& v) {
    put(static_cast<uint8_t>(v ? 1 : 0));
    put(v.value_or(0.0));
  }
  const std::vector<uint8_t>& bytes() const { return m_bytes; }

 private:
  std::vector<uint8_t> m_bytes;
};

// Reads what ByteWriter wrote; a read past the end is a checkpoint that does not fit.
class ByteReader {
 public:
  ByteReader(std::span<const uint8_t> bytes, std::string path) : m_bytes(bytes), m_path(std::move(path)) {}
  template <typename T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, m_bytes.data() + m_at, sizeof(T));
    m_at += sizeof(T);
    return v;
  }
  std::string getString() {
    const uint64_t n = get<uint64_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(m_bytes.data() + m_at), static_cast<size_t>(n));
    m_at += static_cast<size_t>(n);
    return s;
  }
  std::vector<double> getDoubles() {
    const uint64_t n = get<uint64_t>();
    need(n * sizeof(double));
    std::vector<double> v(static_cast<size_t>(n));
    for (double& x : v) x = get<double>();
    return v;
  }
  std::optional<double> getOptional() {
    const bool has = get<uint8_t>() != 0;
    const double v = get<double>();
    return has ? std::optional<double>(v) : std::nullopt;
  }
  bool atEnd() const { return m_at == m_bytes.size(); }
  const std::string& path() const { return m_path; }

 private:
  void need(uint64_t n) const {
    if (n > m_bytes.size() - m_at)
      throw OutputError(m_path + ": /application: ends early: not a whole checkpoint of this agridem version");
  }
  std::span<const uint8_t> m_bytes;
  std::string m_path;
  size_t m_at = 0;
};

template <typename F>
auto hdf5(const std::string& path, const char* what, F&& f) -> decltype(f()) {
  H5::Exception::dontPrint();
  try {
    return f();
  } catch (const H5::Exception& e) {
    throw OutputError(path + ": " + what + ": " + e.getDetailMsg());
  }
}

template <typename T>
void setAttr(H5::H5Object& obj, const std::string& name, const H5::PredType& type, const T& value) {
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, &value);
}

void setStringAttr(H5::H5Object& obj, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  const char* p = value.c_str();
  a.write(type, &p);
}

void writeBytes(H5::H5File& file, const std::string& name, const std::vector<uint8_t>& bytes) {
  const hsize_t n = bytes.size();
  H5::DataSpace space(1, &n);
  H5::DataSet ds = file.createDataSet(name, H5::PredType::NATIVE_UINT8, space);
  if (n > 0) ds.write(bytes.data(), H5::PredType::NATIVE_UINT8);
}

std::vector<uint8_t> readBytes(const H5::H5File& file, const std::string& path, const std::string& name) {
  if (!file.nameExists(name)) throw OutputError(path + ": " + name + ": missing: not a checkpoint file");
  H5::DataSet ds = file.openDataSet(name);
  std::vector<uint8_t> bytes(static_cast<size_t>(ds.getSpace().getSimpleExtentNpoints()));
  if (!bytes.empty()) ds.read(bytes.data(), H5::PredType::NATIVE_UINT8);
  return bytes;
}

uint64_t readChecksum(const H5::H5File& file, const std::string& path, const std::string& name) {
  H5::Group root = file.openGroup("/");
  if (!root.attrExists(name)) throw OutputError(path + ": attribute " + name + ": missing: not a checkpoint file");
  uint64_t v = 0;
  root.openAttribute(name).read(H5::PredType::NATIVE_UINT64, &v);
  return v;
}

// The two byte datasets, each checked against its checksum.
std::pair<std::vector<uint8_t>, std::vector<uint8_t>> readBlobs(const std::string& path) {
  return hdf5(path, "cannot read the checkpoint", [&] {
    H5::H5File file(path, H5F_ACC_RDONLY);
    {
      H5::Group root = file.openGroup("/");
      int version = 0;
      if (!root.attrExists("format_version")) throw OutputError(path + ": not a checkpoint file (no format_version)");
      root.openAttribute("format_version").read(H5::PredType::NATIVE_INT, &version);
      if (version != kCheckpointFormatVersion)
        throw OutputError(path + ": format_version = " + std::to_string(version) + ": this agridem reads version " +
                          std::to_string(kCheckpointFormatVersion) + " only");
    }
    std::vector<uint8_t> application = readBytes(file, path, "/application");
    std::vector<uint8_t> simulation = readBytes(file, path, "/simulation");
    for (const auto& [name, bytes] : {std::pair{"application", &application}, std::pair{"simulation", &simulation}}) {
      const uint64_t stored = readChecksum(file, path, std::string(name) + "_checksum");
      const uint64_t now = fnv1a(bytes->data(), bytes->size());
      if (stored != now)
        throw OutputError(path + ": /" + name + ": checksum " + hex(now) + " where the file says " + hex(stored) +
                          ": the checkpoint is corrupted");
    }
    return std::pair{std::move(application), std::move(simulation)};
  });
}

void encodeHeader(const RunState& run, ByteWriter& w) {
  const CheckpointPlan& plan = run.checkpoints;
  w.put(kApplicationMagic);
  w.put(agridemVersion());
  w.put(fs::absolute(run.def.file).lexically_normal().string());
  w.put(static_cast<uint64_t>(run.def.overrides.size()));
  for (const auto& [key, value] : run.def.overrides) {
    w.put(key);
    w.put(value);
  }
  w.put(run.options.loadingSpeedup);
  w.put(run.options.duration);
  w.put(static_cast<int32_t>(run.world().threadCount()));
  w.put(run.options.flushInterval);
  w.put(plan.interval);
  w.put(run.sim->time());
  w.put(static_cast<int64_t>(run.world().stepCount()));
  w.put(static_cast<uint64_t>(plan.fileHashes.size()));
  for (const auto& [file, hash] : plan.fileHashes) {
    w.put(file);
    w.put(hash);
  }
}

CheckpointHeader decodeHeader(ByteReader& r, const std::string& path) {
  if (r.get<uint64_t>() != kApplicationMagic) throw OutputError(path + ": /application: not an agridem checkpoint");
  CheckpointHeader h;
  h.formatVersion = kCheckpointFormatVersion;
  h.agridemVersion = r.getString();
  h.scenarioPath = r.getString();
  const uint64_t overrides = r.get<uint64_t>();
  for (uint64_t i = 0; i < overrides; ++i) {
    std::string key = r.getString();
    h.overrides.emplace_back(std::move(key), r.getString());
  }
  h.loadingSpeedup = r.getOptional();
  h.duration = r.getOptional();
  h.threads = r.get<int32_t>();
  h.flushInterval = r.get<double>();
  h.checkpointInterval = r.get<double>();
  h.time = r.get<double>();
  h.step = r.get<int64_t>();
  const uint64_t files = r.get<uint64_t>();
  for (uint64_t i = 0; i < files; ++i) {
    std::string file = r.getString();
    h.fileHashes.emplace_back(std::move(file), r.getString());
  }
  return h;
}

// The application's state after the header: where the output goes on, the measurements, the
// domain watch. Doubles are copied bit for bit (NaN included).
void encodeState(const RunState& run, ByteWriter& w) {
  w.put(static_cast<int64_t>(run.writer->seriesCount()));
  w.put(static_cast<int64_t>(run.writer->frameCount()));
  w.put(run.nextSeries);
  w.put(run.nextFrame);
  w.put(run.frameTimes);
  const Measurements& m = run.measured;
  w.put(static_cast<uint64_t>(m.curve.size()));
  for (const std::vector<double>& row : m.curve) w.put(row);
  for (double v : {m.peakForce, m.displacementAtPeak, m.maxKineticToStrain, m.kineticTimeIntegral,
                   m.strainTimeIntegral, m.impulse, m.lastCutForce, m.impactSpeed, m.bodyEnergy0})
    w.put(v);
  w.put(m.largeOverlapSteps);
  w.put(m.cutPhases.saved());
  const DomainWatch::Tally tally = run.domainWatch ? run.domainWatch->tally() : DomainWatch::Tally{};
  w.put(static_cast<int32_t>(tally.seen));
  for (int f = 0; f < 6; ++f) w.put(static_cast<int32_t>(tally.faceCount[f]));
}

std::pair<int64_t, int64_t> decodeState(ByteReader& r, RunState& run) {
  const int64_t rows = r.get<int64_t>();
  const int64_t frames = r.get<int64_t>();
  run.nextSeries = r.get<double>();
  run.nextFrame = r.get<double>();
  run.frameTimes = r.getDoubles();
  Measurements& m = run.measured;
  const uint64_t curveRows = r.get<uint64_t>();
  m.curve.clear();
  for (uint64_t i = 0; i < curveRows; ++i) m.curve.push_back(r.getDoubles());
  for (double* v : {&m.peakForce, &m.displacementAtPeak, &m.maxKineticToStrain, &m.kineticTimeIntegral,
                    &m.strainTimeIntegral, &m.impulse, &m.lastCutForce, &m.impactSpeed, &m.bodyEnergy0})
    *v = r.get<double>();
  m.largeOverlapSteps = r.get<int64_t>();
  if (!m.cutPhases.restore(r.getDoubles()))
    throw OutputError(r.path() + ": /application: the cut's phases do not fit the scenario's test.edge");
  DomainWatch::Tally tally;
  tally.seen = r.get<int32_t>();
  for (int f = 0; f < 6; ++f) tally.faceCount[f] = r.get<int32_t>();
  if (run.domainWatch) run.domainWatch->restoreTally(tally);
  return {rows, frames};
}

// The bytes of a file; empty with `ok` false when it cannot be read.
std::string fileBytes(const std::string& path, bool& ok) {
  std::string bytes;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ok = f != nullptr;
  if (!f) return bytes;
  char buf[65536];
  for (size_t n = 0; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) bytes.append(buf, n);
  ok = std::ferror(f) == 0;
  std::fclose(f);
  return bytes;
}

// fsync() of a file or folder, so that the rename publishes bytes that are on the disk.
void syncPath(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

std::string agridemVersion() { return AGRIDEM_VERSION; }

std::vector<std::pair<std::string, std::string>> scenarioFileHashes(const ScenarioDef& def) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [name, text] : def.sources) out.emplace_back(name, hex(fnv1a(text.data(), text.size())));
  for (const PartSpec& part : def.parts)
    for (const PartMeshSpec& mesh : part.meshes) {
      bool ok = false;
      const std::string bytes = fileBytes(mesh.file, ok);
      out.emplace_back(mesh.file, ok ? hex(fnv1a(bytes.data(), bytes.size())) : std::string("unreadable"));
    }
  return out;
}

void planCheckpoints(RunState& run, std::optional<double> wallTimeEstimate) {
  CheckpointPlan& plan = run.checkpoints;
  if (const std::optional<double>& asked = run.options.checkpointInterval) {
    plan.enabled = *asked > 0.0;
    plan.interval = std::max(0.0, *asked);
  } else {
    plan.enabled = true;
    plan.interval = wallTimeEstimate && *wallTimeEstimate > kDefaultCheckpointInterval ? kDefaultCheckpointInterval : 0.0;
  }
}

void writeCheckpoint(RunState& run) {
  if (run.checkpoints.fileHashes.empty()) run.checkpoints.fileHashes = scenarioFileHashes(run.def);
  run.writer->flush();  // the rows and frames the checkpoint counts are on disk
  ByteWriter app;
  encodeHeader(run, app);
  encodeState(run, app);
  const std::vector<uint8_t> blob = run.sim->saveState();
  const std::string path = (fs::path(run.folder.dir) / kCheckpointFileName).string();
  const std::string tmp = path + ".tmp";
  registerTemporaryFile(tmp);
  try {
    hdf5(path, "cannot write the checkpoint", [&] {
      H5::H5File file(tmp, H5F_ACC_TRUNC);
      H5::Group root = file.openGroup("/");
      setAttr(root, "format_version", H5::PredType::NATIVE_INT, kCheckpointFormatVersion);
      setStringAttr(root, "agridem_version", agridemVersion());
      setStringAttr(root, "scenario", run.def.name);
      setAttr(root, "time_s", H5::PredType::NATIVE_DOUBLE, run.sim->time());
      setAttr(root, "step", H5::PredType::NATIVE_INT64, static_cast<int64_t>(run.world().stepCount()));
      setAttr(root, "application_checksum", H5::PredType::NATIVE_UINT64, fnv1a(app.bytes().data(), app.bytes().size()));
      setAttr(root, "simulation_checksum", H5::PredType::NATIVE_UINT64, fnv1a(blob.data(), blob.size()));
      writeBytes(file, "/application", app.bytes());
      writeBytes(file, "/simulation", blob);
      file.close();
    });
    syncPath(tmp, O_RDONLY);
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw OutputError(path + ": cannot rename the temporary checkpoint into place: " + errnoText(errno));
    syncPath(run.folder.dir, O_RDONLY | O_DIRECTORY);
  } catch (...) {
    std::remove(tmp.c_str());
    unregisterTemporaryFile(tmp);
    throw;
  }
  unregisterTemporaryFile(tmp);
  ++run.checkpoints.written;
}

CheckpointHeader readCheckpointHeader(const std::string& path) {
  const auto [application, simulation] = readBlobs(path);
  ByteReader r(application, path);
  return decodeHeader(r, path);
}

std::pair<int64_t, int64_t> restoreCheckpoint(RunState& run, const std::string& path) {
  const auto [application, simulation] = readBlobs(path);
  ByteReader r(application, path);
  const CheckpointHeader header = decodeHeader(r, path);
  run.checkpoints.fileHashes = header.fileHashes;
  run.checkpoints.interval = header.checkpointInterval;
  try {
    run.sim->restoreState(simulation);
  } catch (const std::exception& e) {
    throw OutputError(path + ": /simulation: does not fit the scenario as built now: " + e.what());
  }
  const std::pair<int64_t, int64_t> at = decodeState(r, run);
  if (!r.atEnd()) throw OutputError(path + ": /application: bytes left over: not a checkpoint of this agridem version");
  if (static_cast<int64_t>(run.frameTimes.size()) != at.second)
    throw OutputError(path + ": /application: " + std::to_string(run.frameTimes.size()) + " frame times for " +
                      std::to_string(at.second) + " frames");
  return at;
}

void settleCheckpoint(const RunState& run) {
  if (run.folder.dir.empty()) return;
  const bool nothingLeft = run.status == "completed" || run.status == "completed (stop displacement reached)" ||
                           run.status == "completed (full pass of the blade)";
  if (!nothingLeft || run.report.exitCode != kExitOk) return;
  std::error_code ec;
  fs::remove(fs::path(run.folder.dir) / kCheckpointFileName, ec);
}

}  // namespace app
