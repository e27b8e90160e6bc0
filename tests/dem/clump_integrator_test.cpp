// The clumps' spin (dem/clump_integrator.cpp): an axisymmetric clump (two spheres on a line,
// the study's bark particle) takes the exact torque-free turn; checked against the closed form
// of the free symmetric top, on the lane path (turns below 0.01 rad a step) and on the scalar
// path (larger turns). The asymmetric clump's implicit midpoint rule is checked in world_test.cpp.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/dem.h"
#include "dem/templates.h"
#include "dem/world_state.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

using test::singleMaterialDef;

constexpr double kDensity = 1000.0;

/// A free two-sphere clump (axis along the template's x) turned by `orientation`, spinning at w0.
WorldDef twoSphereClumpDef(double dt, const Quat& orientation, const Vec3& w0) {
  WorldDef def = singleMaterialDef(kDensity, 1e4, 0.25, 0.5, 0.3);  // soft: only for the dt check
  def.templates.push_back(TemplateDef{"pair", {SphereDef{Vec3(-0.005, 0, 0), 0.01}, SphereDef{Vec3(0.005, 0, 0), 0.01}}, 0});
  def.gravity.setZero();
  def.timeStep = dt;
  def.particles.push_back(ParticleDef{0, Vec3::Zero(), orientation, Vec3::Zero(), w0});
  return def;
}

Quat rotationOf(const Vec3& phi) {
  const double angle = phi.norm();
  return angle > 0.0 ? Quat(Eigen::AngleAxisd(angle, phi / angle)) : Quat::Identity();
}

/// Runs the clump for `steps` steps and compares its orientation and spin with the free
/// symmetric top: L constant in the world frame, q(t) = R(t L / I_perp) q0 R(t (1/I_ax -
/// 1/I_perp) (a.L) e) with e the body axis and a = q0 e.
void expectClosedForm(double dt, int steps, const Vec3& w0, double tolerance) {
  const Quat q0(Eigen::AngleAxisd(0.7, Vec3(1, -2, 0.5).normalized()));
  const WorldDef def = twoSphereClumpDef(dt, q0, w0);
  World world(def);
  const TemplateProperties tp = computeTemplateProperties(def.templates[0], kDensity);
  // The template's moments about x (the axis) and the mean of the two others.
  const double iAx = tp.inertia(0, 0), iPerp = 0.5 * (tp.inertia(1, 1) + tp.inertia(2, 2));
  ASSERT_GT(std::abs(iPerp - iAx), 0.1 * iAx);  // a clearly prolate clump: the axis precesses
  const Vec3 e = Vec3::UnitX();
  const Vec3 L = world.particleAngularMomentum(0);
  const double axialMomentum = (q0 * e).dot(L);
  for (int k = 0; k < steps; ++k) ASSERT_EQ(world.step(), static_cast<uint32_t>(kStepOk));
  const double t = steps * dt;
  const Quat expected = rotationOf(t / iPerp * L) * q0 * rotationOf(t * (1.0 / iAx - 1.0 / iPerp) * axialMomentum * e);
  const Quat q = world.orientations()[0];
  EXPECT_LT(q.angularDistance(expected), tolerance);
  // w = L / I_perp + (1/I_ax - 1/I_perp) (a.L) a with a the axis now.
  const Vec3 a = expected * e;
  const Vec3 wExpected = L / iPerp + (1.0 / iAx - 1.0 / iPerp) * axialMomentum * a;
  EXPECT_LT((world.angularVelocities()[0] - wExpected).norm(), tolerance * wExpected.norm());
  EXPECT_LT((world.particleAngularMomentum(0) - L).norm(), 1e-13 * L.norm());
  // The run went round several times (the test is not a short one).
  EXPECT_GT(t * wExpected.norm(), 10.0);
}

TEST(ClumpIntegrator, AxisymmetricClumpFollowsTheFreeSymmetricTop) {
  // |w| dt = 1e-3: the lanes' series turn. 20 000 steps, about 20 rad.
  expectClosedForm(1e-4, 20000, Vec3(3.0, -5.0, 8.0), 1e-11);
}

TEST(ClumpIntegrator, AxisymmetricClumpAtHighSpinTakesTheExactRotation) {
  // |w| dt = 0.03: turns beyond the series' 0.01 rad, by the scalar path's exact rotation.
  expectClosedForm(1e-4, 2000, Vec3(90.0, -150.0, 240.0), 1e-11);
}

