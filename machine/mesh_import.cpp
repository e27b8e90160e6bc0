// importMesh: assimp scene -> TriangleMesh, with welding, degenerate-triangle removal and
// closedness check. assimp types stay in this file.
#include "machine/mesh_import.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>
#include <utility>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "machine/mesh_internal.h"

namespace machine {

namespace {

// Most degenerate-triangle warnings written one by one; the rest are summed up in one line.
constexpr int kMaxListedWarnings = 10;

// A vector as "(x, y, z)" for messages. (A stream, not `"(" + std::string`: GCC 12 warns
// falsely with -Wrestrict on that pattern at -O3.)
std::string vectorText(const Eigen::Vector3d& v) {
  std::ostringstream text;
  text.precision(6);
  text << '(' << v.x() << ", " << v.y() << ", " << v.z() << ')';
  return text.str();
}

// Vertex welding on a uniform hash grid of cell size `tolerance`: a vertex joins the first
// earlier vertex within `tolerance` (searched in the 27 neighbouring cells), else it starts a
// new one. With tolerance 0 only bit-identical coordinates are merged. O(n) expected.
class VertexWelder {
 public:
  explicit VertexWelder(double tolerance) : m_tolerance(tolerance) {}

  // Index of the welded vertex for `p` (adds it if new).
  int add(const Eigen::Vector3d& p) {
    if (m_tolerance <= 0.0) {
      const std::array<double, 3> key{p.x(), p.y(), p.z()};
      const auto [it, inserted] = m_exact.try_emplace(key, static_cast<int>(m_vertices.size()));
      if (inserted) m_vertices.push_back(p);
      return it->second;
    }
    const std::array<std::int64_t, 3> cell = cellOf(p);
    const double tol2 = m_tolerance * m_tolerance;
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = m_grid.find(hashOf({cell[0] + dx, cell[1] + dy, cell[2] + dz}));
          if (it == m_grid.end()) continue;
          for (const int candidate : it->second) {
            if ((m_vertices[static_cast<std::size_t>(candidate)] - p).squaredNorm() <= tol2) {
              return candidate;
            }
          }
        }
      }
    }
    const int index = static_cast<int>(m_vertices.size());
    m_vertices.push_back(p);
    m_grid[hashOf(cell)].push_back(index);
    return index;
  }

  std::vector<Eigen::Vector3d>& vertices() { return m_vertices; }

 private:
  std::array<std::int64_t, 3> cellOf(const Eigen::Vector3d& p) const {
    // Clamped far inside int64's range: a point 1e10 tolerances from the origin or more (or a
    // quotient that overflowed) shares the edge cells, and the neighbours' cell + 1 cannot
    // overflow. Candidates are always checked by distance, so only the speed is at stake.
    const auto cell = [this](double x) {
      return static_cast<std::int64_t>(std::clamp(std::floor(x / m_tolerance), -1e18, 1e18));
    };
    return {cell(p.x()), cell(p.y()), cell(p.z())};
  }
  // Hash collisions only cost a distance test: candidates are always checked by distance.
  static std::uint64_t hashOf(const std::array<std::int64_t, 3>& c) {
    return static_cast<std::uint64_t>(c[0]) * 73856093ULL ^
           static_cast<std::uint64_t>(c[1]) * 19349663ULL ^
           static_cast<std::uint64_t>(c[2]) * 83492791ULL;
  }

  double m_tolerance;
  std::vector<Eigen::Vector3d> m_vertices;
  std::unordered_map<std::uint64_t, std::vector<int>> m_grid;
  std::map<std::array<double, 3>, int> m_exact;
};

// One triangle as read from the file, before welding: three positions (unit: m).
struct RawTriangle {
  std::array<Eigen::Vector3d, 3> corners;
};

