// The promise of the result file (docs/output.md): a run that is killed outright (SIGKILL: no
// handler, no last write) leaves a file that opens and holds a consistent prefix of the run,
// everything up to its last flush. The program runs as a child with a flush interval of
// 0.5 s; the test waits until rows have reached the disk, kills it half an interval later
// (rows and frames have been written since, and no flush is under way: a kill during a flush
// is outside the promise), and reads the file with the HDF5 C++ API.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "tests/apps/scratch_dir.h"
#include "apps/output_h5.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const std::string kCli = AGRIDEM_CLI;
const std::string kSource = AGRIDEM_SOURCE_DIR;

using ScratchDir = agridem_test::ScratchDir;

// Every dataset below `group` (recursively), by path, with its length along the first axis.
void collectRows(H5::Group& group, const std::string& path, std::map<std::string, hsize_t>& rows) {
  for (hsize_t i = 0; i < group.getNumObjs(); ++i) {
    const std::string name = group.getObjnameByIdx(i);
    const std::string child = path + "/" + name;
    if (group.getObjTypeByIdx(i) == H5G_GROUP) {
      H5::Group g = group.openGroup(name);
      collectRows(g, child, rows);
    } else {
      H5::DataSpace space = group.openDataSet(name).getSpace();
      std::vector<hsize_t> dims(static_cast<size_t>(space.getSimpleExtentNdims()));
      space.getSimpleExtentDims(dims.data());
      rows[child] = dims.at(0);
    }
  }
}

// The first-axis lengths of all datasets under `group` of the file at `path`.
std::map<std::string, hsize_t> rowsUnder(const std::string& path, const std::string& group) {
  H5::H5File file(path, H5F_ACC_RDONLY);
  H5::Group g = file.openGroup(group);
  std::map<std::string, hsize_t> rows;
  collectRows(g, group, rows);
  return rows;
}

// Rows of /series/time while the writer has the file open, 0 while it cannot be read.
size_t seriesRowsNow(const std::string& path) {
  try {
    return readResultSeries(path, "/series/time").size();
  } catch (const OutputError&) {
    return 0;
  }
}

