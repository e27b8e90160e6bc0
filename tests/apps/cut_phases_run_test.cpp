// The cut's work by phase in a run (apps/cut_phases.h through `agridem run`'s code path,
// loadScenario + runScenario): the shipped Charpy cut (10 ms, a few seconds) and the full-pass
// end rule on a short run. The edge's track is checked against the hinge's closed form before
// the blade touches anything: the edge at x = l_s sin(theta0 + omega0 t) (rig frame, l_s =
// 815 mm, theta0 = -1.2 deg, omega0 = 3.47 m/s / l_s; gravity adds 0.3 rad/s^2 here, 0.07 us
// on the time the edge reaches the stalk).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "apps/resume.h"
#include "apps/run_checkpoint.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using agridem_test::readText;
const fs::path kScenarios = fs::path(AGRIDEM_SOURCE_DIR) / "scenarios";

constexpr double kStrikerRadius = 0.815;              // m
constexpr double kTheta0 = -1.2 * M_PI / 180.0;       // rad
constexpr double kOmega0 = 3.47 / kStrikerRadius;     // rad/s
constexpr double kHalfDiameter = 12.4e-3;             // m

// The end rule's case: an edge point 27 mm ahead of the real one, no wedge depth, 0.5 mm of
// margin (below).
const std::vector<std::pair<std::string, std::string>> kFullPassSoon = {
    {"test.edge[0]", "27 mm"}, {"test.blade_depth", "0 mm"}, {"test.end", "full_pass"}, {"test.full_pass_margin", "0.5 mm"}};

// When the free-swinging arm-frame point (ahead, 0, -l_s) is at x (unit: s): its x is
// l_s sin(theta) + ahead cos(theta) = hypot(l_s, ahead) sin(theta + atan2(ahead, l_s)).
double freeSwingTime(double x, double ahead = 0.0) {
  const double theta = std::asin(x / std::hypot(kStrikerRadius, ahead)) - std::atan2(ahead, kStrikerRadius);
  return (theta - kTheta0) / kOmega0;
}

struct CutRun {
  RunReport report;
  std::string json, log;
  // A number of summary.json; NaN when absent, null or not a number.
  double value(const std::string& key) const { return agridem_test::summaryNumber(json, key); }
  bool isNull(const std::string& key) const {
    std::string quoted = "\"";
    quoted.append(key).append("\": null");
    return json.find(quoted) != std::string::npos;
  }
};

CutRun runCharpy(const std::string& outName, const std::vector<std::pair<std::string, std::string>>& sets,
                 std::optional<int64_t> maxSteps = std::nullopt) {
  LoadOptions load;
  int line = 0;
  for (const auto& [path, value] : sets) load.overrides.push_back(KeyOverride{path, value, "--set", ++line});
  const ScenarioDef def = loadScenario((kScenarios / "charpy_cutting.yaml").string(), load);
  RunOptions opt;
  opt.outputDir = (fs::path(testing::TempDir()) / outName).string();
  fs::remove_all(opt.outputDir);
  opt.quiet = true;
  opt.threads = 1;
  opt.maxSteps = maxSteps;
  std::ostringstream log;
  opt.log = &log;
  CutRun r;
  r.report = runScenario(def, opt);
  r.json = readText(fs::path(opt.outputDir) / "summary.json");
  r.log = log.str();
  return r;
}

TEST(CutPhasesRun, TheShippedCutSplitsItsWorkIntoPhasesThatAddUpToTheWhole) {
  const CutRun r = runCharpy("agridem_cut_phases_shipped", {});
  ASSERT_EQ(r.report.exitCode, kExitOk) << r.report.message << "\n" << r.log;
  const double whole = r.value("cutting_work_trapezoid_J");
  const double crossing = r.value("cutting_work_crossing_J"), wedge = r.value("cutting_work_wedge_passing_J"),
               after = r.value("cutting_work_after_J");
  ASSERT_GT(whole, 0.5) << r.json;
  // The same segments booked twice: equal to round-off (summary.json prints 10 digits).
  EXPECT_NEAR(crossing + wedge + after, whole, 1e-9 * whole) << r.json;
  // The 10 ms end the edge 17.5 mm past the axis: past the far side (12.4 mm), not the full
  // thickness (12.4 + 18.66 mm), so the crossing and the wedge take the work and `after` none.
  EXPECT_GT(crossing, 0.0);
  EXPECT_GT(wedge, 0.0);
  EXPECT_EQ(after, 0.0);
  EXPECT_TRUE(r.isNull("full_thickness_past_far_side_s")) << r.json;
  EXPECT_GT(r.value("peak_force_crossing_N"), 0.0);
  EXPECT_LE(r.value("peak_force_crossing_N"), r.value("peak_cutting_force_N"));
  // Before it touches the stalk the arm swings freely: the closed form to a fraction of a step.
  EXPECT_NEAR(r.value("edge_meets_stalk_s"), freeSwingTime(-kHalfDiameter), 0.5e-6) << r.json;
  // The cut slows the arm by its work (about 3 J of 204 J by then, -0.7 % of the speed at most)
  // and gravity speeds it by 12 um of travel at most: the far side a little later than free.
  const double tFar = freeSwingTime(kHalfDiameter);
  EXPECT_GT(r.value("edge_past_far_side_s"), tFar - 5e-6) << r.json;
  EXPECT_LT(r.value("edge_past_far_side_s"), tFar * 1.007) << r.json;
  // The run's last lines print the phases.
  EXPECT_NE(r.log.find("cutting work by phase"), std::string::npos) << r.log;
}

