// Verification case G8 of docs/verification.md: a sphere launched sliding without spin on a
// flat plane (the billiard-ball problem). Coulomb friction mu m g decelerates the centre and
// spins the sphere up until the contact point stops slipping:
//   t* = 2 v0 / (7 mu g),  v* = 5 v0 / 7,  w* = v* / R,  s* = 12 v0^2 / (49 mu g),
// then it rolls at constant speed (no rolling friction).
//
// The sphere is first put at rest on the plane: it starts touching, falls into its static
// Hertz overlap under gravity and settles there through the contact damping (e = 0.5). Then
// it gets v0 along +x. Contact-point slip is v_x - R w_y; the end of slip is its first zero
// crossing, interpolated linearly between the two steps around it (t*, and v, w, x there).
// Measured values are printed ("[G8] ...") for docs/verification.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>

#include "dem/dem.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

using test::addRigidWallMaterial;
using test::addSphereTemplate;
using test::planeWall;
using test::singleMaterialDef;

void report(const char* quantity, double measured, double expected, const char* unit) {
  std::cout << "[G8] " << quantity << ": measured " << std::setprecision(7) << measured << " " << unit << ", expected "
            << expected << " " << unit << " (" << std::showpos << std::setprecision(3)
            << 100.0 * (measured - expected) / expected << std::noshowpos << " %)\n";
}

TEST(Verification, G8_SphereLaunchedSlidingWithoutSpin) {
  // Inputs of verification.md G8: R = 5 mm, g = 9.81 m/s^2, mu = 0.3, v0 = 1 m/s, w0 = 0,
  // mu_r = 0. Density and stiffness are free; a glass-like density and E = 1 GPa keep the
  // static overlap at 0.25 um (5e-5 R) and the contact period at 0.8 ms.
  const double radius = 5e-3, g = 9.81, mu = 0.3, v0 = 1.0;
  WorldDef def = singleMaterialDef(2500.0, 1.0e9, 0.3, 0.5, mu, 0.0);
  const int wall = addRigidWallMaterial(def, 0.5, mu, 0.0);
  addSphereTemplate(def, radius);
  def.gravity = Vec3(0.0, 0.0, -g);
  def.timeStep = 2e-6;              // 400 steps per period of the static contact
  def.expectedImpactSpeed = 0.1;    // the settling sphere never moves faster
  def.walls.push_back(planeWall("floor", wall, Vec3::Zero(), Vec3::UnitZ()));
  def.particles.push_back(ParticleDef{0, Vec3(0.0, 0.0, radius), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  World world(def);

  // Settle into the static overlap (25 contact periods; the damping leaves ~e^-30).
  const double settleTime = 0.02;
  while (world.time() < settleTime) ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
  ASSERT_EQ(world.wallContactCount(), 1);
  ASSERT_LT(world.velocities()[0].norm(), 1e-6);

  // Launch: v0 along +x, no spin.
  world.setParticleVelocity(0, Vec3(v0, 0.0, 0.0), Vec3::Zero());
  const double t0 = world.time(), x0 = world.positions()[0].x();
  const auto slipOf = [&world, radius] { return world.velocities()[0].x() - radius * world.angularVelocities()[0].y(); };

  const double tStar = 2.0 * v0 / (7.0 * mu * g), vStar = 5.0 * v0 / 7.0;
  const double wStar = vStar / radius, sStar = 12.0 * v0 * v0 / (49.0 * mu * g);
  // verification.md: t* = 0.09708 s, v* = 0.714286 m/s, w* = 142.857 rad/s, s* = 0.08321 m.
  EXPECT_NEAR(tStar, 0.09708, 1e-5);
  EXPECT_NEAR(sStar, 0.08321, 1e-5);

  // Slide until the slip first crosses zero.
  double prevSlip = slipOf(), prevTime = t0, prevV = v0, prevW = 0.0, prevX = x0;
  double slipEnd = -1.0, vEnd = 0.0, wEnd = 0.0, xEnd = 0.0;
  while (world.time() < t0 + 2.0 * tStar) {
    ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
    const double slip = slipOf(), v = world.velocities()[0].x(), w = world.angularVelocities()[0].y();
    const double x = world.positions()[0].x();
    if (slip <= 0.0) {
      const double f = prevSlip / (prevSlip - slip);  // fraction of the step at the crossing
      slipEnd = prevTime + f * (world.time() - prevTime) - t0;
      vEnd = prevV + f * (v - prevV);
      wEnd = prevW + f * (w - prevW);
      xEnd = prevX + f * (x - prevX);
      break;
    }
    prevSlip = slip;
    prevTime = world.time();
    prevV = v;
    prevW = w;
    prevX = x;
  }
  ASSERT_GT(slipEnd, 0.0) << "the sphere was still slipping after " << 2.0 * tStar << " s";
  report("end of slip t*", slipEnd, tStar, "s");
  report("speed at t* v*", vEnd, vStar, "m/s");
  report("spin at t* w*", wEnd, wStar, "rad/s");
  report("slide distance s*", xEnd - x0, sStar, "m");
  // Tolerances: t*, s* +-1 %; v* +-0.5 % (w* = v*/R: held to the same 0.5 %).
  EXPECT_NEAR(slipEnd, tStar, 0.01 * tStar);
  EXPECT_NEAR(xEnd - x0, sStar, 0.01 * sStar);
  EXPECT_NEAR(vEnd, vStar, 0.005 * vStar);
  EXPECT_NEAR(wEnd, wStar, 0.005 * wStar);

  // Rolling: the tangential spring rings once the slip stops; the ripples must stay below
  // 0.5 % of v*, and the speed must drift by <= 0.1 % per second (0.2 s of rolling).
  const double rollStart = world.time(), rollTime = 0.2;
  double vEarly = 0.0, maxRipple = 0.0;
  bool earlyTaken = false;
  while (world.time() < rollStart + rollTime) {
    ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
    const double v = world.velocities()[0].x();
    maxRipple = std::max(maxRipple, std::abs(v - vEnd) / vStar);
    if (!earlyTaken && world.time() >= rollStart + 0.02) {
      vEarly = v;
      earlyTaken = true;
    }
  }
  const double drift = std::abs(world.velocities()[0].x() - vEarly) / vStar / (world.time() - rollStart - 0.02);
  std::cout << "[G8] rolling: largest ripple " << std::setprecision(3) << 100.0 * maxRipple << " % of v*, drift "
            << 100.0 * drift << " % per second, final slip " << slipOf() << " m/s\n";
  EXPECT_LE(maxRipple, 0.005);
  EXPECT_LE(drift, 0.001);
}

}  // namespace
}  // namespace dem
