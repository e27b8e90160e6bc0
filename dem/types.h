// Plain definition structs of the DEM core, with defaults and units, and the small value
// types the World hands back (status flags, energy terms, wall wrenches, profile).
// All quantities are SI. Frames: "world" unless a field says "body" (a particle's frame,
// origin at its centre of mass) or "wall" (the wall's own mesh frame).
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/math.h"

namespace dem {

/// Thrown by World's constructor and the Def helpers when a definition is invalid. The
/// message names the item, the field, the value and the rule; all problems found are listed,
/// one per line.
class DefinitionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A particle or wall material (study Table 2; machine parts are steel, model.md §4).
struct MaterialDef {
  std::string name;              ///< used in messages and in interaction lookup
  double density = 2650.0;       ///< rho (unit: kg/m^3); unused for walls
  double youngsModulus = 2.5e8;  ///< E (unit: Pa); for G given, E = 2 G (1 + nu)
  double poissonRatio = 0.25;    ///< nu, in (-1, 0.5)
};

/// E from a shear modulus G and Poisson's ratio nu: E = 2 G (1 + nu) (unit: Pa).
inline double youngsModulusFromShear(double shearModulus, double poissonRatio) {
  return 2.0 * shearModulus * (1.0 + poissonRatio);
}

/// Contact parameters of one pair of materials (study Table 3). The order of the two
/// materials does not matter.
struct InteractionDef {
  int materialA = 0;             ///< index into WorldDef::materials
  int materialB = 0;             ///< index into WorldDef::materials
  double restitution = 0.5;      ///< e in (0, 1]; sets the Hertz-Mindlin damping (model.md §4)
  double friction = 0.3;         ///< Coulomb mu >= 0
  double rollingFriction = 0.0;  ///< mu_r >= 0, EDEM rolling model "type A" (model.md §4)
};

/// One sphere of a particle template, in the template's frame (unit: m).
struct SphereDef {
  Vec3 localCenter = Vec3::Zero();  ///< centre in the template frame (unit: m)
  double radius = 0.0;              ///< r > 0 (unit: m)
};

/// A particle template: one sphere, or a rigid clump of overlapping spheres (the study's
/// two-sphere bark particle). Mass, centre of mass and inertia are those of the union of the
/// spheres (computed once, dem/templates.cpp).
struct TemplateDef {
  std::string name;                 ///< used in messages
  std::vector<SphereDef> spheres;   ///< at least one
  int material = 0;                 ///< index into WorldDef::materials
};

/// One particle at the start of the run. The template frame is placed at `position` with
/// `orientation`; the particle's body frame has its origin at the centre of mass.
struct ParticleDef {
  int templateIndex = 0;                        ///< index into WorldDef::templates
  Vec3 position = Vec3::Zero();                 ///< template-frame origin (unit: m, world)
  Quat orientation = Quat::Identity();          ///< template frame -> world
  Vec3 velocity = Vec3::Zero();                 ///< of the centre of mass (unit: m/s, world)
  Vec3 angularVelocity = Vec3::Zero();          ///< (unit: rad/s, world)
};

/// A wall: a triangle mesh, rigid, moved from outside (World::setWallState). Vertices that
/// coincide exactly are merged at creation so that neighbouring triangles share their edges
/// (one contact, not two, on a shared edge). Or an infinite analytic plane (`isPlane`), for
/// verification against the mesh.
struct WallDef {
  std::string name;                               ///< used in messages and results
  std::vector<Vec3> localVertices;                ///< (unit: m, wall frame)
  std::vector<std::array<int, 3>> triangles;      ///< indices into localVertices
  int material = 0;                               ///< index into WorldDef::materials
  bool isPlane = false;                           ///< analytic plane instead of a mesh
  Vec3 planePoint = Vec3::Zero();                 ///< a point of the plane (unit: m, wall frame)
  Vec3 planeNormal = Vec3::UnitZ();               ///< the side particles are on (wall frame)
  Transform initialPose;                          ///< wall frame -> world at t = 0
};

/// Everything the World needs at creation. Indices in the defs refer to these vectors.
struct WorldDef {
  std::vector<MaterialDef> materials;
  std::vector<InteractionDef> interactions;   ///< one per material pair that can meet
  std::vector<TemplateDef> templates;
  std::vector<ParticleDef> particles;
  std::vector<WallDef> walls;
  Vec3 gravity = Vec3(0.0, 0.0, -9.81);       ///< (unit: m/s^2, world)
  double timeStep = 1e-6;                     ///< dt (unit: s)
  double skin = 1e-3;                         ///< Verlet skin of the neighbour list (unit: m)
  /// Whether the damped normal force may turn attractive (pull) before the spheres separate.
  /// Default true: then the restitution is exactly the input e (Antypov & Elliott 2011),
  /// and this is what EDEM, LIGGGHTS and the peers' benchmarks do. false clips it at 0.
  bool allowAttractiveNormalForce = true;
  /// Whether the rolling-friction torque of a particle-wall contact also acts (reversed) on
  /// the wall. Default false, as in EDEM: the wall feels the contact force only.
  bool applyRollingTorqueToWalls = false;
  /// Highest impact speed expected (unit: m/s), for the Hertz contact time in the time-step
  /// check at creation.
  double expectedImpactSpeed = 5.0;
  /// Refuse dt above this fraction of the smallest Hertz contact time (at expectedImpactSpeed).
  double maxStepFractionOfContactTime = 0.1;
  /// Warn (World::warnings) when dt is above this fraction of the Rayleigh time.
  double warnStepFractionOfRayleighTime = 0.3;
};

/// Handle of a wall (index into WorldDef::walls; walls are never removed).
struct WallId {
  int index = -1;
  bool isValid() const { return index >= 0; }
};

/// Bit flags for numerical trouble found during a step. The step never throws; the caller
/// stops the run and reports (World::statusMessage).
enum StepStatus : uint32_t {
  kStepOk = 0,
  kStepNonFinite = 1u << 0,         ///< a position or velocity became NaN or infinite
  kStepTooLarge = 1u << 1,          ///< dt * sqrt(k/m*) of the stiffest contact above the limit
  kStepLargeOverlap = 1u << 2,      ///< an overlap above 20 % of the smaller radius
};

/// Force, torque and power that the particles exert on one wall in the last step.
struct WallWrench {
  Vec3 force = Vec3::Zero();            ///< sum of contact forces on the wall (unit: N, world)
  Vec3 torque = Vec3::Zero();           ///< about the wall's reference point (unit: N m, world)
  double power = 0.0;                   ///< sum F . v_wall(contact point) (unit: W); > 0: the
                                        ///< particles push the wall along its motion
  int contactCount = 0;                 ///< particle contacts on this wall
};

/// Energy terms of the particle system (unit: J). Stored terms are state functions of the
/// current step; dissipated and work terms are accumulated since the World was created.
struct EnergyTerms {
  double kineticTranslational = 0.0;    ///< sum 1/2 m v^2
  double kineticRotational = 0.0;       ///< sum 1/2 w . I w
  double potentialGravity = 0.0;        ///< sum -m g . x (zero at the world origin)
  double contactNormalElastic = 0.0;    ///< sum (8/15) E* sqrt(R*) delta^(5/2)
  double contactTangentialElastic = 0.0;///< sum 1/2 |F_t,spring|^2 / k_t
  double dissipatedNormalDamping = 0.0; ///< work of the normal dashpots
  double dissipatedTangentialDamping = 0.0; ///< work of the tangential dashpots
  double dissipatedFriction = 0.0;      ///< Coulomb sliding
  double dissipatedRollingFriction = 0.0;   ///< rolling-friction torques
  double workByWalls = 0.0;             ///< work done by all walls on the particles
};

/// Wall-clock time spent in each stage of the step, accumulated (unit: s).
struct StepProfile {
  double integrate = 0.0;     ///< both velocity-Verlet half steps and the position update
  double walls = 0.0;         ///< wall vertex update
  double broadphase = 0.0;    ///< neighbour list rebuilds
  double pairForces = 0.0;    ///< sphere-sphere contacts
  double wallForces = 0.0;    ///< sphere-wall contacts
  int rebuildCount = 0;       ///< neighbour list rebuilds so far
  int64_t stepCount = 0;      ///< steps so far
};

}  // namespace dem
