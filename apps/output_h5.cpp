// HDF5 result writer: one extendible dataset per field, chunked along the first (time or
// frame) axis. Series rows are buffered per dataset (Column) and written as one hyperslab per
// block; frames are written as they come; the file is flushed on the writer's wall-clock
// interval. Between flushes the HDF5 library holds the changed metadata (dataset extents,
// chunk indices) in its cache, so the file on disk keeps the state of the last flush.
#include "apps/output_h5.h"

#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <atomic>
#include <deque>
#include <exception>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include <H5Cpp.h>

#include "apps/output_folder.h"

namespace app {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The system's reason for the innermost failure on HDF5's error stack: its file driver writes
// "errno = N" into the message of a failed read, write, truncate or open.
// Collects the messages of the error stack, outermost first.
herr_t collectMessages(unsigned, const H5E_error2_t* e, void* data) {
  auto* messages = static_cast<std::vector<std::string>*>(data);
  messages->push_back(e->desc ? std::string(e->desc) : std::string());
  return 0;
}

// The system's reason in the stack's messages ("errno = N"); empty when there is none.
std::string systemReason() {
  std::vector<std::string> messages;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collectMessages, &messages);
  for (const std::string& m : messages) {
    const size_t p = m.find("errno = ");
    if (p == std::string::npos) continue;
    const int n = std::atoi(m.c_str() + p + 8);
    if (n > 0) return errnoText(n);
  }
  return {};
}

// The system's reason of the first failed HDF5 call in the current guarded() call, recorded by
// HDF5's automatic error handler while the error stack is whole (the destructors that run
// while the exception unwinds clear it).
thread_local std::string g_systemReason;

herr_t recordFailure(hid_t, void*) {
  if (g_systemReason.empty()) g_systemReason = systemReason();
  return 0;
}

// HDF5 prints nothing; each failure's system reason is recorded for guarded().
void quietHdf5Errors() {
  H5::Exception::dontPrint();
  H5Eset_auto2(H5E_DEFAULT, recordFailure, nullptr);
}

// Turns HDF5's exceptions into OutputError with the file name and, when the system refused
// something, its reason (e.g. "No space left on device").
template <typename F>
auto guarded(const std::string& path, const char* what, F&& f) -> decltype(f()) {
  g_systemReason.clear();
  quietHdf5Errors();  // a reader elsewhere in the process may have set HDF5's handler
  try {
    return f();
  } catch (const H5::Exception& e) {
    const std::string reason = g_systemReason;
    throw OutputError(path + ": " + what + ": " + (reason.empty() ? e.getDetailMsg() : reason + " (" + e.getDetailMsg() + ")"));
  }
}

// A dataset of frames (one frame a chunk) is written straight to the file: its whole chunks
// gain nothing from HDF5's chunk cache, which would hold every frame until the next flush and
// make that flush write them all (the run's last flush, mostly). Series datasets keep the cache:
// their chunks fill over several blocks of rows.
H5::DSetAccPropList accessFor(hsize_t chunkRows) {
  H5::DSetAccPropList access;
  if (chunkRows == 1) access.setChunkCache(0, 0, 1.0);
  return access;
}

