// Triangle meshes of machine parts: import from CAD files (assimp) with validation, and the
// mass properties of a closed mesh. Only Eigen and std types appear here; assimp stays in
// mesh_import.cpp.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "machine/error.h"

namespace machine {

/// A mesh file could not be read or breaks a rule of importMesh. The message names the file,
/// what is wrong, the value and the rule, e.g.
/// `meshes/blade.stl: triangle 17 is degenerate (area 0 m^2): triangles must have a positive area`.
class MeshImportError : public MachineError {
 public:
  using MachineError::MachineError;
};

/// A triangle mesh as plain data. Owned by value; no connectivity beyond the index triples.
struct TriangleMesh {
  /// Vertex positions (unit: m) in the mesh's own (part) frame; after import, welded (unique).
  std::vector<Eigen::Vector3d> vertices;
  /// Triangles as indices into `vertices`, counter-clockwise seen from outside (outward normal
  /// by the right-hand rule), in the order the file lists them (degenerate ones removed).
  std::vector<std::array<int, 3>> triangles;
};

/// How importMesh reads a file.
struct MeshImportOptions {
  /// Scale from file units to metres (unit: m per file unit): 1 for a file in m, 0.001 for a
  /// CAD file in mm. Must be finite and > 0.
  double unitToMetre = 1.0;
  /// Weld distance relative to the bounding-box diagonal (unit: 1): vertices closer than
  /// weldTolerance * diagonal are merged into one. Must be finite and >= 0.
  double weldTolerance = 1e-9;
  /// Throw if the mesh is not closed (a part whose mass comes from its shape needs a closed,
  /// consistently oriented mesh).
  bool requireClosed = false;
  /// Throw on the first degenerate triangle instead of removing it with a warning.
  bool rejectDegenerate = false;
};

/// What importMesh found; filled when a pointer is passed. All counts are numbers of items.
struct MeshImportReport {
  /// The file as given to importMesh.
  std::string path;
  /// Number of assimp meshes (after node instancing) that contributed triangles.
  int meshCount = 0;
  /// Triangles read from the file (after triangulation of polygons), before removal.
  int inputTriangleCount = 0;
  /// Vertices read from the file (per mesh instance, before welding).
  int inputVertexCount = 0;
  /// Vertices merged into another vertex by welding.
  int weldedVertexCount = 0;
  /// Triangles removed because their area was zero after welding.
  int degenerateTriangleCount = 0;
  /// Faces skipped because they were points or lines, not triangles.
  int nonTriangleFaceCount = 0;
  /// Triangles and vertices in the returned mesh.
  int triangleCount = 0;
  int vertexCount = 0;
  /// Directed edges without an opposite partner (edges on the border of a hole).
  int boundaryEdgeCount = 0;
  /// Edges used by more than two triangles, or twice in the same direction (flipped triangles).
  int nonManifoldEdgeCount = 0;
  /// Every edge is shared by exactly two triangles with opposite orientation.
  bool closed = false;
  /// Signed volume (unit: m^3) by the divergence theorem; meaningful when closed. Negative means
  /// the triangles face inward.
  double signedVolume = 0.0;
  /// Axis-aligned bounding box of the returned vertices (unit: m, part frame).
  Eigen::Vector3d boundsMin = Eigen::Vector3d::Zero();
  Eigen::Vector3d boundsMax = Eigen::Vector3d::Zero();
  /// Human-readable warnings, each starting with the file name.
  std::vector<std::string> warnings;
};

/// Read a triangle mesh from any file assimp reads (STL ASCII/binary, OBJ, PLY, glTF, ...).
/// Polygons are triangulated (vertex order kept), node transforms of the scene are applied so
/// a multi-node file loads as drawn, coordinates are scaled by options.unitToMetre, duplicate
/// vertices welded, degenerate triangles removed and counted, closedness checked.
/// Throws MeshImportError: file missing or unreadable (assimp's error string included), no
/// triangles, non-finite coordinates, bad options, open mesh when options.requireClosed.
TriangleMesh importMesh(const std::string& path, const MeshImportOptions& options = {},
                        MeshImportReport* report = nullptr);

/// Check a mesh in memory with importMesh's rules (indices in range, finite coordinates,
/// closedness) and fill `report`; `name` labels the messages. Throws MeshImportError.
void validateMesh(const TriangleMesh& mesh, const std::string& name, bool requireClosed,
                  MeshImportReport* report = nullptr);

/// Mass properties of a homogeneous rigid body.
struct MassProperties {
  /// Mass (unit: kg).
  double mass = 0.0;
  /// Volume (unit: m^3).
  double volume = 0.0;
  /// Centre of mass (unit: m) in the mesh's own frame.
  Eigen::Vector3d centerOfMass = Eigen::Vector3d::Zero();
  /// Inertia tensor about the centre of mass (unit: kg m^2), axes of the mesh's own frame.
  Eigen::Matrix3d inertiaAboutCom = Eigen::Matrix3d::Zero();
};

/// Mass, volume, centre of mass and inertia of a closed, outward-oriented mesh filled with
/// material of `density` (unit: kg/m^3), by the divergence theorem (Eberly, "Polyhedral Mass
/// Properties (Revisited)", 2002, after Mirtich 1996). Throws MeshImportError if the mesh is
/// not closed, its volume is <= 0 (inward triangles) or the density is not finite and > 0.
MassProperties computeMassProperties(const TriangleMesh& closedMesh, double density);

/// Edge topology of a mesh: counts used by importMesh and computeMassProperties.
struct MeshTopology {
  /// Directed edges whose reverse is missing.
  int boundaryEdgeCount = 0;
  /// Directed edges used more than once (non-manifold or inconsistently oriented).
  int nonManifoldEdgeCount = 0;
  /// True when both counts are zero and the mesh has triangles.
  bool closed = false;
};

/// Count boundary and non-manifold edges of `mesh` (indices must be in range).
MeshTopology analyzeTopology(const TriangleMesh& mesh);

}  // namespace machine
