// The agridem program: exit codes, messages on stderr, nothing written for invalid input,
// Ctrl-C keeps a readable result, numerical trouble stops with its code.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "tests/apps/scratch_dir.h"
#include "apps/output_h5.h"
#include "apps/runner.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const std::string kCli = AGRIDEM_CLI;
const std::string kSource = AGRIDEM_SOURCE_DIR;

struct Result {
  int exitCode = -1;
  std::string output;  // stdout and stderr
};

Result runCli(const std::string& args) {
  Result r;
  const std::string command = kCli + " " + args + " 2>&1";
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

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

TEST(Cli, UsageErrors) {
  EXPECT_EQ(runCli("").exitCode, kExitUsage);
  EXPECT_EQ(runCli("frobnicate").exitCode, kExitUsage);
  EXPECT_EQ(runCli("run").exitCode, kExitUsage);
  EXPECT_EQ(runCli("--help").exitCode, kExitOk);
  EXPECT_EQ(runCli("mesh x.stl --unit furlong").exitCode, kExitUsage);
}

TEST(Cli, InvalidScenarioWritesNothing) {
  const ScratchDir scratch("agridem_cli_invalid");
  const fs::path& dir = scratch.path();
  writeFile(dir / "bad.yaml", "materials:\n  a: {density: 1000 kg/m^3, shear_modulus: 1 MPa, poisson: 0.7}\n");
  const Result check = runCli("check " + (dir / "bad.yaml").string());
  EXPECT_EQ(check.exitCode, kExitInvalidInput);
  EXPECT_NE(check.output.find((dir / "bad.yaml").string() + ":2: materials.a.poisson = 0.7: must be in (-1, 0.5)"),
            std::string::npos)
      << check.output;
  EXPECT_NE(check.output.find(":1: specimen: missing required key"), std::string::npos) << check.output;
  const Result run = runCli("run " + (dir / "bad.yaml").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(run.exitCode, kExitInvalidInput);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(Cli, MeshReport) {
  const Result r = runCli("mesh " + kSource + "/meshes/press_jaw.stl --unit mm");
  EXPECT_EQ(r.exitCode, kExitOk) << r.output;
  EXPECT_NE(r.output.find("triangles:      12"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("size:           0.15 x 0.06 x 0.01 m"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("closed:         yes"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mass:           0.7065 kg"), std::string::npos) << r.output;  // 150x60x10 mm steel
  const Result missing = runCli("mesh /nonexistent/part.stl");
  EXPECT_EQ(missing.exitCode, kExitInvalidInput);
}

TEST(Cli, RunCheckInfo) {
  const ScratchDir scratch("agridem_cli_run");
  const fs::path& dir = scratch.path();
  const std::string scenario = kSource + "/scenarios/demo_settle.yaml";
  EXPECT_EQ(runCli("check " + scenario).exitCode, kExitOk);
  const Result run = runCli("run " + scenario + " --steps 50 --profile -o " + (dir / "out").string());
  ASSERT_EQ(run.exitCode, kExitOk) << run.output;
  // --profile: the table at the end; summary.json has the same stages either way.
  EXPECT_NE(run.output.find("profile: 50 DEM steps in "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("  DEM pair forces "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("  output: flushes "), std::string::npos) << run.output;
  {
    std::ifstream in(dir / "out/summary.json");
    std::stringstream text;
    text << in.rdbuf();
    const std::string json = text.str();
    EXPECT_NE(json.find("\"profile\": {"), std::string::npos) << json;
    EXPECT_NE(json.find("    \"dem_pair_forces_s\": "), std::string::npos) << json;
    EXPECT_NE(json.find("    \"output_flush_s\": "), std::string::npos) << json;
  }
  EXPECT_TRUE(fs::exists(dir / "out/demo_settle.h5"));
  EXPECT_TRUE(fs::exists(dir / "out/demo_settle.xdmf"));
  EXPECT_TRUE(fs::exists(dir / "out/demo_settle_curve.csv"));
  EXPECT_TRUE(fs::exists(dir / "out/summary.json"));
  const Result info = runCli("info " + (dir / "out/demo_settle.h5").string());
  EXPECT_EQ(info.exitCode, kExitOk);
  EXPECT_NE(info.output.find("status:          completed (step limit)"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("particles:       288"), std::string::npos) << info.output;
}

TEST(Cli, NumericalTroubleStopsWithItsCode) {
  const ScratchDir scratch("agridem_cli_trouble");
  const fs::path& dir = scratch.path();
  // Two spheres overlapping by half a radius at the start: the first step flags the overlap.
  writeFile(dir / "overlap.yaml", R"(
materials:
  grain: {density: 1000 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}
templates:
  ball: {type: sphere, radius: 2 mm, material: grain}
specimen:
  type: particles
  particles:
    - {template: ball, position: [0, 0, 0]}
    - {template: ball, position: [3 mm, 0, 0]}
solver: {time_step: auto, duration: 10 ms}
)");
  const Result r = runCli("run " + (dir / "overlap.yaml").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.exitCode, kExitNumerical) << r.output;
  EXPECT_NE(r.output.find("numerical trouble at t = "), std::string::npos) << r.output;
  const std::string h5 = (dir / "out/overlap.h5").string();
  EXPECT_EQ(readResultAttribute(h5, "status").rfind("failed: ", 0), 0u);
  EXPECT_GE(readResultSeries(h5, "/frames/time").size(), 1u);
}

TEST(Cli, InterruptKeepsAReadableResult) {
  const ScratchDir scratch("agridem_cli_interrupt");
  const fs::path& dir = scratch.path();
  const std::string scenario = kSource + "/scenarios/demo_settle.yaml";
  const std::string out = (dir / "out").string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) {
      dup2(devnull, 1);
      dup2(devnull, 2);
    }
    execl(kCli.c_str(), kCli.c_str(), "run", scenario.c_str(), "-o", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the result file exists and has a frame or two, then press Ctrl-C.
  const fs::path h5 = fs::path(out) / "demo_settle.h5";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!fs::exists(h5) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), kExitInterrupted);
  EXPECT_EQ(readResultAttribute(h5.string(), "status"), "interrupted");
  const std::vector<double> t = readResultSeries(h5.string(), "/series/time");
  ASSERT_GE(t.size(), 2u);
  EXPECT_LT(t.back(), 0.6);  // stopped before the end of the 0.6 s run
  EXPECT_TRUE(fs::exists(fs::path(out) / "summary.json"));
}

}  // namespace
}  // namespace app
