// agridem run|check FILE --set key.path=value: the option's text, its location ("--set N"),
// values with units validated like the file's, the lines and summary.json that say what was
// set, and the command line's exit codes.
#include "apps/set_option.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "tests/apps/cli_run.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using agridem_test::readText;
const std::string kSource = AGRIDEM_SOURCE_DIR;
const std::string kDemo = kSource + "/scenarios/demo_settle.yaml";

using agridem_test::ScratchDir;

agridem_test::CliResult runCli(const std::string& args) { return agridem_test::runProgram(AGRIDEM_CLI, args); }

// The overrides of the given --set texts, as agridem builds them.
LoadOptions withSets(const std::vector<std::string>& texts) {
  LoadOptions options;
  for (size_t i = 0; i < texts.size(); ++i) {
    std::string error;
    const std::optional<KeyOverride> o = parseSetOption(texts[i], static_cast<int>(i) + 1, error);
    EXPECT_TRUE(o.has_value()) << texts[i] << ": " << error;
    if (o) options.overrides.push_back(*o);
  }
  return options;
}

std::vector<std::string> problemsWith(const std::vector<std::string>& texts) {
  try {
    loadScenario(kDemo, withSets(texts));
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  return {};
}

TEST(SetOption, SplitsAtTheFirstEqualsAndTrims) {
  std::string error;
  const std::optional<KeyOverride> o = parseSetOption(" solver.duration = 8 ms ", 3, error);
  ASSERT_TRUE(o.has_value()) << error;
  EXPECT_EQ(o->path, "solver.duration");
  EXPECT_EQ(o->value, "8 ms");
  EXPECT_EQ(o->file, "--set");
  EXPECT_EQ(o->line, 3);
  const std::optional<KeyOverride> eq = parseSetOption("name=a=b", 1, error);
  ASSERT_TRUE(eq.has_value());
  EXPECT_EQ(eq->value, "a=b");
  for (const char* bad : {"solver.duration", "=8 ms", " = 1", ""}) {
    EXPECT_FALSE(parseSetOption(bad, 1, error).has_value()) << bad;
    EXPECT_EQ(error, "must be key.path=value, e.g. --set \"solver.duration=8 ms\"");
  }
  EXPECT_EQ(sourceLocation("--set", 2), "--set 2");
  EXPECT_EQ(sourceLocation("a.yaml", 2), "a.yaml:2");
}

TEST(SetOption, ValuesWithUnitsAreReadLikeTheFilesValues) {
  const ScenarioDef def = loadScenario(kDemo, withSets({"solver.duration=8 ms", "materials.grain.density=1.5 g/cm^3",
                                                        "specimen.count[2]=2", "output.particles=false"}));
  EXPECT_DOUBLE_EQ(def.solver.duration, 0.008);
  EXPECT_DOUBLE_EQ(def.materials[0].density, 1500.0);
  EXPECT_EQ(def.specimen.count[2], 2);
  EXPECT_FALSE(def.output.particles);
  // What was set, in order, for the run's lines and summary; and beside the files' texts.
  EXPECT_EQ(def.overrides, (std::vector<std::pair<std::string, std::string>>{{"solver.duration", "8 ms"},
                                                                            {"materials.grain.density", "1.5 g/cm^3"},
                                                                            {"specimen.count[2]", "2"},
                                                                            {"output.particles", "false"}}));
  ASSERT_EQ(def.sources.size(), 2u);
  EXPECT_EQ(def.sources[1].first, "--set");
  EXPECT_EQ(def.sources[1].second,
            "solver.duration = 8 ms\nmaterials.grain.density = 1.5 g/cm^3\nspecimen.count[2] = 2\noutput.particles = false\n");
  EXPECT_EQ(overrideLines(def.overrides)[0], "set: solver.duration = 8 ms");
  // Without --set, nothing says so.
  EXPECT_TRUE(loadScenario(kDemo).overrides.empty());
  EXPECT_EQ(loadScenario(kDemo).sources.size(), 1u);
}

TEST(SetOption, BadValuesNameTheOptionItsPositionAndTheKey) {
  EXPECT_EQ(problemsWith({"solver.duration=8 ms", "solver.duration=8 kg"}),
            std::vector<std::string>{
                "--set 2: solver.duration = 8 kg: wrong dimension: expected time (s, ms, min), got mass (kg, g)"});
  EXPECT_EQ(problemsWith({"solver.durration=8 ms"}),
            std::vector<std::string>{"--set 1: solver.durration: unknown key (did you mean \"duration\"?)"});
  EXPECT_EQ(problemsWith({"specimen.count[5]=1"}),
            std::vector<std::string>{"--set 1: specimen.count[5] = 1: specimen.count has 3 items: no item [5]"});
  EXPECT_EQ(problemsWith({"materials.grain.poisson=0.7"}),
            std::vector<std::string>{"--set 1: materials.grain.poisson = 0.7: must be in (-1, 0.5)"});
  // ~ removes a key, as in a file over an include.
  EXPECT_EQ(problemsWith({"solver.duration=~"}),
            std::vector<std::string>{"--set 1: solver.duration: missing required key (or solver.stop) (removed by ~ here)"});
  EXPECT_EQ(problemsWith({"specimen.count[2]=~"}),
            std::vector<std::string>{"--set 1: specimen.count[2] = ~: only a map key can be removed with ~, not a list item"});
  EXPECT_EQ(problemsWith({"solver.duration.unit=~"}),
            std::vector<std::string>{
                "--set 1: solver.duration.unit = ~: solver.duration = 0.6 s is not a map: cannot hold the key \"unit\""});
  EXPECT_EQ(problemsWith({"specimen.jitter=~", "no.such.key=~"}), std::vector<std::string>{});
  EXPECT_DOUBLE_EQ(loadScenario(kDemo, withSets({"specimen.jitter=null"})).specimen.jitter, 0.0);  // its default
  // A file's problems come first, then the command line's, each in its order.
  const ScratchDir scratch("agridem_set_order");
  const fs::path bad = scratch.path() / "bad.yaml";
  std::ofstream(bad) << "include: " << kDemo << "\nsolver:\n  duration: 1 kg\n";
  LoadOptions options = withSets({"a.b=1", "output.interval=-1 s"});
  try {
    loadScenario(bad.string(), options);
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.problems(),
              (std::vector<std::string>{
                  bad.string() + ":3: solver.duration = 1 kg: wrong dimension: expected time (s, ms, min), got mass (kg, g)",
                  "--set 1: a: unknown key (known keys: name, description, include, materials, contact, templates, "
                  "specimen, bond_types, bonds, parts, solver, output, test)",
                  "--set 2: output.interval = -1 s: must be > 0"}));
  }
}

