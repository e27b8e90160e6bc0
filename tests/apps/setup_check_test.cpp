// The set-up check (apps/setup_check.h) against closed forms: boxes and spheres placed at known
// overlaps and gaps, a kinematic box and a hinged arm passing a box at a known clearance, the
// moment a tool reaches a sphere, and the refusals and warnings with their file, line and key.
#include "apps/setup_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;

// An ASCII STL of axis-aligned boxes (unit: mm), outward normals, counter-clockwise from outside.
void writeBoxes(const fs::path& file, const std::vector<std::array<double, 6>>& boxes) {
  std::ofstream out(file);
  out << "solid boxes\n";
  for (const auto& b : boxes) {
    const double x[2] = {b[0], b[3]}, y[2] = {b[1], b[4]}, z[2] = {b[2], b[5]};
    auto v = [&](int i, int j, int k) { return std::array<double, 3>{x[i], y[j], z[k]}; };
    auto tri = [&](std::array<double, 3> p, std::array<double, 3> q, std::array<double, 3> r) {
      out << " facet normal 0 0 0\n  outer loop\n";
      for (const auto& c : {p, q, r}) out << "   vertex " << c[0] << " " << c[1] << " " << c[2] << "\n";
      out << "  endloop\n endfacet\n";
    };
    auto quad = [&](std::array<double, 3> p, std::array<double, 3> q, std::array<double, 3> r, std::array<double, 3> s) {
      tri(p, q, r);
      tri(p, r, s);
    };
    quad(v(0, 0, 0), v(0, 1, 0), v(1, 1, 0), v(1, 0, 0));  // z low, normal -z
    quad(v(0, 0, 1), v(1, 0, 1), v(1, 1, 1), v(0, 1, 1));  // z high
    quad(v(0, 0, 0), v(1, 0, 0), v(1, 0, 1), v(0, 0, 1));  // y low
    quad(v(0, 1, 0), v(0, 1, 1), v(1, 1, 1), v(1, 1, 0));  // y high
    quad(v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0));  // x low
    quad(v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1));  // x high
  }
  out << "endsolid boxes\n";
}

// Three spheres of r = 2.5 mm at x = -6, 0, 6 mm on the x axis (particles 0, 1, 2); `parts`
// and `rest` (solver, output, test) as given.
std::string scenario(const std::string& parts, const std::string& rest) {
  return R"(name: setup_check_test
materials:
  grain: {density: 1200 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}
  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}
templates:
  ball: {type: sphere, radius: 2.5 mm, material: grain}
specimen:
  type: particles
  particles:
    - {template: ball, position: [-6 mm, 0, 0]}
    - {template: ball, position: [0, 0, 0]}
    - {template: ball, position: [6 mm, 0, 0]}
parts:
)" + parts + rest;
}

// A floor far below the spheres, for scenarios that need a part but test something else.
const std::string kFarFloor = "  floor: {mesh: floor.stl, unit: mm, position: [0, 0, -100 mm]}\n";
const std::string kShortRun = "solver:\n  time_step: auto\n  duration: 10 ms\noutput:\n  interval: 1 ms\n";

class SetupCheck : public testing::Test {
 protected:
  SetupCheck() : m_dir("setup_check_test") {
    writeBoxes(m_dir.path() / "blade.stl", {{-1, -20, -1, 1, 20, 10}});
    writeBoxes(m_dir.path() / "block.stl", {{0, -5, -5, 10, 5, 5}});
    writeBoxes(m_dir.path() / "slider.stl", {{0, 0, -5, 10, 10, 5}});
    // A plate 1 mm thick with a raised step 2 mm high on it (one mesh, two closed boxes).
    writeBoxes(m_dir.path() / "stepped_blade.stl", {{-20, -20, 0, 20, 20, 1}, {-5, -5, 1, 5, 5, 3}});
    writeBoxes(m_dir.path() / "arm.stl", {{-2, -2, 0, 2, 2, 100}});
    writeBoxes(m_dir.path() / "floor.stl", {{-20, -20, -10, 20, 20, 0}});
  }
  ScenarioDef load(const std::string& text) { return loadScenarioText(text, "test.yaml", m_dir.path().string()); }
  SetupFindings check(const std::string& text) { return checkScenarioSetup(load(text)); }
  agridem_test::ScratchDir m_dir;
};

