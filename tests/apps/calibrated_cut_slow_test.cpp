// The calibrated set's cut (docs/validation.md, "A calibrated set"): scenarios/charpy_cutting_calibrated.yaml
// run for its whole 10 ms (r = 1.71749 mm, 5099 steps) must give the study's measured cutting
// work, 17.57 J (model.md §7, mean of 5 cuts), within 5 %, the target the bark strength factor
// was fitted to (studies/calibrate_cut.yaml). Labelled `slow`: about 15 s on one core of a
// loaded 2-core machine.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using agridem_test::readText;
using agridem_test::summaryNumber;
const fs::path kScenarios = fs::path(AGRIDEM_SOURCE_DIR) / "scenarios";

// The study's measured cutting work (unit: J).
constexpr double kMeasuredCutJ = 17.57;

TEST(CalibratedScenarioSlow, TheCalibratedCutMeetsTheMeasuredWorkWithinFivePercent) {
  const ScenarioDef def = loadScenario((kScenarios / "charpy_cutting_calibrated.yaml").string());
  RunOptions opt;
  opt.outputDir = (fs::path(testing::TempDir()) / "agridem_calibrated_cut").string();
  fs::remove_all(opt.outputDir);
  opt.quiet = true;
  opt.threads = 1;
  std::ostringstream log;
  opt.log = &log;
  const RunReport r = runScenario(def, opt);
  ASSERT_EQ(r.exitCode, kExitOk) << r.message << "\n" << log.str();
  const std::string json = readText(fs::path(opt.outputDir) / "summary.json");
  const double work = summaryNumber(json, "cutting_work_trapezoid_J");
  EXPECT_NEAR(work, kMeasuredCutJ, 0.05 * kMeasuredCutJ) << json;
  // The flywheel pays for it (model.md §8): its loss is the blade's work within issue 15's 0.1 %
  // (measured: 16.81345 against 16.81335 J).
  EXPECT_NEAR(summaryNumber(json, "flywheel_energy_loss_J"), summaryNumber(json, "blade_work_J"),
              1e-3 * summaryNumber(json, "blade_work_J"));
}

}  // namespace
}  // namespace app
