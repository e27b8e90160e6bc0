// Internal state of dem::World: flat arrays (SoA), one per field, with their indexing
// documented. Included by the .cpp files of dem/ and by tests; not part of the facade.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/bonds.h"
#include "dem/contact_force.h"
#include "dem/types.h"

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
  std::vector<Vec3> vertices;                      ///< per vertex, world, current (unit: m)
  std::vector<Vec3> verticesAtBuild;               ///< per vertex, world, at the last list rebuild
  Vec3 planePointAtBuild = Vec3::Zero();
  Vec3 planeNormalAtBuild = Vec3::UnitZ();
  Transform pose;                                  ///< wall frame -> world
  Vec3 linearVelocity = Vec3::Zero();              ///< of the frame origin (unit: m/s)
  Vec3 angularVelocity = Vec3::Zero();             ///< (unit: rad/s)
  bool poseChanged = true;                         ///< world vertices need an update
  bool movedSinceBuild = true;                     ///< checked by neighborListsExpired
  WallWrench wrench;                               ///< last step
  double work = 0.0;                               ///< by the wall on the particles (unit: J)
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
};

/// Everything World owns. Particle arrays are indexed by particle (0..particleCount-1),
/// sphere arrays by sphere (0..sphereCount-1); spheres of one particle are consecutive.
struct WorldState {
  WorldDef def;                                 ///< as given (validated)
  double dt = 0.0;
  double time = 0.0;
  int64_t stepCount = 0;
  std::vector<std::string> warnings;
  uint32_t lastStatus = kStepOk;
  std::string lastStatusDetail;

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
  /// When allSingleSpheres, per coordinate (3 per particle, index 3 i + axis), for the
  /// integrator's straight loops: 1/m (1/kg), 1/I (1/(kg m^2)) and the weight m g (N).
  std::vector<double> coordinateInvMass, coordinateInvInertia, coordinateWeight;

  // ---- spheres ----
  std::vector<Vec3> spherePos;       ///< world centre (m)
  std::vector<Vec3> sphereLocal;     ///< centre relative to the owner's COM, body frame (m)
  std::vector<double> radius;        ///< (m)
  std::vector<int> owner;            ///< particle index
  std::vector<int> sphereMaterial;   ///< material index
  std::vector<Vec3> spherePosAtBuild;///< at the last neighbour-list rebuild (m)

  // ---- sphere-sphere neighbour list (half list, j > i), CSR by i, j ascending ----
  std::vector<int> pairStart;        ///< per sphere + 1 sentinel
  std::vector<int> pairOther;        ///< per candidate pair: sphere j
  std::vector<Vec3> pairShear;       ///< per candidate pair: tangential displacement of j rel. i (m)
  std::vector<double> pairEffRadius; ///< per candidate pair: R* = r_i r_j / (r_i + r_j) (m)
  std::vector<double> pairEffMass;   ///< per candidate pair: m* of the two owners (kg)
  std::vector<int> scratchStart;     ///< rebuild scratch (kept to avoid allocation)
  std::vector<int> scratchOther;
  std::vector<Vec3> scratchShear;
  /// per sphere: its margin h_i, the distance it may move before the lists expire (m). The
  /// base margin is skin/2; a sphere much faster than the bulk at the rebuild gets up to
  /// WorldDef::maxSkinFactor times that (docs/dem.md, "Neighbour search").
  std::vector<double> sphereMargin;
  std::vector<uint8_t> sphereWide;   ///< per sphere: 1 if its margin is above the base one
  std::vector<double> scratchValues; ///< rebuild scratch for quantiles (speeds, coordinates)
  /// Sphere-sphere pairs (i < j, keys i << 32 | j) with a wide sphere, gathered before the CSR.
  std::vector<uint64_t> scratchWidePairs;
  /// Sorted keys (i << 32 | j, i < j) of sphere pairs that never interact by contact
  /// (bonded pairs; filled by dem/bonds while the bond is intact).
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
  std::vector<FeatureHit> scratchHits;        ///< per sphere, reused
  std::vector<uint8_t> scratchPrevUsed;       ///< parallel to wallContactsPrev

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

// Stage functions of the step (each in its own .cpp), in the order World::step calls them.
void buildNeighborLists(WorldState& s);            // dem/neighbor_grid.cpp
bool neighborListsExpired(const WorldState& s);    // dem/neighbor_grid.cpp
void computePairForces(WorldState& s);             // dem/contacts.cpp
void updateWallVertices(WorldState& s);            // dem/walls.cpp
void computeWallForces(WorldState& s);             // dem/walls.cpp
/// Largest rolling-friction torque on `body` that cannot reverse its angular speed in one
/// step (unit: N m). dem/contacts.cpp.
double maxRollingTorque(const WorldState& s, int body, double angularSpeed);
/// Squared distance of p to the wall feature (triangle index, or -1 for the plane); writes
/// the closest point. dem/walls.cpp.
double wallFeatureDistanceSquared(const WallState& wall, int triangle, const Vec3& p, Vec3* closest);

}  // namespace dem
