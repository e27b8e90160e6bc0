// Smoke test over scenarios/: every file is checked and run for a few steps ;
// a file that cannot run alone must be included by one that can (maize_internode.yaml).
// And the short Charpy cut end to end: its summary.json has every key.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <fstream>
#include <set>
#include <sstream>

#include "apps/output_h5.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const fs::path kScenarios = fs::path(AGRIDEM_SOURCE_DIR) / "scenarios";

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `"key": ` as it stands in summary.json (built by append: GCC 12's -Wrestrict misfires on
// `"literal" + std::string` chains at -O3).
std::string jsonKey(const std::string& key) {
  std::string out = "\"";
  out.append(key);
  out.append("\": ");
  return out;
}

// The number after `"key": ` in summary.json; -1 (and a failure) when the key is missing.
double summaryNumber(const std::string& json, const std::string& key) {
  const size_t at = json.find(jsonKey(key));
  EXPECT_NE(at, std::string::npos) << key << " missing in\n" << json;
  return at == std::string::npos ? -1.0 : std::stod(json.substr(at + key.size() + 4));
}

// Runs a shipped scenario through the code of `agridem run` into a fresh folder of the
// temporary directory (its name carries the process id); returns summary.json's text.
std::string runToSummary(const std::string& file, const std::string& outName, fs::path& outDir,
                         std::optional<int64_t> maxSteps = std::nullopt) {
  const ScenarioDef def = loadScenario((kScenarios / file).string());
  RunOptions opt;
  outDir = fs::path(testing::TempDir()) / (outName + "_" + std::to_string(::getpid()));
  opt.outputDir = outDir.string();
  fs::remove_all(opt.outputDir);
  opt.maxSteps = maxSteps;
  opt.quiet = true;
  std::ostringstream log;
  opt.log = &log;
  const RunReport r = runScenario(def, opt);
  EXPECT_EQ(r.exitCode, kExitOk) << r.message;
  return readText(outDir / "summary.json");
}

std::vector<fs::path> scenarioFiles() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kScenarios))
    if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(ScenarioSmoke, EveryFileChecksAndRunsTenSteps) {
  const std::vector<fs::path> files = scenarioFiles();
  ASSERT_GE(files.size(), 5u);  // demo + maize_internode + the three study tests
  std::set<std::string> included;     // canonical paths of files included by a runnable one
  std::vector<std::pair<fs::path, std::string>> notRunnable;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    ScenarioDef def;
    try {
      def = loadScenario(file.string());
    } catch (const ScenarioError& e) {
      notRunnable.emplace_back(file, e.what());
      continue;
    }
    for (size_t i = 1; i < def.sources.size(); ++i) included.insert(fs::weakly_canonical(def.sources[i].first).string());
    EXPECT_NO_THROW(checkScenario(def));
    RunOptions opt;
    opt.outputDir = (fs::path(testing::TempDir()) / "agridem_smoke" / def.name).string();
    fs::remove_all(opt.outputDir);
    opt.maxSteps = 10;
    opt.quiet = true;
    std::ostringstream log;
    opt.log = &log;
    const RunReport r = runScenario(def, opt);
    EXPECT_EQ(r.exitCode, kExitOk) << r.message;
    EXPECT_EQ(r.steps, 10);
    EXPECT_EQ(readResultAttribute(r.resultFile, "status"), "completed (step limit)");
    EXPECT_GE(readResultSeries(r.resultFile, "/series/time").size(), 2u);  // start and end rows at least
    EXPECT_TRUE(fs::exists(fs::path(opt.outputDir) / "summary.json"));
    EXPECT_TRUE(fs::exists(fs::path(opt.outputDir) / (def.name + ".xdmf")));
  }
  // A file that does not run alone is a fragment: some runnable scenario must include it.
  for (const auto& [file, why] : notRunnable)
    EXPECT_TRUE(included.count(fs::weakly_canonical(file).string()) == 1)
        << file << " neither runs nor is included by a scenario that runs:\n" << why;
}