// Walk the node tree, applying each node's accumulated transform to the meshes it instances,
// so a multi-node file loads as drawn.
void collectNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent,
                 const std::string& path, double unitToMetre, std::vector<RawTriangle>& out,
                 MeshImportReport& report) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned int k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
    report.inputVertexCount += static_cast<int>(mesh.mNumVertices);
    // Transform and check every vertex of this instance.
    std::vector<Eigen::Vector3d> points(mesh.mNumVertices);
    for (unsigned int v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& raw = mesh.mVertices[v];
      const Eigen::Vector3d rawPoint(static_cast<double>(raw.x), static_cast<double>(raw.y),
                                     static_cast<double>(raw.z));
      if (!rawPoint.allFinite()) {
        throw MeshImportError(path + ": vertex " + std::to_string(v) + " of mesh \"" +
                              mesh.mName.C_Str() + "\" has a non-finite coordinate " +
                              vectorText(rawPoint) + ": coordinates must be finite numbers");
      }
      const aiVector3D placed = transform * raw;
      points[v] = unitToMetre * Eigen::Vector3d(static_cast<double>(placed.x),
                                                static_cast<double>(placed.y),
                                                static_cast<double>(placed.z));
      // Finite as written, not once placed by the file's node transforms (in float) and
      // scaled to metres: 3e38 in a file of unit 1e300 m.
      if (!points[v].allFinite()) {
        throw MeshImportError(path + ": vertex " + std::to_string(v) + " of mesh \"" + mesh.mName.C_Str() +
                              "\" at " + vectorText(rawPoint) + " in the file is beyond the range of a number once "
                              "placed and scaled to metres (unit " + detail::numberText(unitToMetre) +
                              " m): coordinates times the unit must be finite numbers");
      }
    }
    // Keep triangles in file order; skip points and lines (triangulation made polygons
    // into triangles already).
    bool contributed = false;
    for (unsigned int f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) {
        ++report.nonTriangleFaceCount;
        continue;
      }
      RawTriangle triangle;
      for (int c = 0; c < 3; ++c) triangle.corners[static_cast<std::size_t>(c)] = points[face.mIndices[c]];
      out.push_back(triangle);
      contributed = true;
    }
    if (contributed) ++report.meshCount;
  }
  for (unsigned int c = 0; c < node.mNumChildren; ++c) {
    collectNode(scene, *node.mChildren[c], transform, path, unitToMetre, out, report);
  }
}

// Fill the topology, volume and bounds fields of `report` from a welded mesh.
void describeMesh(const TriangleMesh& mesh, MeshImportReport& report) {
  const MeshTopology topology = analyzeTopology(mesh);
  report.boundaryEdgeCount = topology.boundaryEdgeCount;
  report.nonManifoldEdgeCount = topology.nonManifoldEdgeCount;
  report.closed = topology.closed;
  report.signedVolume = detail::signedVolume(mesh);
  report.triangleCount = static_cast<int>(mesh.triangles.size());
  report.vertexCount = static_cast<int>(mesh.vertices.size());
  if (!mesh.vertices.empty()) {
    Eigen::Vector3d lo = mesh.vertices.front();
    Eigen::Vector3d hi = lo;
    for (const Eigen::Vector3d& v : mesh.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    report.boundsMin = lo;
    report.boundsMax = hi;
  }
}

// The rule for an open mesh where a closed one is required, with the counts.
void requireClosedMesh(const std::string& name, const MeshImportReport& report) {
  if (report.closed) return;
  throw MeshImportError(name + ": mesh is not closed (" + std::to_string(report.boundaryEdgeCount) +
                        " boundary edges, " + std::to_string(report.nonManifoldEdgeCount) +
                        " non-manifold or flipped edges): a part whose mass comes from its "
                        "shape needs every edge shared by exactly two triangles with opposite "
                        "orientation");
}

}  // namespace

namespace detail {

std::string numberText(double value) {
  std::ostringstream text;
  text.precision(6);
  text << value;
  return text.str();
}

double signedVolume(const TriangleMesh& mesh) {
  // Sum of signed tetrahedra (origin, a, b, c), taken about the first vertex to keep the
  // terms small for a part drawn far from its origin.
  if (mesh.vertices.empty()) return 0.0;
  const Eigen::Vector3d origin = mesh.vertices.front();
  double sixVolume = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<std::size_t>(t[0])] - origin;
    const Eigen::Vector3d b = mesh.vertices[static_cast<std::size_t>(t[1])] - origin;
    const Eigen::Vector3d c = mesh.vertices[static_cast<std::size_t>(t[2])] - origin;
    sixVolume += a.dot(b.cross(c));
  }
  return sixVolume / 6.0;
}

}  // namespace detail

