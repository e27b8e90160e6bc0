// Triangle-mesh walls: one contact per touched feature on shared edges and vertices, two in
// a concave corner, and a mesh that behaves exactly as the analytic plane.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/dem.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

using test::addRigidWallMaterial;
using test::addSphereTemplate;
using test::planeWall;
using test::singleMaterialDef;
using test::tiledSquare;

/// A sphere of radius 3 mm pressed 10 um into `wall` at `centre`, one step, no gravity.
WallWrench pressedSphere(const WallDef& wallTemplate, const Vec3& centre, int* contacts) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  const int m = addRigidWallMaterial(def, 0.5, 0.3);
  addSphereTemplate(def, 0.003);
  def.gravity.setZero();
  def.particles.push_back(ParticleDef{0, centre, Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  WallDef wall = wallTemplate;
  wall.material = m;
  def.walls.push_back(wall);
  World world(def);
  world.step();
  *contacts = world.wallContactCount();
  return world.wallWrench(WallId{0});
}

TEST(Walls, SharedEdgeOfCoplanarTrianglesGivesOneContact) {
  int planeContacts = 0, meshContacts = 0;
  const WallWrench plane = pressedSphere(planeWall("p", 0, Vec3::Zero(), Vec3::UnitZ()), Vec3(0, 0, 0.00299), &planeContacts);
  // 4 x 4 cells of 2 triangles: (0, 0) is a vertex shared by 6 triangles; the diagonal of
  // a cell, and the cell borders, are shared edges.
  const WallDef mesh = tiledSquare("m", 0, 0.1, 4);
  const Vec3 points[] = {Vec3(0, 0, 0.00299), Vec3(0.0125, 0.0125, 0.00299), Vec3(0.0125, 0.0, 0.00299),
                         Vec3(0.0, 0.01, 0.00299), Vec3(0.005, 0.007, 0.00299)};
  for (const Vec3& p : points) {
    const WallWrench w = pressedSphere(mesh, p, &meshContacts);
    EXPECT_EQ(meshContacts, 1) << p.transpose();
    EXPECT_NEAR(w.force.z(), plane.force.z(), 1e-12 * std::abs(plane.force.z())) << p.transpose();
  }
  EXPECT_EQ(planeContacts, 1);
}

/// Closed box [-h, h]^3 with outward normals, 12 triangles.
WallDef cube(double h) {
  WallDef w;
  w.name = "cube";
  for (int k = 0; k < 8; ++k) w.localVertices.emplace_back(k & 1 ? h : -h, k & 2 ? h : -h, k & 4 ? h : -h);
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    w.triangles.push_back({f[0], f[1], f[2]});
    w.triangles.push_back({f[0], f[2], f[3]});
  }
  return w;
}

TEST(Walls, ConvexEdgeAndCornerGiveOneContact) {
  const double h = 0.01, r = 0.003, depth = 1e-5;
  int contacts = 0;
  // Over the middle of the top front edge (x free, y = -h, z = h), pressed along (0, -1, 1).
  const Vec3 edgeDir = Vec3(0, -1, 1).normalized();
  const WallWrench e = pressedSphere(cube(h), Vec3(0.002, -h, h) + (r - depth) * edgeDir, &contacts);
  EXPECT_EQ(contacts, 1);
  EXPECT_NEAR(e.force.normalized().dot(-edgeDir), 1.0, 1e-12);
  // Over a corner.
  const Vec3 cornerDir = Vec3(1, 1, 1).normalized();
  const WallWrench c = pressedSphere(cube(h), Vec3(h, h, h) + (r - depth) * cornerDir, &contacts);
  EXPECT_EQ(contacts, 1);
  EXPECT_NEAR(c.force.normalized().dot(-cornerDir), 1.0, 1e-12);
  // Just inside a face near an edge: only the face pushes (no tilted edge contact).
  const WallWrench f = pressedSphere(cube(h), Vec3(0.0, -h + 0.0005, h + r - depth), &contacts);
  EXPECT_EQ(contacts, 1);
  EXPECT_NEAR(f.force.normalized().z(), -1.0, 1e-12);
}

