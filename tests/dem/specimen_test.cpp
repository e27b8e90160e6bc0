// Internode builder (dem/specimen.cpp): layout and counts of the study's first internode,
// typed bonds, mass and its scaling, other internodes, and the bonded internode at rest.
#include <gtest/gtest.h>

#include <string>

#include <cmath>
#include <cstdio>

#include "dem/dem.h"
#include "dem/specimen.h"

namespace dem {
namespace {

TEST(Specimen, StudyInternodeLayoutAndCounts) {
  const InternodeModel m = buildInternode(InternodeDef{});
  std::printf("%s", m.report.c_str());
  // 12 bark columns fit with the zip offset (model.md §3); clumps of pitch 3 r along 120.63 mm.
  EXPECT_EQ(m.barkColumns, 12);
  EXPECT_EQ(m.particleCounts[0], 6 * 15);
  EXPECT_EQ(m.particleCounts[1], 6 * 15);
  EXPECT_EQ(m.pithLayers, 23);
  EXPECT_EQ(m.particleCounts[2] + m.particleCounts[3], 23 * m.pithPerLayer);
  EXPECT_EQ(m.particleCounts[2], 12 * m.pithPerLayer);  // P3 on even layers
  // Every bond type occurs; no two unbonded spheres overlap.
  for (int k = 0; k < 5; ++k) EXPECT_GT(m.bondCounts[k], 0) << "bond type " << k;
  EXPECT_GE(m.minUnbondedGap, 0.0);
  // Bark axial bonds: 14 per P1 column and 14 per P2 column (15 clumps end to end).
  EXPECT_EQ(m.bondCounts[0], 12 * 14);
  // Pith axial bonds: each sphere of a layer to the same one in the next layer.
  EXPECT_EQ(m.bondCounts[2], 22 * m.pithPerLayer);
  // Mass: union of the clump spheres, reported against the real 42.52 g.
  EXPECT_NEAR(m.realMass, 42.52e-3, 1e-12);
  EXPECT_GT(m.modelMass, m.realMass);
  EXPECT_NE(m.report.find("vs real 42.52 g"), std::string::npos);
  // The bonds' section: fewer than the solid circle's second moment, but of its order.
  EXPECT_GT(m.sectionSecondMoment, 0.05 * m.solidSecondMoment);
  EXPECT_LT(m.sectionSecondMoment, m.solidSecondMoment);
}

TEST(Specimen, DensityScalingHitsTargetMassInTheWorld) {
  InternodeDef in;
  in.targetMass = 42.52e-3;
  const InternodeModel m = buildInternode(in);
  EXPECT_NEAR(m.modelMass, 42.52e-3, 1e-12);
  WorldDef def = m.fragment;
  def.gravity.setZero();
  def.timeStep = 2e-7;
  World world(def);
  double total = 0.0;
  for (int i = 0; i < world.particleCount(); ++i) total += world.particleMass(i);
  EXPECT_NEAR(total, 42.52e-3, 1e-6 * 42.52e-3);
  EXPECT_EQ(world.bondCount(), static_cast<int>(def.bonds.size()));
  // World's bond types follow the particle-type pairs as the builder counted them.
  std::array<int, 5> counts{};
  for (int k = 0; k < world.bondCount(); ++k) ++counts[world.bondInfo(k).bondType];
  EXPECT_EQ(counts, m.bondCounts);
}

TEST(Specimen, OtherInternodesWithoutCodeChanges) {
  InternodeDef in;
  in.diameter = 32e-3;
  in.length = 60e-3;
  in.sphereRadius = 2.0e-3;
  const InternodeModel m = buildInternode(in);
  EXPECT_GT(m.barkColumns, 12);
  EXPECT_EQ(m.barkColumns % 2, 0);
  EXPECT_GT(m.pithPerLayer, 5);  // a wider pith holds more than one ring
  EXPECT_GE(m.minUnbondedGap, 0.0);
  for (int k = 0; k < 5; ++k) EXPECT_GT(m.bondCounts[k], 0) << "bond type " << k;
  InternodeDef bad;
  bad.diameter = 10e-3;
  EXPECT_THROW(buildInternode(bad), DefinitionError);
}

// More bark columns than fit around the ring would overlap (and 1000 of them took minutes to
// bond): refused at once with the count that fits; the count that fits is accepted.
TEST(Specimen, MoreBarkColumnsThanFitAreRefused) {
  InternodeDef in;
  in.barkColumns = 1000;
  try {
    buildInternode(in);
    ADD_FAILURE() << "1000 bark columns were accepted";
  } catch (const DefinitionError& e) {
    EXPECT_NE(std::string(e.what()).find("must be at most 12"), std::string::npos) << e.what();
  }
  in.barkColumns = 14;
  EXPECT_THROW(buildInternode(in), DefinitionError);
  in.barkColumns = 12;
  EXPECT_EQ(buildInternode(in).barkColumns, 12);
  in.barkColumns = 10;  // fewer than fit: gaps between the columns, allowed
  EXPECT_EQ(buildInternode(in).barkColumns, 10);
}

/// The study's internode, bonded, left alone (no gravity, no load) for `steps` steps.
void internodeAtRest(int steps) {
  const InternodeModel m = buildInternode(InternodeDef{});
  WorldDef def = m.fragment;
  def.gravity.setZero();
  def.timeStep = 2e-7;
  World world(def);
  std::printf("bonds' critical time step %.4g s\n", world.bondCriticalTimeStep());
  const std::vector<Vec3> x0(world.positions().begin(), world.positions().end());
  double maxLoad = 0.0;
  for (int k = 0; k < steps; ++k) {
    ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
    if (k % 1000 == 0 || k == steps - 1) {
      for (const BondLoads& L : world.bondLoads()) maxLoad = std::max(maxLoad, L.forceOnA.norm() + L.torqueOnA.norm());
    }
  }
  double drift = 0.0;
  for (int i = 0; i < world.particleCount(); ++i) drift = std::max(drift, (world.positions()[i] - x0[i]).norm());
  EXPECT_EQ(world.intactBondCount(), world.bondCount());
  EXPECT_EQ(world.pairContactCount(), 0);
  EXPECT_LT(drift, 1e-12);
  EXPECT_LT(maxLoad, 1e-9);
  std::printf("internode at rest, %d steps: max drift %.3e m, max bond load %.3e\n", steps, drift, maxLoad);
}

TEST(Specimen, BondedInternodeAtRestStaysAtRest) { internodeAtRest(10000); }

}  // namespace
}  // namespace dem
