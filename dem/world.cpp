// dem::World: creation from a validated WorldDef, the step pipeline, and read-only views.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "dem/dem.h"
#include "dem/templates.h"
#include "dem/validate.h"
#include "dem/world_state.h"

namespace dem {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Inverse world-frame inertia of body i applied to v: R I_body^-1 R^T v.
Vec3 applyInverseInertia(const WorldState& s, int i, const Vec3& v) {
  if (s.isotropic[i]) return s.invInertiaIso[i] * v;
  const Mat3 r = s.orientation[i].toRotationMatrix();
  return r * (s.invInertiaBody[i] * (r.transpose() * v));
}

// Stage 1: first velocity half step, position and orientation update, sphere positions.
// Returns false if a position or angular velocity is no longer finite.
// Rotation: L is advanced in the world frame (so a free body keeps it exactly); the
// orientation is advanced by exp(dt w_mid) with w_mid = I_world(q_mid)^-1 L_half, solved by
// fixed-point iteration: the implicit midpoint rule, second order and time-reversible. For
// spheres (isotropic) w = L/I and no iteration is needed.
bool integrateHalf1(WorldState& s) {
  const double dt = s.dt, halfDt = 0.5 * s.dt;
  const int particleCount = static_cast<int>(s.position.size());
  // Raw pointers: the arrays do not alias, and the compiler cannot know it through `s`.
  Vec3* position = s.position.data();
  Vec3* velocity = s.velocity.data();
  Vec3* angularMomentum = s.angularMomentum.data();
  Vec3* angularVelocity = s.angularVelocity.data();
  Vec3* force = s.force.data();
  Vec3* torque = s.torque.data();
  Quat* orientation = s.orientation.data();
  Vec3* spherePos = s.spherePos.data();
  const double* invMass = s.invMass.data();
  const double* mass = s.mass.data();
  const double* invInertiaIso = s.invInertiaIso.data();
  const uint8_t* isotropic = s.isotropic.data();
  const int* firstSphere = s.firstSphere.data();
  const Vec3 gravity = s.def.gravity;
  const bool renormalise = (s.stepCount & 1023) == 0;
  const bool trackSphereOrientation = s.def.trackSphereOrientation;
  // Finite check: NaN and infinity propagate through the sum (independent lanes, no long
  // dependency chain in the loop).
  Vec3 checksum = Vec3::Zero();
  for (int i = 0; i < particleCount; ++i) {
    velocity[i] += (halfDt * invMass[i]) * force[i];
    position[i] += dt * velocity[i];
    angularMomentum[i] += halfDt * torque[i];
    if (isotropic[i]) {
      const Vec3 w = invInertiaIso[i] * angularMomentum[i];
      angularVelocity[i] = w;
      // The orientation of a sphere does not enter its dynamics (output only): when tracked,
      // the exact rotation, renormalised every 1024 steps against round-off drift.
      if (trackSphereOrientation) {
        orientation[i] = quatFromRotationVector(dt * w) * orientation[i];
        if (renormalise) orientation[i].normalize();
      }
      spherePos[firstSphere[i]] = position[i];
    } else {
      const Quat q0 = orientation[i];
      const Vec3& L = angularMomentum[i];
      Vec3 wMid = angularVelocity[i];
      for (int iteration = 0; iteration < 6; ++iteration) {
        const Mat3 r = (quatFromRotationVector(halfDt * wMid) * q0).toRotationMatrix();
        const Vec3 wNext = r * (s.invInertiaBody[i] * (r.transpose() * L));
        const double change = (wNext - wMid).squaredNorm();
        wMid = wNext;
        if (change <= 1e-28 * (1.0 + wMid.squaredNorm())) break;
      }
      orientation[i] = (quatFromRotationVector(dt * wMid) * q0).normalized();
      angularVelocity[i] = applyInverseInertia(s, i, L);
      const Mat3 r = orientation[i].toRotationMatrix();
      for (int k = firstSphere[i]; k < firstSphere[i + 1]; ++k) {
        spherePos[k] = position[i] + r * s.sphereLocal[k];
      }
    }
    // Forces of this step start from gravity.
    force[i] = mass[i] * gravity;
    torque[i].setZero();
    checksum += position[i] + angularVelocity[i];
  }
  return checksum.allFinite();
}

// Stage 7: second velocity half step; returns false if the state is no longer finite.
bool integrateHalf2(WorldState& s) {
  const double halfDt = 0.5 * s.dt;
  const int particleCount = static_cast<int>(s.position.size());
  Vec3* velocity = s.velocity.data();
  Vec3* angularMomentum = s.angularMomentum.data();
  Vec3* angularVelocity = s.angularVelocity.data();
  const Vec3* force = s.force.data();
  const Vec3* torque = s.torque.data();
  const double* invMass = s.invMass.data();
  const double* invInertiaIso = s.invInertiaIso.data();
  const uint8_t* isotropic = s.isotropic.data();
  Vec3 checksum = Vec3::Zero();
  for (int i = 0; i < particleCount; ++i) {
    velocity[i] += (halfDt * invMass[i]) * force[i];
    angularMomentum[i] += halfDt * torque[i];
    angularVelocity[i] = isotropic[i] ? Vec3(invInertiaIso[i] * angularMomentum[i])
                                      : applyInverseInertia(s, i, angularMomentum[i]);
    checksum += velocity[i] + angularVelocity[i];
  }
  return checksum.allFinite();
}

}  // namespace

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

  // Walls: weld coincident vertices, build edge ids, place at the initial pose.
  for (const WallDef& wd : def.walls) s.walls.push_back(makeWallState(wd));
  updateWallVertices(s);
  s.needRebuild = true;

  // Bonds: explicit and touching pairs, strengths, excluded contact pairs, dt check
  // against the bonds' critical step (dem/bonds.cpp; throws DefinitionError).
  createBonds(s);
}

