// Internal state of dem::World: flat arrays (SoA), one per field, with their indexing
// documented. Included by the .cpp files of dem/ and by tests; not part of the facade.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/bonds.h"
#include "dem/clump_lanes.h"
#include "dem/contact_force.h"
#include "dem/contact_ledger.h"
#include "dem/types.h"
#include "dem/wall_motion_bound.h"

namespace dem {

/// Mass properties of a particle template (union of its spheres), in the body frame whose
/// origin is the centre of mass and whose axes are the template's axes.
struct TemplateProperties {
  double mass = 0.0;                    ///< (unit: kg)
  double volume = 0.0;                  ///< (unit: m^3)
  Vec3 centerOfMass = Vec3::Zero();     ///< in the template frame (unit: m)
  Mat3 inertia = Mat3::Zero();          ///< about the centre of mass, template axes (unit: kg m^2)
  std::vector<Vec3> localSphereCenters; ///< sphere centres relative to the centre of mass (unit: m)
  std::vector<double> sphereRadii;      ///< (unit: m)
  bool isotropic = true;                ///< inertia = I * identity (single spheres)
};

/// Wall data: the mesh in its own frame, adjacency, and the current world vertices.
struct WallState {
  std::string name;
  int material = 0;
  bool isPlane = false;
  Vec3 localPlanePoint = Vec3::Zero();
  Vec3 localPlaneNormal = Vec3::UnitZ();
  Vec3 planePoint = Vec3::Zero();                  ///< world
  Vec3 planeNormal = Vec3::UnitZ();                ///< world, unit
  std::vector<Vec3> localVertices;                 ///< per vertex, welded (unit: m, wall frame)
  std::vector<std::array<int, 3>> triangles;       ///< per triangle: vertex indices
  std::vector<std::array<int, 3>> triangleEdges;   ///< per triangle: edge ids of (v0v1, v1v2, v2v0)
  /// per edge: 1 if a contact on it is a true edge contact (a boundary edge, or a fold of
  /// more than kFlatAngle); 0 if its two triangles are coplanar, when the edge belongs to the
  /// plane of both and a contact on it is taken as a face contact.
  std::vector<uint8_t> edgeActive;
  std::vector<uint8_t> vertexActive;               ///< per vertex: 0 if every edge at it is flat
  std::vector<Vec3> faceNormals;                   ///< per triangle, world, unit (right-hand order)
  std::vector<Vec3> localFaceNormals;              ///< per triangle, wall frame, unit (zero if degenerate)
  /// The pose rotation that faceNormals were turned by (a wall that only translates, like a
  /// press ram or an indenter, keeps its normals).
  Quat faceNormalsRotation = Quat::Identity();
  /// The triangles of the wall's candidates (ascending), valid while activeTrianglesValid: a
  /// turning wall turns only their normals each step, the others' at the next build of the
  /// wall candidates (faceNormalsPartial until then). dem/walls.cpp, dem/neighbor_grid.cpp.
  std::vector<int> activeTriangles;
  bool activeTrianglesValid = false;
  bool faceNormalsPartial = false;
  std::vector<Vec3> vertices;                      ///< per vertex, world, current (unit: m)
  std::vector<Vec3> verticesAtBuild;               ///< per vertex, world, at the last wall-list build
  Vec3 planePointAtBuild = Vec3::Zero();
  Vec3 planeNormalAtBuild = Vec3::UnitZ();
  Transform pose;                                  ///< wall frame -> world
  Vec3 linearVelocity = Vec3::Zero();              ///< of the frame origin (unit: m/s)
  Vec3 angularVelocity = Vec3::Zero();             ///< (unit: rad/s)
  bool poseChanged = true;                         ///< world vertices need an update
  bool movedSinceBuild = true;                     ///< since the wall-list build (updateNeighborLists)
  WallMotionBound motionBound;                     ///< of the mesh's displacement (dem/wall_motion_bound.h)
  WallWrench wrench;                               ///< last step
  double work = 0.0;                               ///< by the wall on the particles (unit: J)
  bool hasMassModel = false;                       ///< false: infinite mass (dem/wall_mass.h)
  WallMassModel massModel;                         ///< while hasMassModel (World::setWallMassModel)
};

/// Feature of a triangle that holds the closest point to a sphere centre.
enum class Feature : uint8_t { Face, Edge, Vertex };

/// A touched wall feature of one sphere, before duplicates are dropped (dem/walls.cpp).
struct FeatureHit {
  int wall = -1;
  int triangle = -1;                ///< -1 for an analytic plane
  Feature feature = Feature::Face;
  int featureId = -1;               ///< edge id or vertex index within the wall
  Vec3 closest = Vec3::Zero();      ///< closest point on the wall (unit: m, world)
  double distance2 = 0.0;           ///< squared distance to the sphere centre (unit: m^2)
  bool kept = true;
};

/// Persistent sphere-wall contact with its tangential history (one per touched feature).
struct WallContact {
  int sphere = -1;
  int wall = -1;
  Vec3 normal = Vec3::Zero();      ///< from the wall to the sphere centre (world, unit)
  Vec3 shear = Vec3::Zero();       ///< accumulated tangential displacement (unit: m, world)
  double overlap = 0.0;            ///< (unit: m)
  ContactLoadHistory history;      ///< this step's loads, the next step's books read (dem/contact_ledger.h)
};

/// One chunk's part of the wall stage (dem/walls.cpp): its contacts, in sphere order, and its
/// partial sums, added in chunk order by the stage.
struct WallChunk {
  std::vector<WallContact> contacts;
  std::vector<WallWrench> wrench;  ///< per wall
  std::vector<double> work;        ///< per wall: work on the particles (unit: J)
  double normalElastic = 0.0, tangentialElastic = 0.0, normalDamping = 0.0, tangentialDamping = 0.0;
  double friction = 0.0, rolling = 0.0, wallWork = 0.0;  ///< (unit: J)
  double elasticWork = 0.0;  ///< the contacts' elastic forces on the particles (unit: J; dem/contact_ledger.h)
  double maxStiffness = 0.0, maxOverlapRatio = 0.0;
  std::vector<FeatureHit> hits;    ///< scratch
};

/// Candidate spheres per chunk of the wall stage (its boundaries then move to whole particles).
inline constexpr int kWallChunkSpheres = 32;

/// Everything World owns. Particle arrays are indexed by particle (0..particleCount-1),
/// sphere arrays by sphere (0..sphereCount-1); spheres of one particle are consecutive.
/// Most threads of a step (World::setThreadCount clamps to it).
inline constexpr int kMaxThreads = 256;
/// WorldState::minimumParallelItems by default (docs/dem.md, "Threads": measured on 2 cores).
/// An item is about 20-40 ns of a stage's work: a bond, a clump, a sphere of the pair stage;
/// eight particles of the integrator's straight loops (memory-bound, about 3 ns a particle);
/// an eighth of a wall-candidate sphere (about 150 ns a contact).
inline constexpr int kDefaultMinimumParallelItems = 2000;
inline constexpr int kIntegratorItemsPerWorkItem = 8;
inline constexpr int kWallItemsPerCandidate = 8;
/// Fewest particles per thread's part of the integrator's straight loops and of the pair
/// stage's gather (fewer: fewer parts; the split does not change the results).
inline constexpr int kParticlesPerThreadPart = 64;
/// Rows (spheres) of the neighbour list per chunk of the pair stage: the unit of its energy
/// sums, so that they do not depend on the thread count.
inline constexpr int kPairChunkSpheres = 128;
/// Rows of the pair list's build per chunk on several threads (dem/neighbor_grid.cpp).
inline constexpr int kPairListChunkRows = 2048;

/// A clump's inertia as the clump integrator sees it (dem/clump_integrator.cpp): where two
/// principal moments are equal and the body axes are principal, the symmetry axis in the body
/// frame and the moments, for the exact torque-free turn of an axisymmetric body.
struct ClumpAxis {
  bool axisymmetric = false;
  Vec3 axis = Vec3::UnitZ();  ///< unit, body frame
  double invPerp = 0.0;       ///< 1/I_perp (1/(kg m^2))
  double invAxExcess = 0.0;   ///< 1/I_ax - 1/I_perp (1/(kg m^2))
};

struct WorldState {
  WorldDef def;                                 ///< as given (validated)
  int threadCount = 1;                          ///< World::setThreadCount
  /// A stage runs on the threads only with at least this many items (particles, clumps,
  /// spheres, bonds, wall-candidate spheres; stageThreads): below it the threads' start and
  /// join cost more than they save. Any value gives the same results; tests set 0 to run the
  /// threaded ways on small worlds.
  int minimumParallelItems = kDefaultMinimumParallelItems;
  /// Rows per chunk of the pair list's build on several threads (tests lower it, so that a
  /// small world is built in several chunks; any value gives the same list).
  int pairListChunkRows = kPairListChunkRows;
  double dt = 0.0;
  double time = 0.0;
  int64_t stepCount = 0;
  std::vector<std::string> warnings;
  uint32_t lastStatus = kStepOk;
  std::string lastStatusDetail;
  /// The figures of the last flagged step, from which its message is written only when asked
  /// for (World::statusMessage, the checkpoint: settleStatusDetail); while lastStatusDetailPending,
  /// lastStatusDetail is stale. A stream costs about 12 k instructions, and the Charpy cut flags
  /// most of its steps (overlaps over 20 % allowed by solver.large_overlap: warn).
  struct StatusFigures {
    uint32_t status = kStepOk;
    int64_t stepCount = 0;
    double time = 0.0;                 ///< (s)
    double dt = 0.0;                   ///< (s)
    double stepPerPeriod = 0.0;        ///< dt sqrt(S_n/m*) of the stiffest contact (1)
    double maxStiffnessPerMass = 0.0;  ///< S_n/m* of the stiffest contact (1/s^2)
    double maxOverlapRatio = 0.0;      ///< overlap / smaller radius (1)
  };
  StatusFigures lastStatusFigures;
  bool lastStatusDetailPending = false;

