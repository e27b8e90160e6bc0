// Parts made of several meshes: each piece read from its own file, scaled, turned and placed in
// the part frame, and the pieces joined into one triangle mesh, the union that the particles
// see and whose mass the machine integrates. Only Eigen and std types appear here.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "machine/mesh_import.h"

namespace machine {

/// One mesh file of a part and where it goes in the part frame. A point p of the file (in file
/// units) lands at
///
///     position + rotation * (scale * unitToMetre * p)        (unit: m, part frame)
///
/// that is: unit and scale first, then the rotation about the file's origin, then the
/// translation of that origin to `position`.
struct MeshPiece {
  /// The mesh file (any format importMesh reads).
  std::string path;
  /// Names the piece in messages, e.g. "parts.arm.meshes[1].mesh"; empty: the path alone.
  std::string label;
  /// File unit (unit: m per file unit): 0.001 for mm, 0.0254 for inches. Finite and > 0.
  double unitToMetre = 1.0;
  /// Scale factor applied with the unit (unit: 1). Finite and > 0 (a negative one would
  /// mirror the piece and turn its triangles inside out).
  double scale = 1.0;
  /// File axes to part axes (a unit quaternion; normalised on use, a zero or non-finite one is
  /// refused).
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  /// Where the file's origin goes (unit: m, part frame).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

/// How assembleMesh reads and checks the pieces.
struct MeshAssemblyOptions {
  /// Every piece must be closed and outward (positive volume): the rule for a part whose mass
  /// comes from its shape. Each piece is checked on its own, so that a piece drawn inside out
  /// is named even where the others' volume would hide it in the sum.
  bool requireClosed = false;
  /// Weld distance of each piece relative to its own bounding-box diagonal (importMesh).
  double weldTolerance = 1e-9;
};

/// Two pieces whose solids overlap: their shared volume counts twice in the part's mass.
struct MeshPieceOverlap {
  int first = 0;   ///< index of the first piece
  int second = 0;  ///< index of the second piece (> first)
  /// What showed it, for the message: "vertex 3 of piece 1 is inside piece 0" or "an edge of
  /// piece 0 crosses a triangle of piece 1".
  std::string evidence;
  /// The warning, naming both pieces by their labels (assembleMesh fills it).
  std::string message;
};

/// What assembleMesh found; filled when a pointer is passed.
struct MeshAssemblyReport {
  /// importMesh's report of each piece, in the order given; bounds (boundsMin, boundsMax) are
  /// in the part frame, after placement (unit: m).
  std::vector<MeshImportReport> pieces;
  /// Index of each piece's first triangle (and first vertex) in the joined mesh.
  std::vector<int> firstTriangle;
  std::vector<int> firstVertex;
  /// Pairs of pieces found overlapping (findMeshOverlaps).
  std::vector<MeshPieceOverlap> overlaps;
  /// The pieces' own warnings, each prefixed with the piece's label, then one per overlap.
  std::vector<std::string> warnings;
};

/// A piece broke a rule: what() is "<label>: <detail>"; pieceIndex() says which piece, so that
/// a caller can name where it was written.
class MeshPieceError : public MeshImportError {
 public:
  MeshPieceError(int pieceIndex, const std::string& label, const std::string& detail);
  int pieceIndex() const { return m_pieceIndex; }
  /// The message without the label (importMesh's message, which starts with the file).
  const std::string& detail() const { return m_detail; }

 private:
  int m_pieceIndex;
  std::string m_detail;
};

/// Every vertex p of `mesh` moved to position + rotation * (scale * p); triangles and their
/// winding kept (scale > 0 and a proper rotation keep the outward orientation).
TriangleMesh transformMesh(const TriangleMesh& mesh, double scale, const Eigen::Quaterniond& rotation,
                           const Eigen::Vector3d& position);

/// The meshes one after the other: vertices of later meshes follow earlier ones, their indices
/// offset. Nothing is welded across meshes, so each keeps its own edges: a union of closed
/// meshes is closed, and its volume integrals (computeMassProperties) are the sums of the
/// pieces' (volume, first and second moments), which is the mass of the union when the pieces
/// do not overlap.
TriangleMesh joinMeshes(const std::vector<TriangleMesh>& meshes);

/// Pairs of closed meshes whose solids overlap (more than touching): a vertex or a triangle's
/// centre of one strictly inside the other (generalised winding number), or an edge of one
/// crossing a triangle of the other through its interior. Open meshes are skipped (their inside
/// is not defined). Only pairs whose bounding boxes overlap are tested, and only the vertices,
/// edges and triangles in the boxes' intersection. Pieces that share a face or stand apart are
/// not reported. A pair too large to test (more than 2e7 point-triangle and edge-triangle tests
/// one way) is reported with the evidence "bounding boxes overlap (too many triangles to test)".
std::vector<MeshPieceOverlap> findMeshOverlaps(const std::vector<TriangleMesh>& meshes);

/// Reads every piece (importMesh with its unit), checks it with importMesh's rules (and, with
/// options.requireClosed, closed and of positive volume), places it in the part frame
/// (MeshPiece) and joins them (joinMeshes). Overlapping pieces are kept (a warning each: their
/// shared volume counts twice in the mass). Throws MeshPieceError naming the piece: a bad unit,
/// scale, rotation or position, a file importMesh refuses, an open or inward piece where closed
/// ones are required; MeshImportError for an empty list.
TriangleMesh assembleMesh(const std::vector<MeshPiece>& pieces, const MeshAssemblyOptions& options = {},
                          MeshAssemblyReport* report = nullptr);

}  // namespace machine
