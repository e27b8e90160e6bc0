// The run's domain (apps/domain.h): solver.domain read and checked with file, line and key;
// the default box; a run where a few particles leave completes with particles_removed and the
// removed flags in the result file; the Charpy cut with its gripper moved away and a gravity
// far too large stops, failed, with the message that says how many left, where and what to
// check; the study's scenarios keep every particle in their default domain.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "apps/domain.h"
#include "apps/output_h5.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using agridem_test::readText;
using agridem_test::writeFile;
using agridem_test::ScratchDir;
const std::string kSource = AGRIDEM_SOURCE_DIR;

/// Nine balls resting on a plate, and the last one thrown up at 3 m/s; `solver` is the
/// solver map's extra lines.
std::string throwScenario(const std::string& solverExtra) {
  std::string particles;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      particles += "    - {template: ball, position: [" + std::to_string(6 * i) + " mm, " + std::to_string(6 * j) +
                   " mm, 2.5 mm]" + (i == 2 && j == 2 ? ", velocity: [0, 0, 3]" : "") + "}\n";
  return R"(
materials:
  grain: {density: 1200 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}
  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}
templates:
  ball: {type: sphere, radius: 2.5 mm, material: grain}
specimen:
  type: particles
  particles:
)" + particles + R"(parts:
  plate:
    mesh: )" + kSource + R"(/scenarios/meshes/tray.stl
    unit: mm
    material: steel
    position: [6 mm, 6 mm, 0]
solver:
  time_step: auto
  duration: 60 ms
)" + solverExtra + R"(
output: {interval: 10 ms}
)";
}

RunReport runQuiet(const ScenarioDef& def, const fs::path& out, std::ostringstream& log) {
  RunOptions opt;
  opt.outputDir = out.string();
  opt.quiet = true;
  opt.log = &log;
  opt.threads = 1;
  return runScenario(def, opt);
}

TEST(Domain, AFewParticlesLeaveAndTheRunCompletesWithThemCounted) {
  const ScratchDir scratch("agridem_domain_throw");
  const fs::path& dir = scratch.path();
  // The box's top 40 mm above the plate: the thrown ball (apex 0.46 m) leaves after ~14 ms.
  writeFile(dir / "throw.yaml", throwScenario("  domain: {min: [-60 mm, -60 mm, -20 mm], max: [80 mm, 80 mm, 40 mm]}"));
  const ScenarioDef def = loadScenario((dir / "throw.yaml").string());
  ASSERT_TRUE(def.solver.domain);
  EXPECT_EQ(def.solver.domain->second, dem::Vec3(0.08, 0.08, 0.04));
  EXPECT_EQ(def.solver.maxRemovedFraction, 0.2);
  std::ostringstream log;
  const RunReport r = runQuiet(def, dir / "out", log);
  ASSERT_EQ(r.exitCode, kExitOk) << r.message << "\n" << log.str();
  EXPECT_EQ(r.status, "completed");
  const std::string text = log.str();
  EXPECT_NE(text.find("domain: (-0.06, -0.06, -0.02) .. (0.08, 0.08, 0.04) m (solver.domain)"), std::string::npos) << text;
  EXPECT_NE(text.find("s: particle 8 left the domain at (0.012, 0.012, 0.04"), std::string::npos) << text;
  EXPECT_NE(text.find("particles removed: 1 of 9 left the domain (through the face z max: 1"), std::string::npos) << text;
  const std::string json = readText(dir / "out" / "summary.json");
  EXPECT_NE(json.find("\"particles_removed\": 1"), std::string::npos) << json;
  // The last frame marks it removed, the others in.
  const std::vector<double> active = readResultSeries(r.resultFile, "/frames/particle_active");
  ASSERT_EQ(active.size() % 9, 0u);
  ASSERT_GE(active.size(), 18u);
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(active[i], 1.0) << i;                                  // the first frame: all in
    EXPECT_EQ(active[active.size() - 9 + i], i == 8 ? 0.0 : 1.0) << i;  // the last
  }
}

TEST(Domain, TheDefaultBoxHoldsThePartsTheSpecimenAndAMargin) {
  const ScratchDir scratch("agridem_domain_default");
  const fs::path& dir = scratch.path();
  writeFile(dir / "throw.yaml", throwScenario(""));
  const ScenarioDef def = loadScenario((dir / "throw.yaml").string());
  EXPECT_FALSE(def.solver.domain);
  std::ostringstream log;
  const RunReport r = runQuiet(def, dir / "out", log);
  ASSERT_EQ(r.exitCode, kExitOk) << r.message;
  // The tray (80 x 80 mm floor, 40 mm walls, centred on x, y = 6 mm) and the balls: x from
  // -34 to 46 mm, z from 0 to 40 mm (the walls); 50 % of the largest extent, 80 mm, added.
  EXPECT_NE(log.str().find("domain: (-0.074, -0.074, -0.04) .. (0.086, 0.086, 0.08) m (default"), std::string::npos)
      << log.str();
  // The thrown ball leaves through the top (80 mm) after ~30 ms.
  EXPECT_NE(readText(dir / "out" / "summary.json").find("\"particles_removed\": 1"), std::string::npos);
}