  // pair parameters, per material pair [a * materialCount + b]
  int materialCount = 0;
  std::vector<MaterialPairParams> pairParams;
  std::vector<TemplateProperties> templates;

  // ---- particles (rigid bodies) ----
  std::vector<Vec3> position;        ///< centre of mass (m)
  std::vector<Quat> orientation;     ///< body -> world
  std::vector<Vec3> velocity;        ///< (m/s)
  std::vector<Vec3> angularMomentum; ///< about the COM (kg m^2/s, world)
  std::vector<Vec3> angularVelocity; ///< (rad/s, world), = I_world^-1 L
  std::vector<Vec3> force;           ///< accumulated this step (N)
  std::vector<Vec3> torque;          ///< about the COM (N m)
  std::vector<double> mass;          ///< (kg)
  std::vector<double> invMass;       ///< (1/kg)
  std::vector<double> invInertiaIso; ///< 1/I for isotropic bodies, else 0 (1/(kg m^2))
  std::vector<Mat3> invInertiaBody;  ///< I^-1 in the body frame
  std::vector<uint8_t> isotropic;    ///< 1: spheres (no orientation needed for w)
  std::vector<int> templateIndex;
  std::vector<int> firstSphere;      ///< per particle + 1 sentinel: spheres [first[i], first[i+1])
  bool allSingleSpheres = true;      ///< every particle is one sphere: sphere index = particle index
  /// Per coordinate (3 per particle, index 3 i + axis), for the integrator's straight loops:
  /// 1/m (1/kg), 1/I (1/(kg m^2); 0 for a clump, whose spin the clump pass integrates) and the
  /// weight m g (N).
  std::vector<double> coordinateInvMass, coordinateInvInertia, coordinateWeight;
  /// The particles that are one isotropic sphere, and the others (clumps), ascending: the
  /// integrator's passes after the straight loops in a world that is not allSingleSpheres.
  std::vector<int> sphereParticles, clumpParticles;
  std::vector<Vec3> clumpSpinGuess;  ///< per clump: scratch of integrateHalf1 (unit: rad/s)
  std::vector<uint8_t> clumpBlockFinite;  ///< per block of clumps: scratch of the clump passes
  /// Per clump of clumpParticles: whether its inertia is axisymmetric, for the exact free turn
  /// (dem/clump_integrator.cpp; set by classifyClumps).
  std::vector<ClumpAxis> clumpAxes;
  /// The clumps in blocks of lanes, kept between the steps (dem/clump_lanes.h; laid out by
  /// classifyClumps).
  std::vector<ClumpLanes> clumpLanes;