// A whole list, written as the file writes it, takes the list's place; the reader checks it as
// it checks the file's, at the --set. Text after the closing bracket (a unit written once for
// the list) is refused rather than dropped, as yaml-cpp would drop it.
TEST(SetOption, AWholeListIsSetAsTheFileWritesIt) {
  const ScenarioDef def = loadScenario(kDemo, withSets({"specimen.origin=[1 mm, -2 mm, 30 mm]", "specimen.count=[2, 3, 4]"}));
  EXPECT_DOUBLE_EQ(def.specimen.origin.x(), 0.001);
  EXPECT_DOUBLE_EQ(def.specimen.origin.y(), -0.002);
  EXPECT_DOUBLE_EQ(def.specimen.origin.z(), 0.030);
  EXPECT_EQ(def.specimen.count[0], 2);
  EXPECT_EQ(def.specimen.count[2], 4);
  EXPECT_EQ(def.overrides.front(), (std::pair<std::string, std::string>{"specimen.origin", "[1 mm, -2 mm, 30 mm]"}));
  const std::string rule = "not a list as a scenario file writes one (e.g. [0, 0, 1 mm], a unit with each value)";
  EXPECT_EQ(problemsWith({"specimen.origin=[1, 2, 3] mm"}),
            std::vector<std::string>{"--set 1: specimen.origin = [1, 2, 3] mm: " + rule + ": \"mm\" after the closing bracket"});
  EXPECT_EQ(problemsWith({"specimen.origin=[1 mm, 2 mm"}),
            std::vector<std::string>{"--set 1: specimen.origin = [1 mm, 2 mm: " + rule + ": end of sequence flow not found"});
  EXPECT_EQ(problemsWith({"output.interval=1 s", "specimen.origin=[1 mm, 2 mm]"}),
            std::vector<std::string>{
                "--set 2: specimen.origin = [1 mm, 2 mm]: must be a list of 3 values of length (m, mm), e.g. [0, 0, 10 mm]"});
  EXPECT_EQ(problemsWith({"specimen.origin=[1 mm, 2 kg, 3 mm]"}),
            std::vector<std::string>{
                "--set 1: specimen.origin[1] = 2 kg: wrong dimension: expected length (m, mm), got mass (kg, g)"});
  EXPECT_EQ(problemsWith({"solver=[1, 2]"}),
            std::vector<std::string>{"--set 1: solver = [1, 2]: solver = {...} is a map: a list cannot take its place"});
  // One value of a list, as before; a plain value for a whole list says how to give one.
  EXPECT_DOUBLE_EQ(loadScenario(kDemo, withSets({"specimen.origin[2]=20 mm"})).specimen.origin.z(), 0.020);
  EXPECT_EQ(problemsWith({"specimen.origin=20 mm"}),
            std::vector<std::string>{"--set 1: specimen.origin = 20 mm: specimen.origin = [-16.5 mm, -16.5 mm, 10 mm] is not "
                                     "a single value: give the path of one value in it, or the whole list as the file "
                                     "writes it (e.g. [0, 0, 1 mm])"});
}