std::string joined(const std::vector<std::string>& lines) {
  std::string all;
  for (const std::string& l : lines) all += l + "\n";
  return all;
}

// Line (1-based) of the first line of `text` holding `what`.
int lineOf(const std::string& text, const std::string& what) {
  const size_t at = text.find(what);
  EXPECT_NE(at, std::string::npos) << what;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

// A blade left in the stalk: the sphere at x = 0 has its centre inside the 2 mm thick blade,
// 1 mm from its nearest faces (x = +-1 mm, z = -1 mm): it reaches r + 1 = 3.5 mm into it. The
// spheres at x = +-6 mm are 5 mm from the blade's faces: clear.
TEST_F(SetupCheck, BladeInsideTheSpecimenIsRefusedWithPartDepthAndParticle) {
  const std::string text = scenario("  blade: {mesh: blade.stl, unit: mm, material: steel}\n", kShortRun);
  const SetupFindings f = check(text);
  ASSERT_EQ(f.errors.size(), 1u) << joined(f.errors);
  EXPECT_NE(f.errors[0].find("test.yaml:" + std::to_string(lineOf(text, "  blade: {")) +
                             ": parts.blade.mesh: part 'blade' overlaps the specimen at t = 0: 1 sphere of 1 particle "
                             "reaches into it, the deepest by 3.5 mm (particles 1; tolerance 1 nm)"),
            std::string::npos)
      << f.errors[0];
  EXPECT_NE(f.errors[0].find("its position is [0, 0, 0]: forgotten?"), std::string::npos) << f.errors[0];
}

// A floor whose top is at z = -2.2 mm: every sphere (lowest point -2.5 mm) reaches 0.3 mm into it;
// with its top at -2.501 mm (1 um below the spheres) it touches none.
TEST_F(SetupCheck, FloorOverlapDepthAndToleranceAreClosedForm) {
  SetupFindings f = check(scenario("  floor: {mesh: floor.stl, unit: mm, position: [0, 0, -2.2 mm]}\n", kShortRun));
  ASSERT_EQ(f.errors.size(), 1u) << joined(f.errors);
  EXPECT_NE(f.errors[0].find("part 'floor' overlaps the specimen at t = 0: 3 spheres of 3 particles reach into it, the "
                             "deepest by 0.3 mm (particles "),
            std::string::npos)
      << f.errors[0];
  EXPECT_EQ(f.errors[0].find("forgotten?"), std::string::npos) << f.errors[0];
  f = check(scenario("  floor: {mesh: floor.stl, unit: mm, position: [0, 0, -2.501 mm]}\n", kShortRun));
  EXPECT_TRUE(f.errors.empty()) << joined(f.errors);
}

// A kinematic box slides along +y past a fixed block with its face 0.37 mm from the block's:
// the smallest clearance is 0.37 mm, below the default 0.5 mm; with 0.6 mm it passes.
TEST_F(SetupCheck, KinematicBoxPassingABlockAtAKnownGap) {
  auto parts = [](const std::string& gapX) {
    return "  block: {mesh: block.stl, unit: mm, material: steel, position: [0, 0, 40 mm]}\n"
           "  slider:\n    mesh: slider.stl\n    unit: mm\n    position: [" + gapX + ", -40 mm, 40 mm]\n"
           "    motion: kinematic\n    velocity: [0, 4 m/s, 0]\n";
  };
  const std::string text = scenario(parts("10.37 mm"), kShortRun);
  SetupFindings f = check(text);
  ASSERT_EQ(f.errors.size(), 1u) << joined(f.errors);
  EXPECT_NE(f.errors[0].find("test.yaml:" + std::to_string(lineOf(text, "velocity: [0, 4")) +
                             ": parts.slider.velocity: parts 'slider' and 'block' come within 0.37 mm at t = "),
            std::string::npos)
      << f.errors[0];
  EXPECT_NE(f.errors[0].find("must be >= solver.min_clearance = 0.5 mm"), std::string::npos) << f.errors[0];
  ASSERT_EQ(f.clearances.size(), 1u);
  EXPECT_NEAR(f.clearances[0].distance, 0.37e-3, 1e-9);
  // The slider's y range [-40, -30] mm + 4 mm/ms t meets the block's [-5, 5] mm from t = 6.25 ms
  // on; samples are 0.05 mm of travel (12.5 us) apart there.
  EXPECT_GE(f.clearances[0].time, 6.25e-3 - 1e-9);
  EXPECT_LE(f.clearances[0].time, 6.25e-3 + 0.05e-3 / 4.0 + 1e-9);

  f = check(scenario(parts("10.6 mm"), kShortRun));
  EXPECT_TRUE(f.errors.empty()) << joined(f.errors);
  ASSERT_EQ(f.clearances.size(), 1u);
  EXPECT_NEAR(f.clearances[0].distance, 0.6e-3, 1e-9);
  // solver.min_clearance is the rule: 1 mm refuses the 0.6 mm pass.
  f = check(scenario(parts("10.6 mm"), "solver:\n  time_step: auto\n  duration: 10 ms\n  min_clearance: 1 mm\n"
                                       "output:\n  interval: 1 ms\n"));
  ASSERT_EQ(f.errors.size(), 1u) << joined(f.errors);
  EXPECT_NE(f.errors[0].find("come within 0.6 mm"), std::string::npos) << f.errors[0];
}

// A blade with a raised step slides under a fixing unit: the plate passes 2.37 mm below it, the
// step 0.37 mm: refused for the step (the case testers found on a Charpy blade).
TEST_F(SetupCheck, RaisedStepOfABladePassingTheFixingUnitIsRefused) {
  const std::string parts =
      "  fixing_unit: {mesh: block.stl, unit: mm, material: steel, position: [-5 mm, 0, 58.37 mm]}\n"
      "  blade:\n    mesh: stepped_blade.stl\n    unit: mm\n    position: [-60 mm, 0, 50 mm]\n"
      "    motion: kinematic\n    velocity: [10 m/s, 0, 0]\n";
  const SetupFindings f = check(scenario(parts, kShortRun));
  ASSERT_EQ(f.errors.size(), 1u) << joined(f.errors);
  EXPECT_NE(f.errors[0].find("parts 'blade' and 'fixing_unit' come within 0.37 mm"), std::string::npos) << f.errors[0];
  ASSERT_EQ(f.clearances.size(), 1u);
  EXPECT_NEAR(f.clearances[0].distance, 0.37e-3, 1e-9);
}

// A hinged arm (4 x 4 x 100 mm, hanging from a pivot at z = 100 mm, axis y) swings through the
// bottom past a block whose face is 0.45 mm beside it in y: refused; 0.8 mm passes. The arm
// passes the block only near the bottom, where the gap in y is the clearance.
TEST_F(SetupCheck, HingedArmPassingABlockAtAKnownGap) {
  auto parts = [](const std::string& gapY) {
    return "  block: {mesh: block.stl, unit: mm, material: steel, position: [-5 mm, " + gapY + ", 205 mm]}\n"
           "  arm:\n    mesh: arm.stl\n    unit: mm\n    motion: dynamic\n    density: 7850 kg/m^3\n"
           "    position: [0, 0, 200 mm]\n"
           "    hinge: {pivot: [0, 0, 300 mm], axis: [0, 1, 0], initial_angle: -10 deg, impact_speed: 2 m/s, "
           "striker_radius: 100 mm}\n";
  };
  // The spheres lie 200 mm below the arm: the arm does not reach them.
  const std::string run = "solver:\n  time_step: auto\n  duration: 40 ms\noutput:\n  interval: 1 ms\n";
  SetupFindings f = check(scenario(parts("7.45 mm"), run));
  ASSERT_EQ(f.errors.size(), 1u) << joined(f.errors);
  EXPECT_NE(f.errors[0].find("parts.arm.hinge: parts 'arm' and 'block' come within 0.45 mm"), std::string::npos)
      << f.errors[0];
  EXPECT_NE(f.errors[0].find("(hinge angle "), std::string::npos) << f.errors[0];
  ASSERT_EQ(f.clearances.size(), 1u);
  EXPECT_NEAR(f.clearances[0].distance, 0.45e-3, 1e-9);
  f = check(scenario(parts("7.8 mm"), run));
  EXPECT_TRUE(f.errors.empty()) << joined(f.errors);
  ASSERT_EQ(f.clearances.size(), 1u);
  EXPECT_NEAR(f.clearances[0].distance, 0.8e-3, 1e-9);
  // Swung for 2 ms only, from -10 deg at 20 rad/s (to -7.7 deg), the arm stays millimetres away.
  f = check(scenario(parts("7.45 mm"), "solver:\n  time_step: auto\n  duration: 2 ms\noutput:\n  interval: 1 ms\n"));
  EXPECT_TRUE(f.errors.empty()) << joined(f.errors);
}

// A tool 1 mm above the middle sphere's top, coming down at 0.1 m/s, meets it after 10 ms.
TEST_F(SetupCheck, ToolMeetsTheSpecimenAtTheClosedFormTime) {
  const std::string parts =
      "  tool:\n    mesh: block.stl\n    unit: mm\n    position: [-5 mm, 0, 8.5 mm]\n"
      "    motion: kinematic\n    velocity: [0, 0, -0.1 m/s]\n";
  const std::string test = "test: {kind: compression, part: tool, direction: [0, 0, -1]}\n";
  SetupFindings f = check(scenario(parts, "solver:\n  time_step: auto\n  duration: 20 ms\noutput:\n  interval: 1 ms\n" + test));
  EXPECT_TRUE(f.errors.empty()) << joined(f.errors);
  ASSERT_TRUE(f.impactTime.has_value());
  // The block's lower face at z = 3.5 mm, the spheres' tops at 2.5 mm: 1 mm at 0.1 m/s. The
  // advancement stops within 1 um of contact: 10 us.
  EXPECT_NEAR(*f.impactTime, 10e-3, 10e-6);
  EXPECT_NE(joined(f.notes).find("test.part 'tool' meets the specimen at t = "), std::string::npos) << joined(f.notes);
  // Over 5 ms it never gets there: refused, naming test.part.
  const std::string shortRun = "solver:\n  time_step: auto\n  duration: 5 ms\noutput:\n  interval: 1 ms\n" + test;
  const std::string text = scenario(parts, shortRun);
  f = check(text);
  ASSERT_EQ(f.errors.size(), 1u) << joined(f.errors);
  EXPECT_NE(f.errors[0].find("test.yaml:" + std::to_string(lineOf(text, "test: {")) +
                             ": test.part = tool: the part never meets the specimen during the run (5 ms"),
            std::string::npos)
      << f.errors[0];
}

TEST_F(SetupCheck, OutputIntervalBelowTheTimeStepIsRefusedWithKeyAndLine) {
  const std::string text = scenario(kFarFloor, "solver:\n  time_step: 1 us\n  duration: 10 ms\noutput:\n  interval: 1e-30 s\n");
  const SetupFindings f = check(text);
  ASSERT_EQ(f.errors.size(), 1u) << joined(f.errors);
  EXPECT_EQ(f.errors[0], "test.yaml:" + std::to_string(lineOf(text, "interval: 1e-30")) +
                             ": output.interval = 1e-30 s: must be >= the time step of a coupled step (1 us)");
  // And `check` throws it as a ScenarioError (exit code 3).
  EXPECT_THROW(checkScenario(load(text)), ScenarioError);
}

TEST_F(SetupCheck, TimeStepThatWouldNeverFinishIsRefused) {
  const std::string text = scenario(kFarFloor, "solver:\n  time_step: 1e-300 s\n  duration: 10 ms\noutput:\n  interval: 1 ms\n");
  const SetupFindings f = check(text);
  ASSERT_EQ(f.errors.size(), 1u) << joined(f.errors);
  EXPECT_EQ(f.errors[0].rfind("test.yaml:" + std::to_string(lineOf(text, "time_step: 1e-300")) +
                                  ": solver.time_step = 1e-300 s: the run of 10 ms would take 1e+298 steps: at most 1e+09",
                              0),
            0u)
      << f.errors[0];
  // Below the limit of 1e9 steps: 10 ms at 20 ps (5e8 steps) passes, with the estimate of its length.
  const SetupFindings ok =
      check(scenario(kFarFloor, "solver:\n  time_step: 2e-11 s\n  duration: 10 ms\noutput:\n  interval: 1 ms\n"));
  EXPECT_TRUE(ok.errors.empty()) << joined(ok.errors);
  EXPECT_NE(joined(ok.notes).find("estimate: 500000000 DEM steps (10 ms / 2e-11 s), about "), std::string::npos)
      << joined(ok.notes);
}

TEST_F(SetupCheck, StopThatCanNeverBeReachedIsRefused) {
  const std::string parts = "  tool:\n    mesh: block.stl\n    unit: mm\n    position: [-5 mm, 0, 20 mm]\n"
                            "    motion: kinematic\n    velocity: [0, 0, 0]\n";
  const std::string text = scenario(parts, "solver:\n  time_step: auto\n  stop: {part: tool, displacement: 5 mm}\n"
                                           "output:\n  interval: 1 ms\n");
  const SetupFindings f = check(text);
  ASSERT_EQ(f.errors.size(), 1u) << joined(f.errors);
  EXPECT_NE(f.errors[0].find("test.yaml:" + std::to_string(lineOf(text, "stop: {")) +
                             ": solver.stop.part = tool: the part does not move (velocity 0), so it never reaches"),
            std::string::npos)
      << f.errors[0];
}

// A bare [0, 0, -200] meant as mm/min is read as m/s: the check says so, and that the bending
// tool then moves at 200 m/s.
TEST_F(SetupCheck, BareNumbersAndFastQuasiStaticToolsAreWarnedHowTheyWereRead) {
  const std::string parts = "  tool:\n    mesh: block.stl\n    unit: mm\n    position: [-5 mm, 0, 8.5 mm]\n"
                            "    motion: kinematic\n    velocity: [0, 0, -200]\n";
  const std::string text = scenario(parts, "solver:\n  time_step: auto\n  duration: 10 ms\noutput:\n  interval: 1 ms\n"
                                           "test: {kind: bending, part: tool, direction: [0, 0, -1]}\n");
  const SetupFindings f = check(text);
  EXPECT_TRUE(f.errors.empty()) << joined(f.errors);
  const std::string line = std::to_string(lineOf(text, "velocity: [0, 0, -200]"));
  ASSERT_EQ(f.warnings.size(), 2u) << joined(f.warnings);
  EXPECT_EQ(f.warnings[0], "test.yaml:" + line +
                               ": parts.tool.velocity: part 'tool' moves at 200 m/s (after the loading speed-up of 1) in "
                               "a quasi-static bending test: above 1 m/s, far from the laboratory's mm/min (check the unit)");
  EXPECT_EQ(f.warnings[1], "test.yaml:" + line + ": parts.tool.velocity[2] = -200: no unit: read as -200 m/s");
}

}  // namespace
}  // namespace app