TEST(KilledRun, LeavesAReadableFileUpToItsLastFlush) {
  // The writer holds HDF5's lock on the file; a reader that does not ask for one may read it.
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);
  H5::Exception::dontPrint();
  const ScratchDir scratch("agridem_kill");
  const fs::path& dir = scratch.path();
  const std::string scenario = kSource + "/scenarios/demo_settle.yaml";
  const std::string out = (dir / "out").string();
  const std::string h5 = out + "/demo_settle.h5";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) {
      dup2(devnull, 1);
      dup2(devnull, 2);
    }
    // Far longer than the test waits: the run is always killed in the middle.
    execl(kCli.c_str(), kCli.c_str(), "run", scenario.c_str(), "-o", out.c_str(), "--duration", "1000",
          "--flush-interval", "0.5", "-q", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Until rows are on disk (a flush after the one at creation, which has none), then half a
  // flush interval longer, so that the kill falls between two flushes.
  size_t seenRows = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (seenRows < 3 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    seenRows = fs::exists(h5) ? seriesRowsNow(h5) : 0;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the run ended before it was killed";
  ASSERT_GE(seenRows, 3u) << "no rows reached the file within 60 s (flush interval 0.5 s)";

  // The file opens; it says it never finished.
  EXPECT_EQ(readResultAttribute(h5, "status"), "running");
  // Every time-series dataset has the same rows, at least those seen before the kill.
  const std::map<std::string, hsize_t> series = rowsUnder(h5, "/series");
  ASSERT_GE(series.size(), 5u);
  const hsize_t rows = series.at("/series/time");
  EXPECT_GE(rows, seenRows);
  for (const auto& [name, n] : series) EXPECT_EQ(n, rows) << name;
  // Times and step counts increase row by row.
  const std::vector<double> t = readResultSeries(h5, "/series/time");
  const std::vector<double> steps = readResultSeries(h5, "/series/steps");
  ASSERT_EQ(t.size(), rows);
  ASSERT_EQ(steps.size(), rows);
  EXPECT_EQ(t.front(), 0.0);
  for (size_t i = 1; i < t.size(); ++i) {
    ASSERT_GT(t[i], t[i - 1]) << "row " << i;
    ASSERT_GT(steps[i], steps[i - 1]) << "row " << i;
  }
  // Every frame dataset has the same frames; each frame's time is one of the rows' (a frame is
  // written with its row), so the frames are a prefix of the same run.
  const std::map<std::string, hsize_t> frames = rowsUnder(h5, "/frames");
  const hsize_t frameCount = frames.at("/frames/time");
  EXPECT_GE(frameCount, 1u);
  for (const auto& [name, n] : frames) EXPECT_EQ(n, frameCount) << name;
  const std::vector<double> ft = readResultSeries(h5, "/frames/time");
  size_t row = 0;
  for (size_t f = 0; f < ft.size(); ++f) {
    while (row < t.size() && t[row] < ft[f]) ++row;
    ASSERT_LT(row, t.size()) << "frame " << f << " at t = " << ft[f] << " s has no series row";
    EXPECT_EQ(t[row], ft[f]) << "frame " << f;
  }
  // The particle states of the last frame are whole: finite everywhere.
  const std::vector<double> positions = readResultSeries(h5, "/frames/particle_position");
  ASSERT_EQ(positions.size() % frameCount, 0u);
  for (double x : positions) ASSERT_TRUE(std::isfinite(x));
}

// SIGKILL at any instant, set-up included: the result file, if it exists, opens and says how
// far the run got (status running, rows and frames of one length each); before it exists the
// folder holds at most the temporary file, never a file that does not open. The instants: four
// fixed ones in the set-up (building the internode of the bending case), the moment the
// temporary file appears (its layout being written), and 0.1 s after the file got its name.
TEST(KilledRun, AtAnyInstantTheVisibleFileOpens) {
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);
  H5::Exception::dontPrint();
  const ScratchDir scratch("agridem_kill_instants");
  // The bending test, not the Charpy cut: swung for 60 ms the Charpy arm sweeps into the
  // gripper, and the set-up check refuses that run (apps/setup_check.h).
  const std::string scenario = kSource + "/scenarios/three_point_bending.yaml";
  const double delays[] = {0.05, 0.2, 0.35, 0.6};
  const int instants = static_cast<int>(std::size(delays)) + 2;
  for (int k = 0; k < instants; ++k) {
    const std::string out = (scratch.path() / ("out" + std::to_string(k))).string();
    const std::string h5 = out + "/three_point_bending.h5";
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int devnull = ::open("/dev/null", O_WRONLY);
      if (devnull >= 0) {
        dup2(devnull, 1);
        dup2(devnull, 2);
      }
      // 60 ms of the bending test (the tool 20 mm down): a run of a few seconds, so that it is
      // still going at the last instant on a fast machine.
      execl(kCli.c_str(), kCli.c_str(), "run", scenario.c_str(), "-o", out.c_str(), "--flush-interval", "0.2",
            "--duration", "0.06", "--threads", "1", "-q", static_cast<char*>(nullptr));
      _exit(127);
    }
    std::string when;
    if (k < static_cast<int>(std::size(delays))) {
      std::this_thread::sleep_for(std::chrono::duration<double>(delays[k]));
      when = std::to_string(delays[k]) + " s after the start";
    } else {
      const std::string awaited = k == instants - 2 ? h5 + ".tmp" : h5;
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
      while (!fs::exists(awaited) && !fs::exists(h5) && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      if (k == instants - 1) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      when = k == instants - 2 ? "when the temporary file appeared" : "0.1 s after the file got its name";
    }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed " << when;
    if (k == instants - 1) {
      ASSERT_TRUE(fs::exists(h5)) << "no result file within 60 s";
    }
    if (!fs::exists(h5)) continue;
    EXPECT_EQ(readResultAttribute(h5, "status"), "running") << "killed " << when;
    const std::map<std::string, hsize_t> series = rowsUnder(h5, "/series");
    for (const auto& [name, n] : series) EXPECT_EQ(n, series.at("/series/time")) << name << ", killed " << when;
    const std::map<std::string, hsize_t> frames = rowsUnder(h5, "/frames");
    for (const auto& [name, n] : frames) EXPECT_EQ(n, frames.at("/frames/time")) << name << ", killed " << when;
    EXPECT_NO_THROW(describeResultFile(h5)) << "killed " << when;
  }
}

}  // namespace
}  // namespace app
