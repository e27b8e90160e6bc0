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

/// The inertia a moving wall opposes to a contact, for the contact's damping mass (docs/dem.md,
/// "Contact law"): an inverse mass model about a reference point c, world frame. The wall's
/// effective mass at a contact point p along the unit normal n is
///   m_w = 1 / (inverseMass + (r x n) . inverseInertia (r x n)),   r = p - c,
/// and the contact damps with the reduced mass m_p m_w / (m_p + m_w). A free body: inverseMass
/// = 1/M, c = its centre of mass, inverseInertia = R I^-1 R^T; a body on a hinge (axis a through
/// h, moment I_a about it): inverseMass = 0, c = h, inverseInertia = a a^T / I_a. A wall without
/// a model (the default; World::clearWallMassModel) has infinite mass: m* = m_p.
struct WallMassModel {
  double inverseMass = 0.0;              ///< w (unit: 1/kg); 0: the wall does not translate
  Vec3 referencePoint = Vec3::Zero();    ///< c (unit: m, world)
  Mat3 inverseInertia = Mat3::Zero();    ///< about c, world axes, symmetric (unit: 1/(kg m^2))
};

/// Bond law of a bond type (model.md §5; docs/bonds.md).
enum class BondLaw : uint8_t {
  /// Timoshenko beam element between the two attachment points (Brown, Chen & Ooi 2014),
  /// forces from the total deformation in a co-rotated frame. The default.
  TimoshenkoBeam,
  /// EDEM's / PFC's incremental parallel bond (Potyondy & Cundall 2004): stiffness per unit
  /// area, shear force and moments accumulated and re-projected onto the bond plane.
  ParallelBond,
};

/// How BondTypeDef::dampingCoefficient is read (docs/bonds.md).
enum class BondDampingConvention : uint8_t {
  /// A fraction zeta of critical damping per degree of freedom: c = 2 zeta sqrt(m* k), with
  /// m* the reduced mass (or reduced rotational inertia) of the two ends. The default.
  FractionOfCritical,
  /// PFC / EDEM "local" damping: per degree of freedom a force (moment) of magnitude
  /// alpha |elastic force (moment)| opposing the deformation rate.
  LocalForceFraction,
};

/// Which shear stress of the section the break test compares with tau_max (docs/bonds.md,
/// "Breakage"): the transverse force's part of it; the torque's part is |T| r_b / J either way.
enum class BondShearStress : uint8_t {
  /// |V| / A, the mean over the section (Potyondy & Cundall's form, model.md §5.4). The default.
  MeanOverSection,
  /// (4/3) |V| / A, the peak of a solid circular section (at its neutral axis, Jourawski).
  SolidSectionPeak,
};

/// Parameters of one bond type (model.md §5, Tables 4-6). Stresses positive.
struct BondTypeDef {
  std::string name;                        ///< used in messages and reports
  BondLaw law = BondLaw::TimoshenkoBeam;   ///< which bond law
  double youngsModulus = 1e8;              ///< E of the bond (unit: Pa)
  double poissonRatio = 0.15;              ///< nu of the bond, in (-1, 0.5); G = E/(2(1+nu))
  double maxCompressiveStress = 1e300;     ///< sigma_c,max (unit: Pa), > 0
  double maxTensileStress = 1e300;         ///< sigma_t,max (unit: Pa), > 0
  double maxShearStress = 1e300;           ///< tau_max (unit: Pa), > 0
  double dampingCoefficient = 0.0;         ///< zeta or alpha (see dampingConvention), >= 0
  BondDampingConvention dampingConvention = BondDampingConvention::FractionOfCritical;  ///< how dampingCoefficient is read
  double strengthCoV = 0.0;                ///< coefficient of variation of the three strengths, >= 0
  BondShearStress shearStress = BondShearStress::MeanOverSection;  ///< the break test's shear stress
  double radiusMultiplier = 1.0;           ///< r_b = radiusMultiplier * min(r_i, r_j), > 0
  /// ParallelBond only: normal stiffness per unit area k_n (unit: Pa/m); 0 means E / L.
  double normalStiffnessPerArea = 0.0;
  /// ParallelBond only: shear stiffness per unit area k_s (unit: Pa/m); 0 means G / L.
  double shearStiffnessPerArea = 0.0;
};

/// Bond type of every bond between particles of two templates ("particle types"); the
/// order of the two templates does not matter.
struct BondTypeRuleDef {
  int templateA = 0;   ///< index into WorldDef::templates
  int templateB = 0;   ///< index into WorldDef::templates
  int bondType = 0;    ///< index into WorldDef::bondTypes
};