TEST(Walls, ConcaveCornerGivesTwoContacts) {
  // Floor z = 0 and side wall x = 0 meeting at a right angle; sphere touching both.
  WallDef corner;
  corner.name = "corner";
  corner.localVertices = {Vec3(0, -0.05, 0), Vec3(0.05, -0.05, 0), Vec3(0.05, 0.05, 0), Vec3(0, 0.05, 0),
                          Vec3(0, -0.05, 0.05), Vec3(0, 0.05, 0.05)};
  corner.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 5}, {0, 5, 4}};
  int contacts = 0;
  const WallWrench w = pressedSphere(corner, Vec3(0.00299, 0.0, 0.00299), &contacts);
  EXPECT_EQ(contacts, 2);
  EXPECT_LT(w.force.x(), 0.0);  // the sphere pushes the side wall towards -x
  EXPECT_LT(w.force.z(), 0.0);  // and the floor down
  EXPECT_NEAR(w.force.x(), w.force.z(), 1e-12 * std::abs(w.force.z()));
}

/// Sphere launched sliding with spin over a surface, friction on; returns the trajectory
/// and the wall contact count of every step.
std::vector<Vec3> rollAcross(const WallDef& surface, std::vector<int>* contactsPerStep) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3, 0.01);
  const int m = addRigidWallMaterial(def, 0.5, 0.3, 0.01);
  const double r = 0.0025;
  addSphereTemplate(def, r);
  def.particles.push_back(ParticleDef{0, Vec3(-0.03, -0.021, r - 1e-6), Quat::Identity(), Vec3(1.0, 0.6, 0), Vec3(0, 0, 30)});
  WallDef wall = surface;
  wall.material = m;
  def.walls.push_back(wall);
  def.timeStep = 1e-6;
  World world(def);
  std::vector<Vec3> path;
  for (int k = 0; k < 50000; ++k) {
    world.step();
    contactsPerStep->push_back(world.wallContactCount());
    if (k % 1000 == 0) path.push_back(world.positions()[0]);
  }
  path.push_back(world.positions()[0]);
  path.push_back(world.angularVelocities()[0]);
  return path;
}

TEST(Walls, SphereRollingOverManyTrianglesMovesAsOnAnAnalyticPlane) {
  std::vector<int> planeCounts, meshCounts;
  const std::vector<Vec3> onPlane = rollAcross(planeWall("p", 0, Vec3::Zero(), Vec3::UnitZ()), &planeCounts);
  // 40 x 40 cells of 2.5 mm: the sphere crosses dozens of edges and vertices.
  const std::vector<Vec3> onMesh = rollAcross(tiledSquare("m", 0, 0.1, 40), &meshCounts);
  // The launch bounces a little (0 contacts for a while), then it rolls: the mesh gives
  // exactly the plane's contact at every step, never two.
  ASSERT_EQ(planeCounts.size(), meshCounts.size());
  int differing = 0, rollingSteps = 0;
  for (size_t k = 0; k < planeCounts.size(); ++k) {
    differing += planeCounts[k] != meshCounts[k];
    rollingSteps += meshCounts[k] == 1;
    EXPECT_LE(meshCounts[k], 1) << k;
  }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(rollingSteps, 45000);
  ASSERT_EQ(onPlane.size(), onMesh.size());
  EXPECT_GT((onPlane.back() - onPlane.front()).norm(), 0.0);
  for (size_t k = 0; k < onPlane.size(); ++k) {
    EXPECT_LT((onPlane[k] - onMesh[k]).norm(), 1e-9 * (1.0 + onPlane[k].norm())) << k;
  }
}

}  // namespace
}  // namespace dem
