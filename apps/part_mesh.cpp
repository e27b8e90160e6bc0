// A scenario part's mesh from its mesh files (machine::assembleMesh), and the checks of those
// files made while the scenario is loaded.
#include "apps/part_mesh.h"

#include <sstream>

#include <Eigen/Geometry>

#include "apps/input_file.h"
#include "machine/mesh_assembly.h"

namespace app {

namespace {


// "file:line: parts.arm.meshes[1].mesh = blade.obj: ", the start of a message about one item.
std::string itemPrefix(const PartMeshSpec& item) {
  return item.ref.file + ":" + std::to_string(item.ref.line) + ": " + item.ref.path + " = " + item.asWritten + ": ";
}

// One piece of a part, read and placed: its bounding box in the part frame (unit: m).
struct PlacedBox {
  const PartMeshSpec* item;
  Eigen::AlignedBox3d box;
};

// The pieces of a part together, each of a fine size: a piece placed far from the others (a
// position without its unit, read as metres) makes the part as large as the distance, and the
// set-up check would then sweep a rig hundreds of metres across. Blamed on the piece farthest
// from the first one.
void checkPiecesTogether(const std::vector<PlacedBox>& pieces, double specimenSize, std::vector<std::string>& problems) {
  if (pieces.size() < 2 || specimenSize <= 0.0) return;
  Eigen::AlignedBox3d whole;
  for (const PlacedBox& p : pieces) whole.extend(p.box);
  const double across = whole.diagonal().norm();
  if (!(across > 100.0 * specimenSize)) return;
  const PlacedBox* farthest = &pieces[1];
  for (const PlacedBox& p : pieces)
    if ((p.box.center() - pieces[0].box.center()).norm() > (farthest->box.center() - pieces[0].box.center()).norm())
      farthest = &p;
  std::string positionKey = farthest->item->ref.path;  // parts.<name>.meshes[i].mesh
  positionKey.replace(positionKey.size() - 4, 4, "position");
  std::ostringstream s;
  s << itemPrefix(*farthest->item) << "placed, the part's " << pieces.size() << " meshes are " << across
    << " m across together against a specimen of " << specimenSize
    << " m: must be within 100 times the specimen size (check " << positionKey << " and its unit)";
  problems.push_back(s.str());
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
  // Each piece's box placed in the part frame, for the size of the pieces together.
  std::vector<PlacedBox> placed;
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
      const machine::TriangleMesh mesh = machine::transformMesh(machine::importMesh(item.file, options), item.scale,
                                                                item.rotation, item.position);
      Eigen::AlignedBox3d box;
      for (const Eigen::Vector3d& v : mesh.vertices) box.extend(v);
      const double across = box.diagonal().norm();
      // A mesh 100 times larger or smaller than the specimen is a unit forgotten (mm read as m).
      if (specimenSize > 0.0 && (across > 100.0 * specimenSize || across < 0.01 * specimenSize)) {
        std::ostringstream s;
        s << where << "mesh is " << across << " m across against a specimen of " << specimenSize
          << " m: must be within 1/100 to 100 times the specimen size (check " << item.unitKey << ")";
        problems.push_back(s.str());
        continue;
      }
      placed.push_back({&item, box});
    } catch (const std::exception& e) {
      problems.push_back(where + "cannot be used: " + e.what());
    }
  }
  // Only when every piece is fine by itself: one piece's problem is said once, at that piece.
  if (placed.size() == part.meshes.size()) checkPiecesTogether(placed, specimenSize, problems);
}

}  // namespace app
