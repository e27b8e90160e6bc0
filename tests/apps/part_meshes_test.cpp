// Parts made of several meshes (`meshes:`, docs/scenarios.md "Parts of several meshes"): the
// union equals a pre-joined file to round-off, the example scenario's arm is the arm plus the
// inch OBJ blade placed where the study's edge is (and what the result file holds), `mesh:` and
// `meshes:` across includes, and the message for every bad item.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/output_h5.h"
#include "apps/part_mesh.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "machine/mesh_import.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const std::string kScenarioDir = std::string(AGRIDEM_SOURCE_DIR) + "/scenarios";
constexpr double kSteel = 7850.0;  // kg/m^3

// A small valid scenario (a lattice of balls) whose part `tray` the tests below replace.
std::string scenarioWith(const std::string& parts) {
  return "name: part_meshes_test\n"
         "materials:\n"
         "  grain: {density: 1200 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}\n"
         "  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}\n"
         "templates:\n"
         "  ball: {type: sphere, radius: 2.5 mm, material: grain}\n"
         "specimen: {type: lattice, template: ball, origin: [0, 0, 10 mm], count: [2, 3, 4], spacing: 6 mm}\n"
         "solver: {time_step: 2 us, duration: 1 ms}\n"
         "parts:\n" +
         parts;
}

