// Output folders that never lose or mix a result, a status that is the truth, every number
// watched (docs/output.md, "The output folder" and "The status"): the agridem program run as a
// child on tiny runs, and the watchers on hand-made states.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

#include "tests/apps/scratch_dir.h"
#include "apps/output_files.h"
#include "apps/output_folder.h"
#include "apps/output_h5.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "apps/state_watch.h"
#include "dem/dem.h"
#include "dem/world_state.h"
#include "machine/machine.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using agridem_test::readText;
using agridem_test::writeFile;
const std::string kCli = AGRIDEM_CLI;
const std::string kSource = AGRIDEM_SOURCE_DIR;
const std::string kSettle = kSource + "/scenarios/demo_settle.yaml";

struct Result {
  int exitCode = -1;
  std::string output;  // stdout and stderr
};

// Runs `agridem ARGS` in the folder `cwd` through the shell, output captured.
Result runCli(const std::string& args, const fs::path& cwd = fs::current_path()) {
  Result r;
  const std::string command = "cd '" + cwd.string() + "' && " + kCli + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

using ScratchDir = agridem_test::ScratchDir;

// The "status" value of a summary.json.
std::string summaryStatus(const fs::path& dir) {
  const std::string json = readText(dir / "summary.json");
  const std::string key = "\"status\": \"";
  const size_t p = json.find(key);
  if (p == std::string::npos) return {};
  return json.substr(p + key.size(), json.find('"', p + key.size()) - p - key.size());
}

// Names in `dir` ending in .tmp, and the lock file: what no exit may leave behind.
std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 4 && n.substr(n.size() - 4) == ".tmp") out.push_back(n);
    if (n == kLockFileName) out.push_back(n);
  }
  return out;
}

// Starts `agridem run SCENARIO -o OUT ARGS...` as a child, output to /dev/null.
pid_t startRun(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  const int devnull = ::open("/dev/null", O_WRONLY);
  if (devnull >= 0) {
    dup2(devnull, 1);
    dup2(devnull, 2);
  }
  std::vector<char*> argv{const_cast<char*>(kCli.c_str()), const_cast<char*>("run")};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(kCli.c_str(), argv.data());
  _exit(127);
}

// Waits until `path` exists (at most 30 s).
bool waitFor(const fs::path& path) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!fs::exists(path) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return fs::exists(path);
}

