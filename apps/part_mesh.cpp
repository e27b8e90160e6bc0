// A scenario part's mesh from its mesh files (machine::assembleMesh), and the checks of those
// files made while the scenario is loaded.
#include "apps/part_mesh.h"

#include <sstream>

#include "apps/input_file.h"
#include "machine/mesh_assembly.h"

namespace app {

namespace {


// "file:line: parts.arm.meshes[1].mesh = blade.obj: ", the start of a message about one item.
std::string itemPrefix(const PartMeshSpec& item) {
  return item.ref.file + ":" + std::to_string(item.ref.line) + ": " + item.ref.path + " = " + item.asWritten + ": ";
}

machine::MeshPiece pieceOf(const PartMeshSpec& item) {
  machine::MeshPiece piece;
  piece.path = item.file;
  piece.label = item.ref.path;
  piece.unitToMetre = item.unitToMetre;
  piece.scale = item.scale;
  piece.rotation = item.rotation;
  piece.position = item.position;
  return piece;
}

}  // namespace

std::optional<machine::TriangleMesh> loadPartMesh(const PartSpec& part, bool requireClosed,
                                                  std::vector<std::string>& problems,
                                                  std::vector<std::string>& warnings) {
  if (part.meshes.empty()) {
    problems.push_back("parts." + part.name + ": no mesh file: a part needs mesh or meshes");
    return std::nullopt;
  }
  std::vector<machine::MeshPiece> pieces;
  for (const PartMeshSpec& item : part.meshes) pieces.push_back(pieceOf(item));
  machine::MeshAssemblyOptions options;
  options.requireClosed = requireClosed;
  machine::MeshAssemblyReport report;
  try {
    machine::TriangleMesh mesh = machine::assembleMesh(pieces, options, &report);
    // Overlaps only, and only where the mass comes from the shape (they count twice in it);
    // the pieces' own import warnings (an open static tray, degenerate triangles removed) are
    // what `agridem mesh` reports for a file.
    if (requireClosed)
      for (const machine::MeshPieceOverlap& overlap : report.overlaps) warnings.push_back(overlap.message);
    return mesh;
  } catch (const machine::MeshPieceError& e) {
    const PartMeshSpec& item = part.meshes[static_cast<std::size_t>(e.pieceIndex())];
    problems.push_back(itemPrefix(item) + "cannot be used: " + e.detail());
  } catch (const std::exception& e) {
    problems.push_back(itemPrefix(part.meshes.front()) + "cannot be used: " + e.what());
  }
  return std::nullopt;
}

void checkPartMeshFiles(const PartSpec& part, double specimenSize, std::vector<std::string>& problems) {
  for (const PartMeshSpec& item : part.meshes) {
    if (item.file.empty() || item.unitToMetre <= 0.0) continue;  // reported where read
    const std::string where = itemPrefix(item);
    if (const std::string reason = unreadableFileReason(item.file); !reason.empty()) {
      problems.push_back(where + "cannot read " + item.file + ": " + reason);
      continue;
    }
    try {
      machine::MeshImportOptions options;
      options.unitToMetre = item.unitToMetre;
      const machine::TriangleMesh placed = machine::transformMesh(machine::importMesh(item.file, options), item.scale,
                                                                  item.rotation, item.position);
      Eigen::Vector3d lo = placed.vertices.front(), hi = lo;
      for (const Eigen::Vector3d& v : placed.vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      const double across = (hi - lo).norm();
      // A mesh 100 times larger or smaller than the specimen is a unit forgotten (mm read as m).
      if (specimenSize > 0.0 && (across > 100.0 * specimenSize || across < 0.01 * specimenSize)) {
        std::ostringstream s;
        s << where << "mesh is " << across << " m across against a specimen of " << specimenSize
          << " m: must be within 1/100 to 100 times the specimen size (check " << item.unitKey << ")";
        problems.push_back(s.str());
      }
    } catch (const std::exception& e) {
      problems.push_back(where + "cannot be used: " + e.what());
    }
  }
}

}  // namespace app