TEST(ScenarioSmoke, ShortCharpyCutEndToEnd) {
  // The whole default run: 10 ms of simulated time, the blade meets the stalk after about
  // 1.5 ms and its edge is past the far side after 8.5 ms (a few seconds of wall time).
  fs::path dir;
  const std::string json = runToSummary("charpy_cutting.yaml", "agridem_charpy_e2e", dir);
  for (const std::string& key : summaryKeys(TestKind::Cutting))
    EXPECT_NE(json.find(jsonKey(key)), std::string::npos) << key << " missing in\n" << json;
  // The keys the issue names, spelled out.
  for (const char* key : {"scenario", "steps", "simulated_time_s", "wall_time_s", "particle_count", "bond_count",
                          "bonds_broken", "energy_residual_relative", "cutting_work_trapezoid_J",
                          "flywheel_energy_loss_J", "blade_work_J", "peak_cutting_force_N", "impact_speed_m_s"})
    EXPECT_NE(json.find(jsonKey(key)), std::string::npos) << key;
  // The blade cut the stalk: it did work, and the flywheel paid for it (model.md §8: the
  // flywheel's loss equals the blade's work; 5 % allows for the ledger's residual).
  auto value = [&json](const std::string& key) { return summaryNumber(json, key); };
  EXPECT_GT(value("blade_work_J"), 0.0);
  EXPECT_GT(value("peak_cutting_force_N"), 0.0);
  EXPECT_NEAR(value("flywheel_energy_loss_J"), value("blade_work_J"), 0.05 * value("blade_work_J"));
  EXPECT_NEAR(value("impact_speed_m_s"), 3.47, 0.01 * 3.47);
  EXPECT_NEAR(value("simulated_time_s"), 10.0e-3, 1e-5);
  EXPECT_GT(value("bonds_broken"), 0.0);
  EXPECT_EQ(value("particles_removed"), 0.0);  // the default domain holds every particle
  EXPECT_GT(value("cutting_work_trapezoid_J"), 0.0);
  EXPECT_TRUE(fs::exists(dir / "charpy_cutting_curve.csv"));
}

// A short three-point bending run (the tool touches the stalk after 1.5 ms at the scenario's
// speed-up): both kinetic-to-strain ratios are reported, the mean (a ratio of time integrals over
// the loading steps) is positive and cannot exceed the largest per-step ratio.
TEST(ScenarioSmoke, ShortBendingRunReportsBothKineticToStrainRatios) {
  fs::path dir;  // 2000 steps, 5 ms: 1.5 ms of approach, 3.5 ms (1.2 mm) of loading
  const std::string json = runToSummary("three_point_bending.yaml", "agridem_bending_short", dir, 2000);
  auto value = [&json](const std::string& key) { return summaryNumber(json, key); };
  const double maxRatio = value("max_kinetic_to_strain_ratio"), meanRatio = value("mean_kinetic_to_strain_ratio");
  EXPECT_GT(meanRatio, 0.0);
  EXPECT_LE(meanRatio, maxRatio);
  EXPECT_GT(value("peak_force_N"), 0.0);
}

// The shipped side compression runs to its end, 75 % of the diameter (about 2 s of wall time):
// the crushed stalk's pieces that slide off the jaws leave the domain and are counted, and the
// scenario's solver.max_removed_fraction lets the test go on with what stays between the jaws.
// (With the default share, 0.2, it stopped just short of the end: a shipped scenario that fails.)
TEST(ScenarioSmoke, SideCompressionRunsToSeventyFivePercent) {
  fs::path dir;
  const std::string json = runToSummary("side_compression.yaml", "agridem_compression", dir);
  auto value = [&json](const std::string& key) { return summaryNumber(json, key); };
  EXPECT_NE(json.find("stop displacement reached"), std::string::npos) << json;
  EXPECT_GT(value("force_at_75pct_N"), 0.0);
  EXPECT_LE(value("particles_removed"), 0.6 * value("particle_count"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace app