  // ---- spheres ----
  std::vector<Vec3> spherePos;       ///< world centre (m)
  std::vector<Vec3> sphereLocal;     ///< centre relative to the owner's COM, body frame (m)
  std::vector<double> radius;        ///< (m)
  std::vector<int> owner;            ///< particle index
  std::vector<int> sphereMaterial;   ///< material index
  std::vector<Vec3> spherePosAtBuild;///< at the last neighbour-list rebuild (m)
  std::vector<Vec3> spherePosAtWallBuild; ///< at the last build of the wall candidates (m)
  /// Builds of the wall candidates alone (a moving wall used up the wall margins; the pair
  /// list stayed valid), besides those of the whole lists (StepProfile::rebuildCount).
  int64_t wallListRefreshCount = 0;
  bool wallListRefreshedAlone = false;  ///< since the last rebuild (then spherePosAtWallBuild differs)

  // ---- sphere-sphere neighbour list (half list, j > i), CSR by i, j ascending ----
  std::vector<int> pairStart;        ///< per sphere + 1 sentinel
  std::vector<int> pairOther;        ///< per candidate pair: sphere j
  std::vector<Vec3> pairShear;       ///< per candidate pair: tangential displacement of j rel. i (m)
  std::vector<ContactLoadHistory> pairLoadHistory;  ///< per candidate pair: last step's loads, for the books
  std::vector<ContactLoadHistory> scratchLoadHistory;
  std::vector<double> pairEffRadius; ///< per candidate pair: R* = r_i r_j / (r_i + r_j) (m)
  std::vector<double> pairEffMass;   ///< per candidate pair: m* of the two owners (kg)
  std::vector<int> scratchStart;     ///< rebuild scratch (kept to avoid allocation)
  std::vector<int> scratchOther;
  std::vector<Vec3> scratchShear;
  std::vector<std::vector<int>> scratchChunkOther;   ///< the pair list's build on threads: a chunk's candidates
  std::vector<std::vector<int>> scratchThreadMarks;  ///< ... and a thread's bonded marks
  /// Incremented at every rebuild of the list (World::step), so that what is derived from it
  /// knows when to follow.
  int64_t pairListVersion = 0;
  // The pair stage on several threads (dem/contacts.cpp): per candidate pair, whether it
  // touched in the step and its loads, as the terms the gather adds to the two owners (unit:
  // N, N m, world); and per particle, the pairs where one of its spheres is sphere j, in pair
  // order (CSR), valid for pairIncomingVersion.
  std::vector<uint8_t> pairTouching;
  std::vector<Vec3> pairLoadForceOnJ, pairLoadTorqueOnI, pairLoadTorqueOnJ, pairLoadRollingOnI, pairLoadRollingOnJ;
  std::vector<int> pairIncomingStart, pairIncoming;
  int64_t pairIncomingVersion = -1;
  /// per sphere: its margin h_i, the distance it may move before the lists expire (m). The
  /// base margin is skin/2; a sphere much faster than the bulk at the rebuild gets up to
  /// WorldDef::maxSkinFactor times that (docs/dem.md, "Neighbour search").
  std::vector<double> sphereMargin;
  std::vector<uint8_t> sphereWide;   ///< per sphere: 1 if its margin is above the base one
  std::vector<double> scratchValues; ///< rebuild scratch for quantiles (speeds, coordinates)
  /// Sphere-sphere pairs (i < j, keys i << 32 | j) with a wide sphere, gathered before the CSR.
  std::vector<uint64_t> scratchWidePairs;
  /// Sorted keys (i << 32 | j, i < j) of sphere pairs that never interact by contact
  /// (bonded pairs; filled by dem/bonds while the bond is intact). The neighbour list leaves
  /// them out; a break puts its pairs in (insertUnbondedPair).
  std::vector<uint64_t> excludedPairs;