std::vector<std::string> problemsOf(const std::string& text) {
  try {
    loadScenarioText(text, "test.yaml", kScenarioDir);
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  return {};
}

machine::TriangleMesh meshOf(const PartSpec& part, bool requireClosed = true) {
  std::vector<std::string> problems, warnings;
  const std::optional<machine::TriangleMesh> mesh = loadPartMesh(part, requireClosed, problems, warnings);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_TRUE(warnings.empty()) << warnings.front();
  return mesh.value_or(machine::TriangleMesh{});
}

const PartSpec& partNamed(const ScenarioDef& def, const std::string& name) {
  const int i = def.partIndex(name);
  EXPECT_GE(i, 0) << name;
  return def.parts.at(static_cast<size_t>(i));
}

TEST(PartMeshes, TwoPiecesEqualThePreJoinedFile) {
  // meshes/charpy_arm_with_blade.stl is charpy_arm.stl with charpy_blade.stl at (0, 0, -815) mm
  // (tools/make_meshes.py); the same part from the two files must be the same to round-off.
  const ScenarioDef def = loadScenarioText(
      scenarioWith("  joined: {mesh: ../meshes/charpy_arm_with_blade.stl, unit: mm}\n"
                   "  pieces:\n"
                   "    meshes:\n"
                   "      - {mesh: ../meshes/charpy_arm.stl, unit: mm}\n"
                   "      - {mesh: ../meshes/charpy_blade.stl, unit: mm, position: [0, 0, -815 mm]}\n"),
      "test.yaml", kScenarioDir);
  ASSERT_EQ(partNamed(def, "pieces").meshes.size(), 2u);
  const machine::TriangleMesh joined = meshOf(partNamed(def, "joined"));
  const machine::TriangleMesh pieces = meshOf(partNamed(def, "pieces"));
  ASSERT_EQ(pieces.triangles.size(), joined.triangles.size());
  ASSERT_EQ(pieces.vertices.size(), joined.vertices.size());
  EXPECT_EQ(pieces.triangles, joined.triangles);
  double worst = 0.0;
  for (size_t v = 0; v < joined.vertices.size(); ++v)
    worst = std::max(worst, (pieces.vertices[v] - joined.vertices[v]).norm());
  EXPECT_LE(worst, 1e-15);  // m: the blade's -815 mm added in double, not in the file's float
  const machine::MassProperties a = machine::computeMassProperties(joined, kSteel);
  const machine::MassProperties b = machine::computeMassProperties(pieces, kSteel);
  EXPECT_NEAR(b.mass, a.mass, 1e-12 * a.mass);
  EXPECT_LE((b.centerOfMass - a.centerOfMass).norm(), 1e-12);
  EXPECT_LE((b.inertiaAboutCom - a.inertiaAboutCom).cwiseAbs().maxCoeff(), 1e-12 * a.inertiaAboutCom.norm());
  EXPECT_NEAR(a.mass, 59.60, 0.005);  // meshes/README.md
}

TEST(PartMeshes, ExampleArmIsTheArmAndTheInchBladeWithItsEdgeWhereTheStudysIs) {
  const ScenarioDef def = loadScenario(kScenarioDir + "/charpy_cutting_obj_blade.yaml");
  const PartSpec& arm = partNamed(def, "arm");
  ASSERT_EQ(arm.meshes.size(), 2u);  // `meshes:` replaced charpy_cutting.yaml's `mesh:`
  EXPECT_DOUBLE_EQ(arm.meshes[1].unitToMetre, 0.0254);
  const machine::TriangleMesh both = meshOf(arm);
  machine::MeshImportOptions mm;
  mm.unitToMetre = 1e-3;
  const machine::TriangleMesh armAlone = machine::importMesh(kScenarioDir + "/../meshes/charpy_arm.stl", mm);
  ASSERT_EQ(both.vertices.size(), armAlone.vertices.size() + 10);  // the OBJ's 10 corners
  // Mass: the arm's and the blade's, whose volume is its section (1.01171875 in^2, from the
  // corners in tools/make_obj_blade.py) times its 2.5 in width.
  const double bladeVolume = 1.01171875 * 2.5 * std::pow(0.0254, 3);  // m^3
  const double mass = machine::computeMassProperties(both, kSteel).mass;
  EXPECT_NEAR(mass, machine::computeMassProperties(armAlone, kSteel).mass + kSteel * bladeVolume, 1e-12 * mass);
  // The blade in the arm frame: x -88.9 .. 0 mm, y +-31.75 mm, z -819.7625 .. -811.825 mm;
  // its edge, the two corners at x = 0, on the line x = 0, z = -815 mm.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  int edgeCorners = 0;
  for (size_t v = armAlone.vertices.size(); v < both.vertices.size(); ++v) {
    const Eigen::Vector3d& p = both.vertices[v];
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    if (std::abs(p.x()) < 1e-12) {
      ++edgeCorners;
      EXPECT_NEAR(p.z(), -0.815, 1e-12);
      EXPECT_NEAR(std::abs(p.y()), 0.03175, 1e-12);
    }
  }
  EXPECT_EQ(edgeCorners, 2);
  EXPECT_LE((lo - Eigen::Vector3d(-0.0889, -0.03175, -0.8197625)).norm(), 1e-12);
  EXPECT_LE((hi - Eigen::Vector3d(0.0, 0.03175, -0.811825)).norm(), 1e-12);
}

TEST(PartMeshes, ExampleRunsAndItsResultFileHoldsTheUnion) {
  const ScenarioDef def = loadScenario(kScenarioDir + "/charpy_cutting_obj_blade.yaml");
  const std::string check = checkScenario(def);
  EXPECT_EQ(check.find("warning"), std::string::npos) << check;  // no overlap, no open piece
  const agridem_test::ScratchDir dir("agridem_part_meshes_run");
  RunOptions opt;
  opt.outputDir = (dir.path() / "out").string();
  opt.maxSteps = 3;
  opt.quiet = true;
  std::ostringstream log;
  opt.log = &log;
  const RunReport r = runScenario(def, opt);
  ASSERT_EQ(r.exitCode, kExitOk) << r.message << log.str();
  const machine::TriangleMesh both = meshOf(partNamed(def, "arm"));
  const std::vector<double> written = readResultSeries(r.resultFile, "/bodies/arm/vertices");
  ASSERT_EQ(written.size(), 3 * both.vertices.size());
  double worst = 0.0;
  for (size_t v = 0; v < both.vertices.size(); ++v)
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(written[3 * v + static_cast<size_t>(k)] - both.vertices[v][k]));
  EXPECT_EQ(worst, 0.0);
  EXPECT_EQ(readResultSeries(r.resultFile, "/bodies/arm/triangles").size(), 3 * both.triangles.size());
}