MeshTopology analyzeTopology(const TriangleMesh& mesh) {
  // Count directed edges: a closed, consistently oriented 2-manifold has each directed edge
  // (a, b) exactly once and its reverse (b, a) exactly once.
  std::unordered_map<std::uint64_t, int> directed;
  directed.reserve(mesh.triangles.size() * 3);
  const auto key = [](int a, int b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
           static_cast<std::uint32_t>(b);
  };
  for (const auto& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) {
      ++directed[key(t[static_cast<std::size_t>(e)], t[static_cast<std::size_t>((e + 1) % 3)])];
    }
  }
  MeshTopology topology;
  for (const auto& [edge, count] : directed) {
    const int a = static_cast<int>(edge >> 32);
    const int b = static_cast<int>(edge & 0xffffffffULL);
    if (count > 1) topology.nonManifoldEdgeCount += 1;
    const auto reverse = directed.find(key(b, a));
    if (reverse == directed.end()) topology.boundaryEdgeCount += 1;
  }
  topology.closed = !mesh.triangles.empty() && topology.boundaryEdgeCount == 0 &&
                    topology.nonManifoldEdgeCount == 0;
  return topology;
}

void validateMesh(const TriangleMesh& mesh, const std::string& name, bool requireClosed,
                  MeshImportReport* report) {
  MeshImportReport local;
  MeshImportReport& out = report != nullptr ? *report : local;
  out = MeshImportReport{};
  out.path = name;
  if (mesh.triangles.empty()) {
    throw MeshImportError(name + ": mesh has no triangles: a machine part needs at least one");
  }
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.vertices[v].allFinite()) {
      throw MeshImportError(name + ": vertex " + std::to_string(v) + " has a non-finite coordinate " +
                            vectorText(mesh.vertices[v]) + ": coordinates must be finite numbers");
    }
  }
  const int vertexCount = static_cast<int>(mesh.vertices.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (const int index : mesh.triangles[t]) {
      if (index < 0 || index >= vertexCount) {
        throw MeshImportError(name + ": triangle " + std::to_string(t) + " uses vertex index " +
                              std::to_string(index) + ": indices must be in [0, " +
                              std::to_string(vertexCount) + ")");
      }
    }
  }
  out.inputTriangleCount = static_cast<int>(mesh.triangles.size());
  out.inputVertexCount = vertexCount;
  describeMesh(mesh, out);
  if (requireClosed) requireClosedMesh(name, out);
}