// A dataset that grows along its first axis; each row has the shape `rowShape`.
class Extendible {
 public:
  Extendible() = default;
  Extendible(H5::Group& group, const std::string& name, const H5::PredType& type,
             std::vector<hsize_t> rowShape, hsize_t chunkRows)
      : m_rowShape(std::move(rowShape)), m_type(&type) {
    std::vector<hsize_t> dims{0}, maxDims{H5S_UNLIMITED}, chunk{chunkRows};
    for (hsize_t d : m_rowShape) {
      dims.push_back(d);
      maxDims.push_back(d);
      chunk.push_back(std::max<hsize_t>(d, 1));
    }
    H5::DataSpace space(static_cast<int>(dims.size()), dims.data(), maxDims.data());
    H5::DSetCreatPropList props;
    props.setChunk(static_cast<int>(chunk.size()), chunk.data());
    m_set = group.createDataSet(name, type, space, props, accessFor(chunkRows));
  }
  // Appends `rows` rows, row-major, each of `rowSize()` values: one extent change and one
  // hyperslab write.
  void append(const void* data, hsize_t rows = 1) {
    if (rows == 0) return;
    std::vector<hsize_t> dims{m_rows + rows};
    for (hsize_t d : m_rowShape) dims.push_back(d);
    m_set.extend(dims.data());
    H5::DataSpace file = m_set.getSpace();
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    start[0] = m_rows;
    count[0] = rows;
    file.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
    H5::DataSpace mem(static_cast<int>(count.size()), count.data());
    if (rowSize() > 0) m_set.write(data, *m_type, mem, file);
    m_rows += rows;
  }
  // An existing dataset of a result file re-opened for appending (agridem resume), cut to its
  // first `keepRows` rows: rows a killed run wrote after its checkpoint are dropped. Throws
  // OutputError naming `path` and the dataset when it holds fewer rows than that.
  Extendible(const H5::Group& group, const std::string& name, const H5::PredType& type, hsize_t keepRows,
             const std::string& path)
      : m_type(&type) {
    if (!group.nameExists(name))
      throw OutputError(path + ": " + name + ": missing: not the result file the checkpoint was taken with");
    m_set = group.openDataSet(name);
    H5::DataSpace space = m_set.getSpace();
    std::vector<hsize_t> dims(static_cast<size_t>(space.getSimpleExtentNdims()));
    space.getSimpleExtentDims(dims.data());
    if (H5::DSetCreatPropList created = m_set.getCreatePlist(); created.getLayout() == H5D_CHUNKED) {
      std::vector<hsize_t> chunk(dims.size());
      created.getChunk(static_cast<int>(chunk.size()), chunk.data());
      if (chunk[0] == 1) m_set = group.openDataSet(name, accessFor(1));  // a frame dataset
    }
    if (dims.empty() || dims[0] < keepRows)
      throw OutputError(path + ": " + name + ": holds " + std::to_string(dims.empty() ? 0 : dims[0]) + " rows, the checkpoint " +
                        std::to_string(keepRows) + ": not the result file the checkpoint was taken with");
    m_rowShape.assign(dims.begin() + 1, dims.end());
    if (dims[0] > keepRows) {
      dims[0] = keepRows;
      if (H5Dset_extent(m_set.getId(), dims.data()) < 0)  // unlike H5Dextend, it shrinks
        throw OutputError(path + ": " + name + ": cannot cut it to the checkpoint's " + std::to_string(keepRows) + " rows");
    }
    m_rows = keepRows;
  }
  hsize_t rows() const { return m_rows; }
  // Values per row (product of rowShape).
  size_t rowSize() const {
    size_t n = 1;
    for (hsize_t d : m_rowShape) n *= static_cast<size_t>(d);
    return n;
  }

 private:
  H5::DataSet m_set;
  std::vector<hsize_t> m_rowShape;
  const H5::PredType* m_type = nullptr;
  hsize_t m_rows = 0;
};

// A time-series dataset and its rows not yet written.
template <typename T>
struct Column {
  Extendible set;
  std::vector<T> pending;   // whole rows, row-major

  Column() = default;
  explicit Column(Extendible e) : set(std::move(e)) { pending.reserve(set.rowSize() * kSeriesBufferRows); }
  void push(const T* values, size_t count) { pending.insert(pending.end(), values, values + count); }
  void push(const T& value) { pending.push_back(value); }
  void push(const dem::Vec3& v) {
    const T d[3] = {v.x(), v.y(), v.z()};
    push(d, 3);
  }
  // The rows not yet written, taken out of the column (to be written by write(rows)).
  std::vector<T> take() {
    std::vector<T> rows;
    rows.reserve(pending.capacity());
    rows.swap(pending);
    return rows;
  }
  void write(const std::vector<T>& rows) {
    const size_t width = set.rowSize();
    if (width > 0 && !rows.empty()) set.append(rows.data(), rows.size() / width);
  }
};

// Rows of every series column, taken together; written in the order they were taken.
struct RowBlock {
  struct Rows {
    Column<double>* doubleColumn = nullptr;
    Column<int64_t>* integerColumn = nullptr;
    std::vector<double> doubles;
    std::vector<int64_t> integers;
  };
  std::vector<Rows> columns;
  void take(Column<double>& c) { columns.push_back({&c, nullptr, c.take(), {}}); }
  void take(Column<int64_t>& c) { columns.push_back({nullptr, &c, {}, c.take()}); }
  void write() const {
    for (const Rows& r : columns) {
      if (r.doubleColumn) r.doubleColumn->write(r.doubles);
      if (r.integerColumn) r.integerColumn->write(r.integers);
    }
  }
};

// The writer's own thread (ResultWriter::writeInBackground): jobs run one after another in
// the order they were posted; the first that throws stops the rest, and its exception goes to
// the caller's next post() or drain(). It sleeps on a condition variable while there is
// nothing to do, so it takes no time from the step loop's thread then.
class WriterThread {
 public:
  WriterThread() : m_thread([this] { work(); }) {}
  ~WriterThread() {
    {
      const std::lock_guard<std::mutex> lock(m_mutex);
      m_stopping = true;
    }
    m_wake.notify_all();
    m_thread.join();
  }
  WriterThread(const WriterThread&) = delete;
  WriterThread& operator=(const WriterThread&) = delete;

