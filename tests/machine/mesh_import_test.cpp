// importMesh and computeMassProperties: formats, welding, closedness, closed-form mass
// properties, unit conversion and the messages for bad meshes.
#include "machine/mesh_import.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "tests/machine/mesh_test_util.h"

namespace machine {
namespace {

// Dyadic sizes and offset: exact in float, so binary STL and PLY (float) give the same numbers.
constexpr double kA = 0.5;
constexpr double kB = 0.25;
constexpr double kC = 0.125;
const Eigen::Vector3d kOrigin(0.25, -0.5, 1.0);

// Triangles as sorted corner triples, rotated so the smallest corner comes first (orientation
// kept): the same set for any vertex numbering.
std::vector<std::array<std::array<double, 3>, 3>> canonicalTriangles(const TriangleMesh& m) {
  std::vector<std::array<std::array<double, 3>, 3>> out;
  for (const auto& t : m.triangles) {
    std::array<std::array<double, 3>, 3> c;
    for (std::size_t k = 0; k < 3; ++k) {
      const Eigen::Vector3d& v = m.vertices[static_cast<std::size_t>(t[k])];
      c[k] = {v.x(), v.y(), v.z()};
    }
    const auto first = std::min_element(c.begin(), c.end()) - c.begin();
    std::rotate(c.begin(), c.begin() + first, c.end());
    out.push_back(c);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void expectClosedFormBox(const MassProperties& p, double a, double b, double c, double density,
                         const Eigen::Vector3d& origin, double relTol) {
  const double mass = density * a * b * c;
  EXPECT_NEAR(p.volume, a * b * c, relTol * a * b * c);
  EXPECT_NEAR(p.mass, mass, relTol * mass);
  EXPECT_NEAR((p.centerOfMass - (origin + 0.5 * Eigen::Vector3d(a, b, c))).norm(), 0.0, relTol * (a + b + c));
  Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
  expected(0, 0) = mass * (b * b + c * c) / 12.0;
  expected(1, 1) = mass * (c * c + a * a) / 12.0;
  expected(2, 2) = mass * (a * a + b * b) / 12.0;
  EXPECT_LE((p.inertiaAboutCom - expected).cwiseAbs().maxCoeff(), relTol * expected.maxCoeff())
      << p.inertiaAboutCom;
}

TEST(MeshImport, SameMeshFromStlAsciiBinaryObjPly) {
  const auto dir = test::freshTempDir("formats");
  const TriangleMesh box = test::makeBox(kA, kB, kC, kOrigin);
  test::writeAsciiStl(dir / "box_ascii.stl", box);
  test::writeBinaryStl(dir / "box_binary.stl", box);
  test::writeObj(dir / "box.obj", box);
  test::writePly(dir / "box.ply", box);

  const auto reference = canonicalTriangles(box);
  const MassProperties expected = computeMassProperties(box, 7850.0);
  for (const char* name : {"box_ascii.stl", "box_binary.stl", "box.obj", "box.ply"}) {
    SCOPED_TRACE(name);
    MeshImportReport report;
    const TriangleMesh mesh = importMesh((dir / name).string(), {.requireClosed = true}, &report);
    EXPECT_EQ(mesh.triangles.size(), 12u);
    EXPECT_EQ(mesh.vertices.size(), 8u);
    EXPECT_TRUE(report.closed);
    EXPECT_EQ(report.boundaryEdgeCount, 0);
    EXPECT_EQ(report.degenerateTriangleCount, 0);
    EXPECT_EQ(report.triangleCount, 12);
    EXPECT_NEAR(report.signedVolume, kA * kB * kC, 1e-15);
    EXPECT_EQ(canonicalTriangles(mesh), reference);
    const MassProperties p = computeMassProperties(mesh, 7850.0);
    EXPECT_DOUBLE_EQ(p.mass, expected.mass);
    EXPECT_LE((p.centerOfMass - expected.centerOfMass).norm(), 1e-15);
    EXPECT_LE((p.inertiaAboutCom - expected.inertiaAboutCom).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_EQ(report.boundsMin, kOrigin);
    EXPECT_EQ(report.boundsMax, kOrigin + Eigen::Vector3d(kA, kB, kC));
  }
}

TEST(MeshImport, StlWeldingReportsMergedVertices) {
  // STL stores 3 corners per triangle: 36 corners weld into 8 vertices.
  const auto dir = test::freshTempDir("weld");
  test::writeAsciiStl(dir / "box.stl", test::makeBox(1.0, 1.0, 1.0));
  MeshImportReport report;
  const TriangleMesh mesh = importMesh((dir / "box.stl").string(), {}, &report);
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(report.inputVertexCount - report.weldedVertexCount, 8);
  EXPECT_GE(report.weldedVertexCount, 28);
  EXPECT_TRUE(report.closed);
}

TEST(MassProperties, CubeAndBoxAgainstClosedForm) {
  // Cube of side 0.1 m, steel: m = 7.85 kg, I = m s^2 / 6.
  const MassProperties cube = computeMassProperties(test::makeBox(0.1, 0.1, 0.1), 7850.0);
  EXPECT_NEAR(cube.mass, 7.85, 1e-12);
  EXPECT_NEAR(cube.inertiaAboutCom(0, 0), 7.85 * 0.01 / 6.0, 1e-15);
  expectClosedFormBox(cube, 0.1, 0.1, 0.1, 7850.0, Eigen::Vector3d::Zero(), 1e-12);
  // Box with three different sides, far from the origin (tests the reference-point shift).
  const Eigen::Vector3d far(10.0, -20.0, 5.0);
  const MassProperties box = computeMassProperties(test::makeBox(0.3, 0.05, 0.12, far), 2700.0);
  expectClosedFormBox(box, 0.3, 0.05, 0.12, 2700.0, far, 1e-9);
}

TEST(MassProperties, RotatedBoxHasRotatedInertia) {
  TriangleMesh box = test::makeBox(0.3, 0.1, 0.05, Eigen::Vector3d(-0.15, -0.05, -0.025));
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const MassProperties before = computeMassProperties(box, 1000.0);
  for (Eigen::Vector3d& v : box.vertices) v = r * v;
  const MassProperties after = computeMassProperties(box, 1000.0);
  EXPECT_LE((after.inertiaAboutCom - r * before.inertiaAboutCom * r.transpose()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE(after.centerOfMass.norm(), 1e-15);
}

TEST(MassProperties, RejectsOpenInwardAndBadDensity) {
  TriangleMesh open = test::makeBox(1, 1, 1);
  open.triangles.pop_back();
  try {
    computeMassProperties(open, 1000.0);
    FAIL() << "open mesh accepted";
  } catch (const MeshImportError& e) {
    EXPECT_NE(std::string(e.what()).find("not closed (3 boundary edges"), std::string::npos) << e.what();
  }
  TriangleMesh inward = test::makeBox(1, 1, 1);
  for (auto& t : inward.triangles) std::swap(t[1], t[2]);
  try {
    computeMassProperties(inward, 1000.0);
    FAIL() << "inward mesh accepted";
  } catch (const MeshImportError& e) {
    EXPECT_NE(std::string(e.what()).find("volume = -1 m^3: must be > 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(computeMassProperties(test::makeBox(1, 1, 1), 0.0), MeshImportError);
}

TEST(MeshImport, UnitConversionMillimetres) {
  // A 20 mm cube drawn in mm: 0.02 m sides, steel mass 7850 * 8e-6 = 0.0628 kg.
  const auto dir = test::freshTempDir("mm");
  test::writeBinaryStl(dir / "cube_mm.stl", test::makeBox(20.0, 20.0, 20.0));
  MeshImportReport report;
  const TriangleMesh mesh =
      importMesh((dir / "cube_mm.stl").string(), {.unitToMetre = 0.001, .requireClosed = true}, &report);
  EXPECT_NEAR((report.boundsMax - report.boundsMin - Eigen::Vector3d::Constant(0.02)).norm(), 0.0, 1e-15);
  const MassProperties p = computeMassProperties(mesh, 7850.0);
  EXPECT_NEAR(p.mass, 0.0628, 1e-15);
  EXPECT_NEAR(p.inertiaAboutCom(2, 2), 0.0628 * 2 * 0.02 * 0.02 / 12.0, 1e-18);
}

TEST(MeshImport, NodeTransformsAreApplied) {
  // glTF with two nodes instancing one triangle, the second translated by (0, 0, 2).
  const auto dir = test::freshTempDir("gltf");
  // Buffer: 3 float vertices (36 bytes) + 3 uint16 indices (6 bytes) + 2 padding = 44 bytes.
  const char* buffer64 = "AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA=";
  std::ofstream(dir / "two_nodes.gltf") << R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],
 "nodes":[{"mesh":0},{"mesh":0,"translation":[0,0,2]}],
 "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
 "buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,)" << buffer64 << R"("}],
 "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
              {"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}]})";
  MeshImportReport report;
  const TriangleMesh mesh = importMesh((dir / "two_nodes.gltf").string(), {}, &report);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_FALSE(report.closed);
  EXPECT_NEAR(report.boundsMax.z() - report.boundsMin.z(), 2.0, 1e-12);
}

// ---- Bad meshes: each message names the file and the problem ------------------------------

std::string importError(const std::string& path, const MeshImportOptions& options = {}) {
  try {
    importMesh(path, options);
  } catch (const MeshImportError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(MeshImportErrors, MissingFile) {
  const std::string path = (test::freshTempDir("missing") / "nothere.stl").string();
  const std::string message = importError(path);
  EXPECT_EQ(message, path + ": file not found: a mesh file must exist and be readable");
}

TEST(MeshImportErrors, EmptyFile) {
  const auto path = test::freshTempDir("empty") / "empty.stl";
  std::ofstream(path).close();
  EXPECT_EQ(importError(path.string()), path.string() + ": file is empty (0 bytes): a mesh file must contain triangles");
}

TEST(MeshImportErrors, UnreadableFileIncludesAssimpMessage) {
  const auto path = test::freshTempDir("garbage") / "garbage.xyzmesh";
  std::ofstream(path) << "this is not a mesh\n";
  const std::string message = importError(path.string());
  EXPECT_EQ(message.rfind(path.string() + ": cannot be read as a mesh (assimp: ", 0), 0u) << message;
}

TEST(MeshImportErrors, NoTriangles) {
  const auto path = test::freshTempDir("notri") / "points.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\n";
  const std::string message = importError(path.string());
  EXPECT_NE(message.find(path.string() + ": "), std::string::npos) << message;
  EXPECT_NE(message.find("triangle"), std::string::npos) << message;
}

TEST(MeshImportErrors, NanVertex) {
  const auto path = test::freshTempDir("nan") / "nan.obj";
  std::ofstream(path) << "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n";
  const std::string message = importError(path.string());
  EXPECT_NE(message.find(path.string() + ": vertex 1 "), std::string::npos) << message;
  EXPECT_NE(message.find("non-finite coordinate (nan, 0, 0)"), std::string::npos) << message;
}

TEST(MeshImportErrors, DegenerateTriangleRemovedAndReported) {
  // A closed box plus one extra sliver whose corners are collinear.
  const auto path = test::freshTempDir("degenerate") / "sliver.stl";
  TriangleMesh box = test::makeBox(1, 1, 1);
  box.vertices.push_back(Eigen::Vector3d(0.5, 0.0, 0.0));
  box.triangles.push_back({0, 1, 8});
  test::writeAsciiStl(path, box);
  MeshImportReport report;
  const TriangleMesh mesh = importMesh(path.string(), {}, &report);
  EXPECT_EQ(mesh.triangles.size(), 12u);
  EXPECT_EQ(report.degenerateTriangleCount, 1);
  EXPECT_TRUE(report.closed);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_EQ(report.warnings[0].rfind(path.string() + ": triangle 12 is degenerate (area 0 m^2", 0), 0u)
      << report.warnings[0];
  // With rejectDegenerate the same file throws that message.
  const std::string message = importError(path.string(), {.rejectDegenerate = true});
  EXPECT_EQ(message.rfind(path.string() + ": triangle 12 is degenerate (area 0 m^2", 0), 0u) << message;
  EXPECT_NE(message.find("triangles must have a positive area"), std::string::npos);
}

TEST(MeshImportErrors, OpenMeshWithRequireClosed) {
  const auto path = test::freshTempDir("open") / "open_box.obj";
  TriangleMesh box = test::makeBox(1, 1, 1);
  box.triangles.resize(10);  // top face (+x) missing: a square hole of 4 edges
  test::writeObj(path, box);
  const std::string message = importError(path.string(), {.requireClosed = true});
  EXPECT_EQ(message.rfind(path.string() + ": mesh is not closed (4 boundary edges, 0 non-manifold", 0), 0u)
      << message;
  // Without requireClosed it loads, with a warning.
  MeshImportReport report;
  importMesh(path.string(), {}, &report);
  EXPECT_FALSE(report.closed);
  EXPECT_EQ(report.boundaryEdgeCount, 4);
  EXPECT_FALSE(report.warnings.empty());
}

TEST(MeshImportErrors, BadUnit) {
  const std::string message = importError("any.stl", {.unitToMetre = -1.0});
  EXPECT_EQ(message, "any.stl: unitToMetre = -1: must be finite and > 0 (0.001 for a file in mm)");
}

}  // namespace
}  // namespace machine
