// The output files: the HDF5 writer round trip (extendible datasets, schema version, status,
// rows buffered and written in blocks, flushes on the clock only), summary.json with a nested
// object, the curve CSV and the XDMF index. That a killed run leaves a readable file up to its
// last flush is tested on the program itself (kill_test.cpp).
#include "tests/apps/scratch_dir.h"
#include "apps/output_files.h"
#include "apps/output_h5.h"
#include "apps/run_profile.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace app {
namespace {

namespace fs = std::filesystem;
using agridem_test::readText;

using ScratchDir = agridem_test::ScratchDir;

ResultLayout smallLayout() {
  ResultLayout l;
  l.scenarioName = "round_trip";
  l.sources = {{"a.yaml", "name: round_trip\n"}};
  BodyLayout b;
  b.name = "floor";
  b.motion = "static";
  b.vertices = {dem::Vec3(0, 0, 0), dem::Vec3(1, 0, 0), dem::Vec3(0, 1, 0)};
  b.triangles = {{0, 1, 2}};
  l.bodies = {b};
  l.energyTerms = {"kinetic", "total"};
  l.particleId = {0, 1};
  l.particleType = {0, 0};
  l.particleRadius = {0.001, 0.001};
  l.templateNames = {"ball"};
  l.sphereParticle = {0, 1};
  l.sphereRadius = {0.001, 0.001};
  l.bondEnds = {{0, 1}};
  l.bondType = {0};
  l.bondTypeNames = {"glue"};
  return l;
}

SeriesRow row(double t) {
  SeriesRow r;
  r.time = t;
  r.position = {dem::Vec3(0, 0, t)};
  r.orientation = {dem::Quat::Identity()};
  r.velocity = {dem::Vec3(0, 0, 1)};
  r.angularVelocity = {dem::Vec3::Zero()};
  r.force = {dem::Vec3(0, 0, 10.0 * t)};
  r.torque = {dem::Vec3::Zero()};
  r.driveDisplacement = {dem::Vec3(0, 0, -t)};
  r.energy = {0.5 * t, 1.0};
  r.energyResidual = 1e-3 * t;
  r.bondsBroken = t > 0.15 ? 1 : 0;
  return r;
}

FrameData frame(double t) {
  FrameData f;
  f.time = t;
  f.particlePosition = {dem::Vec3(0, 0, t), dem::Vec3(1, 0, t)};
  f.particleOrientation = {dem::Quat::Identity(), dem::Quat::Identity()};
  f.particleVelocity = {dem::Vec3::Zero(), dem::Vec3::Zero()};
  f.particleAngularVelocity = {dem::Vec3::Zero(), dem::Vec3::Zero()};
  f.spherePosition = f.particlePosition;
  f.bondIntact = {1};
  f.bondBreakTime = {std::nan("")};
  f.bondBreakMode = {0};
  f.bodyVertices = {{dem::Vec3(0, 0, 0), dem::Vec3(1, 0, 0), dem::Vec3(0, 1, 0)}};
  return f;
}

TEST(OutputH5, WritesAndReadsBackWhileOpen) {
  const ScratchDir scratch("agridem_output_h5");
  const fs::path& dir = scratch.path();
  const std::string path = (dir / "r.h5").string();
  ResultWriter w(path, smallLayout(), true, true);
  // Readable right after creation, before any row: the writer flushes.
  EXPECT_EQ(readResultAttribute(path, "status"), "running");
  EXPECT_EQ(readResultAttribute(path, "schema_version"), std::to_string(kResultSchemaVersion));
  for (int i = 0; i < 3; ++i) w.appendSeries(row(0.1 * i));
  w.appendFrame(frame(0.0));
  w.appendFrame(frame(0.2));
  // Still open: after a flush what was appended is in the file.
  w.flush();
  const std::vector<double> t = readResultSeries(path, "/series/time");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t[2], 0.2);
  const std::vector<double> fz = readResultSeries(path, "/series/bodies/floor/force");
  ASSERT_EQ(fz.size(), 9u);  // 3 rows x 3 components
  EXPECT_DOUBLE_EQ(fz[8], 2.0);
  const std::vector<double> e = readResultSeries(path, "/series/energy/kinetic");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_DOUBLE_EQ(e[1], 0.05);
  EXPECT_EQ(readResultSeries(path, "/series/bonds_broken"), (std::vector<double>{0, 0, 1}));
  const std::vector<double> pp = readResultSeries(path, "/frames/particle_position");
  ASSERT_EQ(pp.size(), 12u);  // 2 frames x 2 particles x 3
  EXPECT_DOUBLE_EQ(pp[6 + 5], 0.2);
  EXPECT_EQ(w.frameCount(), 2);
  EXPECT_EQ(w.seriesCount(), 3);
  w.setStatus("completed");
  EXPECT_EQ(readResultAttribute(path, "status"), "completed");
  const std::string info = describeResultFile(path);
  EXPECT_NE(info.find("series rows:     3 (t = 0 .. 0.2 s)"), std::string::npos) << info;
  EXPECT_NE(info.find("frames:          2"), std::string::npos) << info;
  EXPECT_NE(info.find("bonds broken:    1"), std::string::npos) << info;
}

