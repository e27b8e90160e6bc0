// The catch tray of scenarios/three_point_bending.yaml lies under everything that can fall off
// the supports and touches neither the supports nor the specimen, even at the end of the tool's
// stroke, and its rim stands clear of the rig (meshes/README.md, "Three-point bending").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "apps/scenario_yaml.h"
#include "machine/mesh_import.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;
const fs::path kScenarios = fs::path(AGRIDEM_SOURCE_DIR) / "scenarios";

/// A part's mesh in the world frame (unit: m).
machine::TriangleMesh worldMesh(const PartSpec& p) {
  machine::MeshImportOptions o;
  o.unitToMetre = p.unitToMetre;
  machine::TriangleMesh mesh = machine::importMesh(p.meshFile, o);
  for (Vec3& v : mesh.vertices) v = p.orientation * v + p.position;
  return mesh;
}

/// World bounding box of a part's mesh (unit: m).
struct Box {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
};
Box boxOf(const machine::TriangleMesh& mesh) {
  Box b;
  for (const Vec3& v : mesh.vertices) {
    b.lo = b.lo.cwiseMin(v);
    b.hi = b.hi.cwiseMax(v);
  }
  return b;
}
Box partBox(const PartSpec& p) { return boxOf(worldMesh(p)); }

/// Highest z of the mesh's surface above (x, y), or -infinity if nothing is above or below it.
double surfaceTop(const machine::TriangleMesh& mesh, double x, double y) {
  double top = -std::numeric_limits<double>::infinity();
  for (const auto& tri : mesh.triangles) {
    const Vec3 &a = mesh.vertices[tri[0]], &b = mesh.vertices[tri[1]], &c = mesh.vertices[tri[2]];
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-18) continue;  // a vertical face
    const double u = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / det;
    const double v = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / det;
    if (u < 0 || v < 0 || u + v > 1) continue;
    top = std::max(top, a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z()));
  }
  return top;
}

const PartSpec& partNamed(const ScenarioDef& def, const std::string& name) {
  const auto it = std::find_if(def.parts.begin(), def.parts.end(), [&](const PartSpec& p) { return p.name == name; });
  if (it == def.parts.end()) throw std::runtime_error(def.file + ": no part " + name);
  return *it;
}

TEST(BendingFloor, TrayLiesUnderTheRigAndClearOfTheSpecimenAtTheEndOfTheStroke) {
  const ScenarioDef def = loadScenario((kScenarios / "three_point_bending.yaml").string());
  const PartSpec& floorPart = partNamed(def, "catch_floor");
  EXPECT_EQ(floorPart.motion, PartMotion::Static);
  const machine::TriangleMesh floorMesh = worldMesh(floorPart);
  const Box left = partBox(partNamed(def, "support_left"));
  const Box right = partBox(partNamed(def, "support_right"));
  const Box tool = partBox(partNamed(def, "tool"));
  // The stalk lies along x (the scenario's axis); its lowest line at the end of the stroke is
  // the tool's nose, moved down by the stop displacement, less the diameter.
  ASSERT_EQ(def.specimen.axis, Vec3::UnitX());
  ASSERT_EQ(def.solver.stopPart, "tool");
  const double stalkLowestAtEnd = tool.lo.z() - def.solver.stopDisplacement - def.specimen.diameter;
  const double clearance = 10e-3;  // m: more than a sphere diameter (5.2 mm) of room
  // The rig's footprint with a stalk length to spare along x and a diameter along y: the tray's
  // surface under every point of it is its plate, below the supports and the stalk.
  const double halfLength = 0.5 * def.specimen.length;
  const Box rig{Vec3(std::min(left.lo.x(), def.specimen.center.x() - halfLength) - halfLength,
                     std::min(left.lo.y(), def.specimen.center.y() - def.specimen.diameter), 0.0),
                Vec3(std::max(right.hi.x(), def.specimen.center.x() + halfLength) + halfLength,
                     std::max(left.hi.y(), def.specimen.center.y() + def.specimen.diameter), 0.0)};
  double highest = -std::numeric_limits<double>::infinity(), lowest = std::numeric_limits<double>::infinity();
  constexpr int kSamples = 40;
  for (int i = 0; i <= kSamples; ++i) {
    for (int j = 0; j <= kSamples; ++j) {
      const double x = rig.lo.x() + (rig.hi.x() - rig.lo.x()) * i / kSamples;
      const double y = rig.lo.y() + (rig.hi.y() - rig.lo.y()) * j / kSamples;
      const double top = surfaceTop(floorMesh, x, y);
      highest = std::max(highest, top);
      lowest = std::min(lowest, top);
    }
  }
  ASSERT_TRUE(std::isfinite(lowest)) << "the tray does not cover the rig's footprint";
  EXPECT_EQ(highest, lowest) << "the tray's surface under the rig is not one flat plate";
  EXPECT_LT(highest, std::min(left.lo.z(), right.lo.z()) - clearance);
  EXPECT_LT(highest, stalkLowestAtEnd - clearance);
  EXPECT_LT(highest, def.specimen.center.z() - 0.5 * def.specimen.diameter - clearance);
  // Whatever stands above the plate (the rim) is at least `clearance` outside the footprint.
  for (const Vec3& v : floorMesh.vertices) {
    if (v.z() <= highest) continue;
    const bool outsideX = v.x() < rig.lo.x() - clearance || v.x() > rig.hi.x() + clearance;
    const bool outsideY = v.y() < rig.lo.y() - clearance || v.y() > rig.hi.y() + clearance;
    EXPECT_TRUE(outsideX || outsideY) << v.transpose();
  }
}

}  // namespace
}  // namespace app
