// A new cutter against the study's blade (docs/new-cutter.md): the Charpy cut of
// scenarios/charpy_cutting.yaml and of scenarios/charpy_cutting_serrated.yaml (the same run
// with the serrated plate on the arm), each through the code path of `agridem run`
// (loadScenario + runScenario), the scenario's 10 ms of simulated time: the edge crosses the
// stalk and ends 5 mm past its far side (docs/validation.md).
// Both runs must finish with every summary key, and the two blades must give different
// figures: cutting work and peak force differ by more than 20 %.
//
// Why 20 %: both runs are deterministic (same seed, one thread), so a blade swap that did not
// reach the particles (the wrong mesh, the arm's old mesh) gives the same figures to the last
// digit. But the wedge's 0-9 ms cutting work moved by -7 % .. +21 % under small changes of the
// model that leave the blade alone (bond gap tolerance 0.1 / 0.3: -4 % / +18 %; the fixing
// unit's gap 3 mm instead of 1 mm: -36 %; docs/validation.md), so a difference below about 20 %
// would not show that the blade made it. At the time of writing the serrated plate gives +34 %
// work and +22 % peak force (docs/new-cutter.md §5).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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

// `"key": ` as it stands in summary.json (built by append, as in smoke_test.cpp).
std::string jsonKey(const std::string& key) {
  std::string out = "\"";
  out.append(key);
  out.append("\": ");
  return out;
}

struct CutResult {
  std::string json;
  double value(const std::string& key) const {
    const size_t at = json.find(jsonKey(key));
    if (at == std::string::npos) return std::nan("");
    return std::stod(json.substr(at + key.size() + 4));
  }
};

CutResult runCut(const std::string& file, const std::string& outName) {
  const ScenarioDef def = loadScenario((kScenarios / file).string());
  RunOptions opt;
  opt.outputDir = (fs::path(testing::TempDir()) / outName).string();
  fs::remove_all(opt.outputDir);
  opt.quiet = true;
  std::ostringstream log;
  opt.log = &log;
  const RunReport r = runScenario(def, opt);
  EXPECT_EQ(r.exitCode, kExitOk) << file << ": " << r.message << "\n" << log.str();
  CutResult out;
  out.json = readText(fs::path(opt.outputDir) / "summary.json");
  return out;
}

// |other - study| / study: the difference a designer reads against the study's blade.
double relativeDifference(double study, double other) { return std::abs(other - study) / std::abs(study); }

const PartSpec* findPart(const ScenarioDef& def, const std::string& name) {
  for (const PartSpec& p : def.parts)
    if (p.name == name) return &p;
  return nullptr;
}

TEST(NewCutter, SerratedPlateAgainstTheStudysBlade) {
  // The new scenario swaps the arm's mesh and keeps the rig (gripper, fixing unit) as it is.
  const ScenarioDef studyDef = loadScenario((kScenarios / "charpy_cutting.yaml").string());
  const ScenarioDef serratedDef = loadScenario((kScenarios / "charpy_cutting_serrated.yaml").string());
  EXPECT_EQ(serratedDef.name, "charpy_cutting_serrated");
  ASSERT_EQ(serratedDef.parts.size(), studyDef.parts.size());
  for (const PartSpec& p : studyDef.parts) {
    const PartSpec* q = findPart(serratedDef, p.name);
    ASSERT_NE(q, nullptr) << p.name;
    EXPECT_TRUE(q->position.isApprox(p.position)) << p.name;
    if (p.name == "arm")
      EXPECT_NE(fs::path(q->meshFile).filename(), fs::path(p.meshFile).filename());
    else
      EXPECT_EQ(fs::path(q->meshFile).filename(), fs::path(p.meshFile).filename()) << p.name;
  }

  const CutResult wedge = runCut("charpy_cutting.yaml", "agridem_new_cutter_wedge");
  const CutResult serrated = runCut("charpy_cutting_serrated.yaml", "agridem_new_cutter_serrated");

  for (const CutResult* r : {&wedge, &serrated}) {
    ASSERT_FALSE(r->json.empty());
    for (const std::string& key : summaryKeys(TestKind::Cutting))
      EXPECT_NE(r->json.find(jsonKey(key)), std::string::npos) << key << " missing in\n" << r->json;
    EXPECT_NE(r->json.find("\"status\": \"completed\""), std::string::npos) << r->json;
    EXPECT_NEAR(r->value("simulated_time_s"), 10.0e-3, 1e-5);
    // Both blades met the stalk and cut it: work done, bonds broken, the flywheel paid for it
    // (model.md §8; 5 % for the ledger's residual).
    EXPECT_GT(r->value("cutting_work_trapezoid_J"), 0.5);
    EXPECT_GT(r->value("peak_cutting_force_N"), 50.0);
    EXPECT_GT(r->value("bonds_broken"), 100.0);
    EXPECT_NEAR(r->value("flywheel_energy_loss_J"), r->value("blade_work_J"), 0.05 * r->value("blade_work_J"));
    EXPECT_NEAR(r->value("impact_speed_m_s"), 3.47, 0.01 * 3.47);
  }

  const double dWork = relativeDifference(wedge.value("cutting_work_trapezoid_J"), serrated.value("cutting_work_trapezoid_J"));
  const double dPeak = relativeDifference(wedge.value("peak_cutting_force_N"), serrated.value("peak_cutting_force_N"));
  EXPECT_GT(dWork, 0.20) << "cutting work: wedge " << wedge.value("cutting_work_trapezoid_J") << " J, serrated "
                         << serrated.value("cutting_work_trapezoid_J") << " J";
  EXPECT_GT(dPeak, 0.20) << "peak force: wedge " << wedge.value("peak_cutting_force_N") << " N, serrated "
                         << serrated.value("peak_cutting_force_N") << " N";
}

}  // namespace
}  // namespace app