TEST(ClumpIntegrator, ClumpsOfBothKindsInOneBlockTurnAsEachAlone) {
  // An axisymmetric pair and an asymmetric three-sphere clump, far apart, in one block of lanes
  // (both lane functions run and each lane takes its own), against each in a world of its own:
  // bit for bit.
  const double dt = 1e-4;
  const Quat q0(Eigen::AngleAxisd(0.7, Vec3(1, -2, 0.5).normalized()));
  const Vec3 w0(3.0, -5.0, 8.0);
  const TemplateDef tri{"tri", {SphereDef{Vec3(0, 0, 0), 0.01}, SphereDef{Vec3(0.012, 0, 0), 0.008},
                                SphereDef{Vec3(0, 0.009, 0.002), 0.006}}, 0};
  WorldDef pairAlone = twoSphereClumpDef(dt, q0, w0);
  WorldDef triAlone = pairAlone;
  triAlone.templates = {tri};
  triAlone.particles[0].position = Vec3(1, 0, 0);
  WorldDef both = pairAlone;
  both.templates.push_back(tri);
  both.particles.push_back(triAlone.particles[0]);
  both.particles[1].templateIndex = 1;
  World a(pairAlone), b(triAlone), ab(both);
  for (int k = 0; k < 200; ++k) {
    a.step();
    b.step();
    ab.step();
  }
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(ab.orientations()[0].coeffs()[i], a.orientations()[0].coeffs()[i]);
    EXPECT_EQ(ab.orientations()[1].coeffs()[i], b.orientations()[0].coeffs()[i]);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(ab.angularVelocities()[0][i], a.angularVelocities()[0][i]);
    EXPECT_EQ(ab.angularVelocities()[1][i], b.angularVelocities()[0][i]);
  }
  // Both clumps did turn.
  EXPECT_GT(a.orientations()[0].angularDistance(q0), 0.05);
  EXPECT_GT(b.orientations()[0].angularDistance(q0), 0.05);
}

TEST(ClumpIntegrator, LaneSphereCentresAreEigensBitForBit) {
  // The first half step places the spheres of the clumps in its lanes (dem/clump_lanes.h):
  // the centres must be position + R(q) local with Eigen's rotation matrix and product, bit for
  // bit, in each kind of block: all pairs (the exact turn), pairs and three-sphere clumps (both
  // lane functions), three-sphere clumps alone (the iteration), rods of five spheres (more
  // than the lanes place: clump by clump). Some spin fast enough for the scalar form.
  WorldDef def = singleMaterialDef(kDensity, 1e4, 0.25, 0.5, 0.3);
  def.gravity = Vec3(0, 0, -9.81);
  def.timeStep = 1e-4;
  def.templates.push_back(TemplateDef{"pair", {SphereDef{Vec3(-0.005, 0, 0), 0.01}, SphereDef{Vec3(0.005, 0, 0), 0.01}}, 0});
  def.templates.push_back(TemplateDef{"tri", {SphereDef{Vec3(0, 0, 0), 0.01}, SphereDef{Vec3(0.012, 0, 0), 0.008},
                                              SphereDef{Vec3(0, 0.009, 0.002), 0.006}}, 0});
  TemplateDef rod{"rod", {}, 0};
  for (int k = 0; k < 5; ++k) rod.spheres.push_back(SphereDef{Vec3(0.004 * k, 0, 0), 0.005});
  def.templates.push_back(rod);
  const int kinds[] = {40, 56, 10};  // pairs (blocks 0 and 1), tris (blocks 1 and 2), rods (block 3)
  int n = 0;
  for (int t = 0; t < 3; ++t) {
    for (int k = 0; k < kinds[t]; ++k, ++n) {
      const Quat q(Eigen::AngleAxisd(0.3 + 0.1 * n, Vec3(1, 0.5 * std::sin(n), -0.2 * n).normalized()));
      // Every fifth clump at about 200 rad/s: 0.02 rad a step, beyond the series.
      const double speed = n % 5 == 0 ? 200.0 : 3.0 + n;
      const Vec3 w = speed * Vec3(std::cos(n), std::sin(2.0 * n), 0.5).normalized();
      def.particles.push_back(ParticleDef{t, Vec3(0.1 * (n % 10), 0.1 * (n / 10), 0), q, Vec3(0.1 * n, -0.2, 0.3), w});
    }
  }
  World world(def);
  const WorldState& s = world.stateUnchecked();
  ASSERT_EQ(s.clumpLanes.size(), 4u);
  EXPECT_EQ(s.clumpLanes[0].axisymmetricCount, s.clumpLanes[0].laneCount);
  EXPECT_GT(s.clumpLanes[1].axisymmetricCount, 0);
  EXPECT_LT(s.clumpLanes[1].axisymmetricCount, s.clumpLanes[1].laneCount);
  EXPECT_EQ(s.clumpLanes[2].axisymmetricCount, 0);
  EXPECT_EQ(s.clumpLanes[2].sphereSlots, 3);
  EXPECT_EQ(s.clumpLanes[3].sphereSlots, 0);
  for (int step = 0; step < 30; ++step) {
    ASSERT_EQ(world.step(), static_cast<uint32_t>(kStepOk));
    for (int i = 0; i < n; ++i) {
      const Mat3 r = s.orientation[i].toRotationMatrix();
      for (int k = s.firstSphere[i]; k < s.firstSphere[i + 1]; ++k) {
        const Vec3 expected = s.position[i] + r * s.sphereLocal[k];
        for (int a = 0; a < 3; ++a) ASSERT_EQ(s.spherePos[k][a], expected[a]) << "particle " << i << " sphere " << k;
      }
    }
  }
  // The clumps did move and turn.
  EXPECT_GT(world.orientations()[0].angularDistance(def.particles[0].orientation), 0.5);
  EXPECT_GT((world.positions()[50] - def.particles[50].position).norm(), 0.01);
}

}  // namespace
}  // namespace dem
