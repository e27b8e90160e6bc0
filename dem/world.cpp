// dem::World: creation from a validated WorldDef, the step pipeline, and read-only views.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#if defined(__x86_64__)
#include <x86intrin.h>
#endif

#include "dem/dem.h"
#include "dem/parallel.h"
#include "dem/templates.h"
#include "dem/validate.h"
#include "dem/world_state.h"

namespace dem {

namespace {

using Clock = std::chrono::steady_clock;

int64_t clockNanoseconds() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

/// The stage timers' clock. On x86-64 the time-stamp counter (a constant rate on the
/// processors of the last fifteen years, and cheaper to read than steady_clock on a VM; seven
/// reads a step), turned into seconds by its rate against steady_clock over the World's life;
/// elsewhere steady_clock in ns.
uint64_t stageClock() {
#if AGRIDEM_X86_AVX2
  return __rdtsc();
#else
  return static_cast<uint64_t>(clockNanoseconds());
#endif
}

/// 1 if v is NaN or infinite (exponent bits all ones), else 0: OR-ed over a loop, an integer
/// test that keeps it vectorised (a floating-point sum or max would not).
AGRIDEM_ALWAYS_INLINE uint64_t nonFiniteBit(double v) {
  return static_cast<uint64_t>(((doubleBits(v) >> 52) & 0x7ff) == 0x7ff);
}

// The straight loops of the integrator for worlds of single spheres (s.allSingleSpheres;
// sphere index = particle index), over the coordinates as flat arrays: Vec3 is three packed
// doubles, Quat four (x, y, z, w), so coordinate a of particle i is at 3 i + a. Restrict
// parameters: the arrays do not alias, which the vectoriser must be told.

/// First half step of the translation and the spin over the coordinates (integrateHalf1's
/// isotropic branch); with WriteSpheres (sphere index = particle index) the sphere centres too.
/// Returns 1 if a position or angular velocity is not finite. In a world with clumps the
/// clumps' coordinates run here as well, with 1/I = 0 (their spin is integrateClumpsHalf1's).
template <bool WriteSpheres>
AGRIDEM_ALWAYS_INLINE uint64_t coordinateHalf1(int coordinateCount, double dt, double* __restrict position,
                                               double* __restrict velocity, double* __restrict angularMomentum,
                                               double* __restrict angularVelocity, double* __restrict force,
                                               double* __restrict torque, double* __restrict spherePos,
                                               const double* __restrict invMass, const double* __restrict invInertia,
                                               const double* __restrict weight) {
  const double halfDt = 0.5 * dt;
  uint64_t nonFinite = 0;
  for (int k = 0; k < coordinateCount; ++k) {
    velocity[k] += halfDt * invMass[k] * force[k];
    position[k] += dt * velocity[k];
    angularMomentum[k] += halfDt * torque[k];
    angularVelocity[k] = invInertia[k] * angularMomentum[k];
    if constexpr (WriteSpheres) spherePos[k] = position[k];
    // Forces of this step start from gravity.
    force[k] = weight[k];
    torque[k] = 0.0;
    nonFinite |= nonFiniteBit(position[k]) | nonFiniteBit(angularVelocity[k]);
  }
  return nonFinite;
}

AGRIDEM_HOT_CLONES uint64_t sphereHalf1(int coordinateCount, double dt, double* __restrict position,
                                        double* __restrict velocity, double* __restrict angularMomentum,
                                        double* __restrict angularVelocity, double* __restrict force,
                                        double* __restrict torque, double* __restrict spherePos,
                                        const double* __restrict invMass, const double* __restrict invInertia,
                                        const double* __restrict weight) {
  return coordinateHalf1<true>(coordinateCount, dt, position, velocity, angularMomentum, angularVelocity, force, torque,
                               spherePos, invMass, invInertia, weight);
}

AGRIDEM_HOT_CLONES uint64_t particleHalf1(int coordinateCount, double dt, double* __restrict position,
                                          double* __restrict velocity, double* __restrict angularMomentum,
                                          double* __restrict angularVelocity, double* __restrict force,
                                          double* __restrict torque, const double* __restrict invMass,
                                          const double* __restrict invInertia, const double* __restrict weight) {
  return coordinateHalf1<false>(coordinateCount, dt, position, velocity, angularMomentum, angularVelocity, force,
                                torque, nullptr, invMass, invInertia, weight);
}

/// Orientation update q <- exp(dt w) q by quatFromRotationVector's series form for every
/// sphere that turns by less than 0.01 rad in the step; the others are left as they are, and
/// their count returned (the caller gives them the exact form: sphereTurnExact). The choice
/// is made sphere by sphere, so that it does not depend on how the spheres are split.
AGRIDEM_HOT_CLONES int sphereTurn(int particleCount, double dt, const double* __restrict angularVelocity,
                                  double* __restrict orientation) {
  // Most steps no sphere turns that far: a first pass finds out, and the turn then runs without
  // the selects (half the instructions of the select form in the bonded benchmark).
  uint64_t anyLargeTurn = 0;
  for (int k = 0; k < 3 * particleCount; k += 3) {
    const double px = dt * angularVelocity[k], py = dt * angularVelocity[k + 1], pz = dt * angularVelocity[k + 2];
    anyLargeTurn |= static_cast<uint64_t>(px * px + py * py + pz * pz >= 1e-4);
  }
  if (!anyLargeTurn) {
    for (int i = 0; i < particleCount; ++i) {
      const double px = dt * angularVelocity[3 * i], py = dt * angularVelocity[3 * i + 1],
                   pz = dt * angularVelocity[3 * i + 2];
      const double angle2 = px * px + py * py + pz * pz;
      const double c = 1.0 - angle2 * (1.0 / 8.0) + angle2 * angle2 * (1.0 / 384.0);
      const double k = 0.5 - angle2 * (1.0 / 48.0) + angle2 * angle2 * (1.0 / 3840.0);
      const double rx = k * px, ry = k * py, rz = k * pz;
      double* q = orientation + 4 * i;
      const double qx = q[0], qy = q[1], qz = q[2], qw = q[3];
      // (c, r) * q: w = c q_w - r.q_v, v = c q_v + q_w r + r x q_v (as below).
      q[0] = c * qx + qw * rx + (ry * qz - rz * qy);
      q[1] = c * qy + qw * ry + (rz * qx - rx * qz);
      q[2] = c * qz + qw * rz + (rx * qy - ry * qx);
      q[3] = c * qw - (rx * qx + ry * qy + rz * qz);
    }
    return 0;
  }
  int largeTurns = 0;
  for (int i = 0; i < particleCount; ++i) {
    const double px = dt * angularVelocity[3 * i], py = dt * angularVelocity[3 * i + 1],
                 pz = dt * angularVelocity[3 * i + 2];
    const double angle2 = px * px + py * py + pz * pz;
    const bool series = angle2 < 1e-4;
    largeTurns += !series;
    const double c = 1.0 - angle2 * (1.0 / 8.0) + angle2 * angle2 * (1.0 / 384.0);
    const double k = 0.5 - angle2 * (1.0 / 48.0) + angle2 * angle2 * (1.0 / 3840.0);
    const double rx = k * px, ry = k * py, rz = k * pz;
    double* q = orientation + 4 * i;
    const double qx = q[0], qy = q[1], qz = q[2], qw = q[3];
    // (c, r) * q: w = c q_w - r.q_v, v = c q_v + q_w r + r x q_v. Selects, not a branch.
    const double nx = c * qx + qw * rx + (ry * qz - rz * qy);
    const double ny = c * qy + qw * ry + (rz * qx - rx * qz);
    const double nz = c * qz + qw * rz + (rx * qy - ry * qx);
    const double nw = c * qw - (rx * qx + ry * qy + rz * qz);
    q[0] = series ? nx : qx;
    q[1] = series ? ny : qy;
    q[2] = series ? nz : qz;
    q[3] = series ? nw : qw;
  }
  return largeTurns;
}

/// The exact turn of the spheres [begin, end) that sphereTurn left (a turn of 0.01 rad or more).
void sphereTurnExact(WorldState& s, int begin, int end) {
  for (int i = begin; i < end; ++i) {
    const Vec3 turn = s.dt * s.angularVelocity[i];
    if (turn.squaredNorm() >= 1e-4) s.orientation[i] = quatFromRotationVector(turn) * s.orientation[i];
  }
}

/// Second half step (integrateHalf2's isotropic branch); returns 1 if a velocity or angular
/// velocity is not finite.
AGRIDEM_HOT_CLONES uint64_t sphereHalf2(int coordinateCount, double dt, double* __restrict velocity,
                                        double* __restrict angularMomentum, double* __restrict angularVelocity,
                                        const double* __restrict force, const double* __restrict torque,
                                        const double* __restrict invMass, const double* __restrict invInertia) {
  const double halfDt = 0.5 * dt;
  uint64_t nonFinite = 0;
  for (int k = 0; k < coordinateCount; ++k) {
    velocity[k] += halfDt * invMass[k] * force[k];
    angularMomentum[k] += halfDt * torque[k];
    angularVelocity[k] = invInertia[k] * angularMomentum[k];
    nonFinite |= nonFiniteBit(velocity[k]) | nonFiniteBit(angularVelocity[k]);
  }
  return nonFinite;
}

/// The integrator's straight loops over [0, count) in one part per thread (each element's
/// update is its own: any split gives the same bits): part(begin, end) returns its finite
/// check; the parts' checks are OR-ed. `align`: the parts' boundaries (elements).
template <class Part>
uint64_t forEachIntegratorPart(const WorldState& s, int count, int align, Part&& part) {
  const int parts = std::max(1, std::min(stageThreads(s, count / kIntegratorItemsPerWorkItem), count / kParticlesPerThreadPart));
  if (parts == 1) return part(0, count);  // one thread: no per-part array to clear
  uint64_t nonFinitePart[kMaxThreads] = {};
  forEachChunk(parts, parts, [&](int p) {
    int begin = 0, end = 0;
    splitRange(count, parts, p, align, &begin, &end);
    nonFinitePart[p] = part(begin, end);
  });
  uint64_t nonFinite = 0;
  for (int p = 0; p < parts; ++p) nonFinite |= nonFinitePart[p];
  return nonFinite;
}

/// Stage 1 for single spheres; as integrateHalf1.
bool integrateSpheresHalf1(WorldState& s) {
  const int n = static_cast<int>(s.position.size());
  const bool renormalise = (s.stepCount & 1023) == 0;
  return forEachIntegratorPart(s, n, 8, [&](int begin, int end) {
    const int k = 3 * begin;
    const uint64_t nonFinite =
        sphereHalf1(3 * (end - begin), s.dt, s.position.data()->data() + k, s.velocity.data()->data() + k,
                    s.angularMomentum.data()->data() + k, s.angularVelocity.data()->data() + k,
                    s.force.data()->data() + k, s.torque.data()->data() + k, s.spherePos.data()->data() + k,
                    s.coordinateInvMass.data() + k, s.coordinateInvInertia.data() + k, s.coordinateWeight.data() + k);
    // The orientation of a sphere does not enter its dynamics (output only): when tracked, the
    // series form of the turn where a sphere turns by less than 0.01 rad, else the exact
    // rotation; renormalised every 1024 steps against round-off drift.
    if (s.def.trackSphereOrientation) {
      if (sphereTurn(end - begin, s.dt, s.angularVelocity.data()->data() + k,
                     s.orientation.data()->coeffs().data() + 4 * begin) > 0)
        sphereTurnExact(s, begin, end);
      if (renormalise) {
        for (int i = begin; i < end; ++i) s.orientation[i].normalize();
      }
    }
    return nonFinite;
  }) == 0;
}

// Stage 1: first velocity half step, position and orientation update, sphere positions.
// Returns false if a position or angular velocity is no longer finite.
// Rotation: L is advanced in the world frame (so a free body keeps it exactly); the
// orientation is advanced by exp(dt w_mid) with w_mid = I_world(q_mid)^-1 L_half, solved by
// fixed-point iteration: the implicit midpoint rule, second order and time-reversible. For
// spheres (isotropic) w = L/I and no iteration is needed.
// A world of spheres and clumps: the translation and the spheres' spin of every particle in
// the straight loop over the coordinates (as a world of spheres), then the clumps' turns and
// the spheres' centres and orientations over the two index lists (WorldState::clumpParticles,
// sphereParticles): a sphere costs the same as in a world without clumps.
bool integrateHalf1(WorldState& s) {
  if (s.allSingleSpheres) return integrateSpheresHalf1(s);
  const int n = static_cast<int>(s.position.size());
  // The clumps' first guess of w_mid: the angular velocity of the last step (the straight
  // loop sets their w to 0 L); not needed where all clumps are axisymmetric.
  std::vector<Vec3>& guess = s.clumpSpinGuess;
  if (clumpsNeedSpinGuess(s)) {
    for (size_t j = 0; j < s.clumpParticles.size(); ++j) guess[j] = s.angularVelocity[s.clumpParticles[j]];
  }
  const uint64_t nonFinite = forEachIntegratorPart(s, n, 8, [&](int begin, int end) {
    const int k = 3 * begin;
    return particleHalf1(3 * (end - begin), s.dt, s.position.data()->data() + k, s.velocity.data()->data() + k,
                         s.angularMomentum.data()->data() + k, s.angularVelocity.data()->data() + k,
                         s.force.data()->data() + k, s.torque.data()->data() + k, s.coordinateInvMass.data() + k,
                         s.coordinateInvInertia.data() + k, s.coordinateWeight.data() + k);
  });
  const bool finiteClumps = integrateClumpsHalf1(s, guess.data());
  // The orientation of a sphere does not enter its dynamics (output only): when tracked, the
  // exact rotation, renormalised every 1024 steps against round-off drift.
  const bool renormalise = (s.stepCount & 1023) == 0;
  forEachIntegratorPart(s, static_cast<int>(s.sphereParticles.size()), 1, [&](int begin, int end) {
    for (int j = begin; j < end; ++j) {
      const int i = s.sphereParticles[j];
      s.spherePos[s.firstSphere[i]] = s.position[i];
      if (s.def.trackSphereOrientation) {
        s.orientation[i] = quatFromRotationVector(s.dt * s.angularVelocity[i]) * s.orientation[i];
        if (renormalise) s.orientation[i].normalize();
      }
    }
    return uint64_t{0};
  });
  return nonFinite == 0 && finiteClumps;
}

// Stage 7: second velocity half step; returns false if the state is no longer finite. In a
// world with clumps, the straight loop for every particle (a clump's w there is 0 L), then
// the clumps' angular velocity.
bool integrateHalf2(WorldState& s) {
  const int n = static_cast<int>(s.position.size());
  const uint64_t nonFinite = forEachIntegratorPart(s, n, 8, [&](int begin, int end) {
    const int k = 3 * begin;
    return sphereHalf2(3 * (end - begin), s.dt, s.velocity.data()->data() + k, s.angularMomentum.data()->data() + k,
                       s.angularVelocity.data()->data() + k, s.force.data()->data() + k, s.torque.data()->data() + k,
                       s.coordinateInvMass.data() + k, s.coordinateInvInertia.data() + k);
  });
  return nonFinite == 0 && integrateClumpsHalf2(s);
}

}  // namespace

void fillCoordinateArrays(WorldState& s) {
  s.coordinateInvMass.clear();
  s.coordinateInvInertia.clear();
  s.coordinateWeight.clear();
  s.sphereParticles.clear();
  s.clumpParticles.clear();
  for (size_t p = 0; p < s.position.size(); ++p) {
    // A clump's 1/I is 0 here: the straight loops leave its spin to the clump pass.
    const bool sphere = s.isotropic[p] && s.firstSphere[p + 1] - s.firstSphere[p] == 1;
    (sphere ? s.sphereParticles : s.clumpParticles).push_back(static_cast<int>(p));
    // A particle taken out of the domain neither moves nor feels gravity (dem/domain.cpp).
    const double active = s.particleActive.empty() || s.particleActive[p] ? 1.0 : 0.0;
    for (int a = 0; a < 3; ++a) {
      s.coordinateInvMass.push_back(active * s.invMass[p]);
      s.coordinateInvInertia.push_back(sphere ? active * s.invInertiaIso[p] : 0.0);
      s.coordinateWeight.push_back(active * s.mass[p] * s.def.gravity[a]);
    }
  }
  s.clumpSpinGuess.assign(s.clumpParticles.size(), Vec3::Zero());
  classifyClumps(s);
}

World::World(const WorldDef& def) : m_state(std::make_unique<WorldState>()) {
  WorldState& s = *m_state;
  s.warnings = validateWorldDef(def);  // throws DefinitionError listing every problem
  s.def = def;
  s.dt = def.timeStep;
  s.materialCount = static_cast<int>(def.materials.size());
  s.pairParams = buildPairParams(def);

  // Templates: mass properties of the union of spheres.
  for (const TemplateDef& t : def.templates) {
    s.templates.push_back(computeTemplateProperties(t, def.materials[t.material].density));
  }

  // Particles and their spheres.
  const size_t particleCount = def.particles.size();
  s.firstSphere.push_back(0);
  for (size_t p = 0; p < particleCount; ++p) {
    const ParticleDef& pd = def.particles[p];
    const TemplateProperties& tp = s.templates[pd.templateIndex];
    const Quat q = pd.orientation.normalized();
    s.position.push_back(pd.position + q * tp.centerOfMass);
    s.orientation.push_back(q);
    s.velocity.push_back(pd.velocity);
    s.mass.push_back(tp.mass);
    s.invMass.push_back(1.0 / tp.mass);
    s.isotropic.push_back(tp.isotropic ? 1 : 0);
    s.invInertiaIso.push_back(tp.isotropic ? 1.0 / tp.inertia(0, 0) : 0.0);
    s.invInertiaBody.push_back(tp.inertia.inverse());
    s.templateIndex.push_back(pd.templateIndex);
    const Mat3 r = q.toRotationMatrix();
    const Mat3 inertiaWorld = r * tp.inertia * r.transpose();
    s.angularMomentum.push_back(inertiaWorld * pd.angularVelocity);
    s.angularVelocity.push_back(pd.angularVelocity);
    s.force.push_back(tp.mass * def.gravity);
    s.torque.push_back(Vec3::Zero());
    for (size_t k = 0; k < tp.localSphereCenters.size(); ++k) {
      s.sphereLocal.push_back(tp.localSphereCenters[k]);
      s.spherePos.push_back(s.position.back() + r * tp.localSphereCenters[k]);
      s.radius.push_back(tp.sphereRadii[k]);
      s.owner.push_back(static_cast<int>(p));
      s.sphereMaterial.push_back(def.templates[pd.templateIndex].material);
      s.maxRadius = std::max(s.maxRadius, tp.sphereRadii[k]);
    }
    s.firstSphere.push_back(static_cast<int>(s.spherePos.size()));
    if (tp.localSphereCenters.size() != 1) s.allSingleSpheres = false;
  }

  s.particleActive.assign(particleCount, 1);
  s.sphereActive.assign(s.spherePos.size(), 1);
  checkParticlesInsideDomain(s);  // throws DefinitionError naming the particles outside
  fillCoordinateArrays(s);

  // Walls: weld coincident vertices, build edge ids, place at the initial pose.
  for (const WallDef& wd : def.walls) s.walls.push_back(makeWallState(wd));
  updateWallVertices(s);
  s.needRebuild = true;

  // Bonds: explicit and touching pairs, strengths, excluded contact pairs, dt check
  // against the bonds' critical step (dem/bond_create.cpp; throws DefinitionError).
  createBonds(s);

  // The stage clock's origin, for its rate (World::profile).
  s.ticksAtCreation = stageClock();
  s.nanosecondsAtCreation = clockNanoseconds();
}

World::~World() = default;

uint32_t World::step() {
  WorldState& s = *m_state;
  StepProfile& prof = s.profile;
  uint32_t status = kStepOk;
  s.removedEvents.clear();  // the particles this step takes out of the domain (dem/domain.cpp)

  // Stage timers: one clock read per stage boundary (stageClock).
  WorldState::StageTicks& ticks = s.stageTicks;
  uint64_t mark = stageClock();
  auto lap = [&mark](uint64_t& stage) {
    const uint64_t now = stageClock();
    stage += now - mark;
    mark = now;
  };
  const bool finiteState = integrateHalf1(s);
  lap(ticks.integrate);
  if (!finiteState) {
    // Stop before the broadphase would bin NaN positions; the state stays as computed.
    s.time += s.dt;
    ++s.stepCount;
    s.lastStatus = kStepNonFinite;
    std::ostringstream detail;
    detail << "step " << s.stepCount << " (t = " << s.time << " s): a particle position or velocity is NaN or infinite";
    s.lastStatusDetail = detail.str();
    s.lastStatusDetailPending = false;
    return kStepNonFinite;
  }

  updateWallVertices(s);
  lap(ticks.walls);

  if (updateNeighborLists(s)) {
    ++s.pairListVersion;
    ++prof.rebuildCount;
  }
  lap(ticks.broadphase);

  s.maxStiffnessPerMass = 0.0;
  s.maxOverlapRatio = 0.0;
  s.energy.contactNormalElastic = 0.0;
  s.energy.contactTangentialElastic = 0.0;
  computePairForces(s);
  lap(ticks.pairForces);

  applyParticleLoads(s);
  computeBondForces(s);
  lap(ticks.bondForces);

  computeWallForces(s);
  lap(ticks.wallForces);

  if (!integrateHalf2(s)) status |= kStepNonFinite;
  lap(ticks.integrate);

  s.time += s.dt;
  ++s.stepCount;
  ++prof.stepCount;
  // Particles whose centre of mass left the domain, at the end of the step (x and v of t + dt,
  // the state the energy terms read); not after a non-finite state, which is reported instead.
  if (s.def.domain.enabled && !(status & kStepNonFinite)) {
    removeParticlesOutsideDomain(s);
    lap(ticks.integrate);
  }

  // Numerical trouble: the stiffest contact must be resolved by the step. For a Hertz spring
  // of stiffness S_n, the oscillation half-period is pi sqrt(m*/S_n); dt * sqrt(S_n/m*) > 0.3
  // leaves fewer than about 10 steps in it.
  const double stepPerPeriod = s.dt * std::sqrt(s.maxStiffnessPerMass);
  if (stepPerPeriod > kMaxStepTimesContactFrequency) status |= kStepTooLarge;
  if (s.maxOverlapRatio > kMaxOverlapRatio) status |= kStepLargeOverlap;
  s.lastStatus = status;
  if (status == kStepOk) {
    s.lastStatusDetail.clear();
    s.lastStatusDetailPending = false;
    return status;
  }
  // The message is written only when asked for (World::statusMessage): its figures are kept.
  s.lastStatusFigures = {status, s.stepCount, s.time, s.dt, stepPerPeriod, s.maxStiffnessPerMass, s.maxOverlapRatio};
  s.lastStatusDetailPending = true;
  return status;
}

void World::setThreadCount(int threads) { m_state->threadCount = std::clamp(threads, 1, kMaxThreads); }
int World::threadCount() const { return m_state->threadCount; }

std::string World::statusMessage() const {
  const WorldState& s = *m_state;
  return s.lastStatusDetailPending ? statusDetailText(s.lastStatusFigures) : s.lastStatusDetail;
}
double World::time() const { return m_state->time; }
double World::timeStep() const { return m_state->dt; }
int64_t World::stepCount() const { return m_state->stepCount; }
const std::vector<std::string>& World::warnings() const { return m_state->warnings; }

int World::particleCount() const { return static_cast<int>(m_state->position.size()); }
std::span<const Vec3> World::positions() const { return m_state->position; }
std::span<const Quat> World::orientations() const { return m_state->orientation; }
std::span<const Vec3> World::velocities() const { return m_state->velocity; }
std::span<const Vec3> World::angularVelocities() const { return m_state->angularVelocity; }
std::span<const Vec3> World::forces() const { return m_state->force; }
std::span<const Vec3> World::torques() const { return m_state->torque; }
double World::particleMass(int i) const { return m_state->mass.at(i); }
Mat3 World::particleInertiaBody(int i) const {
  return m_state->templates.at(m_state->templateIndex.at(i)).inertia;
}
int World::particleTemplate(int i) const { return m_state->templateIndex.at(i); }
Vec3 World::particleAngularMomentum(int i) const { return m_state->angularMomentum.at(i); }

void World::setParticleVelocity(int i, const Vec3& velocity, const Vec3& angularVelocity) {
  WorldState& s = *m_state;
  if (!s.particleActive.at(i)) return;  // taken out of the domain: stays at rest
  s.velocity.at(i) = velocity;
  s.angularVelocity[i] = angularVelocity;
  const Mat3 r = s.orientation[i].toRotationMatrix();
  s.angularMomentum[i] = r * (s.templates[s.templateIndex[i]].inertia * (r.transpose() * angularVelocity));
}

int World::sphereCount() const { return static_cast<int>(m_state->spherePos.size()); }
std::span<const Vec3> World::spherePositions() const { return m_state->spherePos; }
std::span<const double> World::sphereRadii() const { return m_state->radius; }
std::span<const int> World::sphereOwners() const { return m_state->owner; }

int World::wallCount() const { return static_cast<int>(m_state->walls.size()); }
WallId World::findWall(const std::string& name) const {
  for (size_t w = 0; w < m_state->walls.size(); ++w) {
    if (m_state->walls[w].name == name) return WallId{static_cast<int>(w)};
  }
  return WallId{};
}
void World::setWallState(WallId wall, const Transform& pose, const Vec3& linearVelocity,
                         const Vec3& angularVelocity) {
  WallState& w = m_state->walls.at(wall.index);
  w.pose = pose;
  w.pose.rotation.normalize();
  w.linearVelocity = linearVelocity;
  w.angularVelocity = angularVelocity;
  w.poseChanged = true;
}
Transform World::wallPose(WallId wall) const { return m_state->walls.at(wall.index).pose; }
const WallWrench& World::wallWrench(WallId wall) const { return m_state->walls.at(wall.index).wrench; }
double World::wallWork(WallId wall) const { return m_state->walls.at(wall.index).work; }

int World::pairContactCount() const { return m_state->pairContactCount; }
int World::wallContactCount() const { return m_state->wallContactCount; }

EnergyTerms World::energy() const {
  const WorldState& s = *m_state;
  EnergyTerms e = s.energy;
  // The arrays through local pointers: read through the vectors, GCC reloaded five of their
  // data pointers for every particle. The same expressions in the same order (the same bits).
  const size_t n = s.position.size();
  const Vec3* __restrict position = s.position.data();
  const Vec3* __restrict velocity = s.velocity.data();
  const Vec3* __restrict angularMomentum = s.angularMomentum.data();
  const Vec3* __restrict angularVelocity = s.angularVelocity.data();
  const double* __restrict mass = s.mass.data();
  const uint8_t* __restrict active = s.particleActive.data();
  const Vec3 gravity = s.def.gravity;
  double translational = 0.0, rotational = 0.0, potential = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (!active[i]) continue;  // taken out: its energy is in carriedOutOfDomain
    translational += 0.5 * mass[i] * velocity[i].squaredNorm();
    rotational += 0.5 * angularMomentum[i].dot(angularVelocity[i]);
    potential -= mass[i] * gravity.dot(position[i]);
  }
  e.kineticTranslational = translational;
  e.kineticRotational = rotational;
  e.potentialGravity = potential;
  return e;
}

const StepProfile& World::profile() const {
  WorldState& s = *m_state;
  double secondsPerTick = 1e-9;
#if AGRIDEM_X86_AVX2
  const uint64_t elapsedTicks = stageClock() - s.ticksAtCreation;
  const double elapsedSeconds = 1e-9 * static_cast<double>(clockNanoseconds() - s.nanosecondsAtCreation);
  secondsPerTick = elapsedTicks > 0 ? elapsedSeconds / static_cast<double>(elapsedTicks) : 0.0;
#endif
  const WorldState::StageTicks& t = s.stageTicks;
  StepProfile& p = s.profile;
  p.integrate = secondsPerTick * static_cast<double>(t.integrate);
  p.walls = secondsPerTick * static_cast<double>(t.walls);
  p.broadphase = secondsPerTick * static_cast<double>(t.broadphase);
  p.pairForces = secondsPerTick * static_cast<double>(t.pairForces);
  p.bondForces = secondsPerTick * static_cast<double>(t.bondForces);
  p.wallForces = secondsPerTick * static_cast<double>(t.wallForces);
  return p;
}
WorldState& World::stateUnchecked() { return *m_state; }
const WorldState& World::stateUnchecked() const { return *m_state; }

}  // namespace dem