// Rows are kept in memory and written in blocks of kSeriesBufferRows; with a long interval
// nothing but the creation and the explicit calls flush, and every row comes back in order
// across the block boundaries.
TEST(OutputH5, RowsAreBufferedAndFlushedOnTheClockOnly) {
  const ScratchDir scratch("agridem_output_h5_buffered");
  const fs::path& dir = scratch.path();
  const std::string path = (dir / "r.h5").string();
  const int n = static_cast<int>(2 * kSeriesBufferRows + 17);
  {
    ResultWriter w(path, smallLayout(), true, true, 3600.0);
    EXPECT_EQ(w.flushCount(), 1);  // at creation
    for (int i = 0; i < n; ++i) {
      w.appendSeries(row(1e-3 * i));
      if (i % 100 == 0) w.appendFrame(frame(1e-3 * i));
    }
    EXPECT_EQ(w.flushCount(), 1);
    EXPECT_EQ(w.seriesCount(), n);
    EXPECT_GE(w.profile().series, 0.0);
    w.setStatus("completed");
    EXPECT_EQ(w.flushCount(), 2);
  }
  const std::vector<double> t = readResultSeries(path, "/series/time");
  ASSERT_EQ(t.size(), static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) ASSERT_DOUBLE_EQ(t[static_cast<size_t>(i)], 1e-3 * i) << "row " << i;
  const std::vector<double> force = readResultSeries(path, "/series/bodies/floor/force");
  ASSERT_EQ(force.size(), 3u * static_cast<size_t>(n));
  EXPECT_DOUBLE_EQ(force[3 * (kSeriesBufferRows + 5) + 2], 10.0 * 1e-3 * static_cast<double>(kSeriesBufferRows + 5));
  const std::vector<double> orientation = readResultSeries(path, "/series/bodies/floor/orientation");
  ASSERT_EQ(orientation.size(), 4u * static_cast<size_t>(n));
  EXPECT_DOUBLE_EQ(orientation[4 * static_cast<size_t>(n - 1)], 1.0);  // w of the last row
  EXPECT_EQ(readResultSeries(path, "/series/steps").size(), static_cast<size_t>(n));
  EXPECT_EQ(readResultSeries(path, "/series/energy/total").size(), static_cast<size_t>(n));
  EXPECT_EQ(readResultSeries(path, "/frames/time").size(), static_cast<size_t>((n + 99) / 100));
  EXPECT_EQ(readResultAttribute(path, "status"), "completed");
}

