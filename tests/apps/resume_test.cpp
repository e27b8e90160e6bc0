// agridem resume (docs/cli.md, "resume"; docs/output.md, "The checkpoint"): a run stopped and
// resumed, once or several times, at --steps, by Ctrl-C or by SIGKILL, ends bit-identical to
// the run that was never stopped: every dataset of the result file (read here byte for byte
// with the HDF5 C++ API), the curve CSV, and every figure of summary.json but the wall time and
// the profile. And the folders that cannot be resumed: none, a completed run, a changed
// scenario, a corrupted checkpoint, one another resume holds.
// The case: the Charpy cut (contacts, broken bonds, the hinged flywheel slowing, particles
// squeezed past the large-overlap limit), run whole.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "apps/output_folder.h"
#include "apps/output_h5.h"
#include "apps/resume.h"
#include "apps/run_checkpoint.h"
#include "apps/run_stages.h"
#include "apps/runner.h"
#include "tests/apps/child_process.h"
#include "tests/apps/cli_run.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using agridem_test::readText;
using agridem_test::writeFile;
const std::string kCli = AGRIDEM_CLI;
const std::string kSource = AGRIDEM_SOURCE_DIR;
const std::string kCharpy = kSource + "/scenarios/charpy_cutting.yaml";
const std::string kName = "charpy_cutting";
// The whole cut (10 ms: the blade through the stalk, about 240 bonds broken) at a time step of
// 1 us (10 000 steps, about 1.5 s of stepping: long enough to be stopped in the middle), a row
// every 10 us and a frame every 0.2 ms. Two threads: the resumes must give the same bits with
// any count.
const std::vector<std::string> kCase = {"--threads", "2", "-q", "--set", "solver.time_step=1 us", "--set",
                                        "output.interval=0.2 ms"};

std::vector<std::string> runArgs(const std::string& scenario, const fs::path& out, std::vector<std::string> more = {}) {
  std::vector<std::string> args{"run", scenario, "-o", out.string()};
  args.insert(args.end(), kCase.begin(), kCase.end());
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

std::string quoted(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) s += " '" + a + "'";
  return s;
}

agridem_test::CliResult agridem(const std::vector<std::string>& args) {
  return agridem_test::runProgram(kCli, quoted(args));
}

// ---- the comparison ----

// Every dataset under `group`, by path.
void collectDatasets(const H5::Group& group, const std::string& path, std::vector<std::string>& out) {
  for (hsize_t i = 0; i < group.getNumObjs(); ++i) {
    const std::string name = group.getObjnameByIdx(i);
    const std::string child = path + "/" + name;
    if (group.getObjTypeByIdx(i) == H5G_GROUP) collectDatasets(group.openGroup(name), child, out);
    else out.push_back(child);
  }
}

