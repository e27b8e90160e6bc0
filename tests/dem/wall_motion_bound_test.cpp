// Tests of the walls' displacement bound (dem/wall_motion_bound.h): for meshes moved rigidly
// as the wall update moves them (r l + t of the local vertices), the bound from three or four
// reference vertices is never below the largest displacement of all vertices as the expiry
// test computes it, and no more than round-off above it where the box's corners are vertices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "dem/wall_motion_bound.h"

namespace dem {
namespace {

/// The world vertices of a pose, as the wall update computes them (dem/walls.cpp).
std::vector<Vec3> placed(const std::vector<Vec3>& local, const Quat& q, const Vec3& t) {
  const Mat3 r = q.toRotationMatrix();
  std::vector<Vec3> world(local.size());
  for (size_t v = 0; v < local.size(); ++v) world[v] = r * local[v] + t;
  return world;
}

/// The expiry test's exact value: the largest vertex displacement.
double largestDisplacement(const std::vector<Vec3>& now, const std::vector<Vec3>& atBuild) {
  double d2 = 0.0;
  for (size_t v = 0; v < now.size(); ++v) d2 = std::max(d2, (now[v] - atBuild[v]).squaredNorm());
  return std::sqrt(d2);
}

Quat randomRotation(std::mt19937_64& rng, double maxAngle) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
  return Quat(Eigen::AngleAxisd(maxAngle * u(rng), axis));
}

/// A solid arm-like cloud: a 0.3 m x 0.04 m x 0.01 m box's corners and points inside and on
/// its faces, 0.5 m from the wall frame's origin (as a Charpy arm from its hinge).
std::vector<Vec3> armCloud(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> l;
  for (int c = 0; c < 8; ++c) l.emplace_back(0.5 + 0.3 * (c & 1), 0.04 * ((c >> 1) & 1), 0.01 * ((c >> 2) & 1));
  for (int k = 0; k < 200; ++k) l.emplace_back(0.5 + 0.3 * u(rng), 0.04 * u(rng), 0.01 * u(rng));
  return l;
}

/// A flat 5 x 5 grid of a plate (z = 0), 0.05 m across.
std::vector<Vec3> flatPlate() {
  std::vector<Vec3> l;
  for (int j = 0; j <= 5; ++j)
    for (int i = 0; i <= 5; ++i) l.emplace_back(-0.025 + 0.01 * i, -0.025 + 0.01 * j, 0.0);
  return l;
}

/// Random small and large rigid motions (a third of them translations) from random poses: the
/// bound covers the exact value.
void expectBoundCovers(const std::vector<Vec3>& local, int expectedReferences, std::mt19937_64& rng) {
  const WallMotionBound b = makeWallMotionBound(local);
  ASSERT_EQ(b.vertexCount, local.size());
  ASSERT_EQ(b.referenceCount, expectedReferences);
  ASSERT_GE(b.coordinateSum, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const Quat q0 = randomRotation(rng, M_PI);
    const Vec3 t0(u(rng), u(rng), u(rng));
    // Motions from 1e-9 m and rad (a step's) to 0.1 m and 1 rad.
    const double scale = std::pow(10.0, -9.0 + 8.0 * (trial % 9) / 8.0);
    const Quat q1 = trial % 3 == 0 ? q0 : (randomRotation(rng, scale) * q0).normalized();
    const Vec3 t1 = t0 + scale * Vec3(u(rng), u(rng), u(rng));
    const std::vector<Vec3> atBuild = placed(local, q0, t0), now = placed(local, q1, t1);
    const double exact = largestDisplacement(now, atBuild);
    const double bound = wallDisplacementBound(b, now, atBuild);
    ASSERT_GE(bound, exact) << "trial " << trial << " scale " << scale;
    // The box's corners are vertices of these meshes: the bound is the exact value to its
    // round-off allowances (relative 1e-9, absolute a picometre on metres).
    EXPECT_LE(bound, exact * (1.0 + 1e-8) + 1e-10) << "trial " << trial << " scale " << scale;
  }
  // No motion: no more than the round-off allowance (a picometre on metres).
  const std::vector<Vec3> still = placed(local, randomRotation(rng, M_PI), Vec3(0.3, -0.2, 0.1));
  EXPECT_LT(wallDisplacementBound(b, still, still), 1e-10);
}

TEST(WallMotionBound, CoversEveryVertexOfASolidMeshMovedRigidly) {
  std::mt19937_64 rng(11);
  expectBoundCovers(armCloud(rng), 4, rng);
}

TEST(WallMotionBound, CoversEveryVertexOfAFlatMeshWithThreeReferences) {
  std::mt19937_64 rng(12);
  expectBoundCovers(flatPlate(), 3, rng);
}

TEST(WallMotionBound, NoBoundForSmallOrDegenerateMeshes) {
  // Fewer vertices than the bound pays for, and a line of vertices (no plane to span):
  // the expiry test's loop over every vertex runs.
  std::vector<Vec3> few(kMinVerticesForBound - 1);
  for (size_t v = 0; v < few.size(); ++v) few[v] = Vec3(0.01 * static_cast<double>(v), 0.02 * static_cast<double>(v % 3), 0.0);
  EXPECT_EQ(makeWallMotionBound(few).referenceCount, 0);
  std::vector<Vec3> line(40);
  for (size_t v = 0; v < line.size(); ++v) line[v] = Vec3(0.01 * static_cast<double>(v), 0.0, 0.0);
  EXPECT_EQ(makeWallMotionBound(line).referenceCount, 0);
  // A plate bent out of its plane by far more than round-off, too thin for four references.
  std::vector<Vec3> warped = flatPlate();
  warped[7].z() = 1e-6;
  EXPECT_EQ(makeWallMotionBound(warped).referenceCount, 0);
}

}  // namespace
}  // namespace dem