/// One bond given explicitly, between two different particles.
struct BondDef {
  int particleA = 0;   ///< index into WorldDef::particles
  int particleB = 0;   ///< index into WorldDef::particles, != particleA
  /// Sphere of each particle's template the bond attaches to (its centre is the bond end);
  /// -1: the sphere pair of the two particles with the smallest surface gap.
  int sphereA = -1;
  int sphereB = -1;
  /// Index into WorldDef::bondTypes; -1: from bondTypeRules by the two templates.
  int bondType = -1;
};

/// The domain of a run: an axis-aligned box (unit: m, world). A particle whose centre of mass
/// leaves it is taken out of the run at the end of that step (docs/dem.md, "The domain"). Not
/// enabled: no box, every particle stays (the library's default).
struct DomainBox {
  bool enabled = false;
  Vec3 min = Vec3::Zero();  ///< lower corner (unit: m, world), < max on every axis
  Vec3 max = Vec3::Zero();  ///< upper corner (unit: m, world)
  /// Whether p lies in the box, faces included (false for NaN: a NaN state is reported as
  /// such, not taken out).
  bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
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
  /// Largest per-sphere skin as a multiple of `skin`: at a rebuild a sphere moving much faster
  /// than the bulk gets a skin of its own, up to this factor, so that it does not expire the
  /// lists of everyone every few steps (docs/dem.md, "Neighbour search"). >= 1; 1: one skin
  /// for all spheres.
  double maxSkinFactor = 16.0;
  /// Whether the damped normal force may turn attractive (pull) before the spheres separate.
  /// Default true: then the restitution is exactly the input e (Antypov & Elliott 2011),
  /// and this is what EDEM, LIGGGHTS and the peers' benchmarks do. false clips it at 0.
  bool allowAttractiveNormalForce = true;
  /// Whether single spheres integrate their orientation. A sphere's orientation does not
  /// enter its dynamics (its contacts are the same whichever way it is turned), so by default
  /// it is not tracked and orientations() gives the initial one; turn it on to see spheres
  /// roll in the output. Clumps always integrate theirs.
  bool trackSphereOrientation = false;
  /// Whether the rolling-friction torque of a particle-wall contact also acts (reversed) on
  /// the wall. Default false, as in EDEM: the wall feels the contact force only.
  bool applyRollingTorqueToWalls = false;
  /// Highest impact speed expected (unit: m/s), for the Hertz contact time in the time-step
  /// check at creation.
  double expectedImpactSpeed = 5.0;
  /// Refuse dt above this fraction of the smallest Hertz contact time (at expectedImpactSpeed).
  double maxStepFractionOfContactTime = 0.1;
  /// The box particles are kept in (docs/dem.md, "The domain"); every particle's centre of mass
  /// must be inside it at creation. Not enabled by default.
  DomainBox domain;
  /// Warn (World::warnings) when dt is above this fraction of the Rayleigh time.
  double warnStepFractionOfRayleighTime = 0.3;

  // ---- bonds (model.md §5; dem/bonds.h) ----
  std::vector<BondTypeDef> bondTypes;          ///< bond laws and parameters
  std::vector<BondTypeRuleDef> bondTypeRules;  ///< bond type by template pair
  std::vector<BondDef> bonds;                  ///< bonds given explicitly
  /// Also bond, at creation, every pair of spheres of different particles whose surface gap
  /// |d - r_i - r_j| is at most bondGapTolerance * min(r_i, r_j) and whose templates have a
  /// rule in bondTypeRules (one bond per particle pair: the closest sphere pair).
  bool bondTouchingSpheres = false;
  double bondGapTolerance = 1e-3;              ///< relative to the smaller radius, >= 0
  uint64_t bondSeed = 0;                       ///< seed of the strength draw (std::mt19937_64)
  /// Refuse dt above this fraction of the bonds' critical step (dem/bonds.h,
  /// bondCriticalTimeStep).
  double maxStepFractionOfBondCriticalStep = 0.5;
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
  double bondElastic = 0.0;             ///< strain energy of the intact bonds (stored, now)
  double dissipatedBondDamping = 0.0;   ///< work of the bond dampers
  double lostBondBreakage = 0.0;        ///< strain energy of bonds at their break, less their last half step's work (docs/energy.md)
  /// Energy of the particles taken out of the domain, at the end of the step that took them:
  /// kinetic (both) + potential -m g.x + strain of their bonds (accumulated; docs/energy.md).
  double carriedOutOfDomain = 0.0;
  /// Work of the contacts' Hertz forces on the particles by the integrator's trapezoid rule,
  /// accumulated: with the normal strain, the energy the normal contact law made (docs/energy.md,
  /// "Energy made by the contact laws").
  double contactElasticWork = 0.0;
};

