// The specimen's resolution keys (docs/scenarios.md, docs/specimen.md "Any resolution"):
// resolution_rule, bark_thickness and reference_radius are read and checked with their line,
// key, value and rule, and the prepared world has the tissue rule's counts and multipliers.
#include <gtest/gtest.h>

#include "apps/run_stages.h"
#include "apps/scenario_yaml.h"

namespace app {
namespace {

const std::string kScenarioDir = std::string(AGRIDEM_SOURCE_DIR) + "/scenarios";

std::string charpyWith(const std::string& specimenKeys) {
  return "include: charpy_cutting.yaml\nspecimen:\n" + specimenKeys;
}

std::vector<std::string> problemsOf(const std::string& text) {
  try {
    loadScenarioText(text, "test.yaml", kScenarioDir);
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  return {};
}

TEST(SpecimenResolution, TissueRuleAtTwoThirdsOfTheStudysRadius) {
  const ScenarioDef def = loadScenarioText(
      charpyWith("  sphere_radius: 1.71749 mm\n  clump_spacing: 1.71749 mm\n  resolution_rule: tissue\n"), "test.yaml",
      kScenarioDir);
  EXPECT_TRUE(def.specimen.tissueRule);
  EXPECT_EQ(def.specimen.barkThickness, 0.0);
  EXPECT_DOUBLE_EQ(def.specimen.referenceRadius, 2.57623e-3);
  const Prepared p = prepare(def, nullptr);
  // The builder's counts (tests/dem/specimen_tissue_test.cpp prints them): 965 particles,
  // 2887 bonds; the bark axial bonds' radius multiplier raised from 1 to carry the tissue.
  EXPECT_EQ(p.sim.world.particles.size(), 965u);
  EXPECT_EQ(p.sim.world.bonds.size(), 2887u);
  EXPECT_NEAR(p.sim.world.bondTypes[0].radiusMultiplier, 1.2293, 1e-4);
  bool noted = false;
  for (const std::string& n : p.notes) noted = noted || n.find("tissue rule (reference r = 2.5762 mm)") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(SpecimenResolution, StudyRuleByDefaultAndItsNotesUnchanged) {
  const ScenarioDef def = loadScenarioText(charpyWith("  seed: 0\n"), "test.yaml", kScenarioDir);
  EXPECT_FALSE(def.specimen.tissueRule);
  const Prepared p = prepare(def, nullptr);
  EXPECT_EQ(p.sim.world.particles.size(), 295u);
  for (const std::string& n : p.notes) EXPECT_EQ(n.find("tissue"), std::string::npos) << n;
}

TEST(SpecimenResolution, BadKeysAreReportedWithLineKeyValueAndRule) {
  EXPECT_EQ(problemsOf(charpyWith("  resolution_rule: fine\n")),
            std::vector<std::string>{"test.yaml:3: specimen.resolution_rule = fine: must be one of: study, tissue"});
  EXPECT_EQ(problemsOf(charpyWith("  bark_thickness: 4 mm\n")),
            std::vector<std::string>{"test.yaml:3: specimen.bark_thickness = 4 mm: is read only with resolution_rule: tissue"});
  EXPECT_EQ(problemsOf(charpyWith("  resolution_rule: tissue\n  bark_thickness: 3 mm\n")),
            std::vector<std::string>{
                "test.yaml:4: specimen.bark_thickness = 3 mm: must be at least 2 x sphere_radius (one ring of bark spheres)"});
  EXPECT_EQ(problemsOf(charpyWith("  resolution_rule: tissue\n  sphere_radius: 1.3 mm\n  bark_columns: 12\n")),
            std::vector<std::string>{
                "test.yaml:5: specimen.bark_columns = 12: must be 0 with resolution_rule: tissue (as many as fit)"});
  EXPECT_EQ(problemsOf(charpyWith("  layout_seed: -1\n")),
            std::vector<std::string>{"test.yaml:3: specimen.layout_seed = -1: must be in [0, 4294967295]"});
  EXPECT_EQ(problemsOf(charpyWith("  resolution_rule: tissue\n  reference_radius: -1 mm\n")),
            std::vector<std::string>{"test.yaml:4: specimen.reference_radius = -1 mm: must be > 0"});
}

}  // namespace
}  // namespace app