  // Queues a job; waits while kBackgroundQueueJobs are queued. Throws the thread's error.
  void post(std::function<void()> job) {
    std::unique_lock<std::mutex> lock(m_mutex);
    m_done.wait(lock, [this] { return m_error || m_jobs.size() < kBackgroundQueueJobs; });
    rethrowLocked();
    m_jobs.push_back(std::move(job));
    lock.unlock();
    m_wake.notify_one();
  }
  // Waits until every job posted has run. Throws the thread's error.
  void drain() {
    std::unique_lock<std::mutex> lock(m_mutex);
    m_done.wait(lock, [this] { return m_error || (m_jobs.empty() && !m_busy); });
    rethrowLocked();
  }
  // Throws the thread's error, if it has one.
  void check() {
    const std::lock_guard<std::mutex> lock(m_mutex);
    rethrowLocked();
  }
  // The thread's own time in its jobs so far (unit: s).
  double busySeconds() const {
    const std::lock_guard<std::mutex> lock(m_mutex);
    return m_busySeconds;
  }

 private:
  // An error is thrown once, as a failed call would throw it; the calls after it (the run's
  // status "failed: ...") are tried again, as they would be without the thread.
  void rethrowLocked() {
    if (!m_error) return;
    std::exception_ptr error = m_error;
    m_error = nullptr;
    std::rethrow_exception(error);
  }
  void work() {
    std::unique_lock<std::mutex> lock(m_mutex);
    for (;;) {
      m_wake.wait(lock, [this] { return m_stopping || !m_jobs.empty(); });
      if (m_jobs.empty()) return;  // stopping, and nothing left
      std::function<void()> job = std::move(m_jobs.front());
      m_jobs.pop_front();
      m_busy = true;
      lock.unlock();
      const Clock::time_point start = Clock::now();
      std::exception_ptr error;
      try {
        job();
      } catch (...) {
        error = std::current_exception();
      }
      const double seconds = secondsSince(start);
      lock.lock();
      m_busy = false;
      m_busySeconds += seconds;
      if (error && !m_error) m_error = error;
      if (error) m_jobs.clear();  // nothing handed over after a failure is written
      m_done.notify_all();
    }
  }

  mutable std::mutex m_mutex;
  std::condition_variable m_wake, m_done;
  std::deque<std::function<void()>> m_jobs;
  bool m_busy = false, m_stopping = false;
  std::exception_ptr m_error;
  double m_busySeconds = 0.0;
  std::thread m_thread;  // last: it starts once the members above exist
};

template <typename T>
void writeFixed(H5::Group& g, const std::string& name, const H5::PredType& type, const std::vector<T>& data,
                std::vector<hsize_t> dims) {
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DataSet ds = g.createDataSet(name, type, space);
  if (!data.empty()) ds.write(data.data(), type);
}

void writeStrings(H5::Group& g, const std::string& name, const std::vector<std::string>& strings) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  const hsize_t n = strings.size();
  H5::DataSpace space(1, &n);
  H5::DataSet ds = g.createDataSet(name, type, space);
  std::vector<const char*> ptrs;
  for (const std::string& s : strings) ptrs.push_back(s.c_str());
  if (!ptrs.empty()) ds.write(ptrs.data(), type);
}

void setStringAttr(H5::H5Object& obj, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  if (obj.attrExists(name)) obj.removeAttr(name);
  H5::Attribute a = obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  const char* p = value.c_str();
  a.write(type, &p);
}

void setIntAttr(H5::H5Object& obj, const std::string& name, int value) {
  H5::Attribute a = obj.createAttribute(name, H5::PredType::NATIVE_INT, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_INT, &value);
}

std::vector<double> flat(const std::vector<dem::Vec3>& v) {
  std::vector<double> out;
  out.reserve(v.size() * 3);
  for (const dem::Vec3& x : v) out.insert(out.end(), {x.x(), x.y(), x.z()});
  return out;
}
// Quaternions as (w, x, y, z).
std::vector<double> flat(const std::vector<dem::Quat>& v) {
  std::vector<double> out;
  out.reserve(v.size() * 4);
  for (const dem::Quat& q : v) out.insert(out.end(), {q.w(), q.x(), q.y(), q.z()});
  return out;
}

}  // namespace

