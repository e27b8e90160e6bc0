// assembleMesh: a part's mesh from several files, each placed in the part frame, joined into
// one triangle soup; and the overlap test between the pieces.
#include "machine/mesh_assembly.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "machine/mesh_internal.h"

namespace machine {

namespace {

// Relative tolerance of the overlap tests (unit: 1, of the lengths involved): a vertex on the
// other piece's face or an edge ending on it is touching, not crossing.
constexpr double kTouchTolerance = 1e-9;
// Most edge-triangle tests for one pair before the pair is reported as untested.
constexpr double kMaxCrossingTests = 2e7;

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  void add(const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
  bool meets(const Box& other) const {
    return (lo.array() <= other.hi.array()).all() && (other.lo.array() <= hi.array()).all();
  }
};

Box boundsOf(const TriangleMesh& mesh) {
  Box box;
  for (const Eigen::Vector3d& v : mesh.vertices) box.add(v);
  return box;
}

const Eigen::Vector3d& corner(const TriangleMesh& m, const std::array<int, 3>& t, std::size_t k) {
  return m.vertices[static_cast<std::size_t>(t[k])];
}

// Whether `p` is strictly inside the closed, outward mesh: its generalised winding number, the
// sum of the solid angles of the triangles seen from p over 4 pi (Van Oosterom and Strackee,
// 1983, for each triangle's solid angle), is 1 inside and 0 outside. A point on the surface (in
// the plane of a triangle and within it, up to kTouchTolerance) is touching, not inside: there
// the formula has no limit (+-2 pi for the triangle that holds it).
bool strictlyInside(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double sum = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = corner(mesh, t, 0) - p;
    const Eigen::Vector3d b = corner(mesh, t, 1) - p;
    const Eigen::Vector3d c = corner(mesh, t, 2) - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double det = a.dot(b.cross(c));
    // In the triangle's plane: solid angle 0 outside the triangle; on the surface within it.
    const double longest = std::max({la, lb, lc, (b - a).norm()});
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (std::abs(det) <= kTouchTolerance * longest * n.norm()) {
      const double slack = -kTouchTolerance * n.squaredNorm();
      if (a.cross(b).dot(n) >= slack && b.cross(c).dot(n) >= slack && c.cross(a).dot(n) >= slack) return false;
      continue;
    }
    const double div = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    sum += 2.0 * std::atan2(det, div);
  }
  // 1 inside; 0.5 leaves all the room round-off could take.
  return sum / (4.0 * std::numbers::pi) > 0.5;
}

// Whether the segment p -> q crosses triangle t of `mesh` through the interiors of both
// (Moeller-Trumbore with strict bounds): an edge lying in the triangle's plane, ending on it
// or passing through its border is touching, not crossing.
bool crossesTriangle(const TriangleMesh& mesh, const std::array<int, 3>& t, const Eigen::Vector3d& p,
                     const Eigen::Vector3d& q) {
  const Eigen::Vector3d& a = corner(mesh, t, 0);
  const Eigen::Vector3d e1 = corner(mesh, t, 1) - a;
  const Eigen::Vector3d e2 = corner(mesh, t, 2) - a;
  const Eigen::Vector3d d = q - p;
  const Eigen::Vector3d pvec = d.cross(e2);
  const double det = e1.dot(pvec);
  if (std::abs(det) <= kTouchTolerance * d.norm() * e1.norm() * e2.norm()) return false;  // parallel
  const double inv = 1.0 / det;
  const Eigen::Vector3d tvec = p - a;
  const double u = tvec.dot(pvec) * inv;
  if (u <= kTouchTolerance || u >= 1.0 - kTouchTolerance) return false;
  const Eigen::Vector3d qvec = tvec.cross(e1);
  const double v = d.dot(qvec) * inv;
  if (v <= kTouchTolerance || u + v >= 1.0 - kTouchTolerance) return false;
  const double s = e2.dot(qvec) * inv;
  return s > kTouchTolerance && s < 1.0 - kTouchTolerance;
}

// Evidence that `a` (piece ia) enters `b` (piece ib) inside `region`, or empty. Sets
// `tooLarge` when the edge-triangle tests would exceed kMaxCrossingTests.
std::string entersOther(const TriangleMesh& a, int ia, const TriangleMesh& b, int ib, const Box& region,
                        bool& tooLarge) {
  // Triangles of b and edges of a that reach into the region of both boxes.
  std::vector<std::size_t> trianglesOfB;
  for (std::size_t k = 0; k < b.triangles.size(); ++k) {
    Box box;
    for (std::size_t c = 0; c < 3; ++c) box.add(corner(b, b.triangles[k], c));
    if (box.meets(region)) trianglesOfB.push_back(k);
  }
  std::vector<std::pair<int, int>> edgesOfA;
  for (const auto& t : a.triangles) {
    for (std::size_t e = 0; e < 3; ++e) {
      const int i = t[e];
      const int j = t[(e + 1) % 3];
      if (i > j) continue;  // each edge of a closed mesh once (its other direction has i > j)
      Box box;
      box.add(a.vertices[static_cast<std::size_t>(i)]);
      box.add(a.vertices[static_cast<std::size_t>(j)]);
      if (box.meets(region)) edgesOfA.emplace_back(i, j);
    }
  }
  // Points of a in the region: its vertices, and the centres of its triangles (pieces whose
  // faces lie in each other's planes, a box half pushed into another along an axis, have no
  // vertex inside the other and no edge crossing it). Each is tested against all of b.
  std::vector<std::pair<std::size_t, bool>> points;  // (index, is a triangle's centre)
  const auto centreOf = [&a](std::size_t k) {
    const auto& t = a.triangles[k];
    return Eigen::Vector3d((corner(a, t, 0) + corner(a, t, 1) + corner(a, t, 2)) / 3.0);
  };
  for (std::size_t v = 0; v < a.vertices.size(); ++v)
    if (region.contains(a.vertices[v])) points.emplace_back(v, false);
  for (std::size_t k = 0; k < a.triangles.size(); ++k)
    if (region.contains(centreOf(k))) points.emplace_back(k, true);
  const double tests = static_cast<double>(points.size()) * static_cast<double>(b.triangles.size()) +
                       static_cast<double>(edgesOfA.size()) * static_cast<double>(trianglesOfB.size());
  if (tests > kMaxCrossingTests) {
    tooLarge = true;
    return {};
  }
  for (const auto& [index, isCentre] : points) {
    if (!strictlyInside(b, isCentre ? centreOf(index) : a.vertices[index])) continue;
    return (isCentre ? "the centre of triangle " : "vertex ") + std::to_string(index) + " of piece " +
           std::to_string(ia) + " is inside piece " + std::to_string(ib);
  }
  for (const auto& [i, j] : edgesOfA) {
    const Eigen::Vector3d& p = a.vertices[static_cast<std::size_t>(i)];
    const Eigen::Vector3d& q = a.vertices[static_cast<std::size_t>(j)];
    for (const std::size_t k : trianglesOfB) {
      if (crossesTriangle(b, b.triangles[k], p, q)) {
        return "an edge of piece " + std::to_string(ia) + " crosses triangle " + std::to_string(k) + " of piece " +
               std::to_string(ib);
      }
    }
  }
  return {};
}

}  // namespace