TEST(PartMeshes, MeshAndMeshesAcrossIncludes) {
  const agridem_test::ScratchDir dir("agridem_part_meshes_include");
  const std::string stl = kScenarioDir + "/../meshes/charpy_blade.stl";
  const auto write = [&](const std::string& name, const std::string& text) { std::ofstream(dir.path() / name) << text; };
  const std::string one = "    mesh: " + stl + "\n    unit: mm\n";
  const std::string two = "    meshes:\n      - {mesh: " + stl + ", unit: mm}\n      - {mesh: " + stl +
                          ", unit: mm, position: [0, 0, 20 mm]}\n";
  // The including file's `meshes:` replaces the included `mesh:` ...
  write("base.yaml", scenarioWith("  blade:\n" + one));
  write("main.yaml", "include: base.yaml\nparts:\n  blade:\n" + two);
  EXPECT_EQ(partNamed(loadScenario((dir.path() / "main.yaml").string()), "blade").meshes.size(), 2u);
  // ... and its `mesh:` an included `meshes:`.
  write("base.yaml", scenarioWith("  blade:\n" + two));
  write("main.yaml", "include: base.yaml\nparts:\n  blade:\n" + one);
  EXPECT_EQ(partNamed(loadScenario((dir.path() / "main.yaml").string()), "blade").meshes.size(), 1u);
  // Between two included files, the one merged later.
  write("a.yaml", scenarioWith("  blade:\n" + one));
  write("b.yaml", "parts:\n  blade:\n" + two);
  write("main.yaml", "include: [a.yaml, b.yaml]\n");
  EXPECT_EQ(partNamed(loadScenario((dir.path() / "main.yaml").string()), "blade").meshes.size(), 2u);
}

TEST(PartMeshes, BadItemsNamedWithFileLineAndKey) {
  const std::string blade = "../meshes/charpy_blade.stl";
  EXPECT_EQ(problemsOf(scenarioWith("  tray:\n    mesh: " + blade + "\n    unit: mm\n    meshes:\n      - {mesh: " +
                                    blade + ", unit: mm}\n")),
            std::vector<std::string>{"test.yaml:11: parts.tray.mesh = " + blade +
                                     ": give mesh (one file) or meshes (a list of files), not both (meshes at test.yaml:14)"});
  // A key without a value beside the other is absent (`mesh: ~` over an included `mesh:`).
  EXPECT_EQ(problemsOf(scenarioWith("  tray:\n    mesh: ~\n    meshes: [{mesh: " + blade + ", unit: mm}]\n")),
            std::vector<std::string>{});
  EXPECT_EQ(problemsOf(scenarioWith("  tray: {unit: mm}\n")),
            std::vector<std::string>{"test.yaml:10: parts.tray.mesh: missing required key (or meshes)"});
  EXPECT_EQ(problemsOf(scenarioWith("  tray: {meshes: " + blade + "}\n")),
            std::vector<std::string>{"test.yaml:10: parts.tray.meshes = " + blade +
                                     ": must be a list of meshes, e.g. [{mesh: arm.stl, unit: mm}, {mesh: blade.obj, unit: in}]"});
  EXPECT_EQ(problemsOf(scenarioWith("  tray: {meshes: [" + blade + "]}\n")),
            std::vector<std::string>{"test.yaml:10: parts.tray.meshes[0] = " + blade +
                                     ": must be a map {mesh: file, unit: mm, position: [...], rotation: {...}, scale: 1}"});
  const std::string item = "  tray:\n    meshes:\n      - {mesh: " + blade + ", unit: mm}\n      - ";
  EXPECT_EQ(problemsOf(scenarioWith(item + "{mesh: " + blade + "}\n")),
            std::vector<std::string>{"test.yaml:13: parts.tray.meshes[1].unit: missing required key (or parts.tray.unit for every item)"});
  EXPECT_EQ(problemsOf(scenarioWith(item + "{unit: mm}\n")),
            std::vector<std::string>{"test.yaml:13: parts.tray.meshes[1].mesh: missing required key"});
  EXPECT_EQ(problemsOf(scenarioWith(item + "{mesh: missing.stl, unit: mm}\n")),
            std::vector<std::string>{"test.yaml:13: parts.tray.meshes[1].mesh = missing.stl: cannot read " + kScenarioDir +
                                     "/missing.stl: No such file or directory"});
  EXPECT_EQ(problemsOf(scenarioWith(item + "{mesh: " + blade + ", unit: mm, scale: -2}\n")),
            std::vector<std::string>{"test.yaml:13: parts.tray.meshes[1].scale = -2: must be > 0"});
  EXPECT_EQ(problemsOf(scenarioWith(item + "{mesh: " + blade + ", unit: mm, scale: inf}\n")).size(), 1u);
  EXPECT_EQ(problemsOf(scenarioWith(item + "{mesh: " + blade + ", unit: mm, scale: 2 mm}\n")),
            std::vector<std::string>{"test.yaml:13: parts.tray.meshes[1].scale = 2 mm: wrong dimension: expected "
                                     "dimensionless, got length (m, mm)"});
  EXPECT_EQ(problemsOf(scenarioWith(item + "{mesh: " + blade + ", unit: mm, rotation: {axis: [0, 0, 0], angle: 90 deg}}\n")),
            std::vector<std::string>{"test.yaml:13: parts.tray.meshes[1].rotation.axis = [0, 0, 0]: must have a non-zero length"});
  EXPECT_EQ(problemsOf(scenarioWith(item + "{mesh: " + blade + ", unit: furlong}\n")).size(), 1u);
  EXPECT_EQ(problemsOf(scenarioWith(item + "{mesh: " + blade + ", unit: mm, positon: [0, 0, 1 mm]}\n")),
            std::vector<std::string>{"test.yaml:13: parts.tray.meshes[1].positon: unknown key (did you mean \"position\"?)"});
  // A unit forgotten in one item: the millimetre blade read as metres.
  const std::vector<std::string> huge = problemsOf(scenarioWith(item + "{mesh: " + blade + ", unit: m}\n"));
  ASSERT_EQ(huge.size(), 1u);
  const std::string start = "test.yaml:13: parts.tray.meshes[1].mesh = " + blade + ": mesh is 10";
  EXPECT_EQ(huge[0].substr(0, start.size()), start) << huge[0];
  EXPECT_NE(huge[0].find("(check parts.tray.meshes[1].unit)"), std::string::npos) << huge[0];
  // The part's unit for an item without one: the message names that key.
  const std::vector<std::string> partUnit =
      problemsOf(scenarioWith("  tray:\n    unit: m\n    meshes:\n      - {mesh: " + blade + "}\n"));
  ASSERT_EQ(partUnit.size(), 1u);
  EXPECT_NE(partUnit[0].find("(check parts.tray.unit)"), std::string::npos) << partUnit[0];
}

