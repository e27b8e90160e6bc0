// assembleMesh, joinMeshes, transformMesh, findMeshOverlaps: a part made of several meshes.
// Mass properties of the union against closed forms (boxes: m (b^2 + c^2) / 12 about the
// centre, the parallel-axis theorem, R I R^T for a turned piece), unit conversion, the order
// of the transforms, overlaps, and the messages for bad pieces.
#include "machine/mesh_assembly.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "tests/machine/mesh_test_util.h"

namespace machine {
namespace {

constexpr double kDensity = 7850.0;  // kg/m^3
constexpr double kRel = 1e-12;       // round-off of the volume integrals on a few triangles

// Inertia of a solid box of edges (a, b, c) and mass m about its centre, box axes.
Eigen::Matrix3d boxInertia(double m, double a, double b, double c) {
  return Eigen::Vector3d(m * (b * b + c * c) / 12.0, m * (c * c + a * a) / 12.0, m * (a * a + b * b) / 12.0)
      .asDiagonal();
}

// Parallel-axis theorem: inertia about a point at offset d from the centre of mass.
Eigen::Matrix3d shifted(const Eigen::Matrix3d& aboutCom, double m, const Eigen::Vector3d& d) {
  return aboutCom + m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

double maxAbs(const Eigen::Matrix3d& m) { return m.cwiseAbs().maxCoeff(); }

TEST(MeshAssembly, TwoBoxesApartAddByTheParallelAxisTheorem) {
  // Box 1: 0.2 x 0.1 x 0.05 m at the origin; box 2: 0.04 x 0.3 x 0.1 m, 1 m away along x.
  const double a1 = 0.2, b1 = 0.1, c1 = 0.05, a2 = 0.04, b2 = 0.3, c2 = 0.1;
  const Eigen::Vector3d o1(0.0, 0.0, 0.0), o2(1.0, -0.2, 0.3);
  const TriangleMesh joined = joinMeshes({test::makeBox(a1, b1, c1, o1), test::makeBox(a2, b2, c2, o2)});
  ASSERT_EQ(joined.vertices.size(), 16u);
  ASSERT_EQ(joined.triangles.size(), 24u);
  EXPECT_TRUE(analyzeTopology(joined).closed);  // each box keeps its own edges

  const MassProperties p = computeMassProperties(joined, kDensity);
  const double m1 = kDensity * a1 * b1 * c1, m2 = kDensity * a2 * b2 * c2;
  const Eigen::Vector3d g1 = o1 + 0.5 * Eigen::Vector3d(a1, b1, c1), g2 = o2 + 0.5 * Eigen::Vector3d(a2, b2, c2);
  const double m = m1 + m2;
  const Eigen::Vector3d g = (m1 * g1 + m2 * g2) / m;
  const Eigen::Matrix3d inertia =
      shifted(boxInertia(m1, a1, b1, c1), m1, g1 - g) + shifted(boxInertia(m2, a2, b2, c2), m2, g2 - g);
  EXPECT_NEAR(p.volume, a1 * b1 * c1 + a2 * b2 * c2, kRel * p.volume);
  EXPECT_NEAR(p.mass, m, kRel * m);
  EXPECT_LE((p.centerOfMass - g).norm(), kRel);
  EXPECT_LE(maxAbs(p.inertiaAboutCom - inertia), kRel * maxAbs(inertia)) << p.inertiaAboutCom;
  // The off-diagonal terms are the parallel-axis products -m d_x d_y: not zero here.
  EXPECT_GT(std::abs(inertia(0, 1)), 1e-3 * maxAbs(inertia));
}

TEST(MeshAssembly, TurnedScaledPlacedPieceInOrderScaleRotationTranslation) {
  // A 3 x 2 x 1 (file units: mm) box drawn from (1, 0, 0) mm, read with unit mm, scale 10,
  // turned 30 deg about z, its origin placed at (0.5, 0.25, -1) m.
  const auto dir = test::freshTempDir("assembly_turned");
  test::writeObj(dir / "box.obj", test::makeBox(3.0, 2.0, 1.0, Eigen::Vector3d(1.0, 0.0, 0.0)));
  MeshPiece piece;
  piece.path = (dir / "box.obj").string();
  piece.unitToMetre = 0.001;
  piece.scale = 10.0;
  const double angle = std::numbers::pi / 6.0;
  piece.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
  piece.position = Eigen::Vector3d(0.5, 0.25, -1.0);
  MeshAssemblyReport report;
  const TriangleMesh mesh = assembleMesh({piece}, {.requireClosed = true}, &report);
  const MassProperties p = computeMassProperties(mesh, kDensity);

  // Scaled: 0.03 x 0.02 x 0.01 m, centre at 0.01 * (2.5, 1, 0.5) m in file axes.
  const double a = 0.03, b = 0.02, c = 0.01;
  const double m = kDensity * a * b * c;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d centre = piece.position + R * Eigen::Vector3d(0.025, 0.01, 0.005);
  const Eigen::Matrix3d inertia = R * boxInertia(m, a, b, c) * R.transpose();
  EXPECT_NEAR(p.mass, m, kRel * m);
  EXPECT_LE((p.centerOfMass - centre).norm(), kRel);
  EXPECT_LE(maxAbs(p.inertiaAboutCom - inertia), kRel * maxAbs(inertia)) << p.inertiaAboutCom;
  EXPECT_GT(std::abs(inertia(0, 1)), 1e-3 * maxAbs(inertia));  // turned: a product of inertia
  // The report: volume scaled by the cube of the scale, bounds in the part frame.
  ASSERT_EQ(report.pieces.size(), 1u);
  EXPECT_NEAR(report.pieces[0].signedVolume, a * b * c, kRel * a * b * c);
  EXPECT_NEAR(report.pieces[0].boundsMin.z(), -1.0, 1e-15);
  EXPECT_NEAR(report.pieces[0].boundsMax.z(), -0.99, 1e-15);

  // Translation applied after the rotation: the file's origin lands exactly at `position`.
  // (A translation first would have put the origin at R * position instead.)
  const Eigen::Vector3d fileCorner = R * Eigen::Vector3d(0.01, 0.0, 0.0) + piece.position;
  bool found = false;
  for (const Eigen::Vector3d& v : mesh.vertices) found = found || (v - fileCorner).norm() < 1e-15;
  EXPECT_TRUE(found);
}

TEST(MeshAssembly, InchFileAndMetreFileGiveTheSameMass) {
  // The same 1 x 2 x 3 in box drawn in inches (unit 0.0254) and in metres (unit 1).
  const auto dir = test::freshTempDir("assembly_units");
  test::writeObj(dir / "box_in.obj", test::makeBox(1.0, 2.0, 3.0));
  test::writeObj(dir / "box_m.obj", test::makeBox(0.0254, 0.0508, 0.0762, Eigen::Vector3d(0.1, 0.0, 0.0)));
  MeshPiece inch{.path = (dir / "box_in.obj").string(), .label = "inch", .unitToMetre = 0.0254};
  MeshPiece metre{.path = (dir / "box_m.obj").string(), .label = "metre", .unitToMetre = 1.0};
  const MassProperties pi = computeMassProperties(assembleMesh({inch}), kDensity);
  const MassProperties pm = computeMassProperties(assembleMesh({metre}), kDensity);
  const double a = 0.0254, b = 0.0508, c = 0.0762;  // m
  const double volume = a * b * c;                  // 6 in^3 = 9.83224e-5 m^3
  EXPECT_NEAR(pi.volume, volume, kRel * volume);
  EXPECT_LE(maxAbs(pi.inertiaAboutCom - boxInertia(kDensity * volume, a, b, c)), kRel * maxAbs(pi.inertiaAboutCom));
  // assimp keeps OBJ coordinates as float: 0.0254 m is not a float, the inch file's 1, 2, 3 are.
  // The metre file agrees to float round-off only.
  constexpr double kFloat = 1e-6;
  EXPECT_NEAR(pm.volume, volume, kFloat * volume);
  EXPECT_LE(maxAbs(pi.inertiaAboutCom - pm.inertiaAboutCom), kFloat * maxAbs(pm.inertiaAboutCom));
  // The inch box twice, the second 0.1 m along x: twice the mass, COM midway.
  MeshPiece moved = inch;
  moved.position = Eigen::Vector3d(0.1, 0.0, 0.0);
  MeshAssemblyReport report;
  const TriangleMesh both = assembleMesh({inch, moved}, {.requireClosed = true}, &report);
  const MassProperties pb = computeMassProperties(both, kDensity);
  EXPECT_NEAR(pb.mass, 2.0 * pi.mass, kRel * pb.mass);
  EXPECT_NEAR(pb.centerOfMass.x(), pi.centerOfMass.x() + 0.05, kRel);
  EXPECT_EQ(report.firstTriangle, (std::vector<int>{0, 12}));
  EXPECT_EQ(report.firstVertex, (std::vector<int>{0, 8}));
  EXPECT_TRUE(report.overlaps.empty());
  EXPECT_TRUE(report.warnings.empty());
}

TEST(MeshAssembly, OverlapsFoundTouchingAndApartNot) {
  const TriangleMesh big = test::makeBox(1.0, 1.0, 1.0);
  // Overlapping by a corner: a vertex of each is inside the other.
  EXPECT_EQ(findMeshOverlaps({big, test::makeBox(1.0, 1.0, 1.0, Eigen::Vector3d(0.5, 0.5, 0.5))}).size(), 1u);
  // One inside the other.
  const auto inside = findMeshOverlaps({big, test::makeBox(0.2, 0.2, 0.2, Eigen::Vector3d(0.4, 0.4, 0.4))});
  ASSERT_EQ(inside.size(), 1u);
  EXPECT_EQ(inside[0].evidence, "vertex 0 of piece 1 is inside piece 0");
  // A cross of two bars: no vertex of either inside the other, the edges cross the faces.
  const TriangleMesh barX = test::makeBox(3.0, 1.0, 1.0, Eigen::Vector3d(-1.5, -0.5, 0.0));
  const TriangleMesh barY = test::makeBox(1.0 / 3.0, 3.0, 0.5, Eigen::Vector3d(-1.0 / 6.0, -1.5, 0.25));
  const auto cross = findMeshOverlaps({barX, barY});
  ASSERT_EQ(cross.size(), 1u);
  EXPECT_EQ(cross[0].evidence.find("vertex"), std::string::npos) << cross[0].evidence;
  // Touching along a face (the blade on its holder), and standing apart: no overlap.
  EXPECT_TRUE(findMeshOverlaps({big, test::makeBox(1.0, 1.0, 1.0, Eigen::Vector3d(1.0, 0.0, 0.0))}).empty());
  EXPECT_TRUE(findMeshOverlaps({big, test::makeBox(0.5, 0.5, 0.5, Eigen::Vector3d(1.0, 0.25, 0.25))}).empty());
  EXPECT_TRUE(findMeshOverlaps({big, test::makeBox(1.0, 1.0, 1.0, Eigen::Vector3d(2.0, 0.0, 0.0))}).empty());
  // Boxes that overlap while the solids do not: a box turned 45 deg about z and a cube in the
  // corner of its bounding box.
  const TriangleMesh diamond = transformMesh(test::makeBox(1.0, 1.0, 1.0, Eigen::Vector3d(-0.5, -0.5, 0.0)), 1.0,
                                             Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 4.0, Eigen::Vector3d::UnitZ())),
                                             Eigen::Vector3d::Zero());
  EXPECT_TRUE(findMeshOverlaps({diamond, test::makeBox(0.1, 0.1, 1.0, Eigen::Vector3d(0.55, 0.55, 0.0))}).empty());
}

// A closed, outward UV sphere of radius r about `centre`: nLat bands, nLon segments.
TriangleMesh makeSphere(double r, const Eigen::Vector3d& centre, int nLat, int nLon) {
  TriangleMesh m;
  m.vertices.push_back(centre + Eigen::Vector3d(0.0, 0.0, r));
  for (int i = 1; i < nLat; ++i) {
    const double theta = std::numbers::pi * i / nLat;
    for (int j = 0; j < nLon; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / nLon;
      m.vertices.push_back(centre + r * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                                        std::cos(theta)));
    }
  }
  const int south = static_cast<int>(m.vertices.size());
  m.vertices.push_back(centre - Eigen::Vector3d(0.0, 0.0, r));
  const auto ring = [nLon](int i, int j) { return 1 + (i - 1) * nLon + (j % nLon); };
  for (int j = 0; j < nLon; ++j) {
    m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    for (int i = 1; i + 1 < nLat; ++i) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
    m.triangles.push_back({south, ring(nLat - 1, j + 1), ring(nLat - 1, j)});
  }
  return m;
}