MeshPieceError::MeshPieceError(int pieceIndex, const std::string& label, const std::string& detail)
    : MeshImportError(label.empty() ? detail : label + ": " + detail), m_pieceIndex(pieceIndex), m_detail(detail) {}

TriangleMesh transformMesh(const TriangleMesh& mesh, double scale, const Eigen::Quaterniond& rotation,
                           const Eigen::Vector3d& position) {
  TriangleMesh out;
  out.triangles = mesh.triangles;
  out.vertices.reserve(mesh.vertices.size());
  const Eigen::Quaterniond unit = rotation.normalized();
  for (const Eigen::Vector3d& v : mesh.vertices) out.vertices.push_back(position + unit * (scale * v));
  return out;
}

TriangleMesh joinMeshes(const std::vector<TriangleMesh>& meshes) {
  TriangleMesh out;
  std::size_t vertexCount = 0, triangleCount = 0;
  for (const TriangleMesh& m : meshes) {
    vertexCount += m.vertices.size();
    triangleCount += m.triangles.size();
  }
  out.vertices.reserve(vertexCount);
  out.triangles.reserve(triangleCount);
  for (const TriangleMesh& m : meshes) {
    const int offset = static_cast<int>(out.vertices.size());
    out.vertices.insert(out.vertices.end(), m.vertices.begin(), m.vertices.end());
    for (const auto& t : m.triangles) out.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  }
  return out;
}

std::vector<MeshPieceOverlap> findMeshOverlaps(const std::vector<TriangleMesh>& meshes) {
  std::vector<MeshPieceOverlap> overlaps;
  std::vector<Box> boxes;
  std::vector<bool> closed;
  for (const TriangleMesh& m : meshes) {
    boxes.push_back(boundsOf(m));
    closed.push_back(analyzeTopology(m).closed);
  }
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    for (std::size_t j = i + 1; j < meshes.size(); ++j) {
      if (!closed[i] || !closed[j]) continue;  // the inside of an open mesh is not defined
      // The region both boxes cover, shrunk by the touching tolerance: boxes that only share
      // a face (pieces standing side by side) leave nothing to test.
      const Box& bi = boxes[i];
      const Box& bj = boxes[j];
      Box region;
      region.lo = bi.lo.cwiseMax(bj.lo);
      region.hi = bi.hi.cwiseMin(bj.hi);
      const double size = std::max((bi.hi - bi.lo).norm(), (bj.hi - bj.lo).norm());
      if (((region.hi - region.lo).array() <= kTouchTolerance * size).any()) continue;
      bool tooLarge = false;
      std::string evidence = entersOther(meshes[i], static_cast<int>(i), meshes[j], static_cast<int>(j), region, tooLarge);
      if (evidence.empty()) {
        evidence = entersOther(meshes[j], static_cast<int>(j), meshes[i], static_cast<int>(i), region, tooLarge);
      }
      if (evidence.empty() && tooLarge) evidence = "bounding boxes overlap (too many triangles to test)";
      if (!evidence.empty()) overlaps.push_back({static_cast<int>(i), static_cast<int>(j), evidence, {}});
    }
  }
  return overlaps;
}