TEST(Domain, WithoutPartsThereIsNoDefaultBox) {
  // A ball in free flight with nothing to hold it (a verification case): it falls 20 mm in
  // 64 ms, far past any box around itself, and stays in the run.
  const ScratchDir scratch("agridem_domain_free");
  const fs::path& dir = scratch.path();
  writeFile(dir / "fall.yaml", R"(
materials:
  grain: {density: 1200 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}
templates:
  ball: {type: sphere, radius: 2.5 mm, material: grain}
specimen:
  type: particles
  particles:
    - {template: ball, position: [0, 0, 0]}
solver: {time_step: auto, duration: 64 ms}
output: {interval: 32 ms}
)");
  std::ostringstream log;
  const RunReport r = runQuiet(loadScenario((dir / "fall.yaml").string()), dir / "out", log);
  ASSERT_EQ(r.exitCode, kExitOk) << r.message;
  EXPECT_NE(log.str().find("domain: none (no default box: no part with a mesh"), std::string::npos) << log.str();
  EXPECT_NE(readText(dir / "out" / "summary.json").find("\"particles_removed\": 0"), std::string::npos);
}

TEST(Domain, BadDomainsAreNamedWithFileLineAndKey) {
  const ScratchDir scratch("agridem_domain_bad");
  const fs::path& dir = scratch.path();
  writeFile(dir / "flat.yaml", throwScenario("  domain: {min: [-60 mm, -60 mm, 40 mm], max: [80 mm, 80 mm, 40 mm]}"));
  try {
    loadScenario((dir / "flat.yaml").string());
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("flat.yaml:28: solver.domain.min = [-60 mm, -60 mm, 40 mm]: min[2] = 0.04 m: must be < max[2] = 0.04 m"),
              std::string::npos)
        << what;
  }
  writeFile(dir / "small.yaml", throwScenario("  domain: {min: [-60 mm, -60 mm, -20 mm], max: [10 mm, 80 mm, 40 mm]}"));
  const ScenarioDef small = loadScenario((dir / "small.yaml").string());
  try {
    checkScenario(small);
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("small.yaml:28: solver.domain = (-0.06, -0.06, -0.02) .. (0.01, 0.08, 0.04) m: must hold the "
                        "specimen; particle 6 has a sphere centre at (0.012, 0, 0.0025) m"),
              std::string::npos)
        << what;
  }
  writeFile(dir / "fraction.yaml", throwScenario("  max_removed_fraction: 1.5"));
  try {
    loadScenario((dir / "fraction.yaml").string());
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("fraction.yaml:28: solver.max_removed_fraction = 1.5: must be in [0, 1]"),
              std::string::npos)
        << e.what();
  }
}

TEST(Domain, CharpyWithoutItsGripperAndAGravityFarTooLargeStopsWithTheReason) {
  const ScratchDir scratch("agridem_domain_charpy");
  const fs::path& dir = scratch.path();
  // The gripper moved 2 m aside (no support under the stalk) and gravity 20 000 g: the stalk
  // falls out of the bottom of the default box (about 1 m below the cut) within 4 ms.
  writeFile(dir / "fall.yaml", "include: " + kSource + R"(/scenarios/charpy_cutting.yaml
name: charpy_falling
parts:
  gripper:
    position: [2 m, 0, 0]
solver:
  gravity: [0, 0, -2e5 m/s^2]
)");
  const ScenarioDef def = loadScenario((dir / "fall.yaml").string());
  std::ostringstream log;
  const RunReport r = runQuiet(def, dir / "out", log);
  EXPECT_EQ(r.exitCode, kExitNumerical) << r.message;
  EXPECT_EQ(r.status.rfind("failed: ", 0), 0u) << r.status;
  for (const std::string& part :
       {std::string("particles ("), std::string("left the domain by t = "),
        std::string("more than solver.max_removed_fraction = 0.2"), std::string("through the face z min: "),
        std::string("check for a missing support or gripper, the gravity (solver.gravity)")})
    EXPECT_NE(r.status.find(part), std::string::npos) << part << "\n" << r.status;
  EXPECT_LT(r.simulatedTime, 6e-3);
  EXPECT_NE(log.str().find("warning: t = "), std::string::npos);
  const std::string json = readText(dir / "out" / "summary.json");
  EXPECT_NE(json.find("\"status\": \"failed: "), std::string::npos) << json;
  EXPECT_EQ(json.find("\"particles_removed\": 0"), std::string::npos) << json;
}

}  // namespace
}  // namespace app