int exitCodeOf(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(OutputFolder, WithoutOutputEachRunGetsAFolderOfItsOwn) {
  const ScratchDir scratch("agridem_rel_default");
  for (int i = 0; i < 3; ++i) {
    const Result r = runCli("run " + kSettle + " --steps 5 -q", scratch.path());
    ASSERT_EQ(r.exitCode, kExitOk) << r.output;
    const std::string dir = i == 0 ? "results/demo_settle" : "results/demo_settle-" + std::to_string(i + 1);
    // Printed at the start (before the run's last line) and at the end.
    const size_t first = r.output.find("output: " + dir + "\n");
    ASSERT_NE(first, std::string::npos) << r.output;
    EXPECT_NE(r.output.find("output: " + dir + "\n", first + 1), std::string::npos) << r.output;
    EXPECT_EQ(summaryStatus(scratch.path() / dir), "completed (step limit)");
  }
  EXPECT_TRUE(leftovers(scratch.path() / "results/demo_settle").empty());
}

TEST(OutputFolder, AResultIsRefusedWithoutOverwriteAndReplacedWholeWithIt) {
  const ScratchDir scratch("agridem_rel_overwrite");
  const fs::path out = scratch.path() / "out";
  ASSERT_EQ(runCli("run " + kSettle + " --steps 5 -q -o " + out.string()).exitCode, kExitOk);
  const std::string firstSummary = readText(out / "summary.json");
  // Again into the same folder: refused, the folder named, nothing of the first touched.
  const Result again = runCli("run " + kSettle + " --steps 7 -q -o " + out.string());
  EXPECT_EQ(again.exitCode, kExitOutput) << again.output;
  // (checkpoint.h5 first: the run stopped at --steps keeps the state to resume it from.)
  EXPECT_NE(again.output.find(out.string() + ": the output folder holds a result (checkpoint.h5, demo_settle.h5"),
            std::string::npos)
      << again.output;
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  EXPECT_EQ(readText(out / "summary.json"), firstSummary);
  // Another scenario's files count too; with --overwrite they go and the new result is whole.
  writeFile(out / "other.h5", "not a result of this run");
  writeFile(out / "other.xdmf", "<Xdmf/>");
  const Result replaced = runCli("run " + kSettle + " --steps 7 -q --overwrite -o " + out.string());
  ASSERT_EQ(replaced.exitCode, kExitOk) << replaced.output;
  EXPECT_FALSE(fs::exists(out / "other.h5"));
  EXPECT_FALSE(fs::exists(out / "other.xdmf"));
  EXPECT_NE(readText(out / "summary.json").find("\"steps\": 7,"), std::string::npos);
  EXPECT_EQ(readResultSeries((out / "demo_settle.h5").string(), "/series/steps").back(), 7.0);
  EXPECT_TRUE(leftovers(out).empty());
  // --overwrite needs -o.
  EXPECT_EQ(runCli("run " + kSettle + " --overwrite").exitCode, kExitUsage);
}

TEST(OutputFolder, ASecondRunIntoAFolderInUseFailsAtOnceAndLeavesTheFirstAlone) {
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);
  const ScratchDir scratch("agridem_rel_lock");
  const fs::path out = scratch.path() / "out";
  const pid_t first = startRun({kSettle, "-o", out.string(), "--duration", "1000", "--flush-interval", "0.1", "-q"});
  ASSERT_GT(first, 0);
  ASSERT_TRUE(waitFor(out / "demo_settle.h5"));
  // Even with --overwrite the lock refuses it.
  const auto start = std::chrono::steady_clock::now();
  const Result second = runCli("run " + kSettle + " --steps 5 -q --overwrite -o " + out.string());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(second.exitCode, kExitOutput) << second.output;
  EXPECT_NE(second.output.find(out.string() + ": another agridem run (pid " + std::to_string(first) + ")"),
            std::string::npos)
      << second.output;
  EXPECT_LT(seconds, 10.0);
  // The first goes on and ends as it should, its file whole.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(first, SIGINT);
  EXPECT_EQ(exitCodeOf(first), kExitInterrupted);
  EXPECT_EQ(readResultAttribute((out / "demo_settle.h5").string(), "status"), "interrupted");
  EXPECT_EQ(summaryStatus(out), "interrupted");
  EXPECT_GE(readResultSeries((out / "demo_settle.h5").string(), "/series/time").size(), 2u);
  EXPECT_TRUE(leftovers(out).empty());
}

TEST(OutputFolder, AStaleLockIsTakenOverWithAMessage) {
  const ScratchDir scratch("agridem_rel_stale");
  const fs::path out = scratch.path() / "out";
  fs::create_directories(out);
  writeFile(out / kLockFileName, "999999999\n");  // a pid no process has; no flock held
  const Result r = runCli("run " + kSettle + " --steps 5 -q -o " + out.string());
  EXPECT_EQ(r.exitCode, kExitOk) << r.output;
  EXPECT_NE(r.output.find("took over the lock of an agridem run that is gone (pid 999999999)"), std::string::npos)
      << r.output;
  EXPECT_TRUE(leftovers(out).empty());
}

TEST(OutputFolder, TheLockIsExclusiveInOneProcessToo) {
  const ScratchDir scratch("agridem_rel_lock_unit");
  {
    const FolderLock lock(scratch.path().string());
    EXPECT_TRUE(fs::exists(scratch.path() / kLockFileName));
    EXPECT_THROW(FolderLock second(scratch.path().string()), OutputError);
  }
  EXPECT_FALSE(fs::exists(scratch.path() / kLockFileName));
  EXPECT_TRUE(isResultFileName("summary.json"));
  EXPECT_TRUE(isResultFileName("x.h5.tmp"));
  EXPECT_TRUE(isResultFileName("cut_curve.csv"));
  EXPECT_FALSE(isResultFileName("notes.txt"));
  EXPECT_FALSE(isResultFileName(kLockFileName));
}

