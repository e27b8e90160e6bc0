// agridem preview writes a whole PNG of the set-up (when a Python with matplotlib is there),
// says what is missing when it is not; agridem check and run refuse a set-up the check refuses
// (exit code 3, nothing written).
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "apps/preview.h"
#include "apps/runner.h"
#include "tests/apps/scratch_dir.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const std::string kCli = AGRIDEM_CLI;
const std::string kSource = AGRIDEM_SOURCE_DIR;

struct Result {
  int exitCode = -1;
  std::string output;  // stdout and stderr
};

Result runCli(const std::string& args, const std::string& environment = "") {
  Result r;
  const std::string command = environment + " " + kCli + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Whether Debian's python3 (or the one on PATH) can draw: the test says so when it cannot.
bool haveMatplotlib() {
  return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0 ||
         std::system("python3 -c 'import matplotlib' >/dev/null 2>&1") == 0;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Big-endian 32-bit number at `at` in `bytes`.
uint32_t be32(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

TEST(Preview, WritesAWholePngOfTheCharpyRig) {
  if (!haveMatplotlib()) GTEST_SKIP() << "no python3 with matplotlib (apt-get install python3-matplotlib): not tested";
  const agridem_test::ScratchDir dir("preview_test_png");
  const fs::path png = dir.path() / "setup.png";
  const Result r = runCli("preview " + kSource + "/scenarios/charpy_cutting.yaml -o " + png.string());
  ASSERT_EQ(r.exitCode, kExitOk) << r.output;
  EXPECT_NE(r.output.find("preview: " + png.string()), std::string::npos) << r.output;
  const std::string bytes = readFile(png);
  ASSERT_GT(bytes.size(), 24u);
  // The PNG signature, then the IHDR chunk with the width and height (12 x 10 in at 110 dpi).
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(be32(bytes, 16), 1320u);
  EXPECT_EQ(be32(bytes, 20), 1100u);
  EXPECT_GT(bytes.size(), 20000u);  // three views with parts and spheres, not an empty canvas
  // Nothing else left in the folder (the temporary name is renamed).
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1);
}

TEST(Preview, SaysWhatIsMissingWithoutMatplotlib) {
  const agridem_test::ScratchDir dir("preview_test_missing");
  const fs::path png = dir.path() / "setup.png";
  const Result r = runCli("preview " + kSource + "/scenarios/charpy_cutting.yaml -o " + png.string(),
                          "AGRIDEM_PYTHON=" + (dir.path() / "no_such_python3").string());
  EXPECT_EQ(r.exitCode, kExitOutput) << r.output;
  EXPECT_NE(r.output.find("no Python with the module matplotlib"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("apt-get install python3-matplotlib"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(png));
}

// The tester's case: output.interval 1e-30 s passed check and then the run spun. Now both refuse.
TEST(Preview, CheckAndRunRefuseWhatTheSetUpCheckRefuses) {
  const agridem_test::ScratchDir dir("preview_test_refuse");
  std::string text = readFile(kSource + "/scenarios/charpy_cutting.yaml");
  const size_t at = text.find("interval: 0.5 ms");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 16, "interval: 1e-30 s");
  // Its line in the file (the copy keeps the lines of the scenario).
  const std::string line = std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  // The copy lives in the scratch folder: its include and meshes point at the project's.
  auto replaceOnce = [&text](const std::string& from, const std::string& to) {
    const size_t where = text.find(from);
    ASSERT_NE(where, std::string::npos) << from;
    text.replace(where, from.size(), to);
  };
  replaceOnce("include: maize_internode.yaml", "include: " + kSource + "/scenarios/maize_internode.yaml");
  for (int i = 0; i < 3; ++i) replaceOnce("../meshes/", kSource + "/meshes/");
  const fs::path scenario = dir.path() / "interval.yaml";
  {
    std::ofstream out(scenario);
    out << text;
  }
  const Result check = runCli("check " + scenario.string());
  const Result run = runCli("run " + scenario.string() + " -o " + (dir.path() / "out").string() + " -q");
  EXPECT_EQ(check.exitCode, kExitInvalidInput) << check.output;
  EXPECT_NE(check.output.find("interval.yaml:" + line + ": output.interval = 1e-30 s: must be >= the time step of a coupled step"),
            std::string::npos)
      << check.output;
  EXPECT_EQ(run.exitCode, kExitInvalidInput) << run.output;
  EXPECT_NE(run.output.find("output.interval = 1e-30 s"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
}

}  // namespace
}  // namespace app