TriangleMesh assembleMesh(const std::vector<MeshPiece>& pieces, const MeshAssemblyOptions& options,
                          MeshAssemblyReport* report) {
  MeshAssemblyReport local;
  MeshAssemblyReport& out = report != nullptr ? *report : local;
  out = MeshAssemblyReport{};
  if (pieces.empty()) {
    throw MeshImportError("no mesh pieces: a part made of meshes needs at least one");
  }
  std::vector<TriangleMesh> placed;
  placed.reserve(pieces.size());
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const MeshPiece& piece = pieces[k];
    const int index = static_cast<int>(k);
    const std::string& label = piece.label;
    // The placement first: a bad one would make every later message misleading.
    if (!std::isfinite(piece.scale) || piece.scale <= 0.0) {
      throw MeshPieceError(index, label, "scale = " + detail::numberText(piece.scale) +
                                             ": must be finite and > 0 (a mirror image would turn the "
                                             "triangles inside out)");
    }
    const double norm = piece.rotation.norm();
    if (!piece.rotation.coeffs().allFinite() || !(norm > 1e-12)) {
      throw MeshPieceError(index, label, "rotation is not a rotation (quaternion of length " +
                                             detail::numberText(norm) + "): give an axis of non-zero length");
    }
    if (!piece.position.allFinite()) {
      throw MeshPieceError(index, label, "position is not finite: must be a point in m");
    }
    MeshImportOptions importOptions;
    importOptions.unitToMetre = piece.unitToMetre;
    importOptions.weldTolerance = options.weldTolerance;
    MeshImportReport pieceReport;
    TriangleMesh mesh;
    try {
      mesh = importMesh(piece.path, importOptions, &pieceReport);
    } catch (const MeshImportError& error) {
      throw MeshPieceError(index, label, error.what());
    }
    if (options.requireClosed) {
      if (!pieceReport.closed) {
        throw MeshPieceError(index, label, piece.path + ": mesh is not closed (" +
                                               std::to_string(pieceReport.boundaryEdgeCount) + " boundary edges, " +
                                               std::to_string(pieceReport.nonManifoldEdgeCount) +
                                               " non-manifold or flipped edges): a part whose mass comes from "
                                               "its shape needs every edge shared by exactly two triangles with "
                                               "opposite orientation");
      }
      if (!(pieceReport.signedVolume > 0.0)) {
        throw MeshPieceError(index, label, piece.path + ": volume = " +
                                               detail::numberText(pieceReport.signedVolume) +
                                               " m^3: must be > 0 (triangles counter-clockwise seen from outside)");
      }
    }
    mesh = transformMesh(mesh, piece.scale, piece.rotation, piece.position);
    const Box box = boundsOf(mesh);
    pieceReport.boundsMin = box.lo;
    pieceReport.boundsMax = box.hi;
    // Volume scales with the cube of the scale; rotation and translation keep it.
    pieceReport.signedVolume *= piece.scale * piece.scale * piece.scale;
    for (const std::string& w : pieceReport.warnings) out.warnings.push_back(label.empty() ? w : label + ": " + w);
    out.pieces.push_back(std::move(pieceReport));
    placed.push_back(std::move(mesh));
  }
  int triangles = 0, vertices = 0;
  for (const TriangleMesh& m : placed) {
    out.firstTriangle.push_back(triangles);
    out.firstVertex.push_back(vertices);
    triangles += static_cast<int>(m.triangles.size());
    vertices += static_cast<int>(m.vertices.size());
  }
  for (MeshPieceOverlap overlap : findMeshOverlaps(placed)) {
    const auto name = [&pieces](int k) {
      const MeshPiece& p = pieces[static_cast<std::size_t>(k)];
      return p.label.empty() ? p.path : p.label;
    };
    overlap.message = name(overlap.first) + " and " + name(overlap.second) + " overlap (" + overlap.evidence +
                      "): their shared volume counts twice in the part's mass";
    out.warnings.push_back(overlap.message);
    out.overlaps.push_back(std::move(overlap));
  }
  return joinMeshes(placed);
}

}  // namespace machine