TEST(OutputFolder, ASecondCtrlCLeavesNoTemporaryFile) {
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);
  const ScratchDir scratch("agridem_rel_ctrlc2");
  const fs::path out = scratch.path() / "out";
  const pid_t pid = startRun({kSettle, "-o", out.string(), "--duration", "1000", "-q"});
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(waitFor(out / "demo_settle.h5"));
  kill(pid, SIGINT);
  kill(pid, SIGINT);
  EXPECT_EQ(exitCodeOf(pid), kExitInterrupted);
  EXPECT_TRUE(leftovers(out).empty());
  // Whatever the second Ctrl-C stopped, the file opens.
  EXPECT_NO_THROW(readResultAttribute((out / "demo_settle.h5").string(), "status"));
}

// `threads`: 1 writes the file on the step loop's thread, 2 on the writer's own thread
// (apps/output_h5.h, writeInBackground), whose error reaches the run at its next call.
void expectAWriteErrorGivesTheSystemsReason(const char* threads) {
  const ScratchDir scratch(std::string("agridem_rel_full_") + threads);
  const fs::path out = scratch.path() / "out";
  // The settling demo with a frame (about 40 kB) every 0.1 ms. Files may grow to 512 kB (the
  // result file reaches that after some 12 frames); a write past it fails with EFBIG, as a
  // full disk fails with ENOSPC.
  const std::string scenario = (scratch.path() / "demo_settle.yaml").string();
  {
    std::string text = readText(kSettle);
    const size_t p = text.find("interval: 20 ms");
    ASSERT_NE(p, std::string::npos);
    text.replace(p, 15, "interval: 0.1 ms");
    // Every "meshes/" made absolute (a plain replace: std::regex trips GCC 12's
    // maybe-uninitialized warning in the sanitizer build).
    const std::string absolute = kSource + "/scenarios/meshes/";
    for (size_t at = text.find("meshes/"); at != std::string::npos; at = text.find("meshes/", at + absolute.size()))
      text.replace(at, 7, absolute);
    writeFile(scenario, text);
  }
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    const std::string log = (scratch.path() / "log.txt").string();
    const int logFd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (devnull >= 0) dup2(devnull, 1);
    if (logFd >= 0) dup2(logFd, 2);
    signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{1 << 19, 1 << 19};
    setrlimit(RLIMIT_FSIZE, &limit);
    execl(kCli.c_str(), kCli.c_str(), "run", scenario.c_str(), "-o", out.c_str(), "-q", "--threads", threads,
          static_cast<char*>(nullptr));
    _exit(127);
  }
  EXPECT_EQ(exitCodeOf(pid), kExitOutput);
  const std::string log = readText(scratch.path() / "log.txt");
  EXPECT_NE(log.find("File too large"), std::string::npos) << log;
  const std::string status = summaryStatus(out);
  EXPECT_EQ(status.rfind("failed: ", 0), 0u) << status;
  EXPECT_NE(status.find("File too large"), std::string::npos) << status;
  EXPECT_TRUE(leftovers(out).empty());
}

TEST(Status, AWriteErrorGivesTheSystemsReasonAndTheSummarySaysFailed) { expectAWriteErrorGivesTheSystemsReason("1"); }

TEST(Status, AWriteErrorOfTheWritersThreadGivesTheSystemsReason) { expectAWriteErrorGivesTheSystemsReason("2"); }

