// ScenarioDef: the typed, validated description of one run, as read from a scenario file
// (docs/scenarios.md). Plain structs, SI units; no YAML type. Made by loadScenario
// (apps/scenario_yaml.h), consumed by the runner (apps/runner.h).
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dem/math.h"

namespace app {

/// Bad scenario input. what() lists every problem found, one per line, each as
/// `file:line: key.path = value: rule`.
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(std::vector<std::string> problems);
  /// The problems, one per entry, in the order found.
  const std::vector<std::string>& problems() const { return m_problems; }

 private:
  std::vector<std::string> m_problems;
};

/// Where a value came from, for messages raised after loading (mesh checks, the runner).
struct SourceRef {
  std::string file;  ///< scenario file as named on the command line or by an include
  int line = 0;      ///< 1-based
  std::string path;  ///< key path, e.g. "parts.tool.mesh"
};

/// A material (study Table 2). Given with shear_modulus, youngsModulus = 2 G (1 + nu).
struct MaterialSpec {
  std::string name;
  double density = 2650.0;        ///< (unit: kg/m^3)
  double youngsModulus = 2.5e8;   ///< (unit: Pa)
  double poissonRatio = 0.25;     ///< in (-1, 0.5)
};

/// Contact parameters of one kind of pair (study Table 3).
struct ContactSpec {
  double restitution = 0.5;       ///< in (0, 1]
  double friction = 0.3;          ///< >= 0
  double rollingFriction = 0.01;  ///< >= 0
};

/// A particle template: one sphere, or a rigid clump of spheres (the two-sphere bark particle).
struct TemplateSpec {
  std::string name;
  std::string material;                             ///< a key of materials
  std::vector<std::pair<dem::Vec3, double>> spheres;  ///< (centre in template frame, radius) (unit: m)
};

/// One particle given explicitly (verification runs).
struct ParticleSpec {
  std::string templateName;
  dem::Vec3 position = dem::Vec3::Zero();         ///< (unit: m, world)
  dem::Quat orientation = dem::Quat::Identity();  ///< template frame -> world
  dem::Vec3 velocity = dem::Vec3::Zero();         ///< (unit: m/s)
  dem::Vec3 angularVelocity = dem::Vec3::Zero();  ///< (unit: rad/s)
};

/// How the specimen is made.
enum class SpecimenKind { Particles, Lattice, Internode };

/// The specimen: explicit particles, a lattice block, or the maize internode builder.
struct SpecimenSpec {
  SpecimenKind kind = SpecimenKind::Particles;
  // Particles
  std::vector<ParticleSpec> particles;
  // Lattice: count[0] x count[1] x count[2] particles of `templateName` on a cubic grid.
  std::string templateName;
  dem::Vec3 origin = dem::Vec3::Zero();  ///< centre of the first particle (unit: m)
  std::array<int, 3> count{1, 1, 1};
  double spacing = 0.0;                  ///< grid pitch (unit: m)
  double jitter = 0.0;                   ///< random offset, fraction of the pitch, in [0, 0.5)
  unsigned seed = 1;                     ///< of the jitter
  dem::Vec3 velocity = dem::Vec3::Zero();  ///< initial velocity of every particle (unit: m/s)
  // Internode (model.md §1-3; dem/specimen.h). Materials "bark" and "pith" and the bond
  // types bark_axial, bark_tangential, pith_axial, pith_tangential, pith_to_bark are taken
  // from the scenario's tables by these names.
  double diameter = 24.80e-3;            ///< D (unit: m)
  double length = 120.63e-3;             ///< L (unit: m)
  double sphereRadius = 2.57623e-3;      ///< r of every sphere (unit: m)
  double clumpSpacing = 0.0;             ///< bark clump centre spacing (unit: m); 0: r
  int barkColumns = 0;                   ///< 0: as many as fit
  double layerPitch = 0.0;               ///< pith layer pitch (unit: m); 0: 2 r
  int pithOuterRingCount = 0;            ///< 0: as many as fit
  double gapTolerance = 0.2;             ///< bond spheres whose gap is at most this x r
  dem::Vec3 center = dem::Vec3::Zero();  ///< centre of the internode (unit: m)
  dem::Vec3 axis = dem::Vec3::UnitX();   ///< stalk axis (unit vector)
  double targetMass = 0.0;               ///< > 0: scale densities so the model has this mass (unit: kg)
  double realMass = 42.52e-3;            ///< reported beside the model's mass (unit: kg)
  /// `resolution_rule: tissue` (docs/specimen.md, "Any resolution"): the tissue's bark
  /// thickness and reference radius; `study` (default): the study's layout at any r.
  bool tissueRule = false;
  double barkThickness = 0.0;            ///< (unit: m); 0: 2 x referenceRadius
  double referenceRadius = 2.57623e-3;   ///< (unit: m)
  unsigned layoutSeed = 0;               ///< > 0: the rings turned by seeded angles
  SourceRef ref;
};