// Interval 0: a flush after every append (the old behaviour, for a run that must lose
// nothing); the destructor writes what is in memory.
TEST(OutputH5, ZeroIntervalFlushesEveryAppendAndTheDestructorWritesTheRest) {
  const ScratchDir scratch("agridem_output_h5_zero");
  const fs::path& dir = scratch.path();
  const std::string path = (dir / "r.h5").string();
  {
    ResultWriter w(path, smallLayout(), true, true, 0.0);
    w.appendSeries(row(0.0));
    w.appendSeries(row(0.1));
    w.appendFrame(frame(0.1));
    EXPECT_EQ(w.flushCount(), 4);
  }
  {
    ResultWriter w(path, smallLayout(), true, true, 3600.0);
    for (int i = 0; i < 5; ++i) w.appendSeries(row(0.1 * i));
  }
  EXPECT_EQ(readResultSeries(path, "/series/time").size(), 5u);
  EXPECT_EQ(readResultAttribute(path, "status"), "running");
}

// The writer's own thread (writeInBackground) writes what the caller's thread writes itself:
// every dataset the same, value for value, across several blocks of rows; flushes as many; and
// after flush() everything appended is in the file while the writer is still open.
TEST(OutputH5, TheWritersThreadWritesTheSameFile) {
  const ScratchDir scratch("agridem_output_h5_thread");
  const int n = static_cast<int>(2 * kSeriesBufferRows + 17);
  const std::string inline_ = (scratch.path() / "inline.h5").string(), thread = (scratch.path() / "thread.h5").string();
  for (const std::string& path : {inline_, thread}) {
    ResultWriter w(path, smallLayout(), true, true, 3600.0);
    if (path == thread) w.writeInBackground();
    for (int i = 0; i < n; ++i) {
      w.appendSeries(row(1e-3 * i));
      if (i % 100 == 0) w.appendFrame(frame(1e-3 * i));
      if (i == 700) {
        w.flush();  // on disk now, the writer still open
        EXPECT_EQ(readResultSeries(path, "/series/time").size(), 701u) << path;
        EXPECT_EQ(readResultSeries(path, "/frames/time").size(), 8u) << path;
      }
    }
    EXPECT_EQ(w.seriesCount(), n);
    EXPECT_EQ(w.frameCount(), (n + 99) / 100);
    w.setStatus("completed");
    EXPECT_EQ(w.flushCount(), 3) << path;  // creation, flush(), setStatus()
    const WriterProfile p = w.profile();
    EXPECT_EQ(p.background > 0.0, path == thread) << path;
  }
  for (const char* dataset : {"/series/time", "/series/steps", "/series/bonds_broken", "/series/energy/kinetic",
                              "/series/energy/residual", "/series/bodies/floor/force", "/series/bodies/floor/orientation",
                              "/frames/time", "/frames/particle_position", "/frames/bond_break_time", "/frames/bodies/floor"}) {
    const std::vector<double> a = readResultSeries(inline_, dataset), b = readResultSeries(thread, dataset);
    ASSERT_EQ(a.size(), b.size()) << dataset;
    ASSERT_FALSE(a.empty()) << dataset;
    for (size_t i = 0; i < a.size(); ++i)
      ASSERT_TRUE(a[i] == b[i] || (std::isnan(a[i]) && std::isnan(b[i]))) << dataset << " [" << i << "]";
  }
  EXPECT_EQ(readResultAttribute(thread, "status"), "completed");
}

