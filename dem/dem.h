// The DEM core's facade: a World of rigid particles (single spheres and multi-sphere clumps)
// in Hertz-Mindlin contact with each other and with rigid triangle-mesh walls that are moved
// from outside. The one dem header (with types.h and math.h) other modules include.
//
// Life of a step (dem/world.cpp, World::step):
//   integrateHalf1  v += F/m dt/2, L += tau dt/2; x += v dt; q <- exp(dt w_mid) q
//   updateWalls     world triangle vertices from each wall's pose
//   broadphase      rebuild the cell grid and pair lists if anything moved more than the skin allows
//   pairForces      sphere-sphere Hertz-Mindlin with tangential history and rolling friction
//   bondForces      external loads; bond forces and moments, break test (dem/bond_stage.cpp)
//   wallForces      sphere-triangle contacts, one per touched feature, reactions summed per wall
//   integrateHalf2  v += F/m dt/2, L += tau dt/2
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dem/types.h"

namespace dem {

struct WorldState;  // dem/world_state.h (internal)

/// Time-step figures of a definition (unit: s), from the smallest of each kind.
struct TimeStepEstimate {
  double rayleighTime = 0.0;       ///< pi r sqrt(rho/G) / (0.1631 nu + 0.8766), smallest sphere
  double hertzContactTime = 0.0;   ///< 2.87 (m*^2/(R* E*^2 v))^(1/5) at expectedImpactSpeed,
                                   ///< smallest over particle-particle and particle-wall pairs
  double recommended = 0.0;        ///< min(0.2 rayleighTime, hertzContactTime / 50)
};

/// Rayleigh and Hertz time scales of `def` (validated first; throws DefinitionError).
TimeStepEstimate estimateTimeStep(const WorldDef& def);

/// The particle system. Create from a WorldDef (validated; DefinitionError lists every
/// problem), then set the walls' states and call step() repeatedly.
class World {
 public:
  explicit World(const WorldDef& def);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Advances one time step of timeStep(). Returns StepStatus flags (kStepOk when fine);
  /// on trouble the state is kept as it was computed and statusMessage() explains.
  uint32_t step();
  /// Threads the step runs its stages on (1 by default; clamped to 1..256). The results are
  /// bit-identical for every count: the work is split into chunks that do not depend on it
  /// and summed in chunk order (docs/dem.md, "Threads").
  void setThreadCount(int threads);
  int threadCount() const;
  /// Human-readable explanation of the flags returned by the last step().
  std::string statusMessage() const;

  double time() const;                   ///< simulated time (unit: s)
  double timeStep() const;               ///< dt (unit: s)
  int64_t stepCount() const;
  /// Messages about the definition that are not errors (e.g. dt near the Rayleigh limit).
  const std::vector<std::string>& warnings() const;

  // ---- particles (rigid bodies: a sphere or a clump), indexed 0..particleCount()-1 ----
  int particleCount() const;
  std::span<const Vec3> positions() const;          ///< centres of mass (unit: m, world)
  std::span<const Quat> orientations() const;       ///< body frame -> world
  std::span<const Vec3> velocities() const;         ///< (unit: m/s, world)
  std::span<const Vec3> angularVelocities() const;  ///< (unit: rad/s, world)
  std::span<const Vec3> forces() const;             ///< total force of the last step incl. gravity (unit: N)
  std::span<const Vec3> torques() const;            ///< about the centre of mass (unit: N m)
  double particleMass(int particleIndex) const;     ///< (unit: kg)
  Mat3 particleInertiaBody(int particleIndex) const;///< about the centre of mass, body frame (unit: kg m^2)
  int particleTemplate(int particleIndex) const;
  /// Replaces a particle's velocity and angular velocity (unit: m/s, rad/s, world).
  void setParticleVelocity(int particleIndex, const Vec3& velocity, const Vec3& angularVelocity);
  /// Angular momentum about the particle's centre of mass (unit: kg m^2/s, world).
  Vec3 particleAngularMomentum(int particleIndex) const;

  // ---- spheres (collision elements; a clump has several) ----
  int sphereCount() const;
  std::span<const Vec3> spherePositions() const;    ///< centres (unit: m, world)
  std::span<const double> sphereRadii() const;      ///< (unit: m)
  std::span<const int> sphereOwners() const;        ///< particle index of each sphere

