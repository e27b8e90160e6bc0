// Every number watched, in a whole run (docs/output.md, "The status"): a NaN or an infinity put
// into a wall's wrench, a bond's load or a ledger term at a known step (RunOptions::afterStep)
// stops the run `failed`, exit code 4, naming what and when; the summary and the result file
// say the same, and the figures the poison did not reach stay numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>

#include "apps/output_h5.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "coupling/simulation.h"
#include "dem/dem.h"
#include "dem/world_state.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using agridem_test::readText;
const std::string kSource = AGRIDEM_SOURCE_DIR;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int64_t kPoisonStep = 25;

// Two bonded spheres that start touching the demo's steel tray (a DEM wall; the set-up check
// refuses a start inside a part) and settle on it under gravity; the contact dissipates, so the
// ledger's relative residual is defined. 10 us steps, a row every 10 steps.
// `test`: an optional test block (YAML flow mapping).
ScenarioDef bondedPair(const fs::path& dir, const std::string& test = "") {
  const fs::path file = dir / "bonded_pair.yaml";
  std::ofstream(file) << R"(name: bonded_pair
materials:
  grain: {density: 1200 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}
  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}
templates:
  ball: {type: sphere, radius: 2.5 mm, material: grain}
specimen:
  type: particles
  particles:
    - {template: ball, position: [0, 0, 2.5 mm]}
    - {template: ball, position: [5 mm, 0, 2.5 mm]}
bond_types:
  glue: {pairs: [[ball, ball]], youngs_modulus: 1 MPa, compression_strength: 1 GPa, tension_strength: 1 GPa,
         shear_strength: 1 GPa}
parts:
  tray: {mesh: )" + kSource + R"(/scenarios/meshes/tray.stl, unit: mm, material: steel, motion: static}
solver: {time_step: 10 us, duration: 5 ms}
output: {interval: 1 ms, series_interval: 0.1 ms}
)" << (test.empty() ? "" : "test: " + test + "\n");
  return loadScenario(file.string());
}

struct Outcome {
  RunReport report;
  std::string summary;
  std::string fileStatus;
  int64_t lastStep = -1;  // the world's step count at the last step the run made
  double lastTime = kNan; // (unit: s)
};

// Runs the pair with `poison` applied after every step from kPoisonStep on.
Outcome runPoisoned(const std::string& name, const std::function<void(coupling::Simulation&)>& poison,
                    const std::string& test = "") {
  const agridem_test::ScratchDir scratch("agridem_watch_" + name);
  const ScenarioDef def = bondedPair(scratch.path(), test);
  Outcome out;
  RunOptions opt;
  opt.outputDir = (scratch.path() / "out").string();
  opt.quiet = true;
  opt.threads = 1;
  std::ostringstream log;
  opt.log = &log;
  opt.afterStep = [&](coupling::Simulation& sim) {
    out.lastStep = sim.world().stepCount();
    out.lastTime = sim.time();
    if (out.lastStep >= kPoisonStep) poison(sim);
  };
  out.report = runScenario(def, opt);
  out.summary = readText(scratch.path() / "out/summary.json");
  out.fileStatus = readResultAttribute((scratch.path() / "out/bonded_pair.h5").string(), "status");
  return out;
}

// "at t = 0.00025 s (step 25)", as the runner writes it.
std::string when(const Outcome& o) {
  std::ostringstream s;
  s << "at t = " << o.lastTime << " s (step " << o.lastStep << ")";
  return s.str();
}

void expectFailedWith(const Outcome& o, const std::string& what) {
  const std::string status = "failed: non-finite state " + when(o) + ": " + what;
  EXPECT_EQ(o.report.exitCode, kExitNumerical) << o.report.message;
  EXPECT_EQ(o.report.status.rfind(status, 0), 0u) << o.report.status << "\nexpected: " << status;
  EXPECT_EQ(o.fileStatus, o.report.status);
  EXPECT_NE(o.summary.find("\"status\": \"" + o.report.status + "\""), std::string::npos) << o.summary;
  EXPECT_NE(o.report.message.find("numerical trouble " + when(o) + ": non-finite state of " + what), std::string::npos)
      << o.report.message;
  // The run stopped at that step: the summary's steps and time are those of the failing step.
  EXPECT_NE(o.summary.find("\"steps\": " + std::to_string(o.lastStep) + ","), std::string::npos) << o.summary;
}

TEST(WatchRun, AWallWithANonFiniteWrenchStopsTheRunAtThatStep) {
  const Outcome o = runPoisoned("wall", [](coupling::Simulation& sim) {
    sim.worldUnchecked().stateUnchecked().walls[0].wrench.force.y() = kNan;
  });
  EXPECT_EQ(o.lastStep, kPoisonStep);  // checked after every step
  expectFailedWith(o, "wall 0: force of the particles = (");
  EXPECT_NE(o.report.status.find(", nan, "), std::string::npos) << o.report.status;
  // The ledger stayed finite (a wall's wrench is not one of its terms): every figure a number.
  EXPECT_EQ(o.summary.find("null"), std::string::npos) << o.summary;
}

TEST(WatchRun, ABondWithANonFiniteLoadStopsTheRunAtTheNextRow) {
  const Outcome o = runPoisoned("bond", [](coupling::Simulation& sim) {
    // Bond 0's torque on A made infinite as the bond stage leaves it: in its block (which the
    // bonds' load views read) and in the torque it added to its particle (the sums that the
    // watch tests first). Put in at the row (every 10 steps here: step 30): put in before, the
    // particle's spin would turn infinite in the next step and the DEM would stop the run.
    if (sim.world().stepCount() % 10 != 0) return;
    dem::WorldState& s = sim.worldUnchecked().stateUnchecked();
    s.bonds.blocks[0].field[dem::kTorqueOnAX + 2][0] = kInf;
    s.torque[s.bonds.particleA[0]].z() += kInf;
    s.bonds.loadsCurrent = false;  // the views are filled from the blocks when asked
  });
  // Bonds are watched at every row: the row at step 30.
  EXPECT_EQ(o.lastStep, 30);
  expectFailedWith(o, "bond 0 (particles 0 and 1): force on A = (");
  EXPECT_NE(o.report.status.find("inf) N m, strain energy = "), std::string::npos) << o.report.status;
  EXPECT_EQ(o.summary.find("null"), std::string::npos) << o.summary;
}

TEST(WatchRun, ANonFiniteLedgerTermStopsTheRunAtTheNextRow) {
  const Outcome o = runPoisoned("ledger", [](coupling::Simulation& sim) {
    sim.worldUnchecked().stateUnchecked().energy.dissipatedFriction = kInf;
  });
  EXPECT_EQ(o.lastStep, 30);
  expectFailedWith(o, "energy ledger: dissipated_friction = inf J");
  // The ledger's own figure is not finite, and says so (null) beside status failed.
  EXPECT_NE(o.summary.find("\"energy_residual_relative\": null"), std::string::npos) << o.summary;
}

TEST(WatchRun, WithoutPoisonTheSameRunCompletes) {
  const Outcome o = runPoisoned("none", [](coupling::Simulation&) {});
  EXPECT_EQ(o.report.exitCode, kExitOk) << o.report.message;
  EXPECT_EQ(o.report.status, "completed");
  EXPECT_EQ(o.fileStatus, "completed");
  EXPECT_EQ(o.lastStep, 500);
  // Every figure of a completed run is a number.
  EXPECT_EQ(o.summary.find("null"), std::string::npos) << o.summary;
}

}  // namespace
}  // namespace app