// A write that fails on the writer's thread (the file may grow no further: EFBIG, as a full
// disk gives ENOSPC) reaches the caller at a later call as the same OutputError, with the
// system's reason; the call after it (the run's "failed" status) is tried again. In a child
// process that ends with _exit: HDF5 1.10 does not free a chunk buffer of a write that failed
// (a leak the sanitizer build would report at the end of this test's process; a run that hits
// it ends right after).
TEST(OutputH5, AnErrorOfTheWritersThreadReachesTheCaller) {
  const ScratchDir scratch("agridem_output_h5_thread_error");
  const std::string path = (scratch.path() / "r.h5").string();
  const std::string report = (scratch.path() / "report.txt").string();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::string message, status;
    try {
      ResultWriter w(path, smallLayout(), true, true, 3600.0);
      w.writeInBackground();
      signal(SIGXFSZ, SIG_IGN);
      rlimit before{};
      getrlimit(RLIMIT_FSIZE, &before);
      const rlimit small{static_cast<rlim_t>(fs::file_size(path)) + 4096, before.rlim_max};
      setrlimit(RLIMIT_FSIZE, &small);
      try {
        for (int i = 0; i < 2000 && message.empty(); ++i) w.appendFrame(frame(1e-3 * i));
        w.flush();
      } catch (const OutputError& e) {
        message = e.what();
      }
      setrlimit(RLIMIT_FSIZE, &before);
      w.setStatus("failed: " + message);
      status = readResultAttribute(path, "status");
    } catch (const std::exception& e) {
      status = std::string("unexpected: ") + e.what();
    }
    std::ofstream(report) << message << "\n" << status << "\n";
    _exit(0);
  }
  int wstatus = 0;
  ASSERT_EQ(waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0);
  std::ifstream in(report);
  std::string message, status;
  std::getline(in, message);
  std::getline(in, status);
  EXPECT_NE(message.find(path + ": cannot write a frame"), std::string::npos) << message;
  EXPECT_NE(message.find("File too large"), std::string::npos) << message;
  EXPECT_EQ(status, "failed: " + message);
}

TEST(OutputH5, NegativeFlushIntervalIsAnOutputError) {
  const ScratchDir scratch("agridem_output_h5_bad_interval");
  const fs::path& dir = scratch.path();
  try {
    ResultWriter w((dir / "r.h5").string(), smallLayout(), true, true, -1.0);
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("flush interval = -1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must be"), std::string::npos) << e.what();
  }
}

TEST(OutputH5, UnwritablePathIsAnOutputError) {
  EXPECT_THROW(ResultWriter("/nonexistent-dir/x/r.h5", smallLayout(), true, true), OutputError);
  EXPECT_THROW(readResultSeries("/nonexistent-dir/r.h5", "/series/time"), OutputError);
}

TEST(OutputFiles, SummaryJsonCsvXdmf) {
  const ScratchDir scratch("agridem_output_files");
  const fs::path& dir = scratch.path();
  writeSummaryJson((dir / "summary.json").string(),
                   {{"scenario", std::nullopt, std::string("a \"b\"")}, {"steps", 12.0, std::nullopt}, {"force_at_75pct_N", std::nullopt, std::nullopt}});
  EXPECT_EQ(readText(dir / "summary.json"),
            "{\n  \"scenario\": \"a \\\"b\\\"\",\n  \"steps\": 12,\n  \"force_at_75pct_N\": null\n}\n");
  EXPECT_FALSE(fs::exists(dir / "summary.json.tmp"));
  writeSummaryJson((dir / "nested.json").string(),
                   {{"steps", 12.0, std::nullopt},
                    SummaryValue::object("profile", {{"loop_s", 1.5, std::nullopt}, {"other_s", 0.25, std::nullopt}})});
  EXPECT_EQ(readText(dir / "nested.json"),
            "{\n  \"steps\": 12,\n  \"profile\": {\n    \"loop_s\": 1.5,\n    \"other_s\": 0.25\n  }\n}\n");
  writeCurveCsv((dir / "c.csv").string(), {"x", "y"}, {{0, 1}, {0.5, 2.25}});
  EXPECT_EQ(readText(dir / "c.csv"), "x,y\n0,1\n0.5,2.25\n");
  XdmfLayout x;
  x.h5FileName = "r.h5";
  x.frameTimes = {0.0, 0.1};
  x.sphereCount = 2;
  x.bodies = {{"floor", {3, 1}}};
  writeXdmf((dir / "r.xdmf").string(), x);
  const std::string xdmf = readText(dir / "r.xdmf");
  EXPECT_NE(xdmf.find("<Time Value=\"0.1\"/>"), std::string::npos);
  EXPECT_NE(xdmf.find("r.h5:/frames/sphere_position"), std::string::npos);
  EXPECT_NE(xdmf.find("r.h5:/bodies/floor/triangles"), std::string::npos);
  EXPECT_NE(xdmf.find("<DataItem Dimensions=\"3 3\" Format=\"XML\">1 0 0 1 1 1 1 2 3</DataItem>"), std::string::npos);
}