TEST(MeshAssembly, OverlapTestsOfPiecesTooFineAreSkippedWithTheBoxesNamed) {
  // Two coarse spheres 1 apart (radius 1): a vertex of each is inside the other.
  const TriangleMesh coarse = makeSphere(1.0, Eigen::Vector3d::Zero(), 8, 16);
  ASSERT_TRUE(analyzeTopology(coarse).closed);
  ASSERT_GT(computeMassProperties(coarse, 1.0).volume, 0.0);
  const auto found = findMeshOverlaps({coarse, makeSphere(1.0, Eigen::Vector3d(1.0, 0.0, 0.0), 8, 16)});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].evidence.substr(0, 7), "vertex ") << found[0].evidence;
  // Two fine ones (14 160 triangles each): beyond 2e7 tests the pair is named, not searched.
  const TriangleMesh fine = makeSphere(1.0, Eigen::Vector3d::Zero(), 60, 120);
  ASSERT_EQ(fine.triangles.size(), 14160u);
  const auto untested = findMeshOverlaps({fine, makeSphere(1.0, Eigen::Vector3d(1.0, 0.0, 0.0), 60, 120)});
  ASSERT_EQ(untested.size(), 1u);
  EXPECT_EQ(untested[0].evidence, "bounding boxes overlap (too many triangles to test)");
  // Apart, they are not tested at all.
  EXPECT_TRUE(findMeshOverlaps({fine, makeSphere(1.0, Eigen::Vector3d(2.5, 0.0, 0.0), 60, 120)}).empty());
}