TriangleMesh importMesh(const std::string& path, const MeshImportOptions& options,
                        MeshImportReport* report) {
  MeshImportReport local;
  MeshImportReport& out = report != nullptr ? *report : local;
  out = MeshImportReport{};
  out.path = path;

  // Options first: a bad scale would make every later message misleading.
  if (!std::isfinite(options.unitToMetre) || options.unitToMetre <= 0.0) {
    throw MeshImportError(path + ": unitToMetre = " + detail::numberText(options.unitToMetre) +
                          ": must be finite and > 0 (0.001 for a file in mm)");
  }
  if (!std::isfinite(options.weldTolerance) || options.weldTolerance < 0.0) {
    throw MeshImportError(path + ": weldTolerance = " + detail::numberText(options.weldTolerance) +
                          ": must be finite and >= 0 (relative to the bounding-box diagonal)");
  }

  // Read the file. assimp's messages for a missing file are vague, so test that first.
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw MeshImportError(path + ": file not found: a mesh file must exist and be readable");
  }
  if (std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) == 0) {
    throw MeshImportError(path + ": file is empty (0 bytes): a mesh file must contain triangles");
  }
  Assimp::Importer importer;
  // Triangulate polygons (keeps vertex order). No JoinIdenticalVertices: welding is ours, with
  // a tolerance. No PreTransformVertices: node transforms are applied below, in double.
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw MeshImportError(path + ": cannot be read as a mesh (assimp: " +
                          std::string(importer.GetErrorString()) +
                          "): the file must be a mesh format assimp reads (STL, OBJ, PLY, glTF, ...)");
  }

  // Gather triangles from every node instance, in world (file) coordinates, scaled to m.
  std::vector<RawTriangle> raw;
  collectNode(*scene, *scene->mRootNode, aiMatrix4x4(), path, options.unitToMetre, raw, out);
  out.inputTriangleCount = static_cast<int>(raw.size());
  if (raw.empty()) {
    throw MeshImportError(path + ": file has no triangles (" +
                          std::to_string(scene->mNumMeshes) + " meshes, " +
                          std::to_string(out.nonTriangleFaceCount) +
                          " point or line faces): a machine part needs at least one triangle");
  }

  // Weld distance from the bounding box of all corners.
  Eigen::Vector3d lo = raw.front().corners[0];
  Eigen::Vector3d hi = lo;
  for (const RawTriangle& t : raw) {
    for (const Eigen::Vector3d& p : t.corners) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  const double diagonal = (hi - lo).norm();
  const double tolerance = options.weldTolerance * diagonal;

  // Weld, then drop triangles whose height fell to the weld distance or below (two corners
  // welded together, or three collinear corners): their area is zero at this resolution.
  VertexWelder welder(tolerance);
  std::vector<std::array<int, 3>> triangles;
  triangles.reserve(raw.size());
  for (std::size_t t = 0; t < raw.size(); ++t) {
    std::array<int, 3> indices{};
    for (std::size_t c = 0; c < 3; ++c) indices[c] = welder.add(raw[t].corners[c]);
    const std::vector<Eigen::Vector3d>& v = welder.vertices();
    const Eigen::Vector3d& a = v[static_cast<std::size_t>(indices[0])];
    const Eigen::Vector3d& b = v[static_cast<std::size_t>(indices[1])];
    const Eigen::Vector3d& c = v[static_cast<std::size_t>(indices[2])];
    const double twiceArea = (b - a).cross(c - a).norm();
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const bool degenerate = indices[0] == indices[1] || indices[1] == indices[2] ||
                            indices[2] == indices[0] || twiceArea == 0.0 ||
                            twiceArea <= longest * tolerance;
    if (!degenerate) {
      triangles.push_back(indices);
      continue;
    }
    const std::string message = path + ": triangle " + std::to_string(t) +
                                " is degenerate (area " + detail::numberText(0.5 * twiceArea) +
                                " m^2 after welding at " + detail::numberText(tolerance) +
                                " m): triangles must have a positive area";
    if (options.rejectDegenerate) throw MeshImportError(message);
    ++out.degenerateTriangleCount;
    if (out.degenerateTriangleCount <= kMaxListedWarnings) out.warnings.push_back(message + "; removed");
  }
  if (out.degenerateTriangleCount > kMaxListedWarnings) {
    out.warnings.push_back(path + ": " + std::to_string(out.degenerateTriangleCount) +
                           " degenerate triangles removed in all");
  }
  if (triangles.empty()) {
    throw MeshImportError(path + ": all " + std::to_string(raw.size()) +
                          " triangles are degenerate (zero area after welding): a machine part "
                          "needs at least one triangle of positive area");
  }

  // Keep only referenced vertices, renumbered in order of first use.
  const std::vector<Eigen::Vector3d>& welded = welder.vertices();
  std::vector<int> remap(welded.size(), -1);
  TriangleMesh mesh;
  mesh.triangles.reserve(triangles.size());
  for (const auto& t : triangles) {
    std::array<int, 3> renumbered{};
    for (std::size_t c = 0; c < 3; ++c) {
      int& target = remap[static_cast<std::size_t>(t[c])];
      if (target < 0) {
        target = static_cast<int>(mesh.vertices.size());
        mesh.vertices.push_back(welded[static_cast<std::size_t>(t[c])]);
      }
      renumbered[c] = target;
    }
    mesh.triangles.push_back(renumbered);
  }
  out.weldedVertexCount = out.inputVertexCount - static_cast<int>(welded.size());
  if (out.weldedVertexCount < 0) out.weldedVertexCount = 0;

  // Topology and orientation.
  describeMesh(mesh, out);
  if (out.closed && out.signedVolume <= 0.0) {
    out.warnings.push_back(path + ": closed mesh has signed volume " +
                           detail::numberText(out.signedVolume) +
                           " m^3: triangles must be counter-clockwise seen from outside");
  }
  if (!out.closed && !options.requireClosed) {
    out.warnings.push_back(path + ": mesh is open (" + std::to_string(out.boundaryEdgeCount) +
                           " boundary edges, " + std::to_string(out.nonManifoldEdgeCount) +
                           " non-manifold or flipped edges)");
  }
  if (options.requireClosed) requireClosedMesh(path, out);
  return mesh;
}

}  // namespace machine