struct ResultWriter::Impl {
  std::string path;
  H5::H5File file;
  bool particles = true;
  bool bonds = true;
  size_t bodyCount = 0;
  size_t particleCount = 0, sphereCount = 0, bondCount = 0;
  std::vector<size_t> vertexCounts;
  // series
  Column<double> time, residual;
  Column<int64_t> bondsBroken, steps;
  std::vector<Column<double>> energy;
  struct BodySeries {
    Column<double> position, orientation, velocity, angularVelocity, force, torque, drive;
  };
  std::vector<BodySeries> bodies;
  int64_t pendingRows = 0;  // rows in the columns, not yet written or handed over
  // frames
  Extendible frameTime, pPos, pOri, pVel, pAng, pActive, sPos, bIntact, bTime, bMode;
  std::vector<Extendible> bodyVertices;
  int64_t frames = 0, rows = 0;  // appended (handed over included)
  // flushes
  double flushInterval = kDefaultFlushInterval;
  Clock::time_point lastFlush;  // the last flush done or handed over
  std::atomic<int64_t> flushes{0};
  WriterProfile profile;  // the caller's side; the thread's time is its own
  // Last: stopped (joined) before the datasets it writes go.
  std::unique_ptr<WriterThread> thread;

  // The caller's thread from here on; HDF5 is called only by the writer's thread while there
  // is one. These two run on whichever thread writes.
  void flushFile() {
    file.flush(H5F_SCOPE_GLOBAL);
    ++flushes;
  }
  void writeFrame(const FrameData& f) {
    frameTime.append(&f.time);
    if (particles) {
      pPos.append(flat(f.particlePosition).data());
      pOri.append(flat(f.particleOrientation).data());
      pVel.append(flat(f.particleVelocity).data());
      pAng.append(flat(f.particleAngularVelocity).data());
      if (f.particleActive.size() == particleCount) {
        pActive.append(f.particleActive.data());
      } else {
        const std::vector<uint8_t> all(particleCount, 1);  // no removals given: every particle in
        pActive.append(all.data());
      }
      sPos.append(flat(f.spherePosition).data());
    }
    if (bonds) {
      bIntact.append(f.bondIntact.data());
      bTime.append(f.bondBreakTime.data());
      bMode.append(f.bondBreakMode.data());
    }
    for (size_t b = 0; b < bodyVertices.size(); ++b) bodyVertices[b].append(flat(f.bodyVertices[b]).data());
  }

  // Runs `job` (HDF5 calls) now, or hands it to the writer's thread; errors as OutputError
  // saying `what`.
  void run(const char* what, std::function<void()> job) {
    if (!thread) {
      guarded(path, what, job);
      return;
    }
    thread->post([this, what, job = std::move(job)] { guarded(path, what, job); });
  }
  // The buffered rows, as one block per dataset.
  void writePending() {
    if (pendingRows == 0) return;
    const Clock::time_point start = Clock::now();
    auto block = std::make_shared<RowBlock>();
    block->take(time);
    block->take(steps);
    block->take(bondsBroken);
    for (Column<double>& e : energy) block->take(e);
    block->take(residual);
    for (BodySeries& b : bodies) {
      for (Column<double>* c : {&b.position, &b.orientation, &b.velocity, &b.angularVelocity, &b.force, &b.torque, &b.drive})
        block->take(*c);
    }
    pendingRows = 0;
    run("cannot write the time series", [block] { block->write(); });
    profile.series += secondsSince(start);
  }
  // The rows in memory and a flush of the whole file, done or handed over.
  void flush() {
    writePending();
    const Clock::time_point start = Clock::now();
    run("cannot flush the result file", [this] { flushFile(); });
    lastFlush = Clock::now();
    profile.flush += secondsSince(start);
    ++profile.flushes;
  }
  void flushIfDue() {
    if (secondsSince(lastFlush) >= flushInterval) flush();
  }
  // Waits until everything handed over is on disk (nothing to wait for without a thread).
  void wait() {
    if (!thread) return;
    const Clock::time_point start = Clock::now();
    thread->drain();
    profile.flush += secondsSince(start);
  }
};

