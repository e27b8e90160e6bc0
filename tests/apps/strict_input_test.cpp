// Strict input: a key given twice in one map, a second YAML document, `key: ~` over an
// include, every filesystem error as a located message with the system's reason, the density
// rule of a machine part and of `agridem mesh`, `agridem info` on a file that is not a result.
// Every message is compared whole: it must name the file, the line and the key.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "apps/yaml_tree.h"
#include "tests/apps/cli_run.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const std::string kSource = AGRIDEM_SOURCE_DIR;
const std::string kJaw = kSource + "/meshes/press_jaw.stl";  // a closed 150 x 60 x 10 mm box

using agridem_test::ScratchDir;

agridem_test::CliResult runCli(const std::string& args) { return agridem_test::runProgram(AGRIDEM_CLI, args); }

void writeFile(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// The problems of loading `path`, or an empty list if it loads.
std::vector<std::string> problemsOfFile(const fs::path& path) {
  try {
    loadScenario(path.string());
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  return {};
}

std::vector<std::string> problemsOfText(const std::string& text) {
  try {
    loadScenarioText(text, "test.yaml", kSource + "/scenarios");
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  return {};
}

// The errors of the tree loader alone (no schema).
std::vector<std::string> treeErrors(const std::string& text) {
  std::vector<std::string> errors;
  loadYamlText(text, "t.yaml", "", errors);
  return errors;
}

// A valid scenario with a dynamic part given by density; lines: 13 arm, 14 mesh, 17 density.
std::string baseScenario(const std::string& mesh = kJaw) {
  return "materials:\n"                                                               // 1
         "  grain: {density: 1200 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}\n"     // 2
         "  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}\n"    // 3
         "templates:\n"                                                               // 4
         "  ball: {type: sphere, radius: 2.5 mm, material: grain}\n"                   // 5
         "specimen:\n"                                                                // 6
         "  type: lattice\n"                                                          // 7
         "  template: ball\n"                                                         // 8
         "  origin: [0, 0, 10 mm]\n"                                                  // 9
         "  count: [2, 2, 2]\n"                                                       // 10
         "  spacing: 6 mm\n"                                                          // 11
         "parts:\n"                                                                   // 12
         "  arm:\n"                                                                   // 13
         "    mesh: " + mesh + "\n"                                                   // 14
         "    unit: mm\n"                                                             // 15
         "    motion: dynamic\n"                                                      // 16
         "    density: 7850 kg/m^3\n"                                                 // 17
         "solver:\n"                                                                  // 18
         "  time_step: 2 us\n"                                                        // 19
         "  duration: 10 ms\n";                                                       // 20
}

TEST(StrictInput, BaseScenarioIsValid) {
  const ScratchDir scratch("agridem_strict_base");
  writeFile(scratch.path() / "base.yaml", baseScenario());
  EXPECT_EQ(problemsOfFile(scratch.path() / "base.yaml"), std::vector<std::string>{});
}

TEST(StrictInput, DuplicateKeysAtAnyDepth) {
  EXPECT_EQ(treeErrors("a: 1\nb: 2\na: 3\n"),
            std::vector<std::string>{"t.yaml:3: key 'a' given twice (first at t.yaml:1)"});
  EXPECT_EQ(treeErrors("m:\n  grain: {density: 1, density: 2}\n"),
            std::vector<std::string>{"t.yaml:2: key 'm.grain.density' given twice (first at t.yaml:2)"});
  EXPECT_EQ(treeErrors("s:\n  list:\n    - {template: a}\n    - {template: a, template: b}\n"),
            std::vector<std::string>{"t.yaml:4: key 's.list[1].template' given twice (first at t.yaml:4)"});
  // Three copies: each later one is named, with the first.
  EXPECT_EQ(treeErrors("x: 1\nx: 2\nx: 3\n"),
            (std::vector<std::string>{"t.yaml:2: key 'x' given twice (first at t.yaml:1)",
                                      "t.yaml:3: key 'x' given twice (first at t.yaml:1)"}));
  // The same key in two different maps is no duplicate.
  EXPECT_EQ(treeErrors("a: {k: 1}\nb: {k: 2}\n"), std::vector<std::string>{});
}

TEST(StrictInput, DeletedPartLineIsCaughtNotFolded) {
  // The testers' case: the line "fixing_unit:" deleted, its keys fall into gripper.
  EXPECT_EQ(problemsOfText("parts:\n"
                           "  gripper:\n"
                           "    mesh: meshes/tray.stl\n"
                           "    unit: mm\n"
                           "    mesh: meshes/tray.stl\n"
                           "    unit: mm\n"),
            (std::vector<std::string>{"test.yaml:5: key 'parts.gripper.mesh' given twice (first at test.yaml:3)",
                                      "test.yaml:6: key 'parts.gripper.unit' given twice (first at test.yaml:4)"}));
}

TEST(StrictInput, DuplicatesInAnIncludedFileButNotOverIt) {
  const ScratchDir scratch("agridem_strict_dup_include");
  const fs::path& dir = scratch.path();
  writeFile(dir / "base.yaml", baseScenario());
  // The including file sets the included duration: the merge, no duplicate.
  writeFile(dir / "main.yaml", "include: base.yaml\nsolver:\n  duration: 20 ms\n");
  const ScenarioDef def = loadScenario((dir / "main.yaml").string());
  EXPECT_DOUBLE_EQ(def.solver.duration, 0.02);
  // Twice in the included file: named there.
  writeFile(dir / "dup.yaml", baseScenario() + "  duration: 30 ms\n");
  writeFile(dir / "main2.yaml", "include: dup.yaml\n");
  EXPECT_EQ(problemsOfFile(dir / "main2.yaml"),
            std::vector<std::string>{(dir / "dup.yaml").string() + ":21: key 'solver.duration' given twice (first at " +
                                     (dir / "dup.yaml").string() + ":20)"});
  // Twice in the including file, over the include: still twice in one file.
  writeFile(dir / "main3.yaml", "include: base.yaml\nsolver:\n  duration: 20 ms\n  duration: 30 ms\n");
  EXPECT_EQ(problemsOfFile(dir / "main3.yaml"),
            std::vector<std::string>{(dir / "main3.yaml").string() + ":4: key 'solver.duration' given twice (first at " +
                                     (dir / "main3.yaml").string() + ":3)"});
}

TEST(StrictInput, SecondDocumentIsRefused) {
  const std::string rule = ": a second YAML document ('---') is not allowed; one scenario per file";
  EXPECT_EQ(treeErrors("name: a\n---\nname: b\n"), std::vector<std::string>{"t.yaml:2" + rule});
  EXPECT_EQ(treeErrors("name: a\n...\n---\nname: b\n"), std::vector<std::string>{"t.yaml:3" + rule});
  EXPECT_EQ(treeErrors("name: a\n---\n"), std::vector<std::string>{"t.yaml:2" + rule});
  // Broken YAML after the marker is still a second document.
  EXPECT_EQ(treeErrors("name: a\n---\n[unclosed\n"), std::vector<std::string>{"t.yaml:2" + rule});
  // One document, with its markers: fine.
  EXPECT_EQ(treeErrors("---\nname: a\n"), std::vector<std::string>{});
  EXPECT_EQ(treeErrors("---\nname: a\n...\n"), std::vector<std::string>{});
  EXPECT_EQ(treeErrors("# only a comment\n"), std::vector<std::string>{});
}

TEST(StrictInput, NullRemovesAnIncludedKey) {
  const ScratchDir scratch("agridem_strict_null");
  const fs::path& dir = scratch.path();
  writeFile(dir / "base.yaml", baseScenario());
  // The included arm switched from density to mass.
  writeFile(dir / "mass.yaml",
            "include: base.yaml\nparts:\n  arm:\n    density: ~\n    mass: 2 kg\n"
            "    center_of_mass: [0, 0, 0]\n    inertia: [0.01, 0.01, 0.01]\n");
  const ScenarioDef def = loadScenario((dir / "mass.yaml").string());
  ASSERT_EQ(def.parts.size(), 1u);
  EXPECT_FALSE(def.parts[0].density.has_value());
  ASSERT_TRUE(def.parts[0].mass.has_value());
  EXPECT_DOUBLE_EQ(*def.parts[0].mass, 2.0);
  // Removed and not replaced: the message names the line of the ~.
  const std::string noDensity = (dir / "nodensity.yaml").string();
  writeFile(noDensity, "include: base.yaml\nparts:\n  arm:\n    density: ~\n");
  EXPECT_EQ(problemsOfFile(noDensity),
            std::vector<std::string>{noDensity + ":4: parts.arm.density: missing required key (or mass) for a dynamic "
                                                  "part (removed by ~ here)"});
  const std::string noStep = (dir / "nostep.yaml").string();
  writeFile(noStep, "include: base.yaml\n\nsolver:\n  time_step:\n");
  EXPECT_EQ(problemsOfFile(noStep),
            std::vector<std::string>{noStep + ":4: solver.time_step: missing required key (removed by ~ here)"});
  const std::string noSolver = (dir / "nosolver.yaml").string();
  writeFile(noSolver, "include: base.yaml\nsolver: ~\n");
  EXPECT_EQ(problemsOfFile(noSolver),
            std::vector<std::string>{noSolver + ":2: solver: missing required key (removed by ~ here)"});
  // A later include's ~ removes what an earlier one gave.
  writeFile(dir / "drop_part.yaml", "parts: ~\n");
  writeFile(dir / "two.yaml", "include: [base.yaml, drop_part.yaml]\n");
  EXPECT_TRUE(loadScenario((dir / "two.yaml").string()).parts.empty());
  // Set again after the ~ (an including file over the one that removed it): there again.
  writeFile(dir / "again.yaml", "include: nodensity.yaml\nparts:\n  arm:\n    density: 2 g/cm^3\n");
  const ScenarioDef again = loadScenario((dir / "again.yaml").string());
  ASSERT_TRUE(again.parts[0].density.has_value());
  EXPECT_DOUBLE_EQ(*again.parts[0].density, 2000.0);
}

TEST(StrictInput, NullWithNothingIncludedIsAbsent) {
  const ScratchDir scratch("agridem_strict_null_alone");
  const fs::path& dir = scratch.path();
  writeFile(dir / "alone.yaml", baseScenario() + "description: ~\noutput:\ntest: ~\n");
  const ScenarioDef def = loadScenario((dir / "alone.yaml").string());
  EXPECT_EQ(def.description, "");
  EXPECT_DOUBLE_EQ(def.output.interval, 0.01);  // the default
  EXPECT_EQ(def.test.kind, TestKind::None);
  writeFile(dir / "no_include.yaml", "include: ~\n" + baseScenario());
  EXPECT_EQ(problemsOfFile(dir / "no_include.yaml"), std::vector<std::string>{});
  EXPECT_EQ(problemsOfText("include: {a: b}\n"),
            std::vector<std::string>{"test.yaml:1: include = {...}: must be a file name or a list of file names"});
  // Every way YAML writes a null.
  std::vector<std::string> errors;
  const YamlDocument nulls = loadYamlText("a: ~\nb: null\nc: NULL\nd:\ne: 'null'\n", "t.yaml", "", errors);
  EXPECT_TRUE(errors.empty());
  ASSERT_EQ(nulls.root.entries.size(), 1u);  // only the quoted one is a text
  EXPECT_EQ(nulls.root.entries[0].first, "e");
  EXPECT_EQ(nulls.root.removed.size(), 4u);
  // A null list item is no key to remove: it stays, for the schema to judge.
  const YamlDocument doc = loadYamlText("a: [1, ~]\n", "t.yaml", "", errors);
  EXPECT_TRUE(errors.empty());
  ASSERT_NE(findKeyPath(doc.root, "a[1]"), nullptr);
  EXPECT_EQ(findKeyPath(doc.root, "a[1]")->kind, YamlNode::Kind::Null);
}

TEST(StrictInput, FilesystemErrorsAreLocatedWithTheSystemsReason) {
  const ScratchDir scratch("agridem_strict_fs");
  const fs::path& dir = scratch.path();
  fs::create_directories(dir / "folder");
  fs::create_symlink(dir / "loop_b", dir / "loop_a");
  fs::create_symlink(dir / "loop_a", dir / "loop_b");
  const std::string loop = (dir / "loop_a").string();
  // The scenario file itself.
  EXPECT_EQ(problemsOfFile(dir / "nowhere.yaml"),
            std::vector<std::string>{(dir / "nowhere.yaml").string() + ": cannot read the file: No such file or directory"});
  EXPECT_EQ(problemsOfFile(dir / "folder"),
            std::vector<std::string>{(dir / "folder").string() + ": cannot read the file: Is a directory"});
  EXPECT_EQ(problemsOfFile(loop), std::vector<std::string>{loop + ": cannot read the file: Too many levels of symbolic links"});
  // An include.
  const std::string main = (dir / "main.yaml").string();
  writeFile(main, "include: [folder, loop_a, nowhere.yaml]\n");
  EXPECT_EQ(problemsOfFile(main),
            (std::vector<std::string>{
                main + ":1: include = folder: cannot read " + (dir / "folder").string() + ": Is a directory",
                main + ":1: include = loop_a: cannot read " + loop + ": Too many levels of symbolic links",
                main + ":1: include = nowhere.yaml: cannot read " + (dir / "nowhere.yaml").string() +
                    ": No such file or directory"}));
  // A part's mesh.
  const std::string loopMesh = (dir / "loop_mesh.yaml").string();
  writeFile(loopMesh, baseScenario(loop));
  EXPECT_EQ(problemsOfFile(loopMesh),
            std::vector<std::string>{loopMesh + ":14: parts.arm.mesh = " + loop + ": cannot read " + loop +
                                     ": Too many levels of symbolic links"});
  const std::string folderMesh = (dir / "folder_mesh.yaml").string();
  writeFile(folderMesh, baseScenario((dir / "folder").string()));
  EXPECT_EQ(problemsOfFile(folderMesh),
            std::vector<std::string>{folderMesh + ":14: parts.arm.mesh = " + (dir / "folder").string() + ": cannot read " +
                                     (dir / "folder").string() + ": Is a directory"});
}

TEST(StrictInput, UnreadableFileNamesPermission) {
  if (geteuid() == 0) GTEST_SKIP() << "root reads every file: no permission error to see";
  const ScratchDir scratch("agridem_strict_perm");
  const fs::path file = scratch.path() / "secret.yaml";
  writeFile(file, baseScenario());
  fs::permissions(file, fs::perms::none);
  EXPECT_EQ(problemsOfFile(file), std::vector<std::string>{file.string() + ": cannot read the file: Permission denied"});
}

TEST(StrictInput, PartDensityMustBeASolidsDensity) {
  const ScratchDir scratch("agridem_strict_density");
  const fs::path& dir = scratch.path();
  const std::string rule = ": must be in [1, 1e5] kg/m^3 (lighter than air or over four times the densest metal: a slip "
                           "of the unit or a digit)";
  const auto withDensity = [&](const std::string& value) {
    std::string text = baseScenario();
    text.replace(text.find("density: 7850 kg/m^3\n"), std::string("density: 7850 kg/m^3").size(), "density: " + value);
    writeFile(dir / "d.yaml", text);
    return problemsOfFile(dir / "d.yaml");
  };
  const std::string at = (dir / "d.yaml").string() + ":17: parts.arm.density = ";
  EXPECT_EQ(withDensity("1e308"), std::vector<std::string>{at + "1e308" + rule});
  EXPECT_EQ(withDensity("7850 g/cm^3"), std::vector<std::string>{at + "7850 g/cm^3" + rule});
  EXPECT_EQ(withDensity("0.5"), std::vector<std::string>{at + "0.5" + rule});
  EXPECT_EQ(withDensity("nan"), std::vector<std::string>{at + "nan: must be finite"});
  EXPECT_EQ(withDensity("1e308 g/cm^3"),
            std::vector<std::string>{at + "1e308 g/cm^3: too large (beyond the range of a number in SI units)"});
  EXPECT_EQ(withDensity("1 kg/m^3"), std::vector<std::string>{});      // the bounds are allowed
  EXPECT_EQ(withDensity("100 g/cm^3"), std::vector<std::string>{});
}

// The modules' own checks, found only while the model is built, name a line and a key too.
TEST(StrictInput, BuildProblemsAreLocated) {
  const ScratchDir scratch("agridem_strict_build");
  const fs::path& dir = scratch.path();
  const auto buildProblems = [&](const std::string& from, const std::string& to) {
    std::string text = baseScenario();
    text.replace(text.find(from), from.size(), to);
    writeFile(dir / "b.yaml", text);
    try {
      checkScenario(loadScenario((dir / "b.yaml").string()));
    } catch (const ScenarioError& e) {
      return e.problems();
    }
    return std::vector<std::string>{};
  };
  const std::string at = (dir / "b.yaml").string();
  // A time step far above the contact time: at solver.time_step.
  const std::vector<std::string> step = buildProblems("time_step: 2 us", "time_step: 1 ms");
  ASSERT_EQ(step.size(), 1u);
  EXPECT_EQ(step[0].rfind(at + ":19: solver.time_step: the particle system is invalid:\n", 0), 0u) << step[0];
  EXPECT_NE(step[0].find("timeStep = 0.001 s: must be <= "), std::string::npos) << step[0];
  // A dynamic part whose mass comes from an open mesh: at that part's mesh (found when the
  // part's meshes are loaded, before the machine is built).
  const std::string tray = kSource + "/scenarios/meshes/tray.stl";
  const std::vector<std::string> open = buildProblems(kJaw, tray);
  ASSERT_EQ(open.size(), 1u);
  EXPECT_EQ(open[0].rfind(at + ":14: parts.arm.mesh = " + tray + ": cannot be used: ", 0), 0u) << open[0];
  EXPECT_NE(open[0].find("mesh is not closed"), std::string::npos) << open[0];
}

TEST(StrictInputCli, CheckRefusesDuplicatesAndSecondDocuments) {
  const ScratchDir scratch("agridem_strict_cli_check");
  const fs::path& dir = scratch.path();
  writeFile(dir / "dup.yaml", baseScenario() + "solver:\n  duration: 1 s\n");
  const agridem_test::CliResult dup = runCli("check " + (dir / "dup.yaml").string());
  EXPECT_EQ(dup.exitCode, kExitInvalidInput) << dup.output;
  EXPECT_EQ(dup.output, (dir / "dup.yaml").string() + ":21: key 'solver' given twice (first at " +
                            (dir / "dup.yaml").string() + ":18)\n1 problem found; nothing was run\n");
  writeFile(dir / "two.yaml", baseScenario() + "---\n" + baseScenario());
  const agridem_test::CliResult two = runCli("check " + (dir / "two.yaml").string());
  EXPECT_EQ(two.exitCode, kExitInvalidInput) << two.output;
  EXPECT_NE(two.output.find((dir / "two.yaml").string() + ":21: a second YAML document ('---') is not allowed"),
            std::string::npos)
      << two.output;
}

TEST(StrictInputCli, FilesystemErrorsAreInputErrorsNotInternal) {
  const ScratchDir scratch("agridem_strict_cli_fs");
  const fs::path& dir = scratch.path();
  fs::create_symlink(dir / "loop_b", dir / "loop_a");
  fs::create_symlink(dir / "loop_a", dir / "loop_b");
  const std::string loop = (dir / "loop_a").string();
  writeFile(dir / "loop_mesh.yaml", baseScenario(loop));
  const agridem_test::CliResult run = runCli("run " + (dir / "loop_mesh.yaml").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(run.exitCode, kExitInvalidInput) << run.output;
  EXPECT_EQ(run.output, (dir / "loop_mesh.yaml").string() + ":14: parts.arm.mesh = " + loop + ": cannot read " + loop +
                            ": Too many levels of symbolic links\n1 problem found; nothing was run\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
  const agridem_test::CliResult check = runCli("check " + (dir / "loop_mesh.yaml").string());
  EXPECT_EQ(check.exitCode, kExitInvalidInput) << check.output;
  EXPECT_EQ(check.output, run.output);
  const agridem_test::CliResult missing = runCli("check " + (dir / "nowhere.yaml").string());
  EXPECT_EQ(missing.exitCode, kExitInvalidInput);
  EXPECT_EQ(missing.output, (dir / "nowhere.yaml").string() +
                                ": cannot read the file: No such file or directory\n1 problem found; nothing was run\n");
  const agridem_test::CliResult mesh = runCli("mesh " + loop);
  EXPECT_EQ(mesh.exitCode, kExitInvalidInput);
  EXPECT_EQ(mesh.output, "agridem mesh: " + loop + ": cannot read the file: Too many levels of symbolic links\n");
  const agridem_test::CliResult folder = runCli("mesh " + dir.string());
  EXPECT_EQ(folder.exitCode, kExitInvalidInput);
  EXPECT_EQ(folder.output, "agridem mesh: " + dir.string() + ": cannot read the file: Is a directory\n");
}

TEST(StrictInputCli, MeshDensityRule) {
  const std::string rule = "must be in [1, 1e5] kg/m^3 (lighter than air or over four times the densest metal: a slip of "
                           "the unit or a digit)\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"nan", "must be finite\n"},
      {"inf", "must be finite\n"},
      {"1e308", rule},
      {"0.5", rule},
      {"-7850", "must be > 0\n"},
      {"\"1e308 g/cm^3\"", "too large (beyond the range of a number in SI units)\n"},
  };
  for (const auto& [value, expected] : cases) {
    const agridem_test::CliResult r = runCli("mesh " + kJaw + " --unit mm --density " + value);
    EXPECT_EQ(r.exitCode, kExitUsage) << value << "\n" << r.output;
    std::string shown = value;
    if (shown.front() == '"') shown = shown.substr(1, shown.size() - 2);
    EXPECT_EQ(r.output, "agridem mesh: --density \"" + shown + "\": " + expected) << value;
  }
  const agridem_test::CliResult ok = runCli("mesh " + kJaw + " --unit mm --density 1e5");
  EXPECT_EQ(ok.exitCode, kExitOk) << ok.output;
  EXPECT_NE(ok.output.find("mass:           9 kg"), std::string::npos) << ok.output;  // 9e-5 m^3 at 1e5 kg/m^3
}

TEST(StrictInputCli, InfoOnAFileThatIsNoResult) {
  const ScratchDir scratch("agridem_strict_cli_info");
  const fs::path& dir = scratch.path();
  const agridem_test::CliResult missing = runCli("info " + (dir / "nowhere.h5").string());
  EXPECT_EQ(missing.exitCode, kExitInvalidInput);
  EXPECT_EQ(missing.output, "agridem info: " + (dir / "nowhere.h5").string() +
                                ": cannot read the file: No such file or directory\n");
  const agridem_test::CliResult folder = runCli("info " + dir.string());
  EXPECT_EQ(folder.exitCode, kExitInvalidInput);
  EXPECT_EQ(folder.output, "agridem info: " + dir.string() + ": cannot read the file: Is a directory\n");
  writeFile(dir / "text.h5", "not HDF5\n");
  const agridem_test::CliResult text = runCli("info " + (dir / "text.h5").string());
  EXPECT_EQ(text.exitCode, kExitInvalidInput) << text.output;
  EXPECT_EQ(text.output.rfind("agridem info: " + (dir / "text.h5").string() + ": cannot read the result file", 0), 0u)
      << text.output;
}

}  // namespace
}  // namespace app
