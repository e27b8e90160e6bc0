// Simulation::saveState / restoreState: one blob of three parts, each with its own checks,
//   magic "AGCOUPCK", format version,
//   the DEM world's checkpoint (dem/world_checkpoint.h) and the machine's
//   (machine::Machine::saveState), each preceded by its length,
//   the coupling's own state (per binding the wrench history the next prediction reads, the
//   energy reference, the advance count), and a 64-bit FNV-1a checksum of everything before it.
// Numbers are in the machine's own byte order.
#include <array>
#include <cstring>
#include <string>

#include "coupling/simulation.h"
#include "coupling/simulation_binding_state.h"
#include "dem/world_checkpoint.h"

namespace coupling {

namespace {

constexpr char kMagic[8] = {'A', 'G', 'C', 'O', 'U', 'P', 'C', 'K'};
/// Raised whenever the saved fields change.
constexpr uint32_t kFormatVersion = 1;

uint64_t checksum(const uint8_t* data, size_t size) {
  uint64_t h = 1469598103934665603ull;
  for (size_t k = 0; k < size; ++k) h = (h ^ data[k]) * 1099511628211ull;
  return h;
}

class Writer {
 public:
  std::vector<uint8_t> bytes;
  // Not inlined: GCC 12 at -O3 follows the first appends with their constant sizes and warns
  // (wrongly) of writes out of bounds.
  [[gnu::noinline]] void raw(const void* data, size_t size) {
    if (size == 0) return;  // an empty source may be a null pointer, which memcpy must not get
    const size_t at = bytes.size();
    bytes.resize(at + size);
    std::memcpy(bytes.data() + at, data, size);
  }
  template <class T>
  void value(const T& v) {
    raw(&v, sizeof v);
  }
  void vector(const dem::Vec3& v) { raw(v.data(), 3 * sizeof(double)); }
  void blob(const std::vector<uint8_t>& b) {
    value(static_cast<uint64_t>(b.size()));
    raw(b.data(), b.size());
  }
};

class Reader {
 public:
  explicit Reader(std::span<const uint8_t> bytes) : m_bytes(bytes) {}
  void raw(void* data, size_t size) {
    if (m_bytes.size() - m_at < size) throw CouplingError("coupling checkpoint: truncated (ends inside its data)");
    if (size == 0) return;
    std::memcpy(data, m_bytes.data() + m_at, size);
    m_at += size;
  }
  template <class T>
  T value() {
    T v{};
    raw(&v, sizeof v);
    return v;
  }
  dem::Vec3 vector() {
    dem::Vec3 v;
    raw(v.data(), 3 * sizeof(double));
    return v;
  }
  std::span<const uint8_t> blob(const char* what) {
    const auto size = value<uint64_t>();
    if (size > m_bytes.size() - m_at)
      throw CouplingError(std::string("coupling checkpoint: length of the ") + what + " exceeds the data (corrupted)");
    const std::span<const uint8_t> part = m_bytes.subspan(m_at, static_cast<size_t>(size));
    m_at += static_cast<size_t>(size);
    return part;
  }
  size_t remaining() const { return m_bytes.size() - m_at; }