  // ---- sphere-wall candidates (CSR by sphere): (wall, triangle or -1 for a plane) ----
  std::vector<int> wallCandStart;
  std::vector<int> wallCandWall;
  std::vector<int> wallCandTri;
  /// The spheres with a candidate, ascending: the wall stage visits these only (a stalk on two
  /// supports has few of them).
  std::vector<int> wallCandSpheres;
  std::vector<WallContact> wallContacts;      ///< this step's, ordered by sphere
  std::vector<WallContact> wallContactsPrev;  ///< last step's (history source)
  std::vector<uint8_t> scratchPrevUsed;       ///< parallel to wallContactsPrev
  std::vector<WallChunk> wallChunks;          ///< the wall stage's chunks (reused)
  std::vector<int> wallChunkBounds;           ///< their [begin, end) in wallCandSpheres

  // ---- cell grid (rebuilt with the lists) ----
  Vec3 gridOrigin = Vec3::Zero();
  double cellSize = 0.0;
  std::array<int, 3> gridDims = {1, 1, 1};
  std::vector<int> cellStart;        ///< per cell + 1 sentinel
  std::vector<int> cellSpheres;      ///< sphere indices sorted by cell
  std::vector<int> sphereCell;       ///< per sphere: its cell
  double maxRadius = 0.0;
  /// Bounding box of all sphere centres at the last rebuild (m): the grid itself spans only
  /// the bulk's robust extent, the spheres outside it are clamped into its boundary cells.
  Vec3 sphereBoundsLo = Vec3::Zero();
  Vec3 sphereBoundsHi = Vec3::Zero();
  bool needRebuild = true;