// The profile's stages are disjoint and add up to the loop: the DEM's remainder is the
// coupling's DEM clock minus the DEM's stages, "other" the loop minus every stage; the
// writer's and the runner's parts of the output add.
TEST(RunProfile, StagesAddUpToTheLoop) {
  dem::StepProfile d;
  d.integrate = 0.10;
  d.walls = 0.01;
  d.broadphase = 0.05;
  d.pairForces = 0.20;
  d.wallForces = 0.04;
  d.bondForces = 0.30;
  d.rebuildCount = 7;
  coupling::CouplingProfile c;
  c.dem = 0.75;  // 0.05 more than the DEM's stages
  c.machine = 0.02;
  c.coupling = 0.01;
  WriterProfile w;
  w.series = 0.003;
  w.frames = 0.002;
  w.flush = 0.004;
  w.flushes = 2;
  LoopTimers t;
  t.measurements = 0.006;
  t.ledger = 0.005;
  t.seriesRows = 0.001;
  t.frames = 0.002;
  const RunProfile p = collectProfile(d, c, w, t, 1.0, 4000);
  std::map<std::string, double> s;
  for (const ProfileStage& stage : p.stages) s[stage.key] = stage.seconds;
  EXPECT_DOUBLE_EQ(s.at("dem_pair_forces_s"), 0.20);
  EXPECT_DOUBLE_EQ(s.at("dem_bond_forces_s"), 0.30);
  EXPECT_NEAR(s.at("dem_other_s"), 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(s.at("machine_s"), 0.02);
  EXPECT_DOUBLE_EQ(s.at("output_series_s"), 0.004);
  EXPECT_DOUBLE_EQ(s.at("output_frames_s"), 0.004);
  EXPECT_DOUBLE_EQ(s.at("output_flush_s"), 0.004);
  // 0.75 + 0.02 + 0.01 + 0.006 + 0.005 + 0.004 * 3 = 0.803
  EXPECT_NEAR(s.at("other_s"), 0.197, 1e-12);
  double sum = 0.0;
  for (const ProfileStage& stage : p.stages) sum += stage.seconds;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_EQ(p.flushes, 2);
  EXPECT_EQ(p.neighbourRebuilds, 7);
  // The table: seconds, % of the loop, us per DEM step (0.2 s / 4000 steps = 50 us).
  const std::string table = formatProfile(p);
  EXPECT_NE(table.find("profile: 4000 DEM steps in 1.000 s (7 neighbour rebuilds, 2 flushes)"), std::string::npos) << table;
  EXPECT_NE(table.find("DEM pair forces            0.2000     20.0        50.00"), std::string::npos) << table;
  EXPECT_NE(table.find("loop                       1.0000    100.0       250.00"), std::string::npos) << table;
  // summary.json's object: every stage under its key.
  const SummaryValue v = profileSummary(p);
  EXPECT_TRUE(v.isObject);
  EXPECT_EQ(v.key, "profile");
  ASSERT_EQ(v.members.size(), 5 + p.stages.size());
  EXPECT_EQ(v.members[0].key, "loop_s");
  EXPECT_EQ(v.members[v.members.size() - 2].key, "other_s");
  EXPECT_EQ(v.members.back().key, "output_thread_s");  // beside the loop, not one of its stages
  EXPECT_EQ(table.find("own thread"), std::string::npos) << table;
  // With the result file's own thread: its time is told apart, and the stages still add up.
  w.background = 0.03;
  const RunProfile q = collectProfile(d, c, w, t, 1.0, 4000);
  double qsum = 0.0;
  for (const ProfileStage& stage : q.stages) qsum += stage.seconds;
  EXPECT_NEAR(qsum, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(q.outputThreadSeconds, 0.03);
  EXPECT_NE(formatProfile(q).find("(the result file's own thread wrote for 0.0300 s beside the loop)"), std::string::npos)
      << formatProfile(q);
}

}  // namespace
}  // namespace app
