// SIGTERM and SIGINT honoured within a second in the set-up and in the step loop, and the
// progress lines a pipe gets (docs/cli.md, "Stopping a run" and "Progress"): the agridem program
// run as a child, its stderr captured.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "apps/output_h5.h"
#include "apps/output_folder.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "tests/apps/child_process.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using agridem_test::readText;
using agridem_test::writeFile;
using Clock = std::chrono::steady_clock;
const std::string kCli = AGRIDEM_CLI;
const std::string kSource = AGRIDEM_SOURCE_DIR;
const std::string kSettle = kSource + "/scenarios/demo_settle.yaml";

std::string summaryStatus(const fs::path& dir) {
  const std::string json = readText(dir / "summary.json");
  const std::string key = "\"status\": \"";
  const size_t p = json.find(key);
  if (p == std::string::npos) return {};
  return json.substr(p + key.size(), json.find('"', p + key.size()) - p - key.size());
}

// `agridem run ARGS...` as a child; stdout to /dev/null, stderr into `log` (tests/apps/child_process.h).
pid_t startRun(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all{"run"};
  all.insert(all.end(), args.begin(), args.end());
  return agridem_test::startChild(kCli, all, log);
}

bool waitFor(const fs::path& path) { return agridem_test::waitForFile(path, 30.0); }

// Whether process `pid` has a handler for `signal` (Linux: the SigCgt mask of /proc/PID/status).
bool catches(pid_t pid, int signal) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("SigCgt:", 0) == 0) return ((std::stoull(line.substr(7), nullptr, 16) >> (signal - 1)) & 1u) != 0;
  return false;
}

// Waits (at most 30 s) until `pid` handles `signal`: the program has started and installed its
// handlers, however slowly it loads its libraries.
bool waitUntilCatching(pid_t pid, int signal) {
  const auto deadline = Clock::now() + std::chrono::seconds(30);
  while (!catches(pid, signal) && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  return catches(pid, signal);
}

// Sends `signal` and waits for the child: its exit code (-1 if it died of a signal) and the
// seconds it took to end after the signal.
std::pair<int, double> stopAndWait(pid_t pid, int signal) {
  const auto sent = Clock::now();
  kill(pid, signal);
  int status = 0;
  waitpid(pid, &status, 0);
  const double seconds = std::chrono::duration<double>(Clock::now() - sent).count();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, seconds};
}

// Every "meshes/" of a scenario's text made absolute (the copy lives in a scratch folder).
void absoluteMeshes(std::string& text) {
  const std::string absolute = kSource + "/scenarios/meshes/";
  for (size_t at = text.find("meshes/"); at != std::string::npos; at = text.find("meshes/", at + absolute.size()))
    text.replace(at, 7, absolute);
}

// The settling demo with a row and a frame at every step (output intervals equal to the time
// step, which the set-up accepts): the heaviest output loop a scenario can ask for.
std::string frameEveryStep(const fs::path& dir) {
  std::string text = readText(kSettle);
  const size_t p = text.find("time_step: auto");
  text.replace(p, 15, "time_step: 5 us");
  const size_t q = text.find("interval: 20 ms");
  text.replace(q, 15, "interval: 5 us\n  series_interval: 5 us");
  absoluteMeshes(text);
  const fs::path file = dir / "every_step.yaml";
  writeFile(file, text);
  return file.string();
}

TEST(Stop, SigtermInTheStepLoopEndsTheRunWithinASecondInterrupted) {
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);
  const agridem_test::ScratchDir scratch("agridem_stop_loop");
  const fs::path out = scratch.path() / "out";
  const std::string scenario = frameEveryStep(scratch.path());
  const pid_t pid = startRun({scenario, "-o", out.string(), "--duration", "1000"}, scratch.path() / "log.txt");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(waitFor(out / "demo_settle.h5"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // well into the loop
  const auto [code, seconds] = stopAndWait(pid, SIGTERM);
  const std::string log = readText(scratch.path() / "log.txt");
  EXPECT_EQ(code, kExitInterrupted) << log;
  EXPECT_LT(seconds, 1.0) << log;
  EXPECT_EQ(summaryStatus(out), "interrupted");
  EXPECT_EQ(readResultAttribute((out / "demo_settle.h5").string(), "status"), "interrupted");
  // A frame at every step, the last one where it stopped.
  EXPECT_GE(readResultSeries((out / "demo_settle.h5").string(), "/frames/time").size(), 3u);
  EXPECT_NE(log.find("| interrupted\n"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out / kLockFileName));
}

TEST(Stop, SigtermInTheSetUpEndsAtOnceAndWritesNothing) {
  const agridem_test::ScratchDir scratch("agridem_stop_setup");
  const fs::path out = scratch.path() / "out";
  // 125 000 particles: reading, building and the time-step estimate take seconds.
  std::string text = readText(kSettle);
  text.replace(text.find("count: [6, 6, 8]"), 16, "count: [50, 50, 50]");
  absoluteMeshes(text);
  writeFile(scratch.path() / "big.yaml", text);
  const pid_t pid = startRun({(scratch.path() / "big.yaml").string(), "-o", out.string()}, scratch.path() / "log.txt");
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(waitUntilCatching(pid, SIGTERM));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // into reading and building
  ASSERT_FALSE(fs::exists(out)) << "the set-up ended before the signal: make the specimen larger";
  const auto [code, seconds] = stopAndWait(pid, SIGTERM);
  const std::string log = readText(scratch.path() / "log.txt");
  EXPECT_EQ(code, kExitInterrupted) << log;
  EXPECT_LT(seconds, 1.0) << log;
  EXPECT_NE(log.find("interrupted during set-up; nothing was written"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Stop, AStopRequestedDuringTheSetUpOfAnInProcessRunWritesNothing) {
  const agridem_test::ScratchDir scratch("agridem_stop_inprocess");
  std::atomic<bool> stop{true};
  RunOptions opt;
  opt.outputDir = (scratch.path() / "out").string();
  opt.stopRequested = &stop;
  opt.quiet = true;
  std::ostringstream log;
  opt.log = &log;
  const RunReport r = runScenario(loadScenario(kSettle), opt);
  EXPECT_EQ(r.exitCode, kExitInterrupted);
  EXPECT_EQ(r.message, "interrupted during set-up; nothing was written");
  EXPECT_FALSE(fs::exists(scratch.path() / "out"));
}

TEST(Progress, APipeGetsAStartAndAnEndLineForTheShortestRun) {
  const agridem_test::ScratchDir scratch("agridem_progress_pipe");
  const fs::path out = scratch.path() / "out";
  const pid_t pid = startRun({kSettle, "-o", out.string(), "--steps", "20"}, scratch.path() / "log.txt");
  ASSERT_GT(pid, 0);
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string log = readText(scratch.path() / "log.txt");
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == kExitOk) << log;
  // The expected end is the step limit's: 20 steps of the run's time step.
  const size_t start = log.find("t = 0.0000 / ");
  ASSERT_NE(start, std::string::npos) << log;
  EXPECT_NE(log.find(" s | 0 % | -- steps/s | left --:--:-- | bonds broken 0\n", start), std::string::npos) << log;
  const size_t end = log.find(" s | 100 % | ", start);
  ASSERT_NE(end, std::string::npos) << log;
  EXPECT_NE(log.find("| bonds broken 0 | completed (step limit)\n", end), std::string::npos) << log;
  EXPECT_EQ(log.find('\r'), std::string::npos) << log;
}

}  // namespace
}  // namespace app