ResultWriter::ResultWriter(const std::string& path, const ResultLayout& layout, bool writeParticles, bool writeBonds,
                           double flushInterval, const std::function<void()>& beforePublish)
    : m_impl(std::make_unique<Impl>()) {
  Impl& m = *m_impl;
  m.path = path;
  if (!(flushInterval >= 0.0) || !std::isfinite(flushInterval))
    throw OutputError(path + ": flush interval = " + std::to_string(flushInterval) +
                      " s: must be a finite number of seconds >= 0");
  m.flushInterval = flushInterval;
  m.particles = writeParticles;
  m.bonds = writeBonds;
  // Written under a temporary name until the fixed layout is on disk: the file at `path` is
  // always one that opens (a kill during set-up leaves at most the temporary file).
  const std::string tmp = path + ".tmp";
  registerTemporaryFile(tmp);
  try {
  guarded(path, "cannot create the result file", [&] {
    quietHdf5Errors();
    m.file = H5::H5File(tmp, H5F_ACC_TRUNC);
    H5::Group root = m.file.openGroup("/");
    setIntAttr(root, "schema_version", kResultSchemaVersion);
    setStringAttr(root, "scenario_name", layout.scenarioName);
    setStringAttr(root, "status", "running");
    // The scenario as read, every file.
    H5::Group scen = m.file.createGroup("/scenario");
    std::vector<std::string> names, texts;
    for (const auto& [n, t] : layout.sources) {
      names.push_back(n);
      texts.push_back(t);
    }
    writeStrings(scen, "files", names);
    writeStrings(scen, "texts", texts);
    // Bodies: meshes and time series.
    H5::Group bodies = m.file.createGroup("/bodies");
    H5::Group series = m.file.createGroup("/series");
    H5::Group sbodies = series.createGroup("bodies");
    m.bodyCount = layout.bodies.size();
    for (const BodyLayout& b : layout.bodies) {
      H5::Group g = bodies.createGroup(b.name);
      setStringAttr(g, "motion", b.motion);
      std::vector<int32_t> tri;
      for (const auto& t : b.triangles) tri.insert(tri.end(), {t[0], t[1], t[2]});
      writeFixed(g, "vertices", H5::PredType::NATIVE_DOUBLE, flat(b.vertices), {b.vertices.size(), 3});
      writeFixed(g, "triangles", H5::PredType::NATIVE_INT32, tri, {b.triangles.size(), 3});
      m.vertexCounts.push_back(b.vertices.size());
      H5::Group s = sbodies.createGroup(b.name);
      const auto& D = H5::PredType::NATIVE_DOUBLE;
      using C = Column<double>;
      m.bodies.push_back({C(Extendible(s, "position", D, {3}, 256)), C(Extendible(s, "orientation", D, {4}, 256)),
                          C(Extendible(s, "velocity", D, {3}, 256)), C(Extendible(s, "angular_velocity", D, {3}, 256)),
                          C(Extendible(s, "force", D, {3}, 256)), C(Extendible(s, "torque", D, {3}, 256)),
                          C(Extendible(s, "drive_displacement", D, {3}, 256))});
    }
    m.time = Column<double>(Extendible(series, "time", H5::PredType::NATIVE_DOUBLE, {}, 1024));
    m.steps = Column<int64_t>(Extendible(series, "steps", H5::PredType::NATIVE_INT64, {}, 1024));
    m.bondsBroken = Column<int64_t>(Extendible(series, "bonds_broken", H5::PredType::NATIVE_INT64, {}, 1024));
    H5::Group en = series.createGroup("energy");
    for (const std::string& term : layout.energyTerms)
      m.energy.push_back(Column<double>(Extendible(en, term, H5::PredType::NATIVE_DOUBLE, {}, 1024)));
    m.residual = Column<double>(Extendible(en, "residual", H5::PredType::NATIVE_DOUBLE, {}, 1024));
    // Particles, spheres, bonds: fixed data.
    H5::Group parts = m.file.createGroup("/particles");
    m.particleCount = layout.particleId.size();
    m.sphereCount = layout.sphereRadius.size();
    writeFixed(parts, "id", H5::PredType::NATIVE_INT64, layout.particleId, {m.particleCount});
    writeFixed(parts, "type", H5::PredType::NATIVE_INT32, layout.particleType, {m.particleCount});
    writeFixed(parts, "radius", H5::PredType::NATIVE_DOUBLE, layout.particleRadius, {m.particleCount});
    writeStrings(parts, "type_names", layout.templateNames);
    writeFixed(parts, "sphere_particle", H5::PredType::NATIVE_INT32, layout.sphereParticle, {m.sphereCount});
    writeFixed(parts, "sphere_radius", H5::PredType::NATIVE_DOUBLE, layout.sphereRadius, {m.sphereCount});
    std::vector<int32_t> sphereType;
    for (int32_t p : layout.sphereParticle) sphereType.push_back(layout.particleType[static_cast<size_t>(p)]);
    writeFixed(parts, "sphere_type", H5::PredType::NATIVE_INT32, sphereType, {m.sphereCount});
    H5::Group bonds = m.file.createGroup("/bonds");
    m.bondCount = layout.bondEnds.size();
    std::vector<int32_t> ends;
    for (const auto& e : layout.bondEnds) ends.insert(ends.end(), {e[0], e[1]});
    writeFixed(bonds, "ends", H5::PredType::NATIVE_INT32, ends, {m.bondCount, 2});
    writeFixed(bonds, "type", H5::PredType::NATIVE_INT32, layout.bondType, {m.bondCount});
    writeStrings(bonds, "type_names", layout.bondTypeNames);
    // Frames.
    H5::Group fr = m.file.createGroup("/frames");
    const auto& D = H5::PredType::NATIVE_DOUBLE;
    m.frameTime = Extendible(fr, "time", D, {}, 64);
    if (m.particles) {
      m.pPos = Extendible(fr, "particle_position", D, {m.particleCount, 3}, 1);
      m.pOri = Extendible(fr, "particle_orientation", D, {m.particleCount, 4}, 1);
      m.pVel = Extendible(fr, "particle_velocity", D, {m.particleCount, 3}, 1);
      m.pAng = Extendible(fr, "particle_angular_velocity", D, {m.particleCount, 3}, 1);
      m.pActive = Extendible(fr, "particle_active", H5::PredType::NATIVE_UINT8, {m.particleCount}, 1);
      m.sPos = Extendible(fr, "sphere_position", D, {m.sphereCount, 3}, 1);
    }
    if (m.bonds) {
      m.bIntact = Extendible(fr, "bond_intact", H5::PredType::NATIVE_UINT8, {m.bondCount}, 1);
      m.bTime = Extendible(fr, "bond_break_time", D, {m.bondCount}, 1);
      m.bMode = Extendible(fr, "bond_break_mode", H5::PredType::NATIVE_INT8, {m.bondCount}, 1);
    }
    H5::Group fb = fr.createGroup("bodies");
    for (size_t i = 0; i < layout.bodies.size(); ++i)
      m.bodyVertices.push_back(Extendible(fb, layout.bodies[i].name, D, {m.vertexCounts[i], 3}, 1));
    m.flush();
  });
    if (beforePublish) beforePublish();
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw OutputError(path + ": cannot rename the temporary result file into place: " + errnoText(errno));
  } catch (...) {
    try {
      m.file.close();
    } catch (const H5::Exception&) {
    }
    std::remove(tmp.c_str());
    unregisterTemporaryFile(tmp);
    throw;
  }
  unregisterTemporaryFile(tmp);
  m.profile = WriterProfile{};  // the profile is of the appends, not of the set-up
}

