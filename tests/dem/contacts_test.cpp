// The pair stage (dem/contacts.cpp) against the Hertz closed form where most rows of the
// neighbour list are empty: the clumps' loop reads a row only when it has pairs (its first
// pair is the last row's end), so a contact after many empty rows, in a later chunk of
// kPairChunkSpheres rows, must still get its force.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/dem.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

using test::addSphereTemplate;
using test::singleMaterialDef;

TEST(Contacts, PairsAfterEmptyRowsGetTheHertzForce) {
  const double youngs = 1e7, poisson = 0.25, r = 0.0025, overlap = 2e-5;
  WorldDef def = singleMaterialDef(2650.0, youngs, poisson, 1.0, 0.0);
  const int sphere = addSphereTemplate(def, r);
  // Two-sphere clumps: the world is not all single spheres, so the clumps' loop runs.
  def.templates.push_back(
      TemplateDef{"pair", {SphereDef{Vec3(-0.001, 0, 0), 0.002}, SphereDef{Vec3(0.001, 0, 0), 0.002}}, 0});
  const int clump = static_cast<int>(def.templates.size()) - 1;
  def.gravity.setZero();
  def.timeStep = 1e-7;
  auto addSphere = [&](const Vec3& x) {
    def.particles.push_back(ParticleDef{sphere, x, Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  };
  // A touching pair first (rows 0 and 1), then 150 clumps 5 cm apart (300 rows without a
  // pair), then a second touching pair (rows 302 and 303, the third chunk of 128 rows).
  addSphere(Vec3(-0.1, 0, 0));
  addSphere(Vec3(-0.1 + 2.0 * r - overlap, 0, 0));
  for (int ix = 0; ix < 6; ++ix) {
    for (int iy = 0; iy < 5; ++iy) {
      for (int iz = 0; iz < 5; ++iz) {
        def.particles.push_back(
            ParticleDef{clump, Vec3(0.05 * ix, 0.05 * iy, 0.05 * iz), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
      }
    }
  }
  addSphere(Vec3(0.4, 0.1, 0.1));
  addSphere(Vec3(0.4, 0.1, 0.1 + 2.0 * r - overlap));
  World world(def);
  ASSERT_EQ(world.step(), kStepOk);

  // F = 4/3 E* sqrt(R*) d^(3/2), E* = E / (2 (1 - nu^2)), R* = r/2. In one step of 1e-7 s the
  // spheres move by about 1e-12 m, so the overlap is the initial one to 1e-7.
  const double effYoungs = youngs / (2.0 * (1.0 - poisson * poisson));
  const double hertz = 4.0 / 3.0 * effYoungs * std::sqrt(0.5 * r) * std::pow(overlap, 1.5);
  const int last = world.particleCount() - 1;
  const auto forces = world.forces();
  EXPECT_NEAR(forces[0].x(), -hertz, 1e-6 * hertz);
  EXPECT_NEAR(forces[1].x(), hertz, 1e-6 * hertz);
  EXPECT_NEAR(forces[last - 1].z(), -hertz, 1e-6 * hertz);
  EXPECT_NEAR(forces[last].z(), hertz, 1e-6 * hertz);
  EXPECT_LT(forces[0].tail<2>().norm(), 1e-12 * hertz);
  EXPECT_LT(forces[last].head<2>().norm(), 1e-12 * hertz);
  // The clumps touch nothing.
  for (int p = 2; p < last - 1; ++p) EXPECT_EQ(forces[p].norm(), 0.0) << p;
}

}  // namespace
}  // namespace dem
