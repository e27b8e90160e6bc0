// The distances the set-up check is built on (apps/mesh_distance.h), against closed forms:
// triangle pairs apart, crossing and skew; boxes apart, touching and one inside the other;
// points inside and outside.
#include "apps/mesh_distance.h"

#include <gtest/gtest.h>

#include <cmath>

namespace app {
namespace {

using Vec3 = Eigen::Vector3d;

// A closed box [lo, hi], triangles counter-clockwise seen from outside.
machine::TriangleMesh box(const Vec3& lo, const Vec3& hi) {
  machine::TriangleMesh m;
  for (int k = 0; k < 8; ++k) m.vertices.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
  // Faces as quads (outward by the right-hand rule), split in two.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

const Eigen::Isometry3d kIdentity = Eigen::Isometry3d::Identity();

TEST(MeshDistance, TrianglePairs) {
  const std::array<Vec3, 3> a{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  Vec3 p, q;
  // Parallel, 0.3 above.
  EXPECT_NEAR(triangleDistance(a, {Vec3(0.1, 0.1, 0.3), Vec3(0.5, 0.1, 0.3), Vec3(0.1, 0.5, 0.3)}, p, q), 0.3, 1e-15);
  // Crossing: a vertical triangle through the middle of a.
  EXPECT_EQ(triangleDistance(a, {Vec3(0.2, 0.2, -1), Vec3(0.3, 0.2, 1), Vec3(0.2, 0.3, 1)}, p, q), 0.0);
  // A vertical triangle in x = 2 whose lowest edge is at z = 0.5: from a's vertex (1, 0, 0) to
  // (2, 0, 0.5) on that edge, sqrt(1 + 0.25).
  EXPECT_NEAR(triangleDistance(a, {Vec3(2, -1, 0.5), Vec3(2, 1, 0.5), Vec3(2, 0, 3)}, p, q), std::sqrt(1.25), 1e-15);
  EXPECT_NEAR((p - Vec3(1, 0, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((q - Vec3(2, 0, 0.5)).norm(), 0.0, 1e-15);
  // Skew edges: a's edge along x at y = z = 0 and an edge along y at x = 0.5, z = 0.7.
  EXPECT_NEAR(triangleDistance(a, {Vec3(0.5, -1, 0.7), Vec3(0.5, -2, 0.7), Vec3(0.5, -1.5, 3)}, p, q),
              std::sqrt(1.0 + 0.49), 1e-15);  // from (0.5, 0, 0) to (0.5, -1, 0.7)
}

TEST(MeshDistance, BoxesApartTouchingAndInside) {
  const MeshProximity unit(box(Vec3(0, 0, 0), Vec3(1, 1, 1)));
  EXPECT_TRUE(unit.closed());
  Eigen::Isometry3d shifted = kIdentity;
  shifted.translate(Vec3(1.25, 0.5, 0));
  MeshClearance c = clearanceBetween(unit, kIdentity, unit, shifted);
  EXPECT_NEAR(c.distance, 0.25, 1e-15);
  EXPECT_FALSE(c.overlapping);
  EXPECT_NEAR(c.onA.x(), 1.0, 1e-15);
  EXPECT_NEAR(c.onB.x(), 1.25, 1e-15);
  // Beyond the cutoff: nothing.
  EXPECT_FALSE(std::isfinite(clearanceBetween(unit, kIdentity, unit, shifted, 0.2).distance));
  // Rotated 45 deg about z, its edge 1.25 - sqrt(0.5) from the unit box's face x = 1.
  Eigen::Isometry3d turned = kIdentity;
  turned.translate(Vec3(1.25 + 0.5, 0.5, 0.0));
  turned.rotate(Eigen::AngleAxisd(M_PI / 4, Vec3::UnitZ()));
  turned.translate(Vec3(-0.5, -0.5, 0.0));
  c = clearanceBetween(unit, kIdentity, unit, turned);
  EXPECT_NEAR(c.distance, 1.25 + 0.5 - std::sqrt(0.5) - 1.0, 1e-12);
  // Crossing faces: overlapping, distance 0.
  Eigen::Isometry3d into = kIdentity;
  into.translate(Vec3(0.9, 0.2, 0.3));
  c = clearanceBetween(unit, kIdentity, unit, into);
  EXPECT_TRUE(c.overlapping);
  EXPECT_EQ(c.distance, 0.0);
  // A small box wholly inside: no surfaces meet, yet it overlaps.
  const MeshProximity small(box(Vec3(0.4, 0.4, 0.4), Vec3(0.6, 0.6, 0.6)));
  c = clearanceBetween(unit, kIdentity, small, kIdentity);
  EXPECT_TRUE(c.overlapping);
  c = clearanceBetween(small, kIdentity, unit, kIdentity);
  EXPECT_TRUE(c.overlapping);
}

TEST(MeshDistance, PointsInsideAndOutside) {
  const MeshProximity unit(box(Vec3(0, 0, 0), Vec3(2, 1, 1)));
  EXPECT_NEAR(distanceToSurface(unit, kIdentity, Vec3(1, 0.5, 0.5)).distance, 0.5, 1e-15);
  EXPECT_TRUE(insideMesh(unit, kIdentity, Vec3(1, 0.5, 0.5)));
  EXPECT_TRUE(insideMesh(unit, kIdentity, Vec3(1.99, 0.01, 0.99)));
  EXPECT_FALSE(insideMesh(unit, kIdentity, Vec3(2.01, 0.5, 0.5)));
  EXPECT_FALSE(insideMesh(unit, kIdentity, Vec3(-5, 3, 7)));
  const PointMeshDistance d = distanceToSurface(unit, kIdentity, Vec3(3, 2, 0.5));
  EXPECT_NEAR(d.distance, std::sqrt(2.0), 1e-15);  // to the edge x = 2, y = 1
  EXPECT_NEAR((d.closest - Vec3(2, 1, 0.5)).norm(), 0.0, 1e-15);
  // Placed elsewhere: the pose moves the mesh, not the point.
  Eigen::Isometry3d moved = kIdentity;
  moved.translate(Vec3(10, 0, 0));
  EXPECT_TRUE(insideMesh(unit, moved, Vec3(11, 0.5, 0.5)));
  EXPECT_FALSE(insideMesh(unit, moved, Vec3(1, 0.5, 0.5)));
  // An open mesh (one face missing) has no inside.
  machine::TriangleMesh open = box(Vec3(0, 0, 0), Vec3(1, 1, 1));
  open.triangles.resize(10);
  const MeshProximity openBox(open);
  EXPECT_FALSE(openBox.closed());
  EXPECT_FALSE(insideMesh(openBox, kIdentity, Vec3(0.5, 0.5, 0.5)));
}

}  // namespace
}  // namespace app
