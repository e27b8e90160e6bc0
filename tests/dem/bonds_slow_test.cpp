// Long bond checks (ctest label "slow"): the study's bonded internode left alone for
// 100 000 steps at the production time step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "dem/dem.h"
#include "dem/specimen.h"

namespace dem {
namespace {

TEST(BondsSlow, BondedInternodeAtRestFor100000Steps) {
  // No gravity, no load, dt = 1e-6 s: no drift, no break, no contact, bond loads zero.
  const InternodeModel m = buildInternode(InternodeDef{});
  WorldDef def = m.fragment;
  def.gravity.setZero();
  def.timeStep = 1e-6;
  World world(def);
  const std::vector<Vec3> x0(world.positions().begin(), world.positions().end());
  double maxLoad = 0.0;
  for (int k = 0; k < 100000; ++k) {
    ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
    if (k % 1000 == 0) {
      for (const BondLoads& L : world.bondLoads()) maxLoad = std::max(maxLoad, L.forceOnA.norm() + L.torqueOnA.norm());
    }
  }
  double drift = 0.0;
  for (int i = 0; i < world.particleCount(); ++i) drift = std::max(drift, (world.positions()[i] - x0[i]).norm());
  std::printf("internode at rest, 100000 steps: max drift %.3e m, max bond load %.3e\n", drift, maxLoad);
  EXPECT_EQ(world.intactBondCount(), world.bondCount());
  EXPECT_EQ(world.pairContactCount(), 0);
  EXPECT_LT(drift, 1e-12);
  EXPECT_LT(maxLoad, 1e-9);
  EXPECT_TRUE(world.bondBreakHistory().empty());
}

}  // namespace
}  // namespace dem