/// A bond type (study Tables 4-6), applied to the template pairs listed.
struct BondTypeSpec {
  std::string name;
  std::vector<std::pair<std::string, std::string>> pairs;  ///< template names
  double youngsModulus = 1e8;        ///< (unit: Pa)
  double poissonRatio = 0.15;
  double compressionStrength = 0.0;  ///< sigma_c,max (unit: Pa)
  double tensionStrength = 0.0;      ///< sigma_t,max (unit: Pa)
  double shearStrength = 0.0;        ///< tau_max (unit: Pa)
  double damping = 0.5;              ///< fraction of critical
  double radiusMultiplier = 1.0;
  double strengthCov = 0.0;          ///< coefficient of variation of the strengths
  double strengthScale = 1.0;        ///< the three strengths above are multiplied by it (a fitted factor)
  /// Parallel bond only: stiffnesses per unit area k_n, k_s (unit: Pa/m = N/m^3); 0: E/L, G/L.
  double normalStiffnessPerArea = 0.0;
  double shearStiffnessPerArea = 0.0;
};

/// Bond model settings.
struct BondSettings {
  std::string model = "timoshenko";  ///< "timoshenko" or "parallel"
  std::string shearStress = "mean";  ///< the break test's shear stress: "mean" or "solid_peak"
  double gapTolerance = 1e-3;        ///< bond spheres whose gap is at most this x the smaller radius
  unsigned seed = 1;                 ///< strength sampling
  /// `strength_scale: {factor, types}`: one factor on the strengths of several bond types (a
  /// calibration fits it as one key); applied into BondTypeSpec::strengthScale while loading.
  double strengthScaleFactor = 1.0;
  std::vector<std::string> strengthScaleTypes;  ///< bond type names; empty: every type
};

enum class PartMotion { Static, Kinematic, Dynamic };

/// One mesh file of a part (`parts.<name>.mesh`, or an item of `parts.<name>.meshes`), placed
/// in the part frame: a point p of the file (file units) goes to
/// position + rotation * (scale * unitToMetre * p) (docs/scenarios.md, "Parts of several meshes").
struct PartMeshSpec {
  std::string file;                               ///< as resolved (relative to the file that names it)
  std::string asWritten;                          ///< as written in the file
  double unitToMetre = 1.0;                       ///< file unit (unit: m per file unit); 0: the unit was invalid
  std::string unitKey;                            ///< the key that gave the unit (the item's or the part's)
  double scale = 1.0;                             ///< (unit: 1), > 0
  dem::Quat rotation = dem::Quat::Identity();     ///< file axes -> part axes, applied before `position`
  dem::Vec3 position = dem::Vec3::Zero();         ///< where the file's origin goes (unit: m, part frame)
  SourceRef ref;                                  ///< where the item's `mesh:` was written
};

/// A machine part: a mesh with a pose and a motion.
struct PartSpec {
  std::string name;
  /// Every mesh file of the part; the part's mesh is their union (apps/part_mesh.h,
  /// loadPartMesh). `mesh:` gives one item.
  std::vector<PartMeshSpec> meshes;
  // The first item of `meshes` (the whole mesh of a part written with `mesh:`): file, unit and
  // where it was written. Code that needs the part's shape uses loadPartMesh (all items).
  std::string meshFile;          ///< as resolved (relative to the scenario file's folder)
  std::string meshAsWritten;     ///< as written in the file
  double unitToMetre = 1.0;      ///< mesh file unit (unit: m per file unit)
  std::string material = "steel";
  dem::Vec3 position = dem::Vec3::Zero();         ///< part frame origin (unit: m, world)
  dem::Quat orientation = dem::Quat::Identity();  ///< part frame -> world
  PartMotion motion = PartMotion::Static;
  // Kinematic: constant velocity of the part (unit: m/s, world), multiplied by the loading
  // speed-up of the solver.
  dem::Vec3 velocity = dem::Vec3::Zero();
  // Dynamic: mass from density, or given.
  std::optional<double> density;                  ///< (unit: kg/m^3)
  std::optional<double> mass;                     ///< (unit: kg)
  dem::Vec3 centerOfMass = dem::Vec3::Zero();     ///< (unit: m, part frame)
  dem::Mat3 inertia = dem::Mat3::Identity();      ///< about the COM, part axes (unit: kg m^2)
  // Dynamic with hinge.
  bool hinged = false;
  dem::Vec3 hingePivot = dem::Vec3::Zero();       ///< (unit: m, world)
  dem::Vec3 hingeAxis = dem::Vec3::UnitY();
  double initialAngle = 0.0;                      ///< (unit: rad)
  double initialAngularVelocity = 0.0;            ///< (unit: rad/s)
  std::optional<double> impactSpeed;              ///< tip speed at strikerRadius (unit: m/s)
  double strikerRadius = 0.0;                     ///< (unit: m)
  SourceRef meshRef;                              ///< where the first item's `mesh:` was written
};