TEST(Status, AnIndexThatCannotBeWrittenMakesTheRunFailed) {
  const ScratchDir scratch("agridem_rel_xdmf");
  const fs::path out = scratch.path() / "out";
  // A folder where the XDMF file goes: its rename fails (EISDIR).
  fs::create_directories(out / "demo_settle.xdmf");
  const Result r = runCli("run " + kSettle + " --steps 5 -q -o " + out.string());
  EXPECT_EQ(r.exitCode, kExitOutput) << r.output;
  EXPECT_NE(r.output.find("Is a directory"), std::string::npos) << r.output;
  const std::string status = summaryStatus(out);
  EXPECT_EQ(status.rfind("failed: ", 0), 0u) << status;
  EXPECT_NE(status.find("demo_settle.xdmf"), std::string::npos) << status;
  EXPECT_EQ(readResultAttribute((out / "demo_settle.h5").string(), "status"), status);
  EXPECT_TRUE(leftovers(out).empty());
}

TEST(Status, ErrorMessagesOfTheSmallFilesNameTheSystemsReason) {
  try {
    writeSummaryJson("/nonexistent-folder-of-agridem/summary.json", {});
    FAIL() << "expected OutputError";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder-of-agridem/summary.json: cannot create the file: No such file or directory"),
              std::string::npos)
        << e.what();
  }
}

// A hinged arm loaded from a valid file, then given in the definition a state the reader
// refuses (docs/scenarios.md: a pivot within 100 specimen sizes of its part, an angular speed
// within 1e5 rad/s), so that the run's own watch is what stops it: in-process, as the CLI runs.
RunReport runFlungArm(const fs::path& dir, const dem::Vec3& position, double angularVelocity, std::string& log) {
  writeFile(dir / "fling.yaml", R"(
materials:
  grain: {density: 1200 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}
  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}
templates:
  ball: {type: sphere, radius: 2.5 mm, material: grain}
specimen:
  type: particles
  particles:
    - {template: ball, position: [0, 0, 0.02]}
parts:
  arm:
    mesh: )" + kSource + R"(/meshes/charpy_blade.stl
    unit: mm
    material: steel
    motion: dynamic
    density: 7850 kg/m^3
    position: [0, 0, 0.815]
    hinge:
      pivot: [0, 0, 0.815]
      axis: [0, -1, 0]
      initial_angular_velocity: 1
solver: {time_step: auto, duration: 10 ms}
)");
  ScenarioDef def = loadScenario((dir / "fling.yaml").string());
  def.parts.at(0).position = position;
  def.parts.at(0).initialAngularVelocity = angularVelocity;
  RunOptions opt;
  opt.outputDir = (dir / "out").string();
  opt.quiet = true;
  std::ostringstream out;
  opt.log = &out;
  const RunReport r = runScenario(def, opt);
  log = out.str() + r.message;
  return r;
}

// A dynamic part far from its hinge: swinging at 1e300 rad/s its centre moves at 1e310 m/s.
TEST(Watch, ANonFiniteBodyStopsTheRunFailedWithWhatAndWhen) {
  const ScratchDir scratch("agridem_rel_nonfinite");
  const fs::path& dir = scratch.path();
  std::string log;
  const RunReport r = runFlungArm(dir, dem::Vec3(1e10, 0, 0.815), 1e300, log);
  EXPECT_EQ(r.exitCode, kExitNumerical) << log;
  EXPECT_NE(log.find("non-finite state of body 'arm': velocity = "), std::string::npos) << log;
  const std::string status = summaryStatus(dir / "out");
  EXPECT_EQ(status.rfind("failed: non-finite state at t = 0 s (step 0): body 'arm': velocity", 0), 0u) << status;
  EXPECT_EQ(readResultAttribute((dir / "out/fling.h5").string(), "status"), status);
}

