// The domain box (WorldDef::domain; docs/dem.md, "The domain"): a particle whose centre of mass
// leaves it is taken out of the run at the end of the step. It stays in the arrays (its index
// and output rows stay valid) but no longer moves, touches or pulls anything: velocity and
// angular momentum zero, no gravity (its per-coordinate weight and inverse mass are zeroed), no
// load, its spheres out of the neighbour lists (the next step rebuilds them without it), its
// intact bonds removed. What it carried (kinetic, potential, the strain of those bonds, all at
// the end of the step, the state the ledger would have read) is booked in
// EnergyTerms::carriedOutOfDomain, so that the books stay balanced.
//
// The check is one straight loop over the centres of mass, in the integrator's thread parts
// (any split gives the same answer: an OR of per-particle tests); the removals, rare, run on
// one thread in particle order, so the results are the same for every thread count.
#include <algorithm>
#include <sstream>

#include "dem/bond_internal.h"
#include "dem/dem.h"
#include "dem/parallel.h"
#include "dem/world_state.h"

namespace dem {

namespace {

/// 1 if an active particle of [begin, end) has its centre of mass outside [lo, hi] (NaN is not
/// outside: the step reports it as non-finite). Flat x, y, z coordinates; an integer OR, so that
/// the loop vectorises.
AGRIDEM_HOT_CLONES uint64_t anyOutside(int begin, int end, const double* __restrict position,
                                       const uint8_t* __restrict active, const double* lo, const double* hi) {
  uint64_t outside = 0;
  const double lx = lo[0], ly = lo[1], lz = lo[2], hx = hi[0], hy = hi[1], hz = hi[2];
  for (int i = begin; i < end; ++i) {
    const double x = position[3 * i], y = position[3 * i + 1], z = position[3 * i + 2];
    const uint64_t out = static_cast<uint64_t>(x < lx) | static_cast<uint64_t>(x > hx) |
                         static_cast<uint64_t>(y < ly) | static_cast<uint64_t>(y > hy) |
                         static_cast<uint64_t>(z < lz) | static_cast<uint64_t>(z > hz);
    outside |= out & active[i];
  }
  return outside;
}

/// Whether any active particle is outside the box, in the integrator's parts on the threads.
bool anyParticleOutside(const WorldState& s) {
  const int n = static_cast<int>(s.position.size());
  const int parts =
      std::max(1, std::min(stageThreads(s, n / kIntegratorItemsPerWorkItem), n / kParticlesPerThreadPart));
  uint64_t outsidePart[kMaxThreads] = {};
  const double* lo = s.def.domain.min.data();
  const double* hi = s.def.domain.max.data();
  forEachChunk(parts, parts, [&](int p) {
    int begin = 0, end = 0;
    splitRange(n, parts, p, 8, &begin, &end);
    outsidePart[p] = anyOutside(begin, end, s.position.data()->data(), s.particleActive.data(), lo, hi);
  });
  uint64_t outside = 0;
  for (int p = 0; p < parts; ++p) outside |= outsidePart[p];
  return outside != 0;
}

/// Removes intact bond k with its particle: no break event (not broken by load), its lane off,
/// its contact exclusions gone, and its loads of this step taken off the end that stays, so
/// that the next step's first half kick does not give it the other half of a bond that is gone
/// (Verlet's kicks are the two halves of each step's impulse). Returns its strain energy of
/// this step (unit: J).
double removeBond(WorldState& s, int k) {
  BondTable& bt = s.bonds;
  int lane = 0;
  BondBlock& blk = blockOfBond(bt, k, &lane);
  const double strain = blk.field[kStrainEnergy][lane];
  const auto& f = blk.field;
  const Vec3 forceOnB(f[kForceOnBX][lane], f[kForceOnBX + 1][lane], f[kForceOnBX + 2][lane]);
  const int endA = bt.particleA[k], endB = bt.particleB[k];
  if (s.particleActive[endA]) {
    s.force[endA] += forceOnB;  // the bond's force on A was -forceOnB
    s.torque[endA] -= Vec3(f[kTorqueOnAX][lane], f[kTorqueOnAX + 1][lane], f[kTorqueOnAX + 2][lane]);
  }
  if (s.particleActive[endB]) {
    s.force[endB] -= forceOnB;
    s.torque[endB] -= Vec3(f[kTorqueOnBX][lane], f[kTorqueOnBX + 1][lane], f[kTorqueOnBX + 2][lane]);
  }
  bt.state[k] = BondState::Broken;
  retireBondLane(bt, blk, lane);
  --bt.intactCount;
  ++s.bondsRemovedWithParticles;
  const int a = bt.particleA[k], b = bt.particleB[k];
  for (int i = s.firstSphere[a]; i < s.firstSphere[a + 1]; ++i) {
    for (int j = s.firstSphere[b]; j < s.firstSphere[b + 1]; ++j) {
      auto it = std::lower_bound(s.excludedPairs.begin(), s.excludedPairs.end(), pairKey(i, j));
      if (it != s.excludedPairs.end() && *it == pairKey(i, j)) s.excludedPairs.erase(it);
    }
  }
  return strain;
}

}  // namespace

void checkParticlesInsideDomain(const WorldState& s) {
  const DomainBox& box = s.def.domain;
  if (!box.enabled) return;
  std::ostringstream out;
  int outside = 0;
  for (size_t i = 0; i < s.position.size(); ++i) {
    if (box.contains(s.position[i])) continue;
    if (++outside <= 10) {
      const Vec3& p = s.position[i];
      out << "\n  particles[" << i << "]: centre of mass = (" << p.x() << ", " << p.y() << ", " << p.z()
          << ") m: must be inside the domain box (" << box.min.x() << ", " << box.min.y() << ", " << box.min.z()
          << ") .. (" << box.max.x() << ", " << box.max.y() << ", " << box.max.z() << ") m";
    }
  }
  if (outside == 0) return;
  if (outside > 10) out << "\n  ... and " << outside - 10 << " more";
  throw DefinitionError("invalid DEM definition (" + std::to_string(outside) + " particles outside the domain):" +
                        out.str());
}

void removeParticlesOutsideDomain(WorldState& s) {
  if (!s.def.domain.enabled || s.removedParticleCount == static_cast<int>(s.position.size())) return;
  if (!anyParticleOutside(s)) return;
  const int n = static_cast<int>(s.position.size());
  std::vector<int> removed;
  for (int i = 0; i < n; ++i) {
    if (!s.particleActive[i] || s.def.domain.contains(s.position[i])) continue;
    ParticleRemovedEvent e;
    e.particle = i;
    e.time = s.time;
    e.position = s.position[i];
    e.velocity = s.velocity[i];
    e.kineticTranslational = 0.5 * s.mass[i] * s.velocity[i].squaredNorm();
    e.kineticRotational = 0.5 * s.angularMomentum[i].dot(s.angularVelocity[i]);
    e.potential = -s.mass[i] * s.def.gravity.dot(s.position[i]);
    s.removedEvents.push_back(e);
    removed.push_back(i);
    s.particleActive[i] = 0;
    for (int k = s.firstSphere[i]; k < s.firstSphere[i + 1]; ++k) s.sphereActive[k] = 0;
    s.velocity[i] = Vec3::Zero();
    s.angularMomentum[i] = Vec3::Zero();
    s.angularVelocity[i] = Vec3::Zero();
    s.force[i] = Vec3::Zero();
    s.torque[i] = Vec3::Zero();
    for (int a = 0; a < 3; ++a) {
      s.coordinateInvMass[3 * i + a] = 0.0;
      s.coordinateInvInertia[3 * i + a] = 0.0;
      s.coordinateWeight[3 * i + a] = 0.0;
    }
    if (!s.loadForce.empty()) {
      s.loadForce[i] = Vec3::Zero();
      s.loadTorque[i] = Vec3::Zero();
    }
    ++s.removedParticleCount;
  }
  // Their intact bonds, in bond order; a bond between two particles removed in this step is
  // booked with the first of its ends.
  BondTable& bt = s.bonds;
  for (size_t k = 0; k < bt.particleA.size(); ++k) {
    if (bt.state[k] != BondState::Intact) continue;
    const int a = bt.particleA[k], b = bt.particleB[k];
    if (s.particleActive[a] && s.particleActive[b]) continue;
    const int end = s.particleActive[a] ? b : (s.particleActive[b] ? a : std::min(a, b));
    const auto it = std::lower_bound(removed.begin(), removed.end(), end);
    ParticleRemovedEvent& e = s.removedEvents[static_cast<size_t>(it - removed.begin())];
    const double strain = removeBond(s, static_cast<int>(k));
    e.bondStrain += strain;
    ++e.bondsRemoved;
    // This step's stored bond energy no longer holds it: it is carried out instead.
    s.energy.bondElastic -= strain;
  }
  bt.loadsCurrent = false;
  for (const ParticleRemovedEvent& e : s.removedEvents) {
    s.energy.carriedOutOfDomain += e.energy();
    s.removedHistory.push_back(e);
  }
  // Their spheres leave the lists at the next step's broadphase (before its contacts).
  s.needRebuild = true;
}

std::span<const uint8_t> World::particleActive() const { return m_state->particleActive; }
int World::removedParticleCount() const { return m_state->removedParticleCount; }
std::span<const ParticleRemovedEvent> World::particleRemovedEvents() const { return m_state->removedEvents; }
std::span<const ParticleRemovedEvent> World::particleRemovalHistory() const { return m_state->removedHistory; }
int World::bondsRemovedWithParticles() const { return m_state->bondsRemovedWithParticles; }
int World::brokenBondCount() const { return static_cast<int>(m_state->bonds.history.size()); }

}  // namespace dem