/// Which study test the run is, for the summary and the main curve.
enum class TestKind { None, Bending, Compression, Cutting };

/// The measured quantities of a test.
struct TestSpec {
  TestKind kind = TestKind::None;
  std::string part;                       ///< the part whose load cell is read (tool, jaw, blade)
  dem::Vec3 direction = -dem::Vec3::UnitZ();  ///< loading direction (unit vector)
  double realSpeed = 0.0;                 ///< study's loading rate (unit: m/s), for reports
  // Cutting: the work by phase and the full-pass end (apps/cut_phases.h, apps/cut_phases_yaml.cpp).
  std::optional<dem::Vec3> edge;          ///< test.edge: the blade edge in test.part's frame (unit: m); empty: no phases
  double bladeDepth = 0.0;                ///< test.blade_depth: edge to the blade's full thickness (unit: m)
  bool endAtFullPass = false;             ///< test.end: full_pass
  double fullPassMargin = 0.0;            ///< test.full_pass_margin (unit: m)
};

/// Solver settings.
struct SolverSpec {
  std::optional<double> timeStep;   ///< (unit: s); empty: "auto"
  SourceRef timeStepRef;            ///< where solver.time_step was given, for the build's messages
  double autoFraction = 1.0;        ///< auto: dt = this x dem's recommended step
  double duration = 1.0;            ///< simulated time (unit: s); +infinity: until `stop`
  std::string stopPart;             ///< stop when this kinematic part has moved stopDisplacement
  double stopDisplacement = 0.0;    ///< (unit: m)
  dem::Vec3 gravity{0.0, 0.0, -9.81};  ///< (unit: m/s^2)
  double skin = 0.0;                ///< Verlet skin (unit: m); 0: a tenth of the smallest radius
  double expectedImpactSpeed = 5.0; ///< for the time-step check (unit: m/s)
  double loadingSpeedup = 1.0;      ///< kinematic velocities are multiplied by this (>= 1)
  bool attractiveNormalForce = true;
  /// What a step flagged with dem::kStepLargeOverlap (an overlap above 20 % of a radius) does:
  /// false (default) stops the run; true counts it, warns once and goes on (soft materials
  /// such as the study's pith, G = 1 MPa, reach such overlaps under loads of a few newtons).
  bool continueOnLargeOverlap = false;
  /// solver.wall_damping_mass: true ("body", default) damps a contact with a dynamic part with
  /// the reduced mass of particle and part (coupling::WallDampingMass::Body); false ("infinite",
  /// EDEM's reading) with the particle's mass alone.
  bool wallDampingBodyMass = true;
  /// Smallest distance a moving part may come to any other part over the run's motion (unit: m;
  /// the set-up check, apps/setup_check.h): rigid parts do not see each other.
  double minClearance = 0.5e-3;
  /// solver.domain: the box particles are kept in (unit: m, world); empty: the default, the
  /// parts and the specimen grown by a margin (apps/domain.h, docs/scenarios.md).
  std::optional<std::pair<dem::Vec3, dem::Vec3>> domain;
  SourceRef domainRef;              ///< where solver.domain was written
  /// Share of the specimen's particles that may leave the domain before the run stops (failed).
  double maxRemovedFraction = 0.2;
};

/// Output settings.
struct OutputSpec {
  double interval = 0.01;           ///< between frames (unit: s)
  double seriesInterval = 0.0;      ///< between time-series rows (unit: s); 0: interval / 10
  bool particles = true;            ///< particle states at each frame
  bool bonds = true;                ///< bond states at each frame
};

/// A whole run.
struct ScenarioDef {
  std::string name;                 ///< `name:` or the file stem
  std::string description;
  std::string file;                 ///< the main file as given
  std::vector<std::pair<std::string, std::string>> sources;  ///< every file read, with its text
  std::vector<std::pair<std::string, std::string>> overrides;  ///< (key path, value) set over the files (--set), in order
  std::vector<MaterialSpec> materials;
  ContactSpec particleContact;
  ContactSpec geometryContact;
  std::vector<TemplateSpec> templates;
  SpecimenSpec specimen;
  std::vector<BondTypeSpec> bondTypes;
  BondSettings bonds;
  std::vector<PartSpec> parts;
  SolverSpec solver;
  OutputSpec output;
  TestSpec test;
  /// Where every key given was written (SourceRef::path the key path, e.g. "output.interval",
  /// "parts.tool.velocity[2]"), for messages after loading (apps/setup_check.h).
  std::vector<SourceRef> keyRefs;
  /// Bare numbers (no unit) given for a length, speed or force, each as
  /// `file:line: key = text: no unit: read as <value> <SI unit>` (warned by the set-up check).
  std::vector<std::string> bareNumbers;

  /// Index of a material / template / part by name, or -1.
  int materialIndex(const std::string& n) const;
  int templateIndex(const std::string& n) const;
  int partIndex(const std::string& n) const;
};

}  // namespace app