ResultWriter::ResultWriter(const std::string& path, const ResultLayout& layout, const ResultAppendPoint& at,
                           bool writeParticles, bool writeBonds, double flushInterval)
    : m_impl(std::make_unique<Impl>()) {
  Impl& m = *m_impl;
  m.path = path;
  m.flushInterval = flushInterval;
  m.particles = writeParticles;
  m.bonds = writeBonds;
  if (at.seriesRows < 0 || at.frames < 0)
    throw OutputError(path + ": negative rows or frames to append at");
  const hsize_t rows = static_cast<hsize_t>(at.seriesRows), frames = static_cast<hsize_t>(at.frames);
  try {
    guarded(path, "cannot re-open the result file for appending", [&] {
      quietHdf5Errors();
      m.file = H5::H5File(path, H5F_ACC_RDWR);
      const auto& D = H5::PredType::NATIVE_DOUBLE;
      // The time series, body by body in the layout's order (the order of SeriesRow's vectors).
      H5::Group series = m.file.openGroup("/series");
      m.time = Column<double>(Extendible(series, "time", D, rows, path));
      m.steps = Column<int64_t>(Extendible(series, "steps", H5::PredType::NATIVE_INT64, rows, path));
      m.bondsBroken = Column<int64_t>(Extendible(series, "bonds_broken", H5::PredType::NATIVE_INT64, rows, path));
      H5::Group en = series.openGroup("energy");
      for (const std::string& term : layout.energyTerms) m.energy.push_back(Column<double>(Extendible(en, term, D, rows, path)));
      m.residual = Column<double>(Extendible(en, "residual", D, rows, path));
      H5::Group sbodies = series.openGroup("bodies");
      m.bodyCount = layout.bodies.size();
      for (const BodyLayout& b : layout.bodies) {
        H5::Group g = sbodies.openGroup(b.name);
        using C = Column<double>;
        m.bodies.push_back({C(Extendible(g, "position", D, rows, path)), C(Extendible(g, "orientation", D, rows, path)),
                            C(Extendible(g, "velocity", D, rows, path)), C(Extendible(g, "angular_velocity", D, rows, path)),
                            C(Extendible(g, "force", D, rows, path)), C(Extendible(g, "torque", D, rows, path)),
                            C(Extendible(g, "drive_displacement", D, rows, path))});
        m.vertexCounts.push_back(b.vertices.size());
      }
      // The frames.
      m.particleCount = layout.particleId.size();
      m.sphereCount = layout.sphereRadius.size();
      m.bondCount = layout.bondEnds.size();
      H5::Group fr = m.file.openGroup("/frames");
      m.frameTime = Extendible(fr, "time", D, frames, path);
      if (m.particles) {
        m.pPos = Extendible(fr, "particle_position", D, frames, path);
        m.pOri = Extendible(fr, "particle_orientation", D, frames, path);
        m.pVel = Extendible(fr, "particle_velocity", D, frames, path);
        m.pAng = Extendible(fr, "particle_angular_velocity", D, frames, path);
        m.pActive = Extendible(fr, "particle_active", H5::PredType::NATIVE_UINT8, frames, path);
        m.sPos = Extendible(fr, "sphere_position", D, frames, path);
      }
      if (m.bonds) {
        m.bIntact = Extendible(fr, "bond_intact", H5::PredType::NATIVE_UINT8, frames, path);
        m.bTime = Extendible(fr, "bond_break_time", D, frames, path);
        m.bMode = Extendible(fr, "bond_break_mode", H5::PredType::NATIVE_INT8, frames, path);
      }
      H5::Group fb = fr.openGroup("bodies");
      for (const BodyLayout& b : layout.bodies) m.bodyVertices.push_back(Extendible(fb, b.name, D, frames, path));
      m.rows = at.seriesRows;
      m.frames = at.frames;
      H5::Group root = m.file.openGroup("/");
      setStringAttr(root, "status", "running");
      m.flush();
    });
  } catch (...) {
    try {
      m.file.close();
    } catch (const H5::Exception&) {
    }
    throw;
  }
  m.profile = WriterProfile{};
}