// A dataset's values as bytes (variable-length strings as their characters), its shape first.
std::string datasetBytes(const H5::H5File& file, const std::string& name) {
  H5::DataSet ds = file.openDataSet(name);
  H5::DataSpace space = ds.getSpace();
  std::vector<hsize_t> dims(static_cast<size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(dims.data());
  std::string out;
  for (hsize_t d : dims) out += std::to_string(d) + "x";
  out += "|";
  const size_t n = static_cast<size_t>(space.getSimpleExtentNpoints());
  H5::DataType type = ds.getDataType();
  if (type.getClass() == H5T_STRING && H5Tis_variable_str(type.getId()) > 0) {
    std::vector<char*> strings(n, nullptr);
    if (n > 0) ds.read(strings.data(), type);
    for (char* s : strings) out += std::string(s ? s : "") + '\0';
    if (n > 0) H5::DataSet::vlenReclaim(strings.data(), type, space);
    return out;
  }
  std::vector<char> bytes(n * type.getSize());
  if (n > 0) ds.read(bytes.data(), type);
  return out + std::string(bytes.begin(), bytes.end());
}

// Every dataset of the two result files is the same, byte for byte; so are their statuses.
void expectSameResultFile(const fs::path& a, const fs::path& b) {
  H5::H5File fa(a.string(), H5F_ACC_RDONLY), fb(b.string(), H5F_ACC_RDONLY);
  std::vector<std::string> na, nb;
  collectDatasets(fa.openGroup("/"), "", na);
  collectDatasets(fb.openGroup("/"), "", nb);
  ASSERT_EQ(na, nb);
  ASSERT_GE(na.size(), 30u);
  size_t differing = 0;
  for (const std::string& name : na) {
    const bool same = datasetBytes(fa, name) == datasetBytes(fb, name);
    EXPECT_TRUE(same) << name << " differs";
    differing += same ? 0 : 1;
  }
  EXPECT_EQ(differing, 0u);
  EXPECT_EQ(readResultAttribute(a.string(), "status"), readResultAttribute(b.string(), "status"));
}

// summary.json without the wall time and the profile (the run's timing): one line per figure.
std::string summaryFigures(const fs::path& dir) {
  std::istringstream in(readText(dir / "summary.json"));
  std::string out;
  int profileDepth = 0;
  for (std::string line; std::getline(in, line);) {
    if (profileDepth == 0 && line.find("\"profile\"") != std::string::npos) profileDepth = 1;
    else if (profileDepth > 0) {
      for (char c : line) profileDepth += c == '{' ? 1 : c == '}' ? -1 : 0;
      continue;
    }
    if (profileDepth > 0 || line.find("\"wall_time_s\"") != std::string::npos) continue;
    out += line + "\n";
  }
  return out;
}

// The output folders of the same run, stopped and resumed (b) and not (a), are the same.
void expectSameRun(const fs::path& a, const fs::path& b) {
  expectSameResultFile(a / (kName + ".h5"), b / (kName + ".h5"));
  const std::string csv = readText(a / (kName + "_curve.csv"));
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 50);
  EXPECT_EQ(csv, readText(b / (kName + "_curve.csv")));
  const std::string figures = summaryFigures(a);
  EXPECT_NE(figures.find("\"bonds_broken\""), std::string::npos) << figures;
  EXPECT_EQ(figures, summaryFigures(b));
  EXPECT_EQ(readText(a / (kName + ".xdmf")), readText(b / (kName + ".xdmf")));
  EXPECT_FALSE(fs::exists(b / kCheckpointFileName)) << "a completed run keeps no checkpoint";
}

// The uninterrupted run, once for every test of this process.
class Resume : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);
    H5::Exception::dontPrint();
    s_scratch = new agridem_test::ScratchDir("agridem_resume");
    const agridem_test::CliResult r = agridem(runArgs(kCharpy, reference()));
    ASSERT_EQ(r.exitCode, kExitOk) << r.output;
    // The case is one that tests something: bonds break, the blade loses energy.
    const std::vector<double> broken = readResultSeries((reference() / (kName + ".h5")).string(), "/series/bonds_broken");
    ASSERT_FALSE(broken.empty());
    ASSERT_GT(broken.back(), 0.0) << "no bond broke: the case misses the cut";
  }
  static void TearDownTestSuite() {
    delete s_scratch;
    s_scratch = nullptr;
  }
  static fs::path reference() { return s_scratch->path() / "uninterrupted"; }
  static fs::path dir(const std::string& name) { return s_scratch->path() / name; }
  static agridem_test::ScratchDir* s_scratch;
};
agridem_test::ScratchDir* Resume::s_scratch = nullptr;