TEST(PartMeshes, OpenPieceOfADynamicPartAndOverlapsNamed) {
  const agridem_test::ScratchDir dir("agridem_part_meshes_open");
  // A unit cube (in mm) with one triangle missing.
  const std::string open = (dir.path() / "open.obj").string();
  std::ofstream(open) << "v 0 0 0\nv 10 0 0\nv 0 10 0\nv 10 10 0\nv 0 0 10\nv 10 0 10\nv 0 10 10\nv 10 10 10\n"
                         "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\nf 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\n";
  const std::string blade = "../meshes/charpy_blade.stl";
  const ScenarioDef def = loadScenarioText(
      scenarioWith("  tray:\n    motion: dynamic\n    density: 7850 kg/m^3\n    meshes:\n      - {mesh: " + blade +
                   ", unit: mm}\n      - {mesh: " + open + ", unit: mm, position: [0, 0, 50 mm]}\n"),
      "test.yaml", kScenarioDir);
  try {
    checkScenario(def);
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.problems(),
              std::vector<std::string>{"test.yaml:15: parts.tray.meshes[1].mesh = " + open + ": cannot be used: " + open +
                                       ": mesh is not closed (3 boundary edges, 0 non-manifold or flipped edges): a part "
                                       "whose mass comes from its shape needs every edge shared by exactly two triangles "
                                       "with opposite orientation"});
  }
  // The blade twice, the second 40 mm behind the first: they overlap. In a part whose mass comes
  // from its shape `check` says so; in a static part, where no mass is counted, it does not.
  const std::string twice = "    meshes:\n      - {mesh: " + blade + ", unit: mm}\n      - {mesh: " + blade +
                            ", unit: mm, position: [-40 mm, 0, 0]}\n";
  const std::string dynamicReport = checkScenario(loadScenarioText(
      scenarioWith("  tray:\n    motion: dynamic\n    density: 7850 kg/m^3\n" + twice), "test.yaml", kScenarioDir));
  EXPECT_NE(dynamicReport.find("warning: parts.tray.meshes[0].mesh and parts.tray.meshes[1].mesh overlap ("),
            std::string::npos)
      << dynamicReport;
  const std::string staticReport =
      checkScenario(loadScenarioText(scenarioWith("  tray:\n" + twice), "test.yaml", kScenarioDir));
  EXPECT_EQ(staticReport.find("warning"), std::string::npos) << staticReport;
}

}  // namespace
}  // namespace app