ResultWriter::~ResultWriter() {
  // A destructor must not throw: a run that failed to write has reported it already.
  try {
    m_impl->flush();
    m_impl->wait();
  } catch (...) {
  }
  m_impl->thread.reset();
}

void ResultWriter::writeInBackground() {
  if (!m_impl->thread) m_impl->thread = std::make_unique<WriterThread>();
}

void ResultWriter::appendSeries(const SeriesRow& row) {
  Impl& m = *m_impl;
  if (m.thread) m.thread->check();
  guarded(m.path, "cannot write the time series", [&] {
    const Clock::time_point start = Clock::now();
    m.time.push(row.time);
    m.steps.push(row.steps);
    m.bondsBroken.push(row.bondsBroken);
    // Every energy column gets a value so that all series datasets keep one row count.
    for (size_t i = 0; i < m.energy.size(); ++i) m.energy[i].push(i < row.energy.size() ? row.energy[i] : std::nan(""));
    m.residual.push(row.energyResidual);
    for (size_t b = 0; b < m.bodyCount; ++b) {
      Impl::BodySeries& s = m.bodies[b];
      s.position.push(row.position[b]);
      const dem::Quat& q = row.orientation[b];
      const double qd[4] = {q.w(), q.x(), q.y(), q.z()};
      s.orientation.push(qd, 4);
      s.velocity.push(row.velocity[b]);
      s.angularVelocity.push(row.angularVelocity[b]);
      s.force.push(row.force[b]);
      s.torque.push(row.torque[b]);
      s.drive.push(row.driveDisplacement[b]);
    }
    ++m.rows;
    ++m.pendingRows;
    m.profile.series += secondsSince(start);
    if (m.pendingRows >= (m.thread ? kBackgroundBlockRows : kSeriesBufferRows)) m.writePending();
    m.flushIfDue();
  });
}

void ResultWriter::appendFrame(const FrameData& f) {
  Impl& m = *m_impl;
  if (m.thread) {
    appendFrame(FrameData(f));  // the thread's own copy
    return;
  }
  const Clock::time_point start = Clock::now();
  m.run("cannot write a frame", [&m, &f] { m.writeFrame(f); });
  ++m.frames;
  m.profile.frames += secondsSince(start);
  m.flushIfDue();
}