/// Wall-clock time spent in each stage of the step, accumulated (unit: s).
struct StepProfile {
  double integrate = 0.0;     ///< both velocity-Verlet half steps and the position update
  double walls = 0.0;         ///< wall vertex update
  double broadphase = 0.0;    ///< neighbour list rebuilds
  double pairForces = 0.0;    ///< sphere-sphere contacts
  double wallForces = 0.0;    ///< sphere-wall contacts
  double bondForces = 0.0;    ///< bond forces, moments and break test
  int rebuildCount = 0;       ///< neighbour list rebuilds so far
  int64_t stepCount = 0;      ///< steps so far
};

/// Why a bond broke (model.md §5 criteria, largest end values).
enum class BondBreakMode : uint8_t {
  Tension,       ///< N/A + |M_b| r_b / I >= sigma_t,max
  Compression,   ///< -N/A + |M_b| r_b / I >= sigma_c,max
  Shear,         ///< |V|/A + |T| r_b / J >= tau_max
};

/// A bond that broke. Events of the last step: World::bondBrokenEvents (valid until the next
/// step); all of them: World::bondBreakHistory.
struct BondBrokenEvent {
  int bondIndex = -1;                 ///< index into the bond table (World::bondInfo)
  int particleA = -1;                 ///< particle indices of the two ends
  int particleB = -1;
  BondBreakMode mode = BondBreakMode::Tension;
  double time = 0.0;                  ///< simulated time at the end of the step (unit: s)
  Vec3 position = Vec3::Zero();       ///< bond mid-point (unit: m, world)
  double strainEnergy = 0.0;          ///< elastic energy lost with the bond (unit: J)
  double stressRatio = 0.0;           ///< stress / strength of the mode that broke it (>= 1)
};

/// A particle taken out of the run because its centre of mass left the domain box
/// (WorldDef::domain). Events of the last step: World::particleRemovedEvents; all of them:
/// World::particleRemovalHistory. Energies at the end of the step that took it out.
struct ParticleRemovedEvent {
  int particle = -1;                  ///< particle index (stays in the arrays, inactive)
  double time = 0.0;                  ///< simulated time at the end of the step (unit: s)
  Vec3 position = Vec3::Zero();       ///< centre of mass (unit: m, world)
  Vec3 velocity = Vec3::Zero();       ///< of the centre of mass (unit: m/s, world)
  double kineticTranslational = 0.0;  ///< 1/2 m v^2 (unit: J)
  double kineticRotational = 0.0;     ///< 1/2 w . L (unit: J)
  double potential = 0.0;             ///< -m g . x (unit: J; zero at the world origin)
  double bondStrain = 0.0;            ///< strain energy of the bonds it took with it (unit: J)
  int bondsRemoved = 0;               ///< its intact bonds, removed with it
  /// Everything it carried out (unit: J): what EnergyTerms::carriedOutOfDomain adds.
  double energy() const { return kineticTranslational + kineticRotational + potential + bondStrain; }
};

/// Loads of one bond in the last step, on its two end particles. Forces in world frame;
/// torques about each particle's centre of mass, world frame. Zero for a broken bond.
struct BondLoads {
  Vec3 forceOnA = Vec3::Zero();       ///< (unit: N)
  Vec3 torqueOnA = Vec3::Zero();      ///< (unit: N m)
  Vec3 forceOnB = Vec3::Zero();       ///< (unit: N)
  Vec3 torqueOnB = Vec3::Zero();      ///< (unit: N m)
  double axialForce = 0.0;            ///< N, tension > 0, elastic part (unit: N)
  double shearForce = 0.0;            ///< |V|, elastic part (unit: N)
  double torsion = 0.0;               ///< |T|, elastic part (unit: N m)
  double bendingMoment = 0.0;         ///< largest end |M_b|, elastic part (unit: N m)
  double strainEnergy = 0.0;          ///< (unit: J)
};

/// Fixed data of one bond (World::bondInfo).
struct BondInfo {
  int particleA = -1;                 ///< particle index of end A
  int particleB = -1;                 ///< particle index of end B
  int sphereA = -1;                   ///< sphere index (World::spherePositions) of end A
  int sphereB = -1;                   ///< sphere index of end B
  int bondType = -1;                  ///< index into WorldDef::bondTypes
  bool intact = true;                 ///< false once broken
  double restLength = 0.0;            ///< L, centre distance at creation (unit: m)
  double radius = 0.0;                ///< r_b (unit: m)
  double tensileStrength = 0.0;       ///< this bond's drawn sigma_t,max (unit: Pa)
  double compressiveStrength = 0.0;   ///< this bond's drawn sigma_c,max (unit: Pa)
  double shearStrength = 0.0;         ///< this bond's drawn tau_max (unit: Pa)
};

}  // namespace dem