TEST(SetOptionCli, CheckReportsWhatWasSet) {
  const agridem_test::CliResult r =
      runCli("check --set \"solver.duration=8 ms\" " + kDemo + " --set output.interval=1ms");
  EXPECT_EQ(r.exitCode, kExitOk) << r.output;
  EXPECT_NE(r.output.find("  set: solver.duration = 8 ms\n  set: output.interval = 1ms\n"), std::string::npos) << r.output;
  const agridem_test::CliResult bad = runCli("check " + kDemo + " --set solver.duration=1 --set \"solver.duration=8 kg\"");
  EXPECT_EQ(bad.exitCode, kExitInvalidInput) << bad.output;
  EXPECT_EQ(bad.output,
            "--set 2: solver.duration = 8 kg: wrong dimension: expected time (s, ms, min), got mass (kg, g)\n"
            "1 problem found; nothing was run\n");
  const agridem_test::CliResult shape = runCli("check " + kDemo + " --set solver.duration");
  EXPECT_EQ(shape.exitCode, kExitUsage) << shape.output;
  EXPECT_EQ(shape.output,
            "agridem check: --set 1 \"solver.duration\": must be key.path=value, e.g. --set \"solver.duration=8 ms\"\n");
  EXPECT_EQ(runCli("check " + kDemo + " --set").exitCode, kExitUsage);  // no value
}

TEST(SetOptionCli, RunSaysWhatWasSetAndTheSummaryListsIt) {
  const ScratchDir scratch("agridem_set_run");
  const fs::path out = scratch.path() / "out";
  const agridem_test::CliResult r =
      runCli("run " + kDemo + " -q -o " + out.string() + " --set \"solver.duration=1 ms\" --set specimen.count[2]=1");
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  EXPECT_EQ(r.output.rfind("set: solver.duration = 1 ms\nset: specimen.count[2] = 1\n", 0), 0u) << r.output;
  const std::string json = readText(out / "summary.json");
  EXPECT_NE(json.find("\"overrides\": {\n    \"solver.duration\": \"1 ms\",\n    \"specimen.count[2]\": \"1\"\n  }"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"particle_count\": 36,"), std::string::npos) << json;  // 6 x 6 x 1
  // The run stopped at the duration set (1 ms), not the file's 0.6 s.
  const size_t at = json.find("\"simulated_time_s\": ");
  ASSERT_NE(at, std::string::npos);
  const double t = std::stod(json.substr(at + 20));
  EXPECT_LE(t, 1e-3 + 1e-12);
  EXPECT_GT(t, 0.9e-3);
  // A bad value: nothing is written.
  const fs::path none = scratch.path() / "none";
  const agridem_test::CliResult bad = runCli("run " + kDemo + " -o " + none.string() + " --set parts.tray.unit=furlong");
  EXPECT_EQ(bad.exitCode, kExitInvalidInput) << bad.output;
  EXPECT_NE(bad.output.find("--set 1: parts.tray.unit = furlong: unknown unit \"furlong\""), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(none));
}

}  // namespace
}  // namespace app