  std::vector<WallState> walls;

  // ---- bonds (dem/bonds.h) and external loads ----
  BondTable bonds;
  /// per particle, or empty when no load was set: constant external force (N, world) and
  /// torque about the COM (N m, world) added every step (World::setParticleLoad)
  std::vector<Vec3> loadForce;
  std::vector<Vec3> loadTorque;

  // ---- the domain (WorldDef::domain; dem/domain.cpp) ----
  /// per particle: 1 while in the run, 0 once taken out of the domain (it then stays where it
  /// left, at rest, with no contacts, bonds, gravity or loads; its index stays valid)
  std::vector<uint8_t> particleActive;
  std::vector<uint8_t> sphereActive;  ///< per sphere: its owner's particleActive
  int removedParticleCount = 0;
  /// Intact bonds that went with a removed particle (not broken by load: not in bonds.history).
  int bondsRemovedWithParticles = 0;
  std::vector<ParticleRemovedEvent> removedEvents;   ///< of the last step
  std::vector<ParticleRemovedEvent> removedHistory;  ///< every removal since creation

  // ---- counters of the last step and accumulated energy ----
  int pairContactCount = 0;
  int wallContactCount = 0;
  double maxStiffnessPerMass = 0.0;  ///< max k/m* over contacts this step (1/s^2)
  double maxOverlapRatio = 0.0;      ///< max overlap / smaller radius this step
  EnergyTerms energy;                ///< dissipated / work fields accumulated; stored ones per step
  /// World::profile's stage times, in ticks of the stage clock (dem/world.cpp: the processor's
  /// time-stamp counter on x86-64, else nanoseconds), turned into seconds when it is read; the
  /// counts are kept in `profile` itself.
  StepProfile profile;
  struct StageTicks {
    uint64_t integrate = 0, walls = 0, broadphase = 0, pairForces = 0, bondForces = 0, wallForces = 0;
  } stageTicks;
  uint64_t ticksAtCreation = 0;      ///< the stage clock at creation
  int64_t nanosecondsAtCreation = 0; ///< std::chrono::steady_clock at creation (unit: ns)
};

/// Fills the per-coordinate copies of the masses and inertias (WorldState::coordinateInvMass
/// ...) from the per-particle arrays; called at creation, and by any code that changes a mass
/// or inertia through World::stateUnchecked (tests that hold a particle fixed). dem/world.cpp.
void fillCoordinateArrays(WorldState& s);

/// The message of a flagged step from its figures (dem/step_status.cpp).
std::string statusDetailText(const WorldState::StatusFigures& f);
/// Writes lastStatusDetail from lastStatusFigures if it is pending (before a checkpoint holds it).
void settleStatusDetail(WorldState& s);

/// The threads a stage of `items` items runs on: s.threadCount, or 1 below
/// s.minimumParallelItems.
inline int stageThreads(const WorldState& s, int items) {
  return items >= s.minimumParallelItems ? s.threadCount : 1;
}

// Stage functions of the step (each in its own .cpp), in the order World::step calls them.
void buildNeighborLists(WorldState& s);            // dem/neighbor_grid.cpp
/// Rebuilds the lists when needRebuild is set or the pair list expired (returns true), or the
/// wall candidates alone when only they expired (returns false). dem/neighbor_grid.cpp.
bool updateNeighborLists(WorldState& s);
/// Puts the sphere pair (i, j), no longer bonded, into the pair list in its place (no rebuild).
/// dem/neighbor_grid.cpp.
void insertUnbondedPair(WorldState& s, int i, int j);
void computePairForces(WorldState& s);             // dem/contacts.cpp
/// The clumps' spin in integrateHalf1, after the straight loop over the coordinates (which
/// advanced their L): orientation, angular velocity and sphere centres; guess[j]: the first
/// w_mid of clump j of clumpParticles. integrateHalf2's: w = I_world^-1 L (after the first in the
/// same step: it reads the world axes that the first leaves in WorldState::clumpLanes). Both return false
/// if an angular velocity is not finite. dem/clump_integrator.cpp.
bool integrateClumpsHalf1(WorldState& s, const Vec3* guess);
/// WorldState::clumpAxes from clumpParticles and invInertiaBody (with fillCoordinateArrays).
void classifyClumps(WorldState& s);
/// Whether integrateClumpsHalf1 reads its guess: false where every clump is axisymmetric (their
/// exact turn needs none).
bool clumpsNeedSpinGuess(const WorldState& s);
bool integrateClumpsHalf2(WorldState& s);
/// The domain (dem/domain.cpp): at creation, every particle's centre of mass inside the box
/// (throws DefinitionError naming those outside); at the end of each step, the particles whose
/// centre of mass left it taken out (their energy booked, their bonds removed, an event each).
void checkParticlesInsideDomain(const WorldState& s);
void removeParticlesOutsideDomain(WorldState& s);
void updateWallVertices(WorldState& s);            // dem/walls.cpp
/// Turns the normals of the triangles that updateWallVertices left (WallState::faceNormalsPartial).
void turnAllFaceNormals(WallState& w);             // dem/walls.cpp
void computeWallForces(WorldState& s);             // dem/walls.cpp
/// Largest rolling-friction torque on `body` that cannot reverse its angular speed in one
/// step (unit: N m). dem/contacts.cpp.
double maxRollingTorque(const WorldState& s, int body, double angularSpeed);
/// Squared distance of p to the wall feature (triangle index, or -1 for the plane); writes
/// the closest point. dem/walls.cpp.
double wallFeatureDistanceSquared(const WallState& wall, int triangle, const Vec3& p, Vec3* closest);

}  // namespace dem
