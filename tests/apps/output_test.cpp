// The output files: the HDF5 writer round trip (extendible datasets, schema version, status,
// readable after every append), summary.json, the curve CSV and the XDMF index.
#include "apps/output_files.h"
#include "apps/output_h5.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace app {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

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
  const fs::path dir = freshDir("agridem_output_h5");
  const std::string path = (dir / "r.h5").string();
  ResultWriter w(path, smallLayout(), true, true);
  // Readable right after creation, before any row: the writer flushes.
  EXPECT_EQ(readResultAttribute(path, "status"), "running");
  EXPECT_EQ(readResultAttribute(path, "schema_version"), std::to_string(kResultSchemaVersion));
  for (int i = 0; i < 3; ++i) w.appendSeries(row(0.1 * i));
  w.appendFrame(frame(0.0));
  w.appendFrame(frame(0.2));
  // Still open: what was written is on disk.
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

TEST(OutputH5, UnwritablePathIsAnOutputError) {
  EXPECT_THROW(ResultWriter("/nonexistent-dir/x/r.h5", smallLayout(), true, true), OutputError);
  EXPECT_THROW(readResultSeries("/nonexistent-dir/r.h5", "/series/time"), OutputError);
}

TEST(OutputFiles, SummaryJsonCsvXdmf) {
  const fs::path dir = freshDir("agridem_output_files");
  writeSummaryJson((dir / "summary.json").string(),
                   {{"scenario", std::nullopt, std::string("a \"b\"")}, {"steps", 12.0, std::nullopt}, {"force_at_75pct_N", std::nullopt, std::nullopt}});
  EXPECT_EQ(readText(dir / "summary.json"),
            "{\n  \"scenario\": \"a \\\"b\\\"\",\n  \"steps\": 12,\n  \"force_at_75pct_N\": null\n}\n");
  EXPECT_FALSE(fs::exists(dir / "summary.json.tmp"));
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

}  // namespace
}  // namespace app