TEST(CutPhasesRun, TheFullPassEndsTheRunWhereTheFullThicknessIsTheMarginPastTheFarSide) {
  // An edge point 27 mm ahead of the real one, no wedge depth, 0.5 mm of margin: the run ends
  // where that point is 12.9 mm past the axis, the real edge 14.1 mm before it: in the free
  // swing, before the blade touches the stalk (about 0.86 ms, 350 steps).
  const CutRun r = runCharpy("agridem_cut_phases_full_pass", kFullPassSoon);
  ASSERT_EQ(r.report.exitCode, kExitOk) << r.report.message << "\n" << r.log;
  EXPECT_NE(r.json.find("\"status\": \"completed (full pass of the blade)\""), std::string::npos) << r.json;
  // The closed form of the point 27 mm ahead gives the step the run ends at.
  const double tEnd = freeSwingTime(kHalfDiameter + 0.5e-3, 27e-3);
  const double dt = r.value("time_step_s");
  EXPECT_GE(r.value("simulated_time_s"), tEnd - 0.1 * dt) << r.json;
  EXPECT_LT(r.value("simulated_time_s"), tEnd + 1.1 * dt) << r.json;
  EXPECT_NEAR(r.value("full_thickness_past_far_side_s"), freeSwingTime(kHalfDiameter, 27e-3), 0.5e-6) << r.json;
  EXPECT_EQ(r.value("cutting_work_trapezoid_J"), 0.0) << "the blade touched the stalk: not the free swing";
}

// The booked state travels in the checkpoint: a run stopped at --steps and resumed ends where
// and as the run never stopped, and a run ended by the full pass has nothing left to resume.
TEST(CutPhasesRun, AFullPassStoppedAndResumedEndsAsTheRunNeverStopped) {
  const CutRun whole = runCharpy("agridem_cut_phases_whole", kFullPassSoon);
  ASSERT_EQ(whole.report.exitCode, kExitOk) << whole.report.message;
  // Stopped at 0.79 ms: the point has passed the far side (0.72 ms), the margin not (0.86 ms),
  // so the resumed run must bring the time it passed from the checkpoint.
  const CutRun first = runCharpy("agridem_cut_phases_stopped", kFullPassSoon, 315);
  ASSERT_LT(first.value("full_thickness_past_far_side_s"), first.value("simulated_time_s")) << first.json;
  ASSERT_EQ(first.report.exitCode, kExitOk) << first.report.message;
  const fs::path dir = fs::path(testing::TempDir()) / "agridem_cut_phases_stopped";
  ASSERT_TRUE(fs::exists(dir / kCheckpointFileName)) << "the run stopped at --steps keeps its checkpoint";
  RunOptions commandLine;
  commandLine.quiet = true;
  commandLine.threads = 1;
  std::ostringstream log;
  commandLine.log = &log;
  const ResumeSetUp setUp = setUpResume(dir.string(), commandLine, std::nullopt);
  const RunReport resumed = runScenario(setUp.def, setUp.options);
  ASSERT_EQ(resumed.exitCode, kExitOk) << resumed.message << "\n" << log.str();
  CutRun b;
  b.json = readText(dir / "summary.json");
  for (const char* key : {"simulated_time_s", "steps", "full_thickness_past_far_side_s", "edge_meets_stalk_s",
                          "cutting_work_crossing_J"})
    EXPECT_EQ(b.value(key), whole.value(key)) << key << "\n" << b.json;
  EXPECT_NE(b.json.find("\"status\": \"completed (full pass of the blade)\""), std::string::npos) << b.json;
  EXPECT_FALSE(fs::exists(dir / kCheckpointFileName)) << "a run ended by the full pass keeps no checkpoint";
}

}  // namespace
}  // namespace app