 private:
  std::span<const uint8_t> m_bytes;
  size_t m_at = 0;
};

/// The ledger's numbers in one list, for both directions.
template <class Ledger>
auto ledgerNumbers(Ledger& l) {
  return std::array{&l.time, &l.particleKineticTranslational, &l.particleKineticRotational, &l.particlePotential,
                    &l.contactNormalStrain, &l.contactTangentialStrain, &l.bondStrain, &l.dissipatedNormalDamping,
                    &l.dissipatedTangentialDamping, &l.dissipatedFriction, &l.dissipatedRollingFriction,
                    &l.dissipatedBondDamping, &l.lostBondBreakage, &l.workByWalls, &l.workByUnboundWalls,
                    &l.bodyKinetic, &l.bodyPotential, &l.driveWork, &l.stored, &l.dissipated, &l.total,
                    &l.referenceTotal, &l.residual, &l.energyExchanged, &l.relativeResidual};
}

void writeLedger(Writer& out, const EnergyLedger& l) {
  for (const double* v : ledgerNumbers(l)) out.value(*v);
  out.value(static_cast<uint64_t>(l.bodies.size()));
  for (const BodyEnergy& b : l.bodies) {
    out.value(static_cast<uint64_t>(b.name.size()));
    out.raw(b.name.data(), b.name.size());
    out.value(static_cast<int32_t>(b.motion));
    for (const double v : {b.kinetic, b.potential, b.workOnParticles, b.driveWork}) out.value(v);
  }
}

EnergyLedger readLedger(Reader& in) {
  EnergyLedger l;
  for (double* v : ledgerNumbers(l)) *v = in.value<double>();
  const auto count = in.value<uint64_t>();
  if (count > in.remaining()) throw CouplingError("coupling checkpoint: corrupted ledger");
  l.bodies.resize(static_cast<size_t>(count));
  for (BodyEnergy& b : l.bodies) {
    const auto nameLength = in.value<uint64_t>();
    if (nameLength > in.remaining()) throw CouplingError("coupling checkpoint: corrupted ledger");
    b.name.resize(static_cast<size_t>(nameLength));
    in.raw(b.name.data(), b.name.size());
    b.motion = static_cast<machine::MotionType>(in.value<int32_t>());
    for (double* v : {&b.kinetic, &b.potential, &b.workOnParticles, &b.driveWork}) *v = in.value<double>();
  }
  return l;
}

}  // namespace

std::vector<uint8_t> Simulation::saveState() const {
  Writer out;
  out.raw(kMagic, sizeof kMagic);
  out.value(kFormatVersion);
  out.blob(dem::saveWorldState(*m_world));
  out.blob(m_machine.saveState());
  out.value(static_cast<int32_t>(m_substeps));
  out.value(static_cast<uint64_t>(m_bindings.size()));
  for (size_t b = 0; b < m_bindings.size(); ++b) {
    const BindingState& st = m_bindingStates[b];
    out.value(static_cast<int32_t>(m_bindings[b].body));
    out.value(static_cast<int32_t>(m_bindings[b].wall.index));
    for (const dem::Vec3* v : {&st.last.force, &st.last.torque, &st.previous.force, &st.previous.torque,
                               &st.lastCentre, &st.previousCentre, &st.applied.force, &st.applied.torque})
      out.vector(*v);
  }
  out.value(static_cast<uint8_t>(m_hasReference ? 1 : 0));
  if (m_hasReference) writeLedger(out, m_reference);
  out.value(m_profile.advanceCount);
  out.value(checksum(out.bytes.data(), out.bytes.size()));
  return std::move(out.bytes);
}

void Simulation::restoreState(std::span<const uint8_t> blob) {
  if (blob.size() < sizeof kMagic + sizeof(uint32_t) + sizeof(uint64_t))
    throw CouplingError("coupling checkpoint: too short to be one");
  if (std::memcmp(blob.data(), kMagic, sizeof kMagic) != 0)
    throw CouplingError("coupling checkpoint: not a coupled-run checkpoint");
  uint32_t version = 0;
  std::memcpy(&version, blob.data() + sizeof kMagic, sizeof version);
  if (version != kFormatVersion)
    throw CouplingError("coupling checkpoint: format version " + std::to_string(version) + ", this build reads " +
                        std::to_string(kFormatVersion));
  const size_t bodySize = blob.size() - sizeof(uint64_t);
  uint64_t stored = 0;
  std::memcpy(&stored, blob.data() + bodySize, sizeof stored);
  if (checksum(blob.data(), bodySize) != stored)
    throw CouplingError("coupling checkpoint: checksum mismatch (corrupted or truncated)");

  // Read and check the coupling's part before either module is touched.
  Reader in(blob.first(bodySize));
  char skip[sizeof kMagic + sizeof(uint32_t)];
  in.raw(skip, sizeof skip);
  const std::span<const uint8_t> worldBlob = in.blob("DEM world's state");
  const std::span<const uint8_t> machineBlob = in.blob("machine's state");
  const auto substeps = in.value<int32_t>();
  if (substeps != m_substeps)
    throw CouplingError("coupling checkpoint of another run: demStepsPerMachineStep = " + std::to_string(substeps) +
                        " in the checkpoint, " + std::to_string(m_substeps) + " in this simulation");
  const auto bindingCount = in.value<uint64_t>();
  if (bindingCount != m_bindings.size())
    throw CouplingError("coupling checkpoint of another run: bound parts: " + std::to_string(bindingCount) +
                        " in the checkpoint, " + std::to_string(m_bindings.size()) + " in this simulation");
  std::vector<BindingState> states = m_bindingStates;
  for (size_t b = 0; b < m_bindings.size(); ++b) {
    const auto body = in.value<int32_t>();
    const auto wall = in.value<int32_t>();
    if (body != m_bindings[b].body || wall != m_bindings[b].wall.index)
      throw CouplingError("coupling checkpoint of another run: binding " + std::to_string(b) + " joins body " +
                          std::to_string(body) + " and wall " + std::to_string(wall) + " in the checkpoint, body " +
                          std::to_string(m_bindings[b].body) + " and wall " + std::to_string(m_bindings[b].wall.index) +
                          " in this simulation");
    BindingState& st = states[b];
    for (dem::Vec3* v : {&st.last.force, &st.last.torque, &st.previous.force, &st.previous.torque, &st.lastCentre,
                         &st.previousCentre, &st.applied.force, &st.applied.torque})
      *v = in.vector();
  }
  const bool hasReference = in.value<uint8_t>() != 0;
  const EnergyLedger reference = hasReference ? readLedger(in) : EnergyLedger{};
  const auto advanceCount = in.value<int64_t>();
  if (in.remaining() != 0)
    throw CouplingError("coupling checkpoint: " + std::to_string(in.remaining()) + " bytes after the state");

  // The modules, each of which refuses a blob without changing anything; the world is put
  // back if the machine refuses its part.
  const std::vector<uint8_t> worldBefore = dem::saveWorldState(*m_world);
  dem::restoreWorldState(*m_world, worldBlob);
  try {
    m_machine.restoreState(machineBlob);
  } catch (...) {
    dem::restoreWorldState(*m_world, worldBefore);
    throw;
  }
  m_bindingStates = std::move(states);
  m_hasReference = hasReference;
  m_reference = reference;
  m_profile.advanceCount = advanceCount;
}

}  // namespace coupling