// The hinge's start velocity so large that the arm's kinetic energy overflows: the ledger.
TEST(Watch, ANonFiniteLedgerTermStopsTheRun) {
  const ScratchDir scratch("agridem_rel_ledger");
  const fs::path& dir = scratch.path();
  std::string log;
  const RunReport r = runFlungArm(dir, dem::Vec3(0, 0, 0.815), 1e200, log);
  EXPECT_EQ(r.exitCode, kExitNumerical) << log;
  const std::string status = summaryStatus(dir / "out");
  EXPECT_EQ(status, "failed: non-finite state at t = 0 s (step 0): energy ledger: body_kinetic = inf J") << status;
}

TEST(Watch, WallsBondsAndLedgerTermsAreNamed) {
  // Two bonded spheres (dem) and a plane.
  dem::WorldDef def;
  const double r = 5e-3;
  def.materials.push_back(dem::MaterialDef{"sphere", 1000.0, 1e9, 0.3});
  def.interactions.push_back(dem::InteractionDef{0, 0, 0.5, 0.3, 0.0});
  def.templates.push_back(dem::TemplateDef{"sphere", {dem::SphereDef{dem::Vec3::Zero(), r}}, 0});
  for (const dem::Vec3& p : {dem::Vec3(0, 0, 0), dem::Vec3(2 * r, 0, 0)})
    def.particles.push_back(dem::ParticleDef{0, p, dem::Quat::Identity(), dem::Vec3::Zero(), dem::Vec3::Zero()});
  dem::BondTypeDef bond;
  bond.name = "test";
  bond.youngsModulus = 1e9;
  bond.poissonRatio = 0.3;
  def.bondTypes.push_back(bond);
  def.bondTypeRules.push_back(dem::BondTypeRuleDef{0, 0, 0});
  def.bondTouchingSpheres = true;
  def.gravity.setZero();
  def.timeStep = 1e-6;
  dem::WallDef wall;
  wall.name = "floor";
  wall.isPlane = true;
  wall.initialPose.position = dem::Vec3(0, 0, -1);
  def.walls.push_back(wall);
  dem::World world(def);
  ASSERT_EQ(world.bondCount(), 1);
  world.step();
  EXPECT_EQ(findNonFiniteBond(world), "");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    // A NaN load on a particle that no bond made: the sums are not finite, but no bond is.
    dem::World loaded(def);
    loaded.setParticleLoad(0, dem::Vec3(nan, 0, 0), dem::Vec3::Zero());
    loaded.step();
    EXPECT_FALSE(loaded.forces()[0].allFinite());
    EXPECT_EQ(findNonFiniteBond(loaded), "");
  }
  {
    // A bond whose bending stiffness is NaN (in the table and in its block's constants, which
    // the kernels read): its loads, computed by the step, are NaN, and it is named.
    dem::World broken(def);
    dem::BondTable& bonds = broken.stateUnchecked().bonds;
    bonds.stiffness[0][4] = nan;
    bonds.blocks[0].field[dem::kBendStiffness][0] = nan;
    broken.step();
    EXPECT_EQ(findNonFiniteBond(broken).rfind("bond 0 (particles 0 and 1): force on A = ", 0), 0u)
        << findNonFiniteBond(broken);
  }
  // A wall placed at NaN.
  dem::Transform pose;
  pose.position = dem::Vec3(0, nan, 0);
  world.setWallState(dem::WallId{0}, pose, dem::Vec3::Zero(), dem::Vec3::Zero());
  const machine::Machine noBodies;
  EXPECT_EQ(findNonFiniteBodyOrWall(noBodies, world).rfind("wall 0: position = (0, nan, 0) m", 0), 0u)
      << findNonFiniteBodyOrWall(noBodies, world);
  // The ledger: the first bad term by name, then the residual.
  EXPECT_EQ(findNonFiniteLedger({"a", "b"}, {1.0, std::numeric_limits<double>::infinity()}, 0.0),
            "energy ledger: b = inf J");
  EXPECT_EQ(findNonFiniteLedger({"a"}, {1.0}, nan), "energy ledger: residual = nan J");
  EXPECT_EQ(findNonFiniteLedger({"a"}, {1.0}, 0.0), "");
}

}  // namespace
}  // namespace app
