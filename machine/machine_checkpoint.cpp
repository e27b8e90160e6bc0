// Machine::saveState / restoreState: the state of machine/machine_state.h as bytes. A magic,
// a format version and the body count, the state, and a 64-bit FNV-1a checksum of it. Numbers
// are in the machine's own byte order (a checkpoint is for resuming on the kind of machine that
// wrote it).
#include <cstring>

#include "machine/machine.h"
#include "machine/machine_state.h"

namespace machine {

namespace {

constexpr char kMagic[8] = {'A', 'G', 'M', 'A', 'C', 'H', 'C', 'K'};
/// Raised whenever the saved fields change.
constexpr uint32_t kFormatVersion = 1;

uint64_t checksum(const uint8_t* data, std::size_t size) {
  uint64_t h = 1469598103934665603ull;
  for (std::size_t k = 0; k < size; ++k) h = (h ^ data[k]) * 1099511628211ull;
  return h;
}

class Writer {
 public:
  std::vector<uint8_t> bytes;
  // Not inlined: GCC 12 at -O3 follows the first few appends with their constant sizes and
  // warns (wrongly) of writes out of bounds.
  [[gnu::noinline]] void raw(const void* data, std::size_t size) {
    if (size == 0) return;  // an empty source may be a null pointer, which memcpy must not get
    const std::size_t at = bytes.size();
    bytes.resize(at + size);
    std::memcpy(bytes.data() + at, data, size);
  }
  template <class T>
  void value(const T& v) {
    raw(&v, sizeof v);
  }
  void vector(const Eigen::Vector3d& v) { raw(v.data(), 3 * sizeof(double)); }
};

class Reader {
 public:
  explicit Reader(std::span<const uint8_t> bytes) : m_bytes(bytes) {}
  void raw(void* data, std::size_t size) {
    if (m_bytes.size() - m_at < size) throw MachineError("machine checkpoint: truncated (ends inside its data)");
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
  Eigen::Vector3d vector() {
    Eigen::Vector3d v;
    raw(v.data(), 3 * sizeof(double));
    return v;
  }
  std::size_t remaining() const { return m_bytes.size() - m_at; }

 private:
  std::span<const uint8_t> m_bytes;
  std::size_t m_at = 0;
};

}  // namespace

std::vector<uint8_t> Machine::saveState() const {
  const detail::MachineState state = captureState();
  Writer out;
  out.raw(kMagic, sizeof kMagic);
  out.value(kFormatVersion);
  out.value(static_cast<uint64_t>(state.bodies.size()));
  const std::size_t payloadBegin = out.bytes.size();
  out.value(state.time);
  out.value(state.stepCount);
  out.value(state.badStepCount);
  for (const detail::BodyState& s : state.bodies) {
    out.value(static_cast<uint64_t>(s.name.size()));
    out.raw(s.name.data(), s.name.size());
    out.value(s.motion);
    out.vector(s.bodyPose.position);
    out.raw(s.bodyPose.orientation.coeffs().data(), 4 * sizeof(double));
    for (const Eigen::Vector3d& v : s.vectors) out.vector(v);
    for (const double v : s.numbers) out.value(v);
    for (const double v : s.worldTransform) out.value(v);
    for (const double v : s.interpolationTransform) out.value(v);
    for (const Eigen::Vector3d& v : s.bulletVectors) out.vector(v);
  }
  out.value(checksum(out.bytes.data() + payloadBegin, out.bytes.size() - payloadBegin));
  return std::move(out.bytes);
}

void Machine::restoreState(std::span<const uint8_t> blob) {
  Reader header(blob);
  char magic[sizeof kMagic] = {};
  header.raw(magic, sizeof magic);
  if (std::memcmp(magic, kMagic, sizeof magic) != 0) throw MachineError("machine checkpoint: not a machine checkpoint");
  const auto version = header.value<uint32_t>();
  if (version != kFormatVersion)
    throw MachineError("machine checkpoint: format version " + std::to_string(version) + ", this build reads " +
                       std::to_string(kFormatVersion));
  const auto bodyCount = header.value<uint64_t>();
  if (bodyCount != static_cast<uint64_t>(this->bodyCount()))
    throw MachineError("machine checkpoint of another machine: bodies: " + std::to_string(bodyCount) +
                       " in the checkpoint, " + std::to_string(this->bodyCount()) + " in this machine");
  if (header.remaining() < sizeof(uint64_t)) throw MachineError("machine checkpoint: truncated (no checksum)");
  const std::size_t payloadBegin = blob.size() - header.remaining();
  const std::size_t payloadSize = header.remaining() - sizeof(uint64_t);
  uint64_t stored = 0;
  std::memcpy(&stored, blob.data() + payloadBegin + payloadSize, sizeof stored);
  if (checksum(blob.data() + payloadBegin, payloadSize) != stored)
    throw MachineError("machine checkpoint: checksum mismatch (corrupted or truncated)");

  Reader in(blob.subspan(payloadBegin, payloadSize));
  detail::MachineState state;
  state.time = in.value<double>();
  state.stepCount = in.value<long long>();
  state.badStepCount = in.value<long long>();
  state.bodies.resize(static_cast<std::size_t>(bodyCount));
  for (detail::BodyState& s : state.bodies) {
    const auto nameLength = in.value<uint64_t>();
    if (nameLength > in.remaining()) throw MachineError("machine checkpoint: truncated (in a body name)");
    s.name.resize(static_cast<std::size_t>(nameLength));
    in.raw(s.name.data(), s.name.size());
    s.motion = in.value<uint8_t>();
    s.bodyPose.position = in.vector();
    in.raw(s.bodyPose.orientation.coeffs().data(), 4 * sizeof(double));
    for (Eigen::Vector3d& v : s.vectors) v = in.vector();
    for (double& v : s.numbers) v = in.value<double>();
    for (double& v : s.worldTransform) v = in.value<double>();
    for (double& v : s.interpolationTransform) v = in.value<double>();
    for (Eigen::Vector3d& v : s.bulletVectors) v = in.vector();
  }
  if (in.remaining() != 0)
    throw MachineError("machine checkpoint: " + std::to_string(in.remaining()) + " bytes after the state");
  applyState(state);
}

}  // namespace machine