TEST_F(Resume, StoppedAtStepsAndResumedTwiceEndsBitIdentical) {
  const fs::path b = dir("steps");
  agridem_test::CliResult r = agridem(runArgs(kCharpy, b, {"--steps", "700"}));
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  ASSERT_TRUE(fs::exists(b / kCheckpointFileName)) << r.output;
  EXPECT_EQ(readResultAttribute((b / (kName + ".h5")).string(), "status"), "completed (step limit)");
  // On with another thread count and a step limit of its own, then to the end.
  r = agridem({"resume", b.string(), "--steps", "900", "--threads", "1", "-q"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  EXPECT_NE(r.output.find("resumed from " + (b / kCheckpointFileName).string()), std::string::npos) << r.output;
  // The profile is of this leg's steps (summary `steps` counts the run's, 1600).
  {
    const std::string json = readText(b / "summary.json");
    EXPECT_EQ(agridem_test::summaryNumber(json, "steps"), 1600.0) << json;
    EXPECT_EQ(agridem_test::summaryNumber(json, "dem_steps"), 900.0) << json;
  }
  // The last leg on the run's thread count again (summary.json's `threads` says the last one's).
  r = agridem({"resume", b.string(), "--threads", "2", "-q"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  expectSameRun(reference(), b);
}

TEST_F(Resume, InterruptedByCtrlCAndResumedEndsBitIdentical) {
  const fs::path b = dir("sigint");
  const pid_t pid = agridem_test::startChild(kCli, runArgs(kCharpy, b), dir("sigint.log"));
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(agridem_test::waitForFile(b / (kName + ".h5")));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  ASSERT_EQ(agridem_test::waitForChild(pid), kExitInterrupted) << readText(dir("sigint.log"));
  ASSERT_TRUE(fs::exists(b / kCheckpointFileName));
  const agridem_test::CliResult r = agridem({"resume", b.string(), "-q"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  expectSameRun(reference(), b);
}

TEST_F(Resume, KilledWithSigkillAndResumedEndsBitIdentical) {
  const fs::path b = dir("sigkill");
  // Checkpoints every 0.05 s of wall time; killed 0.02 s after the first, after rows and
  // frames that the resume drops and writes again. (The whole cut takes about 0.3 s of a
  // quiet core: a later kill would find the run ended.)
  const pid_t pid = agridem_test::startChild(kCli, runArgs(kCharpy, b, {"--checkpoint-interval", "0.05 s"}),
                                             dir("sigkill.log"));
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(agridem_test::waitForFile(b / kCheckpointFileName));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(pid, SIGKILL);
  ASSERT_EQ(agridem_test::waitForChild(pid), -1) << "the run ended before it was killed: " << readText(dir("sigkill.log"));
  EXPECT_EQ(readResultAttribute((b / (kName + ".h5")).string(), "status"), "running");
  const agridem_test::CliResult r = agridem({"resume", b.string(), "-q"});
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  EXPECT_NE(r.output.find("took over the lock"), std::string::npos) << r.output;
  expectSameRun(reference(), b);
}

TEST_F(Resume, AFolderWithoutACheckpointOrOfACompletedRunHasNothingToResume) {
  fs::create_directories(dir("empty"));
  agridem_test::CliResult r = agridem({"resume", dir("empty").string()});
  EXPECT_EQ(r.exitCode, kExitInvalidInput) << r.output;
  EXPECT_NE(r.output.find((dir("empty") / kCheckpointFileName).string() + ": no checkpoint"), std::string::npos)
      << r.output;
  r = agridem({"resume", reference().string()});
  EXPECT_EQ(r.exitCode, kExitInvalidInput) << r.output;
  EXPECT_NE(r.output.find(reference().string() + ": the run completed (status \"completed\""), std::string::npos)
      << r.output;
  r = agridem({"resume", dir("missing").string()});
  EXPECT_EQ(r.exitCode, kExitInvalidInput) << r.output;
  EXPECT_NE(r.output.find("no such folder"), std::string::npos) << r.output;
}

TEST_F(Resume, AChangedScenarioIsRefusedNamingTheFile) {
  // The case's file in a scratch folder, including the study's scenario.
  const fs::path scenario = dir("changed.yaml");
  writeFile(scenario, "name: " + kName + "\ninclude: " + kCharpy + "\n");
  const fs::path b = dir("changed");
  agridem_test::CliResult r = agridem(runArgs(scenario.string(), b, {"--steps", "50"}));
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  writeFile(scenario, "name: " + kName + "\ninclude: " + kCharpy + "\n# a comment changes the file\n");
  r = agridem({"resume", b.string()});
  EXPECT_EQ(r.exitCode, kExitInvalidInput) << r.output;
  EXPECT_NE(r.output.find((b / kCheckpointFileName).string() + ": " + scenario.string() + ": changed since the checkpoint"),
            std::string::npos)
      << r.output;
  EXPECT_TRUE(fs::exists(b / "summary.json")) << "a refused resume leaves the folder as it was";
}

TEST_F(Resume, AChangedMeshIsRefusedNamingTheFile) {
  // The gripper's mesh a copy in the scratch folder; its 80-byte STL header (a comment, which
  // the import ignores) is changed after the run.
  const fs::path mesh = dir("gripper.stl");
  fs::copy_file(kSource + "/meshes/cutting_gripper.stl", mesh);
  const fs::path scenario = dir("own_mesh.yaml");
  writeFile(scenario, "name: " + kName + "\ninclude: " + kCharpy + "\nparts:\n  gripper: {mesh: " + mesh.string() + "}\n");
  const fs::path b = dir("own_mesh");
  agridem_test::CliResult r = agridem(runArgs(scenario.string(), b, {"--steps", "50"}));
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  {
    std::fstream f(mesh, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(0);
    f.put('#');
  }
  r = agridem({"resume", b.string()});
  EXPECT_EQ(r.exitCode, kExitInvalidInput) << r.output;
  EXPECT_NE(r.output.find((b / kCheckpointFileName).string() + ": " + mesh.string() + ": changed since the checkpoint"),
            std::string::npos)
      << r.output;
}

TEST_F(Resume, ACorruptedCheckpointIsRefusedByItsChecksum) {
  const fs::path b = dir("corrupted");
  agridem_test::CliResult r = agridem(runArgs(kCharpy, b, {"--steps", "50"}));
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  const fs::path checkpoint = b / kCheckpointFileName;
  haddr_t offset = 0;
  hsize_t size = 0;
  {
    H5::H5File file(checkpoint.string(), H5F_ACC_RDONLY);
    H5::DataSet ds = file.openDataSet("/simulation");
    offset = ds.getOffset();
    size = ds.getStorageSize();
  }
  ASSERT_GT(size, 1000u);
  {
    std::fstream f(checkpoint, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(offset + size / 2));
    char c = 0;
    f.get(c);
    f.seekp(static_cast<std::streamoff>(offset + size / 2));
    f.put(static_cast<char>(c ^ 0x10));
  }
  r = agridem({"resume", b.string()});
  EXPECT_EQ(r.exitCode, kExitInvalidInput) << r.output;
  EXPECT_NE(r.output.find(checkpoint.string() + ": /simulation: checksum"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the checkpoint is corrupted"), std::string::npos) << r.output;
}

TEST_F(Resume, ASecondResumeOfTheSameFolderFailsAtOnce) {
  const fs::path b = dir("twice");
  agridem_test::CliResult r = agridem(runArgs(kCharpy, b, {"--steps", "50"}));
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  const pid_t pid = agridem_test::startChild(kCli, {"resume", b.string()}, dir("twice.log"));
  ASSERT_GT(pid, 0);
  // Until the first resume holds the folder (it says so when it goes on).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (readText(dir("twice.log")).find("resumed from") == std::string::npos && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  r = agridem({"resume", b.string()});
  kill(pid, SIGINT);
  const int first = agridem_test::waitForChild(pid);
  EXPECT_EQ(r.exitCode, kExitOutput) << r.output;
  EXPECT_NE(r.output.find("another agridem run (pid " + std::to_string(pid) + ") is writing into this folder"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(first, kExitInterrupted) << readText(dir("twice.log"));
}

TEST(ResumeOptions, CheckpointsByDefaultEveryFiveMinutesOnlyForRunsEstimatedLonger) {
  const ScenarioDef def;
  RunOptions options;
  std::ostringstream log;
  RunState run(def, options, log);
  planCheckpoints(run, 301.0);
  EXPECT_TRUE(run.checkpoints.enabled);
  EXPECT_EQ(run.checkpoints.interval, kDefaultCheckpointInterval);
  EXPECT_EQ(kDefaultCheckpointInterval, 300.0);
  // Shorter, or no estimate: only where the run stops with something left to do.
  for (const std::optional<double> estimate : {std::optional<double>(299.0), std::optional<double>()}) {
    planCheckpoints(run, estimate);
    EXPECT_TRUE(run.checkpoints.enabled);
    EXPECT_EQ(run.checkpoints.interval, 0.0);
  }
  // Asked for: that interval whatever the estimate; 0: none at all.
  options.checkpointInterval = 30.0;
  planCheckpoints(run, 10.0);
  EXPECT_TRUE(run.checkpoints.enabled);
  EXPECT_EQ(run.checkpoints.interval, 30.0);
  options.checkpointInterval = 0.0;
  planCheckpoints(run, 1000.0);
  EXPECT_FALSE(run.checkpoints.enabled);
}

TEST(ResumeOptions, TheCheckpointIntervalTakesAWallTimeOrOff) {
  std::string error;
  EXPECT_EQ(parseCheckpointInterval("30 s", error), 30.0);
  EXPECT_EQ(parseCheckpointInterval("5 min", error), 300.0);
  EXPECT_EQ(parseCheckpointInterval("0", error), 0.0);
  EXPECT_EQ(parseCheckpointInterval("off", error), 0.0);
  EXPECT_FALSE(parseCheckpointInterval("5 m", error));
  EXPECT_NE(error.find("wrong dimension"), std::string::npos) << error;
  EXPECT_FALSE(parseCheckpointInterval("-1 s", error));
  EXPECT_NE(error.find(">= 0"), std::string::npos) << error;
  const agridem_test::CliResult r = agridem({"run", kCharpy, "--checkpoint-interval", "soon"});
  EXPECT_EQ(r.exitCode, kExitUsage) << r.output;
  EXPECT_NE(r.output.find("agridem run: --checkpoint-interval \"soon\": "), std::string::npos) << r.output;
}

}  // namespace
}  // namespace app