World::~World() = default;

uint32_t World::step() {
  WorldState& s = *m_state;
  StepProfile& prof = s.profile;
  uint32_t status = kStepOk;

  auto t0 = Clock::now();
  const bool finiteState = integrateHalf1(s);
  prof.integrate += secondsSince(t0);
  if (!finiteState) {
    // Stop before the broadphase would bin NaN positions; the state stays as computed.
    s.time += s.dt;
    ++s.stepCount;
    s.lastStatus = kStepNonFinite;
    std::ostringstream detail;
    detail << "step " << s.stepCount << " (t = " << s.time << " s): a particle position or velocity is NaN or infinite";
    s.lastStatusDetail = detail.str();
    return kStepNonFinite;
  }

  t0 = Clock::now();
  updateWallVertices(s);
  prof.walls += secondsSince(t0);

  t0 = Clock::now();
  if (s.needRebuild || neighborListsExpired(s)) {
    buildNeighborLists(s);
    s.needRebuild = false;
    ++prof.rebuildCount;
  }
  prof.broadphase += secondsSince(t0);

  s.maxStiffnessPerMass = 0.0;
  s.maxOverlapRatio = 0.0;
  s.energy.contactNormalElastic = 0.0;
  s.energy.contactTangentialElastic = 0.0;
  t0 = Clock::now();
  computePairForces(s);
  prof.pairForces += secondsSince(t0);

  t0 = Clock::now();
  applyParticleLoads(s);
  computeBondForces(s);
  prof.bondForces += secondsSince(t0);

  t0 = Clock::now();
  computeWallForces(s);
  prof.wallForces += secondsSince(t0);

  t0 = Clock::now();
  if (!integrateHalf2(s)) status |= kStepNonFinite;
  prof.integrate += secondsSince(t0);

  s.time += s.dt;
  ++s.stepCount;
  ++prof.stepCount;

  // Numerical trouble: the stiffest contact must be resolved by the step. For a Hertz spring
  // of stiffness S_n, the oscillation half-period is pi sqrt(m*/S_n); dt * sqrt(S_n/m*) > 0.3
  // leaves fewer than about 10 steps in it.
  std::ostringstream detail;
  const double stepPerPeriod = s.dt * std::sqrt(s.maxStiffnessPerMass);
  if (stepPerPeriod > kMaxStepTimesContactFrequency) {
    status |= kStepTooLarge;
    detail << "time step " << s.dt << " s too large for the stiffest contact: dt*sqrt(k/m*) = "
           << stepPerPeriod << " > " << kMaxStepTimesContactFrequency << " (use dt <= "
           << kMaxStepTimesContactFrequency / std::sqrt(s.maxStiffnessPerMass) << " s); ";
  }
  if (s.maxOverlapRatio > kMaxOverlapRatio) {
    status |= kStepLargeOverlap;
    detail << "overlap of " << 100.0 * s.maxOverlapRatio
           << " % of a sphere radius (limit " << 100.0 * kMaxOverlapRatio
           << " %): particles pass through each other or a wall; ";
  }
  if (status & kStepNonFinite) {
    detail << "a particle position or velocity is NaN or infinite; ";
  }
  s.lastStatus = status;
  s.lastStatusDetail = detail.str();
  if (status != kStepOk) {
    std::ostringstream head;
    head << "step " << s.stepCount << " (t = " << s.time << " s): ";
    s.lastStatusDetail = head.str() + s.lastStatusDetail;
  }
  return status;
}

std::string World::statusMessage() const { return m_state->lastStatusDetail; }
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
  e.kineticTranslational = 0.0;
  e.kineticRotational = 0.0;
  e.potentialGravity = 0.0;
  for (size_t i = 0; i < s.position.size(); ++i) {
    e.kineticTranslational += 0.5 * s.mass[i] * s.velocity[i].squaredNorm();
    e.kineticRotational += 0.5 * s.angularMomentum[i].dot(s.angularVelocity[i]);
    e.potentialGravity -= s.mass[i] * s.def.gravity.dot(s.position[i]);
  }
  return e;
}

const StepProfile& World::profile() const { return m_state->profile; }
WorldState& World::stateUnchecked() { return *m_state; }
const WorldState& World::stateUnchecked() const { return *m_state; }

}  // namespace dem
