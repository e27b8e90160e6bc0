// Key-path overrides of a scenario, study files and their messages, the designs.
#include "apps/study.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "apps/scenario_yaml.h"
#include "apps/yaml_tree.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const std::string kStudies = std::string(AGRIDEM_SOURCE_DIR) + "/studies";

YamlNode tree(const std::string& text) {
  std::vector<std::string> errors;
  YamlDocument doc = loadYamlText(text, "t.yaml", "", errors);
  EXPECT_TRUE(errors.empty());
  return doc.root;
}

TEST(KeyOverride, SetsExistingCreatesMissingAndIndexesLists) {
  YamlNode root = tree("solver: {duration: 10 ms}\nspecimen:\n  particles:\n    - {velocity: [0, 0, -1 m/s]}\n");
  std::string error;
  ASSERT_TRUE(applyOverride(root, {"solver.duration", "8 ms", "s.yaml", 3}, error)) << error;
  ASSERT_TRUE(applyOverride(root, {"contact.particle_geometry.friction", "0.4", "s.yaml", 4}, error)) << error;
  ASSERT_TRUE(applyOverride(root, {"specimen.particles[0].velocity[2]", "-2 m/s", "s.yaml", 5}, error)) << error;
  EXPECT_EQ(findKeyPath(root, "solver.duration")->scalar, "8 ms");
  EXPECT_EQ(findKeyPath(root, "solver.duration")->file, "s.yaml");
  EXPECT_EQ(findKeyPath(root, "solver.duration")->line, 3);
  EXPECT_EQ(findKeyPath(root, "contact.particle_geometry.friction")->scalar, "0.4");
  EXPECT_EQ(findKeyPath(root, "specimen.particles[0].velocity[2]")->scalar, "-2 m/s");
  EXPECT_EQ(findKeyPath(root, "specimen.particles[0].velocity[1]")->scalar, "0");
}

TEST(KeyOverride, RulesOfThePath) {
  YamlNode root = tree("solver: {duration: 10 ms}\nlist: [1, 2]\n");
  std::string error;
  EXPECT_FALSE(applyOverride(root, {"list[2]", "3", "s.yaml", 1}, error));
  EXPECT_EQ(error, "list has 2 items: no item [2]");
  EXPECT_FALSE(applyOverride(root, {"solver.duration.unit", "s", "s.yaml", 1}, error));
  EXPECT_EQ(error, "solver.duration = 10 ms is not a map: cannot hold the key \"unit\"");
  EXPECT_FALSE(applyOverride(root, {"solver", "1", "s.yaml", 1}, error));
  EXPECT_EQ(error, "solver = {...} is not a single value: give the path of one value in it, or the whole list as the "
                   "file writes it (e.g. [0, 0, 1 mm])");
  EXPECT_FALSE(applyOverride(root, {"solver", "[1]", "s.yaml", 1}, error));
  EXPECT_EQ(error, "solver = {...} is a map: a list cannot take its place");
  ASSERT_TRUE(applyOverride(root, {"list", "[3, 4 mm, 5]", "s.yaml", 7}, error)) << error;
  ASSERT_EQ(findKeyPath(root, "list")->items.size(), 3u);
  EXPECT_EQ(findKeyPath(root, "list[1]")->scalar, "4 mm");
  EXPECT_EQ(findKeyPath(root, "list[1]")->line, 7);  // located at the override
  EXPECT_FALSE(applyOverride(root, {"solver[0]", "1", "s.yaml", 1}, error));
  EXPECT_EQ(error, "solver is not a list: cannot take item [0]");
  std::vector<KeyPathSegment> segments;
  for (const char* bad : {"", ".a", "a..b", "a.", "[0]", "a[x]", "a[0]b"}) EXPECT_FALSE(splitKeyPath(bad, segments, error)) << bad;
}

