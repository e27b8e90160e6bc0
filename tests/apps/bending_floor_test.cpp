// The catch floor of scenarios/three_point_bending.yaml lies under everything that can fall off
// the supports and touches neither the supports nor the specimen, even at the end of the tool's
// stroke (meshes/README.md, "Three-point bending").
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "apps/scenario_yaml.h"
#include "machine/mesh_import.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;
const fs::path kScenarios = fs::path(AGRIDEM_SOURCE_DIR) / "scenarios";

/// World bounding box of a part's mesh (unit: m).
struct Box {
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
};
Box partBox(const PartSpec& p) {
  machine::MeshImportOptions o;
  o.unitToMetre = p.unitToMetre;
  const machine::TriangleMesh mesh = machine::importMesh(p.meshFile, o);
  Box b;
  for (const Vec3& v : mesh.vertices) {
    const Vec3 w = p.orientation * v + p.position;
    b.lo = b.lo.cwiseMin(w);
    b.hi = b.hi.cwiseMax(w);
  }
  return b;
}

const PartSpec& partNamed(const ScenarioDef& def, const std::string& name) {
  const auto it = std::find_if(def.parts.begin(), def.parts.end(), [&](const PartSpec& p) { return p.name == name; });
  if (it == def.parts.end()) throw std::runtime_error(def.file + ": no part " + name);
  return *it;
}

TEST(BendingFloor, LiesUnderTheRigAndClearOfTheSpecimenAtTheEndOfTheStroke) {
  const ScenarioDef def = loadScenario((kScenarios / "three_point_bending.yaml").string());
  const PartSpec& floorPart = partNamed(def, "catch_floor");
  EXPECT_EQ(floorPart.motion, PartMotion::Static);
  const Box floor = partBox(floorPart);
  const Box left = partBox(partNamed(def, "support_left"));
  const Box right = partBox(partNamed(def, "support_right"));
  const Box tool = partBox(partNamed(def, "tool"));
  // The stalk lies along x (the scenario's axis); its lowest line at the end of the stroke is
  // the tool's nose, moved down by the stop displacement, less the diameter.
  ASSERT_EQ(def.specimen.axis, Vec3::UnitX());
  ASSERT_EQ(def.solver.stopPart, "tool");
  const double stalkLowestAtEnd = tool.lo.z() - def.solver.stopDisplacement - def.specimen.diameter;
  const double clearance = 10e-3;  // m: more than a sphere diameter (5.2 mm) of room
  EXPECT_LT(floor.hi.z(), std::min(left.lo.z(), right.lo.z()) - clearance);
  EXPECT_LT(floor.hi.z(), stalkLowestAtEnd - clearance);
  EXPECT_LT(floor.hi.z(), def.specimen.center.z() - 0.5 * def.specimen.diameter - clearance);
  // Under the whole rig and the stalk's ends, with a stalk length to spare along x.
  const double halfLength = 0.5 * def.specimen.length;
  EXPECT_LT(floor.lo.x(), std::min(left.lo.x(), def.specimen.center.x() - halfLength) - halfLength);
  EXPECT_GT(floor.hi.x(), std::max(right.hi.x(), def.specimen.center.x() + halfLength) + halfLength);
  EXPECT_LT(floor.lo.y(), std::min(left.lo.y(), def.specimen.center.y() - def.specimen.diameter) - clearance);
  EXPECT_GT(floor.hi.y(), std::max(left.hi.y(), def.specimen.center.y() + def.specimen.diameter) + clearance);
}

}  // namespace
}  // namespace app