TEST(MeshAssembly, OverlappingPiecesAreKeptWithAWarningAndCountTwice) {
  const auto dir = test::freshTempDir("assembly_overlap");
  test::writeObj(dir / "a.obj", test::makeBox(1.0, 1.0, 1.0));
  MeshPiece a{.path = (dir / "a.obj").string(), .label = "parts.p.meshes[0].mesh"};
  MeshPiece b = a;
  b.label = "parts.p.meshes[1].mesh";
  b.position = Eigen::Vector3d(0.5, 0.0, 0.0);
  MeshAssemblyReport report;
  const TriangleMesh mesh = assembleMesh({a, b}, {.requireClosed = true}, &report);
  // Half of `a` pushed into `b` along x: every face in the other's planes, no vertex inside the
  // other; the centres of a's faces at x = 1 are.
  ASSERT_EQ(report.warnings.size(), 1u);
  const std::string start = "parts.p.meshes[0].mesh and parts.p.meshes[1].mesh overlap (the centre of triangle ";
  const std::string end = " of piece 0 is inside piece 1): their shared volume counts twice in the part's mass";
  EXPECT_EQ(report.warnings[0].substr(0, start.size()), start) << report.warnings[0];
  ASSERT_GE(report.warnings[0].size(), end.size());
  EXPECT_EQ(report.warnings[0].substr(report.warnings[0].size() - end.size()), end) << report.warnings[0];
  ASSERT_EQ(report.overlaps.size(), 1u);
  EXPECT_EQ(report.overlaps[0].message, report.warnings[0]);
  EXPECT_EQ(report.overlaps[0].first, 0);
  EXPECT_EQ(report.overlaps[0].second, 1);
  // Counted twice: 2 m^3 although the union's volume is 1.5 m^3.
  EXPECT_NEAR(computeMassProperties(mesh, 1.0).volume, 2.0, kRel);
}