TEST(KeyOverride, ScenarioValidationNamesTheOverride) {
  const std::string path = std::string(AGRIDEM_SOURCE_DIR) + "/scenarios/demo_settle.yaml";
  LoadOptions options;
  options.overrides = {{"solver.durration", "8 ms", "study.yaml", 4},
                       {"templates.sphere.radius", "2 kg", "study.yaml", 5},
                       {"specimen.origin[3]", "1 mm", "study.yaml", 6}};
  try {
    loadScenario(path, options);
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    const std::vector<std::string>& p = e.problems();
    EXPECT_NE(std::find(p.begin(), p.end(), "study.yaml:4: solver.durration: unknown key (did you mean \"duration\"?)"), p.end())
        << e.what();
    EXPECT_NE(std::find(p.begin(), p.end(),
                        "study.yaml:5: templates.sphere.radius = 2 kg: wrong dimension: expected length (m, mm), got mass (kg, g)"),
              p.end())
        << e.what();
    // An override that cannot be set is reported with the others.
    EXPECT_NE(std::find(p.begin(), p.end(), "study.yaml:6: specimen.origin[3] = 1 mm: specimen.origin has 3 items: no item [3]"),
              p.end())
        << e.what();
  }
  options.overrides = {{"solver.duration", "8 ms", "study.yaml", 4}};
  EXPECT_DOUBLE_EQ(loadScenario(path, options).solver.duration, 0.008);
}

TEST(StudyDesign, GridOrderFirstKeySlowest) {
  StudyDef s = loadStudy(kStudies + "/hertz_impact_sweep.yaml", false);
  const std::vector<CaseValues> cases = designCases(s);
  ASSERT_EQ(cases.size(), 9u);
  EXPECT_EQ(cases[0][0].text, "-0.5 m/s");
  EXPECT_EQ(cases[1][0].text, "-0.5 m/s");
  EXPECT_EQ(cases[3][0].text, "-1 m/s");
  EXPECT_DOUBLE_EQ(*cases[0][1].si, 1000.0);
  EXPECT_NEAR(*cases[1][1].si, 2000.0, 1e-9);  // log scale: the geometric middle
  EXPECT_DOUBLE_EQ(*cases[2][1].si, 4000.0);
  EXPECT_EQ(cases[2][1].text, "4000 kg/m^3");
  EXPECT_EQ(resultColumns(s, false)[1], "specimen.particles[0].velocity[2] [m/s]");
}

TEST(StudyDesign, LatinHypercubeOnePointPerStratum) {
  const auto a = latinHypercube(7, 3, 42);
  EXPECT_EQ(a, latinHypercube(7, 3, 42));
  EXPECT_NE(a, latinHypercube(7, 3, 43));
  for (int d = 0; d < 3; ++d) {
    std::vector<int> strata;
    for (const auto& p : a) {
      ASSERT_GE(p[static_cast<size_t>(d)], 0.0);
      ASSERT_LT(p[static_cast<size_t>(d)], 1.0);
      strata.push_back(static_cast<int>(p[static_cast<size_t>(d)] * 7));
    }
    std::sort(strata.begin(), strata.end());
    for (int i = 0; i < 7; ++i) EXPECT_EQ(strata[static_cast<size_t>(i)], i);
  }
}