void ResultWriter::appendFrame(FrameData&& f) {
  Impl& m = *m_impl;
  if (!m.thread) {
    appendFrame(static_cast<const FrameData&>(f));
    return;
  }
  const Clock::time_point start = Clock::now();
  auto frame = std::make_shared<FrameData>(std::move(f));
  m.run("cannot write a frame", [&m, frame] { m.writeFrame(*frame); });
  ++m.frames;
  m.profile.frames += secondsSince(start);
  m.flushIfDue();
}

void ResultWriter::flush() {
  Impl& m = *m_impl;
  m.flush();
  m.wait();
}

void ResultWriter::setStatus(const std::string& status) {
  Impl& m = *m_impl;
  m.writePending();
  m.run("cannot write the status", [&m, status] {
    H5::Group root = m.file.openGroup("/");
    setStringAttr(root, "status", status);
  });
  m.flush();
  m.wait();
}

int64_t ResultWriter::frameCount() const { return m_impl->frames; }
int64_t ResultWriter::seriesCount() const { return m_impl->rows; }
int64_t ResultWriter::flushCount() const { return m_impl->flushes.load(); }
WriterProfile ResultWriter::profile() const {
  WriterProfile p = m_impl->profile;
  p.background = m_impl->thread ? m_impl->thread->busySeconds() : 0.0;
  return p;
}

std::vector<double> readResultSeries(const std::string& path, const std::string& dataset) {
  return guarded(path, ("cannot read " + dataset).c_str(), [&] {
    H5::Exception::dontPrint();
    H5::H5File file(path, H5F_ACC_RDONLY);
    H5::DataSet ds = file.openDataSet(dataset);
    const hssize_t n = ds.getSpace().getSimpleExtentNpoints();
    std::vector<double> out(static_cast<size_t>(n));
    if (n > 0) ds.read(out.data(), H5::PredType::NATIVE_DOUBLE);
    return out;
  });
}

std::string readResultAttribute(const std::string& path, const std::string& name) {
  return guarded(path, ("cannot read attribute " + name).c_str(), [&] {
    quietHdf5Errors();
    H5::H5File file(path, H5F_ACC_RDONLY);
    H5::Group root = file.openGroup("/");
    if (!root.attrExists(name)) return std::string();
    H5::Attribute a = root.openAttribute(name);
    if (a.getTypeClass() == H5T_INTEGER) {
      int v = 0;
      a.read(H5::PredType::NATIVE_INT, &v);
      return std::to_string(v);
    }
    std::string out;
    a.read(a.getStrType(), out);
    return out;
  });
}

std::string describeResultFile(const std::string& path) {
  return guarded(path, "cannot read the result file", [&] {
    quietHdf5Errors();
    H5::H5File file(path, H5F_ACC_RDONLY);
    std::ostringstream out;
    out << "file:            " << path << "\n";
    out << "schema_version:  " << readResultAttribute(path, "schema_version") << "\n";
    out << "scenario:        " << readResultAttribute(path, "scenario_name") << "\n";
    out << "status:          " << readResultAttribute(path, "status") << "\n";
    auto count = [&](const std::string& ds) -> hssize_t {
      if (!file.nameExists(ds)) return -1;
      return file.openDataSet(ds).getSpace().getSimpleExtentNpoints();
    };
    const std::vector<double> t = readResultSeries(path, "/series/time");
    out << "series rows:     " << t.size();
    if (!t.empty()) out << " (t = " << t.front() << " .. " << t.back() << " s)";
    out << "\n";
    const std::vector<double> ft = readResultSeries(path, "/frames/time");
    out << "frames:          " << ft.size();
    if (!ft.empty()) out << " (t = " << ft.front() << " .. " << ft.back() << " s)";
    out << "\n";
    out << "particles:       " << count("/particles/id") << "\n";
    out << "spheres:         " << count("/particles/sphere_radius") << "\n";
    out << "bonds:           " << std::max<hssize_t>(0, count("/bonds/type")) << "\n";
    H5::Group bodies = file.openGroup("/bodies");
    out << "bodies:         ";
    for (hsize_t i = 0; i < bodies.getNumObjs(); ++i) out << " " << bodies.getObjnameByIdx(i);
    out << "\n";
    if (file.nameExists("/series/bonds_broken")) {
      std::vector<double> b = readResultSeries(path, "/series/bonds_broken");
      out << "bonds broken:    " << (b.empty() ? 0.0 : b.back()) << "\n";
    }
    if (file.nameExists("/series/energy/residual")) {
      std::vector<double> r = readResultSeries(path, "/series/energy/residual");
      if (!r.empty()) out << "energy residual: " << r.back() << " J (last row)\n";
    }
    return out.str();
  });
}

}  // namespace app
