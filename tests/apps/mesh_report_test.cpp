// `agridem mesh`: the surface area against closed forms (box, triangle), the report's figures
// under every way of giving the unit and the density, and the messages for bad option values.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "apps/mesh_report.h"
#include "apps/runner.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const std::string kCli = AGRIDEM_CLI;
const std::string kSource = AGRIDEM_SOURCE_DIR;
// The press jaw is a 150 x 60 x 10 mm box (meshes/README.md).
const std::string kJaw = kSource + "/meshes/press_jaw.stl";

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

// The number after `label` in a report line ("surface area:   0.0222 m^2" -> 0.0222); NaN if
// the label is missing.
double figure(const std::string& report, const std::string& label) {
  const size_t at = report.find(label);
  if (at == std::string::npos) return std::nan("");
  return std::stod(report.substr(at + label.size()));
}

// A file of this test process alone (other builds' tests share the temporary folder).
class ScratchFile {
 public:
  ScratchFile(const std::string& name, const std::string& text)
      : m_path(fs::path(testing::TempDir()) / (std::to_string(getpid()) + "_" + name)) {
    std::ofstream(m_path) << text;
  }
  ~ScratchFile() {
    std::error_code ec;
    fs::remove(m_path, ec);
  }
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
  std::string path() const { return m_path.string(); }

 private:
  fs::path m_path;
};

TEST(MeshReport, SurfaceAreaOfABoxAndATriangle) {
  // Unit cube from 12 triangles: area 6.
  machine::TriangleMesh cube;
  for (int i = 0; i < 8; ++i) cube.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  cube.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  EXPECT_NEAR(surfaceArea(cube), 6.0, 1e-14);
  // A 3-4-5 right triangle, tilted out of every coordinate plane: area 3 * 4 / 2 = 6 whatever
  // its orientation (the rotation keeps lengths).
  const Eigen::Matrix3d rot = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  machine::TriangleMesh tri;
  tri.vertices = {rot * Eigen::Vector3d(0, 0, 0), rot * Eigen::Vector3d(3, 0, 0), rot * Eigen::Vector3d(0, 4, 0)};
  tri.triangles = {{0, 1, 2}};
  EXPECT_NEAR(surfaceArea(tri), 6.0, 1e-13);
  EXPECT_EQ(surfaceArea(machine::TriangleMesh{}), 0.0);
}

TEST(MeshReport, BoxAreaScalesWithTheUnitSquared) {
  // 150 x 60 x 10 mm: 2 (150*60 + 150*10 + 60*10) mm^2 = 22200 mm^2 = 0.0222 m^2.
  const std::string mm = describeMesh(kJaw, 1e-3, 7850.0);
  EXPECT_NEAR(figure(mm, "surface area:   "), 0.0222, 0.0222 * 1e-5) << mm;
  EXPECT_NE(mm.find(" m^2\n"), std::string::npos) << mm;
  // The same file read in inches: every length 25.4 times, the area 25.4^2 times.
  const std::string in = describeMesh(kJaw, 0.0254, 7850.0);
  EXPECT_NEAR(figure(in, "surface area:   "), 0.0222 * 25.4 * 25.4, 0.0222 * 25.4 * 25.4 * 1e-5) << in;
}

TEST(MeshReport, OpenMeshHasAnAreaButNoMass) {
  const ScratchFile obj("triangle.obj", "v 0 0 0\nv 3 0 0\nv 0 4 0\nf 1 2 3\n");
  const std::string r = describeMesh(obj.path(), 1e-3, 7850.0);  // a 3-4-5 mm triangle
  EXPECT_NEAR(figure(r, "surface area:   "), 6e-6, 6e-6 * 1e-5) << r;
  EXPECT_NE(r.find("closed:         no"), std::string::npos) << r;
  EXPECT_NE(r.find("mass:           not computed"), std::string::npos) << r;
}

TEST(MeshReportCli, UnitsAsInScenarios) {
  // One millimetre said four ways gives the same report.
  const Result name = runCli("mesh " + kJaw + " --unit mm");
  ASSERT_EQ(name.exitCode, kExitOk) << name.output;
  EXPECT_NE(name.output.find("surface area:   0.0222 m^2"), std::string::npos) << name.output;
  for (const char* unit : {"\"1 mm\"", "0.001", "\"0.1 cm\"", "1mm"}) {
    const Result r = runCli("mesh " + kJaw + " --unit " + unit);
    EXPECT_EQ(r.exitCode, kExitOk) << unit << ": " << r.output;
    EXPECT_EQ(r.output, name.output) << unit;
  }
  // An inch three ways: 25.4 times the millimetre's size.
  const Result inch = runCli("mesh " + kJaw + " --unit in");
  ASSERT_EQ(inch.exitCode, kExitOk) << inch.output;
  EXPECT_NEAR(figure(inch.output, "size:           "), 0.15 * 25.4, 1e-9) << inch.output;
  for (const char* unit : {"\"1 in\"", "\"25.4 mm\"", "0.0254"}) {
    const Result r = runCli("mesh " + kJaw + " --unit " + unit);
    EXPECT_EQ(r.output, inch.output) << unit;
  }
}

TEST(MeshReportCli, DensityWithUnits) {
  // 150 x 60 x 10 mm of steel: 9e-5 m^3 * 7850 kg/m^3 = 0.7065 kg.
  for (const char* density : {"", "--density 7850", "--density \"7.85 g/cm^3\"", "--density \"7850 kg/m^3\"",
                              "--density \"7850 kg m^-3\""}) {
    const Result r = runCli("mesh " + kJaw + " --unit mm " + density);
    EXPECT_EQ(r.exitCode, kExitOk) << density << ": " << r.output;
    EXPECT_NE(r.output.find("density:        7850 kg/m^3"), std::string::npos) << density << ": " << r.output;
    EXPECT_NE(r.output.find("mass:           0.7065 kg"), std::string::npos) << density << ": " << r.output;
  }
  const Result alu = runCli("mesh " + kJaw + " --unit mm --density \"2.7 g/cm^3\"");
  EXPECT_NEAR(figure(alu.output, "mass:           "), 9e-5 * 2700.0, 1e-9) << alu.output;
}

TEST(MeshReportCli, BadValuesAreNamed) {
  struct Case {
    const char* args;
    const char* message;
  };
  const Case cases[] = {
      {"--unit furlong", "agridem mesh: --unit \"furlong\": unknown unit \"furlong\""},
      {"--unit \"1 kg\"", "agridem mesh: --unit \"1 kg\": wrong dimension: expected length (m, mm), got mass (kg, g)"},
      {"--unit 0", "agridem mesh: --unit \"0\": must be > 0"},
      {"--unit=-1", "agridem mesh: --unit \"-1\": must be > 0"},
      {"--density \"7.85 g/cm\"",
       "agridem mesh: --density \"7.85 g/cm\": wrong dimension: expected density (kg/m^3, g/cm^3), got kg m^-1"},
      {"--density=-7850", "agridem mesh: --density \"-7850\": must be > 0"},
      {"--density heavy", "agridem mesh: --density \"heavy\": not a number"},
      {"--density \"7850 kg/m^3 m\"", "agridem mesh: --density \"7850 kg/m^3 m\": wrong dimension"},
  };
  for (const Case& c : cases) {
    const Result r = runCli("mesh " + kJaw + " " + c.args);
    EXPECT_EQ(r.exitCode, kExitUsage) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << ": " << r.output;
  }
}

}  // namespace
}  // namespace app
