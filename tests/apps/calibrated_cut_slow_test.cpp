// The calibrated set's cut (docs/validation.md, "A calibrated set"): scenarios/charpy_cutting_calibrated.yaml
// run for its whole 10 ms (r = 0.644058 mm, 16 218 steps) at the four particle layouts the bark
// strength factor was fitted over (studies/calibrate_cut_converged.yaml, replicates
// specimen.layout_seed 0-3): their mean must give the study's measured cutting work, 17.57 J
// (model.md §7, mean of 5 cuts), within 5 %. Labelled `slow`: four cuts of about 80 s on one core.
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
  double sum = 0.0;
  const unsigned layouts = 4;
  for (unsigned seed = 0; seed < layouts; ++seed) {
    ScenarioDef def = loadScenario((kScenarios / "charpy_cutting_calibrated.yaml").string());
    def.specimen.layoutSeed = seed;
    RunOptions opt;
    opt.outputDir = (fs::path(testing::TempDir()) / ("agridem_calibrated_cut_" + std::to_string(seed))).string();
    fs::remove_all(opt.outputDir);
    opt.quiet = true;
    opt.threads = 1;
    std::ostringstream log;
    opt.log = &log;
    const RunReport r = runScenario(def, opt);
    ASSERT_EQ(r.exitCode, kExitOk) << r.message << "\n" << log.str();
    const std::string json = readText(fs::path(opt.outputDir) / "summary.json");
    sum += summaryNumber(json, "cutting_work_trapezoid_J");
    // The flywheel pays for it (model.md §8): its loss is the blade's work within issue 15's 0.1 %.
    EXPECT_NEAR(summaryNumber(json, "flywheel_energy_loss_J"), summaryNumber(json, "blade_work_J"),
                1e-3 * summaryNumber(json, "blade_work_J"))
        << "layout " << seed;
    fs::remove_all(opt.outputDir);
  }
  EXPECT_NEAR(sum / layouts, kMeasuredCutJ, 0.05 * kMeasuredCutJ);
}

}  // namespace
}  // namespace app