std::string pieceError(const std::vector<MeshPiece>& pieces, const MeshAssemblyOptions& options, int* index) {
  try {
    assembleMesh(pieces, options);
  } catch (const MeshPieceError& e) {
    *index = e.pieceIndex();
    EXPECT_EQ(std::string(e.what()), pieces[static_cast<std::size_t>(e.pieceIndex())].label + ": " + e.detail());
    return e.detail();
  }
  ADD_FAILURE() << "no MeshPieceError";
  return {};
}

TEST(MeshAssembly, BadPiecesNamed) {
  const auto dir = test::freshTempDir("assembly_bad");
  const std::string good = (dir / "good.obj").string();
  test::writeObj(good, test::makeBox(1.0, 1.0, 1.0));
  TriangleMesh open = test::makeBox(1.0, 1.0, 1.0);
  open.triangles.pop_back();
  const std::string openFile = (dir / "open.obj").string();
  test::writeObj(openFile, open);
  TriangleMesh inward = test::makeBox(1.0, 1.0, 1.0);
  for (auto& t : inward.triangles) std::swap(t[1], t[2]);
  const std::string inwardFile = (dir / "inward.obj").string();
  test::writeObj(inwardFile, inward);

  const MeshPiece first{.path = good, .label = "parts.arm.meshes[0].mesh"};
  const auto second = [&](const std::string& path) {
    return MeshPiece{.path = path, .label = "parts.arm.meshes[1].mesh"};
  };
  int index = -1;
  EXPECT_EQ(pieceError({first, second(openFile)}, {.requireClosed = true}, &index),
            openFile + ": mesh is not closed (3 boundary edges, 0 non-manifold or flipped edges): a part whose mass "
                       "comes from its shape needs every edge shared by exactly two triangles with opposite orientation");
  EXPECT_EQ(index, 1);
  // An open piece is fine where the mass does not come from the shape (a static part).
  EXPECT_NO_THROW(assembleMesh({first, second(openFile)}));
  // Inward triangles: named even though the other piece's volume would hide it in the sum.
  EXPECT_EQ(pieceError({first, second(inwardFile)}, {.requireClosed = true}, &index),
            inwardFile + ": volume = -1 m^3: must be > 0 (triangles counter-clockwise seen from outside)");
  EXPECT_EQ(pieceError({first, second((dir / "missing.obj").string())}, {}, &index),
            (dir / "missing.obj").string() + ": file not found: a mesh file must exist and be readable");
  MeshPiece bad = second(good);
  bad.scale = -2.0;
  EXPECT_EQ(pieceError({first, bad}, {}, &index),
            "scale = -2: must be finite and > 0 (a mirror image would turn the triangles inside out)");
  bad = second(good);
  bad.rotation = Eigen::Quaterniond(0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(pieceError({first, bad}, {}, &index),
            "rotation is not a rotation (quaternion of length 0): give an axis of non-zero length");
  bad = second(good);
  bad.unitToMetre = 0.0;
  EXPECT_EQ(pieceError({first, bad}, {}, &index),
            good + ": unitToMetre = 0: must be finite and > 0 (0.001 for a file in mm)");
  EXPECT_EQ(index, 1);
  EXPECT_THROW(assembleMesh({}), MeshImportError);
}

}  // namespace
}  // namespace machine