  // ---- walls ----
  int wallCount() const;
  WallId findWall(const std::string& name) const;   ///< invalid id when there is none
  /// Sets a wall's pose (wall frame -> world) and the velocity of its frame: linear velocity
  /// of the frame origin (unit: m/s) and angular velocity (unit: rad/s), both world. Takes
  /// effect in the next step; the wall is then at `pose` during that step's force evaluation.
  void setWallState(WallId wall, const Transform& pose, const Vec3& linearVelocity,
                    const Vec3& angularVelocity);
  /// The wall's inertia for the damping of its contacts (WallMassModel; docs/dem.md, "Contact
  /// law"), from the next step on, until changed. Throws std::invalid_argument (naming the wall,
  /// the field and the value) if a number is not finite, inverseMass < 0 or inverseInertia is not
  /// symmetric with non-negative diagonal; the wall keeps its model then.
  void setWallMassModel(WallId wall, const WallMassModel& model);
  /// Back to infinite mass (the default): the contact damps with the particle's mass alone.
  void clearWallMassModel(WallId wall);
  /// The wall's model, or nullptr when it has infinite mass.
  const WallMassModel* wallMassModel(WallId wall) const;
  Transform wallPose(WallId wall) const;
  /// Force, torque about the wall frame origin, and power of the particles on the wall, last step.
  const WallWrench& wallWrench(WallId wall) const;
  /// Work done by this wall on the particles since creation (unit: J).
  double wallWork(WallId wall) const;

  // ---- bonds (model.md §5; dem/bonds.h) ----
  int bondCount() const;                ///< bonds created, intact or broken
  int intactBondCount() const;          ///< bonds not broken
  /// Fixed data of bond `bondIndex` (0..bondCount()-1) and whether it is intact.
  BondInfo bondInfo(int bondIndex) const;
  /// Loads of every bond in the last step, indexed by bond (zero for broken bonds).
  std::span<const BondLoads> bondLoads() const;
  /// Bonds broken in the last step; valid until the next step.
  std::span<const BondBrokenEvent> bondBrokenEvents() const;
  /// Every bond break since creation, in order.
  std::span<const BondBrokenEvent> bondBreakHistory() const;
  /// The bonds' critical time step at creation (unit: s; 1e300 without bonds), see
  /// WorldDef::maxStepFractionOfBondCriticalStep.
  double bondCriticalTimeStep() const;
  /// Sets a constant external force (unit: N, world) and torque about the COM (unit: N m,
  /// world) on a particle, added every step until changed (loads of tests and test rigs).
  /// An index out of range, or a particle taken out of the domain, is ignored.
  void setParticleLoad(int particleIndex, const Vec3& force, const Vec3& torque);

  // ---- the domain (WorldDef::domain; docs/dem.md, "The domain") ----
  /// Per particle: 1 while in the run, 0 once its centre of mass left the domain box and it
  /// was taken out (it then rests where it left, with no contacts, bonds or gravity).
  std::span<const uint8_t> particleActive() const;
  int removedParticleCount() const;     ///< particles taken out so far
  /// Particles taken out in the last step; valid until the next step.
  std::span<const ParticleRemovedEvent> particleRemovedEvents() const;
  /// Every removal since creation, in order.
  std::span<const ParticleRemovedEvent> particleRemovalHistory() const;
  /// Bonds that went with a removed particle: not intact any more, but not broken by load
  /// either (bondBreakHistory holds only those; brokenBondCount counts them).
  int bondsRemovedWithParticles() const;
  /// Bonds broken by load (bondBreakHistory().size()); bondCount() - intactBondCount() is
  /// this plus bondsRemovedWithParticles().
  int brokenBondCount() const;

  // ---- contacts, energy, profile ----
  int pairContactCount() const;     ///< sphere-sphere contacts with overlap > 0, last step
  int wallContactCount() const;     ///< sphere-wall contacts with overlap > 0, last step
  EnergyTerms energy() const;       ///< stored terms now, dissipation and work accumulated
  const StepProfile& profile() const;

  /// Internal state, for the modules of dem/ (bonds) and for tests.
  WorldState& stateUnchecked();
  const WorldState& stateUnchecked() const;

 private:
  std::unique_ptr<WorldState> m_state;
};

}  // namespace dem