fs::path writeStudy(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(testing::TempDir()) / "agridem_study_test";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

std::vector<std::string> studyProblems(const fs::path& file, bool calibration) {
  try {
    loadStudy(file.string(), calibration);
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  return {};
}

TEST(StudyFile, LocatedMessages) {
  const std::string base = kStudies + "/hertz_impact.yaml";
  const fs::path f = writeStudy("bad.yaml", "scenario: " + base +
                                                "\nvary:\n  solver.duration: {from: 2 ms, to: 1 kg}\n"
                                                "  a..b: [1]\n  x: 3\noutputs: [peak_forse_N]\ndesign: {kind: sobol}\n");
  const std::vector<std::string> p = studyProblems(f, false);
  const std::string at = f.string() + ":";
  auto has = [&p](const std::string& m) { return std::find(p.begin(), p.end(), m) != p.end(); };
  EXPECT_TRUE(has(at + "3: vary.solver.duration.to = 1 kg: wrong dimension: expected time (s, ms, min) as `from`, got mass (kg, g)"))
      << ::testing::PrintToString(p);
  EXPECT_TRUE(has(at + "4: vary.a..b: key path \"a..b\": must be keys joined by '.', e.g. solver.duration"))
      << ::testing::PrintToString(p);
  EXPECT_TRUE(has(at + "5: vary.x = 3: must be a list of values [a, b, ...] or a range {from: A, to: B, scale: linear|log}"))
      << ::testing::PrintToString(p);
  EXPECT_TRUE(has(at + "6: outputs[0] = peak_forse_N: not a summary figure of this scenario (did you mean \"peak_force_N\"?)"))
      << ::testing::PrintToString(p);
  EXPECT_TRUE(has(at + "7: design.kind = sobol: must be one of: grid, latin_hypercube")) << ::testing::PrintToString(p);

  const fs::path c = writeStudy("badcal.yaml", "scenario: " + base +
                                                   "\nvary:\n  solver.duration: [1 ms, 2 ms]\n"
                                                   "targets:\n  peak_force_N: {value: 2 J}\n  cutting_work_J: {value: 1 J}\n");
  const std::vector<std::string> q = studyProblems(c, true);
  auto hasQ = [&q](const std::string& m) { return std::find(q.begin(), q.end(), m) != q.end(); };
  const std::string atC = c.string() + ":";
  EXPECT_TRUE(hasQ(atC + "3: vary.solver.duration = [1 ms, 2 ms]: a calibration varies ranges only: give {from: A, to: B}"))
      << ::testing::PrintToString(q);
  EXPECT_TRUE(hasQ(atC + "5: targets.peak_force_N.value = 2 J: wrong dimension: expected force (N, kN), got energy (J)"))
      << ::testing::PrintToString(q);
  const fs::path k = writeStudy("badcurve.yaml", "scenario: " + base +
                                                    "\nvary:\n  solver.duration: {from: 1 ms, to: 2 ms}\n"
                                                    "targets:\n  forse_N: {curve: nowhere.csv, x: displacement_m}\n");
  const std::vector<std::string> cq = studyProblems(k, true);
  const std::string atK = k.string() + ":";
  EXPECT_NE(std::find(cq.begin(), cq.end(),
                      atK + "5: targets.forse_N: not a column of this scenario's curve CSV (did you mean \"force_N\"?)"),
            cq.end())
      << ::testing::PrintToString(cq);
  EXPECT_NE(std::find_if(cq.begin(), cq.end(), [&](const std::string& m) {
              return m == atK + "5: targets.forse_N.curve = nowhere.csv: cannot read " +
                              (k.parent_path() / "nowhere.csv").string() + ": No such file or directory";
            }),
            cq.end())
      << ::testing::PrintToString(cq);
  EXPECT_NE(std::find_if(q.begin(), q.end(), [&](const std::string& m) {
              return m.rfind(atC + "6: targets.cutting_work_J: not a summary figure of this scenario", 0) == 0;
            }),
            q.end())
      << ::testing::PrintToString(q);
}

TEST(StudyFile, EveryCaseValidatedBeforeAnyRuns) {
  const fs::path f = writeStudy("cases.yaml", "scenario: " + kStudies + "/hertz_impact.yaml" +
                                                  "\nvary:\n  contact.particle_geometry.restitution: [1, 0.5, 1.5]\n");
  const StudyDef s = loadStudy(f.string(), false);
  try {
    validateCases(s, designCases(s));
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    ASSERT_EQ(e.problems().size(), 1u) << e.what();
    EXPECT_EQ(e.problems()[0], "case 3: " + f.string() + ":3: contact.particle_geometry.restitution = 1.5: must be in (0, 1]");
  }
}

TEST(StudyFile, CaseFileIsTheBaseWithTheKeysOver) {
  const StudyDef s = loadStudy(kStudies + "/hertz_impact_sweep.yaml", false);
  const std::vector<CaseValues> cases = designCases(s);
  const std::string fragment = caseFragmentText(s, cases[8]);
  // The list on the way is written whole (a merge replaces lists), the map key alone.
  EXPECT_NE(fragment.find("velocity: [0, 0, -2 m/s]"), std::string::npos) << fragment;
  EXPECT_NE(fragment.find("position: [0, 0, 2.55 mm]"), std::string::npos) << fragment;
  EXPECT_NE(fragment.find("density: 4000 kg/m^3"), std::string::npos) << fragment;
  EXPECT_EQ(fragment.find("floor"), std::string::npos) << fragment;
  // Read back through an include, it is the case.
  const fs::path dir = fs::path(testing::TempDir()) / "agridem_study_case";
  fs::create_directories(dir);
  std::ofstream(dir / "case.yaml") << caseScenarioText(s, cases[8], dir.string());
  const ScenarioDef def = loadScenario((dir / "case.yaml").string());
  EXPECT_DOUBLE_EQ(def.materials[static_cast<size_t>(def.materialIndex("ball"))].density, 4000.0);
  ASSERT_EQ(def.specimen.particles.size(), 1u);
  EXPECT_DOUBLE_EQ(def.specimen.particles[0].velocity.z(), -2.0);
}

}  // namespace
}  // namespace app
