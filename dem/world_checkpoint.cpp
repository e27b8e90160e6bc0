// dem::World checkpoint (dem/world_checkpoint.h). One list of the evolving fields
// (visitState) serves both directions: an archive that appends the fields' bytes, and one
// that reads them back. Numbers are stored in the machine's own byte order and layout (a
// checkpoint is for resuming on the machine type that wrote it).
//
// The neighbour list, the wall-candidate lists and the cell grid are saved as they are rather
// than rebuilt on restore: a rebuild at another step than the running World's would move the
// next rebuild, and the pair stage's sums follow the list's order, so the results would differ
// in the last bits.
#include "dem/world_checkpoint.h"

#include <cstring>
#include <string>
#include <type_traits>

#include "dem/world_state.h"

namespace dem {

namespace {

constexpr char kMagic[8] = {'A', 'G', 'D', 'E', 'M', 'W', 'C', 'K'};
/// Raised whenever visitState changes (a field added, removed or reordered).
constexpr uint32_t kFormatVersion = 5;

/// FNV-1a, 64 bits, of the payload: a corrupted file is refused instead of stepped.
uint64_t checksum(const uint8_t* data, size_t size) {
  uint64_t h = 1469598103934665603ull;
  for (size_t k = 0; k < size; ++k) {
    h ^= data[k];
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  static constexpr bool kRestoring = false;
  void raw(const void* data, size_t size) {
    if (size == 0) return;  // an empty source may be a null pointer, which memcpy must not get
    const std::size_t at = bytes.size();
    bytes.resize(at + size);
    std::memcpy(bytes.data() + at, data, size);
  }
  /// Writes a container's length; returns it.
  size_t length(size_t n, const char* /*what*/) {
    const uint64_t v = n;
    raw(&v, sizeof v);
    return n;
  }
  std::vector<uint8_t> bytes;
};

class Reader {
 public:
  static constexpr bool kRestoring = true;
  explicit Reader(std::span<const uint8_t> data) : m_data(data) {}
  void raw(void* data, size_t size) {
    if (m_data.size() - m_at < size) throw CheckpointError("dem checkpoint: truncated (ends inside its data)");
    if (size == 0) return;
    std::memcpy(data, m_data.data() + m_at, size);
    m_at += size;
  }
  /// Reads a container's length; one that could not fit in the rest of the blob (every
  /// element takes at least a byte) is refused before anything is allocated.
  size_t length(size_t /*current*/, const char* what) {
    uint64_t v = 0;
    raw(&v, sizeof v);
    if (v > m_data.size() - m_at)
      throw CheckpointError(std::string("dem checkpoint: length of ") + what + " (" + std::to_string(v) +
                            ") exceeds the rest of the data (corrupted)");
    return static_cast<size_t>(v);
  }
  size_t remaining() const { return m_data.size() - m_at; }

 private:
  std::span<const uint8_t> m_data;
  size_t m_at = 0;
};

// ---- fields: one overload per type, each both ways ----

template <class A, class T, std::enable_if_t<std::is_arithmetic_v<T> || std::is_enum_v<T>, int> = 0>
void io(A& a, T& v) {
  a.raw(&v, sizeof v);
}
template <class A>
void io(A& a, Vec3& v) {
  for (int k = 0; k < 3; ++k) io(a, v[k]);
}
template <class A>
void io(A& a, Quat& q) {
  for (int k = 0; k < 4; ++k) io(a, q.coeffs()[k]);
}
template <class A, class T, size_t N>
void io(A& a, std::array<T, N>& v) {
  for (T& x : v) io(a, x);
}
template <class A, class T, size_t N>
void io(A& a, T (&v)[N]) {
  for (T& x : v) io(a, x);
}
template <class A>
void io(A& a, std::string& text) {
  const size_t n = a.length(text.size(), "a text");
  if constexpr (A::kRestoring) text.resize(n);
  if (n > 0) a.raw(text.data(), n);
}
template <class A>
void io(A& a, Transform& t) {
  io(a, t.position);
  io(a, t.rotation);
}
template <class A>
void io(A& a, WallMassModel& m) {
  io(a, m.inverseMass);
  io(a, m.referencePoint);
  for (int k = 0; k < 9; ++k) io(a, m.inverseInertia.data()[k]);
}
template <class A>
void io(A& a, WallWrench& w) {
  io(a, w.force);
  io(a, w.torque);
  io(a, w.power);
  io(a, w.contactCount);
}
template <class A>
void io(A& a, ContactLoadHistory& h) {
  io(a, h.normalElastic);
  io(a, h.normalDamping);
  io(a, h.tangentialSpring);
  io(a, h.tangentialDamping);
  io(a, h.rollingOnI);
  io(a, h.rollingOnJ);
  io(a, h.set);
}
template <class A>
void io(A& a, WallContact& c) {
  io(a, c.sphere);
  io(a, c.wall);
  io(a, c.normal);
  io(a, c.shear);
  io(a, c.overlap);
  io(a, c.history);
}
template <class A>
void io(A& a, BondBrokenEvent& e) {
  io(a, e.bondIndex);
  io(a, e.particleA);
  io(a, e.particleB);
  io(a, e.mode);
  io(a, e.time);
  io(a, e.position);
  io(a, e.strainEnergy);
  io(a, e.stressRatio);
}
template <class A>
void io(A& a, ParticleRemovedEvent& e) {
  io(a, e.particle);
  io(a, e.time);
  io(a, e.position);
  io(a, e.velocity);
  io(a, e.kineticTranslational);
  io(a, e.kineticRotational);
  io(a, e.potential);
  io(a, e.bondStrain);
  io(a, e.bondsRemoved);
}
template <class A>
void io(A& a, BondLoads& l) {
  io(a, l.forceOnA);
  io(a, l.torqueOnA);
  io(a, l.forceOnB);
  io(a, l.torqueOnB);
  io(a, l.axialForce);
  io(a, l.shearForce);
  io(a, l.torsion);
  io(a, l.bendingMoment);
  io(a, l.strainEnergy);
}
template <class A>
void io(A& a, EndLoadSum& e) {
  io(a, e.force);
  io(a, e.torque);
}
/// A whole block: its constants too (they are fixed, but a break changes the lane kinds and
/// counts, and the history rows live among them).
template <class A>
void io(A& a, BondBlock& b) {
  io(a, b.laneCount);
  io(a, b.parallelLaneCount);
  io(a, b.timoshenkoLaneCount);
  io(a, b.generalCount);
  io(a, b.offsetCount);
  io(a, b.maxParticle);
  io(a, b.lane);
  io(a, b.bond);
  io(a, b.particleA);
  io(a, b.particleB);
  for (auto& row : b.field) io(a, row);
  io(a, b.keep);
  io(a, b.dampingPower);
}
template <class A>
void io(A& a, EnergyTerms& e) {
  double* terms[] = {&e.kineticTranslational, &e.kineticRotational, &e.potentialGravity, &e.contactNormalElastic,
                     &e.contactTangentialElastic, &e.dissipatedNormalDamping, &e.dissipatedTangentialDamping,
                     &e.dissipatedFriction, &e.dissipatedRollingFriction, &e.workByWalls, &e.bondElastic,
                     &e.dissipatedBondDamping, &e.lostBondBreakage, &e.carriedOutOfDomain,
                     &e.contactElasticWork};
  for (double* t : terms) io(a, *t);
}

/// A list whose length the state decides (neighbour pairs, contacts, breaks).
template <class A, class T>
void ioList(A& a, std::vector<T>& v, const char* what) {
  const size_t n = a.length(v.size(), what);
  if constexpr (A::kRestoring) v.resize(n);
  for (T& x : v) io(a, x);
}

/// A list whose length the definition fixes (per particle, sphere, wall or bond): restored
/// only onto a World where it has the same length.
template <class A, class T>
void ioFixed(A& a, std::vector<T>& v, const char* what) {
  const size_t n = a.length(v.size(), what);
  if (n != v.size())
    throw CheckpointError(std::string("dem checkpoint: ") + what + ": " + std::to_string(n) +
                          " in the checkpoint, " + std::to_string(v.size()) + " in this world");
  for (T& x : v) io(a, x);
}

/// A per-item list that the first neighbour-list rebuild fills: empty before it, else of the
/// definition's length `count`.
template <class A, class T>
void ioFilledAtBuild(A& a, std::vector<T>& v, size_t count, const char* what) {
  ioList(a, v, what);
  if (!v.empty() && v.size() != count)
    throw CheckpointError(std::string("dem checkpoint: ") + what + ": " + std::to_string(v.size()) +
                          " in the checkpoint, " + std::to_string(count) + " in this world");
}

template <class A>
void ioWall(A& a, WallState& w) {
  io(a, w.planePoint);
  io(a, w.planeNormal);
  ioFixed(a, w.faceNormals, "wall face normals");
  io(a, w.faceNormalsRotation);
  ioList(a, w.activeTriangles, "wall active triangles");
  io(a, w.activeTrianglesValid);
  io(a, w.faceNormalsPartial);
  ioFixed(a, w.vertices, "wall vertices");
  ioFilledAtBuild(a, w.verticesAtBuild, w.vertices.size(), "wall vertices at the last rebuild");
  io(a, w.planePointAtBuild);
  io(a, w.planeNormalAtBuild);
  io(a, w.pose);
  io(a, w.linearVelocity);
  io(a, w.angularVelocity);
  io(a, w.poseChanged);
  io(a, w.movedSinceBuild);
  io(a, w.wrench);
  io(a, w.work);
  io(a, w.hasMassModel);
  io(a, w.massModel);
}

/// Every field of WorldState that the step reads and does not rebuild from the definition, or
/// that the facade reports. Scratch (rebuild buffers, chunk sums, the pair stage's per-pair
/// loads) is left: the step overwrites it before reading it. Any new evolving field of
/// WorldState belongs here, with kFormatVersion raised.
template <class A>
void visitState(A& a, WorldState& s) {
  io(a, s.time);
  io(a, s.stepCount);
  ioList(a, s.warnings, "warnings");
  io(a, s.lastStatus);
  settleStatusDetail(s);  // the text as the step would have written it (read: overwritten)
  io(a, s.lastStatusDetail);

  // Particles, and those the domain box took out (empty flags: no domain).
  ioList(a, s.particleActive, "particle active flags");
  ioList(a, s.sphereActive, "sphere active flags");
  io(a, s.removedParticleCount);
  io(a, s.bondsRemovedWithParticles);
  ioList(a, s.removedEvents, "particle removals of the last step");
  ioList(a, s.removedHistory, "particle removal history");
  // The integrator's per-coordinate masses: a removed particle's are zero (it rests).
  const size_t coordinates = 3 * s.position.size();
  ioFilledAtBuild(a, s.coordinateInvMass, coordinates, "per-coordinate inverse masses");
  ioFilledAtBuild(a, s.coordinateInvInertia, coordinates, "per-coordinate inverse inertias");
  ioFilledAtBuild(a, s.coordinateWeight, coordinates, "per-coordinate weights");
  ioFixed(a, s.position, "particle positions");
  ioFixed(a, s.orientation, "particle orientations");
  ioFixed(a, s.velocity, "particle velocities");
  ioFixed(a, s.angularMomentum, "particle angular momenta");
  ioFixed(a, s.angularVelocity, "particle angular velocities");
  // The forces of the last step: the first half step of the next one reads them.
  ioFixed(a, s.force, "particle forces");
  ioFixed(a, s.torque, "particle torques");
  // External loads: empty until World::setParticleLoad, then per particle.
  ioList(a, s.loadForce, "external forces");
  ioList(a, s.loadTorque, "external torques");
  if (s.loadForce.size() != s.loadTorque.size() || (!s.loadForce.empty() && s.loadForce.size() != s.position.size()))
    throw CheckpointError("dem checkpoint: external loads of " + std::to_string(s.loadForce.size()) +
                          " particles in a world of " + std::to_string(s.position.size()));

  // Spheres and the neighbour list as the running World had them (see the file comment).
  ioFixed(a, s.spherePos, "sphere positions");
  const size_t spheres = s.spherePos.size();
  ioFilledAtBuild(a, s.spherePosAtBuild, spheres, "sphere positions at the last rebuild");
  ioFilledAtBuild(a, s.spherePosAtWallBuild, spheres, "sphere positions at the last wall-list build");
  io(a, s.wallListRefreshCount);
  io(a, s.wallListRefreshedAlone);
  ioList(a, s.pairStart, "neighbour list rows");
  ioList(a, s.pairOther, "neighbour pairs");
  ioList(a, s.pairShear, "pair tangential displacements");
  ioList(a, s.pairLoadHistory, "pair loads of the last step (energy books)");
  ioList(a, s.pairEffRadius, "pair effective radii");
  ioList(a, s.pairEffMass, "pair effective masses");
  ioList(a, s.excludedPairs, "bonded sphere pairs");
  io(a, s.pairListVersion);
  ioFilledAtBuild(a, s.sphereMargin, spheres, "sphere margins");
  ioFilledAtBuild(a, s.sphereWide, spheres, "sphere wide marks");

  // Sphere-wall candidates and the contacts whose history the next step reads.
  ioList(a, s.wallCandStart, "wall candidate rows");
  ioList(a, s.wallCandWall, "wall candidate walls");
  ioList(a, s.wallCandTri, "wall candidate triangles");
  ioList(a, s.wallCandSpheres, "wall candidate spheres");
  ioList(a, s.wallContacts, "wall contacts");
  ioList(a, s.wallContactsPrev, "previous wall contacts");

  // Cell grid of the last rebuild (updateNeighborLists and the next rebuild's reuse read it).
  io(a, s.gridOrigin);
  io(a, s.cellSize);
  io(a, s.gridDims);
  ioList(a, s.cellStart, "grid cells");
  ioList(a, s.cellSpheres, "grid spheres");
  ioFilledAtBuild(a, s.sphereCell, spheres, "sphere cells");
  io(a, s.sphereBoundsLo);
  io(a, s.sphereBoundsHi);
  io(a, s.needRebuild);

  const size_t wallCount = a.length(s.walls.size(), "walls");
  if (wallCount != s.walls.size())
    throw CheckpointError("dem checkpoint: walls: " + std::to_string(wallCount) + " in the checkpoint, " +
                          std::to_string(s.walls.size()) + " in this world");
  for (WallState& w : s.walls) ioWall(a, w);

  // Bonds: states, the blocks (history rows, lane kinds after breaks, last loads), breaks.
  BondTable& bt = s.bonds;
  ioFixed(a, bt.state, "bond states");
  // The blocks' count shrinks as compactBondLanes takes broken lanes out.
  ioList(a, bt.blocks, "bond blocks");
  if (bt.blocks.size() > (bt.state.size() + kBondBlockSize - 1) / kBondBlockSize)
    throw CheckpointError("dem checkpoint: bond blocks: " + std::to_string(bt.blocks.size()) + " for " +
                          std::to_string(bt.state.size()) + " bonds");
  ioFixed(a, bt.slotOfBond, "bond lanes");
  io(a, bt.inactiveLanes);
  io(a, bt.historyOffset);
  ioFixed(a, bt.endLoadSums, "bond end load sums");
  io(a, bt.laneBondSteps);
  ioList(a, bt.loads, "bond loads");
  io(a, bt.loadsCurrent);
  ioList(a, bt.events, "bond breaks of the last step");
  ioList(a, bt.history, "bond break history");
  io(a, bt.intactCount);

  // Counters of the last step and the energy accumulators.
  io(a, s.pairContactCount);
  io(a, s.wallContactCount);
  io(a, s.maxStiffnessPerMass);
  io(a, s.maxOverlapRatio);
  io(a, s.energy);
  io(a, s.profile.rebuildCount);
  io(a, s.profile.stepCount);
}

/// The counts a World's definition fixes, stored ahead of the state so that a checkpoint of
/// another world is refused with figures rather than a length mismatch deep inside.
struct Counts {
  int64_t particles = 0, spheres = 0, walls = 0, bonds = 0;
  double timeStep = 0.0;
};

Counts countsOf(const WorldState& s) {
  return Counts{static_cast<int64_t>(s.position.size()), static_cast<int64_t>(s.spherePos.size()),
                static_cast<int64_t>(s.walls.size()), static_cast<int64_t>(s.bonds.state.size()), s.dt};
}

template <class A>
void ioCounts(A& a, Counts& c) {
  io(a, c.particles);
  io(a, c.spheres);
  io(a, c.walls);
  io(a, c.bonds);
  io(a, c.timeStep);
}

/// The restored lists index each other: refuse a blob whose indices would reach outside them.
void checkConsistency(const WorldState& s) {
  const size_t spheres = s.spherePos.size();
  auto fail = [](const std::string& what) { throw CheckpointError("dem checkpoint: inconsistent " + what); };
  const size_t pairs = s.pairOther.size();
  if (!s.pairStart.empty()) {
    if (s.pairStart.size() != spheres + 1 || s.pairStart.front() != 0 ||
        static_cast<size_t>(s.pairStart.back()) != pairs)
      fail("neighbour list rows");
    for (size_t i = 0; i + 1 < s.pairStart.size(); ++i)
      if (s.pairStart[i] > s.pairStart[i + 1]) fail("neighbour list rows");
  } else if (pairs != 0) {
    fail("neighbour list rows");
  }
  for (const int j : s.pairOther)
    if (j < 0 || static_cast<size_t>(j) >= spheres) fail("neighbour pairs");
  if (s.pairShear.size() != pairs || s.pairEffRadius.size() != pairs || s.pairEffMass.size() != pairs ||
      (!s.pairLoadHistory.empty() && s.pairLoadHistory.size() != pairs))
    fail("pair arrays");
  if ((!s.particleActive.empty() && s.particleActive.size() != s.position.size()) ||
      (!s.sphereActive.empty() && s.sphereActive.size() != spheres))
    fail("active flags");
  for (const ParticleRemovedEvent& e : s.removedHistory)
    if (e.particle < 0 || static_cast<size_t>(e.particle) >= s.position.size()) fail("particle removal history");
  const size_t candidates = s.wallCandWall.size();
  if (!s.wallCandStart.empty() &&
      (s.wallCandStart.size() != spheres + 1 || static_cast<size_t>(s.wallCandStart.back()) != candidates))
    fail("wall candidate rows");
  if (s.wallCandTri.size() != candidates) fail("wall candidate arrays");
  for (size_t k = 0; k < candidates; ++k) {
    const int w = s.wallCandWall[k];
    if (w < 0 || static_cast<size_t>(w) >= s.walls.size() ||
        s.wallCandTri[k] >= static_cast<int>(s.walls[static_cast<size_t>(w)].triangles.size()))
      fail("wall candidates");
  }
  for (const int i : s.wallCandSpheres)
    if (i < 0 || static_cast<size_t>(i) >= spheres) fail("wall candidate spheres");
  for (const auto* list : {&s.wallContacts, &s.wallContactsPrev})
    for (const WallContact& c : *list)
      if (c.sphere < 0 || static_cast<size_t>(c.sphere) >= spheres || c.wall < 0 ||
          static_cast<size_t>(c.wall) >= s.walls.size())
        fail("wall contacts");
  for (const int i : s.cellSpheres)
    if (i < 0 || static_cast<size_t>(i) >= spheres) fail("grid spheres");
  if (s.bonds.historyOffset != 0 && s.bonds.historyOffset != kHistoryRows) fail("bond history offset");
}

}  // namespace

std::vector<uint8_t> saveWorldState(const World& world) {
  // visitState takes the state by non-const reference for both directions; the Writer only
  // reads through it.
  WorldState& s = const_cast<WorldState&>(world.stateUnchecked());
  Writer out;
  out.raw(kMagic, sizeof kMagic);
  uint32_t version = kFormatVersion;
  io(out, version);
  Counts counts = countsOf(s);
  ioCounts(out, counts);
  const size_t payloadBegin = out.bytes.size();
  visitState(out, s);
  uint64_t sum = checksum(out.bytes.data() + payloadBegin, out.bytes.size() - payloadBegin);
  io(out, sum);
  return std::move(out.bytes);
}

void restoreWorldState(World& world, std::span<const uint8_t> blob) {
  WorldState& target = world.stateUnchecked();
  Reader in(blob);
  char magic[sizeof kMagic] = {};
  if (blob.size() < sizeof magic + sizeof(uint32_t)) throw CheckpointError("dem checkpoint: too short to be one");
  in.raw(magic, sizeof magic);
  if (std::memcmp(magic, kMagic, sizeof magic) != 0) throw CheckpointError("dem checkpoint: not a dem world checkpoint");
  uint32_t version = 0;
  io(in, version);
  if (version != kFormatVersion)
    throw CheckpointError("dem checkpoint: format version " + std::to_string(version) + ", this build reads " +
                          std::to_string(kFormatVersion));
  Counts saved;
  ioCounts(in, saved);
  const Counts here = countsOf(target);
  auto compare = [](const char* what, int64_t inBlob, int64_t inWorld) {
    if (inBlob != inWorld)
      throw CheckpointError(std::string("dem checkpoint of another world: ") + what + ": " + std::to_string(inBlob) +
                            " in the checkpoint, " + std::to_string(inWorld) + " in this world");
  };
  compare("particles", saved.particles, here.particles);
  compare("spheres", saved.spheres, here.spheres);
  compare("walls", saved.walls, here.walls);
  compare("bonds", saved.bonds, here.bonds);
  if (std::memcmp(&saved.timeStep, &here.timeStep, sizeof(double)) != 0)
    throw CheckpointError("dem checkpoint of another world: time step " + std::to_string(saved.timeStep) +
                          " s in the checkpoint, " + std::to_string(here.timeStep) + " s in this world");
  const size_t payloadBegin = blob.size() - in.remaining();
  if (in.remaining() < sizeof(uint64_t)) throw CheckpointError("dem checkpoint: truncated (no checksum)");
  const size_t payloadSize = in.remaining() - sizeof(uint64_t);
  uint64_t stored = 0;
  std::memcpy(&stored, blob.data() + payloadBegin + payloadSize, sizeof stored);
  if (checksum(blob.data() + payloadBegin, payloadSize) != stored)
    throw CheckpointError("dem checkpoint: checksum mismatch (corrupted or truncated)");

  // Into a copy, so that a refused blob leaves the World as it was.
  WorldState staged = target;
  Reader payload(blob.subspan(payloadBegin, payloadSize));
  visitState(payload, staged);
  if (payload.remaining() != 0)
    throw CheckpointError("dem checkpoint: " + std::to_string(payload.remaining()) + " bytes after the state");
  checkConsistency(staged);
  // The pair stage's incoming lists follow pairListVersion: rebuilt from the restored list.
  staged.pairIncomingVersion = -1;
  target = std::move(staged);
}

}  // namespace dem
