// A wall's mass model (dem/types.h, WallMassModel): the effective mass at a contact point along
// its normal against closed forms, the contact's damping with the reduced mass, the refusal of
// bad models, and the model carried by a checkpoint.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/dem.h"
#include "dem/wall_mass.h"
#include "dem/world_checkpoint.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

using test::addRigidWallMaterial;
using test::addSphereTemplate;
using test::planeWall;
using test::singleMaterialDef;

// A free body (mass M, inverse inertia about its COM c) and a hinge (axis a through h, moment I_a):
// 1/m_w = 1/M + (r x n).I^-1 (r x n) and ((r x n).a)^2 / I_a, r = p - c.
TEST(WallMass, EffectiveMassAtAPointAlongTheNormalIsTheClosedForm) {
  // Free box: M = 2 kg, principal moments (0.1, 0.2, 0.4) kg m^2 along the world axes, COM at
  // c = (1, 2, 3) m. Struck at p = c + (0.3, 0, 0) along n = y: r x n = (0, 0, 0.3), so
  // 1/m_w = 1/2 + 0.3^2 / 0.4 = 0.725 1/kg.
  WallMassModel box;
  box.inverseMass = 0.5;
  box.referencePoint = Vec3(1, 2, 3);
  box.inverseInertia = Vec3(1.0 / 0.1, 1.0 / 0.2, 1.0 / 0.4).asDiagonal();
  EXPECT_NEAR(wallInverseMassAt(box, Vec3(1.3, 2, 3), Vec3::UnitY()), 0.5 + 0.09 / 0.4, 1e-15);
  // Through the COM (r parallel to n): the mass alone.
  EXPECT_NEAR(wallInverseMassAt(box, Vec3(1, 2.7, 3), Vec3::UnitY()), 0.5, 1e-15);

  // Hinge along y through h = (0, 5, 0) (any point of the axis), I_a = 3 kg m^2, struck at depth
  // 0.8 m below the axis along x: m_w = I_a / 0.8^2 = 4.6875 kg; a point shifted along the axis
  // and a normal with a part along the radius (which the hinge does not resist) change nothing
  // but the normal's lever.
  const Vec3 a = Vec3::UnitY();
  WallMassModel hinge;
  hinge.referencePoint = Vec3(0, 5, 0);
  hinge.inverseInertia = (a * a.transpose()) / 3.0;
  EXPECT_NEAR(1.0 / wallInverseMassAt(hinge, Vec3(0, 0, -0.8), Vec3::UnitX()), 3.0 / 0.64, 1e-12);
  const Vec3 tilted = Vec3(0.6, 0, 0.8);  // lever 0.8 * 0.6 about the axis
  EXPECT_NEAR(1.0 / wallInverseMassAt(hinge, Vec3(0, -2, -0.8), tilted), 3.0 / (0.48 * 0.48), 1e-12);
  // Along the radius: the axis takes it all, infinite mass (1/m_w = 0).
  EXPECT_NEAR(wallInverseMassAt(hinge, Vec3(0, 0, -0.8), Vec3::UnitZ()), 0.0, 1e-15);

  // The damping mass: the reduced mass, or the particle's own where neither can move.
  EXPECT_NEAR(reducedDampingMass(0.1, 10.0, 0.725).mass, 1.0 / 10.725, 1e-15);
  EXPECT_EQ(reducedDampingMass(0.1, 0.0, 0.0).mass, 0.1);
}

/// A sphere (r = 3 mm, m = 2650 kg/m^3 x volume) 10 um into a plane wall and approaching it at
/// 0.5 m/s; one step. Returns the wall's normal force (unit: N).
double normalForceOnWall(const WallMassModel* model) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.0);
  const int m = addRigidWallMaterial(def, 0.5, 0.0);
  addSphereTemplate(def, 0.003);
  def.gravity.setZero();
  def.timeStep = 1e-7;
  def.particles.push_back(ParticleDef{0, Vec3(0, 0, 0.00299), Quat::Identity(), Vec3(0, 0, -0.5), Vec3::Zero()});
  def.walls.push_back(planeWall("floor", m, Vec3::Zero(), Vec3::UnitZ()));
  World world(def);
  if (model) world.setWallMassModel(WallId{0}, *model);
  world.step();
  EXPECT_EQ(world.wallContactCount(), 1);
  return -world.wallWrench(WallId{0}).force.z();
}

// The contact's dashpot scales with sqrt(m*) (docs/dem.md, "Contact law"): against a wall of
// effective mass m_w at the point it is sqrt(mu / m) of the one against a wall of infinite mass,
// mu = m m_w / (m + m_w); the elastic part is the same. The wall here is a hinge whose axis
// (along y) is 0.02 m beside the contact point, I_a = 2e-7 kg m^2: m_w = I_a / 0.02^2 = 5e-4 kg,
// about 1.7 m.
TEST(WallMass, ContactDampsWithTheReducedMassOfParticleAndWall) {
  const double radius = 0.003, depth = 0.003 - 0.00299;
  const double m = 2650.0 * 4.0 / 3.0 * M_PI * radius * radius * radius;
  // The elastic part at the step's overlap (the sphere moved 0.5 m/s x 1e-7 s deeper).
  const double d = depth + 0.5e-7;
  const double eStar = 1.0 / ((1.0 - 0.25 * 0.25) / 2.5e8);
  const double elastic = 4.0 / 3.0 * eStar * std::sqrt(radius) * std::pow(d, 1.5);

  const double infinite = normalForceOnWall(nullptr);
  WallMassModel nothing;  // a model that cannot move: the particle's mass, as without one
  EXPECT_NEAR(normalForceOnWall(&nothing), infinite, 1e-12 * infinite);

  WallMassModel hinge;
  hinge.referencePoint = Vec3(0.02, 0.0, 0.0);
  hinge.inverseInertia = (Vec3::UnitY() * Vec3::UnitY().transpose()) / 2e-7;
  const double mWall = 2e-7 / (0.02 * 0.02);
  const double mu = m * mWall / (m + mWall);
  const double finite = normalForceOnWall(&hinge);
  // The lever is 0.02 m exactly (the contact point lies on x = 0); 1e-6 allows for the elastic
  // part recomputed here from the overlap (round-off of d^1.5 against the step's own).
  EXPECT_NEAR((finite - elastic) / (infinite - elastic), std::sqrt(mu / m), 1e-6);
  EXPECT_GT(infinite - elastic, 0.0);  // the dashpot pushes: the sphere approaches
  std::printf("[wall mass] damping force %.6e N against a wall of infinite mass, %.6e N against m_w = %.3g kg "
              "(ratio %.6f, sqrt(mu/m) %.6f)\n",
              infinite - elastic, finite - elastic, mWall, (finite - elastic) / (infinite - elastic),
              std::sqrt(mu / m));
}

TEST(WallMass, BadModelsAreRefusedAndTheWallKeepsItsModel) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.0);
  const int m = addRigidWallMaterial(def, 0.5, 0.0);
  addSphereTemplate(def, 0.003);
  def.particles.push_back(ParticleDef{0, Vec3(0, 0, 0.01), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.walls.push_back(planeWall("floor", m, Vec3::Zero(), Vec3::UnitZ()));
  World world(def);
  EXPECT_EQ(world.wallMassModel(WallId{0}), nullptr);  // infinite mass by default
  WallMassModel good;
  good.inverseMass = 2.0;
  world.setWallMassModel(WallId{0}, good);
  ASSERT_NE(world.wallMassModel(WallId{0}), nullptr);

  auto refusal = [&](const WallMassModel& bad) {
    try {
      world.setWallMassModel(WallId{0}, bad);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  WallMassModel negative;
  negative.inverseMass = -1.0;
  EXPECT_EQ(refusal(negative), "wall \"floor\": mass model inverseMass = -1 1/kg: must be finite and >= 0");
  WallMassModel notFinite;
  notFinite.referencePoint.x() = std::nan("");
  EXPECT_NE(refusal(notFinite).find("referencePoint"), std::string::npos);
  WallMassModel skew;
  skew.inverseInertia(0, 1) = 1.0;
  EXPECT_NE(refusal(skew).find("not symmetric"), std::string::npos);
  WallMassModel negativeDiagonal;
  negativeDiagonal.inverseInertia(2, 2) = -1.0;
  EXPECT_NE(refusal(negativeDiagonal).find("negative diagonal"), std::string::npos);
  EXPECT_EQ(world.wallMassModel(WallId{0})->inverseMass, 2.0);  // kept

  world.clearWallMassModel(WallId{0});
  EXPECT_EQ(world.wallMassModel(WallId{0}), nullptr);
}

// The model is state the step reads: a checkpoint carries it (docs/dem.md, "Checkpoint").
TEST(WallMass, CheckpointCarriesTheModel) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.0);
  const int m = addRigidWallMaterial(def, 0.5, 0.0);
  addSphereTemplate(def, 0.003);
  def.particles.push_back(ParticleDef{0, Vec3(0, 0, 0.01), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.walls.push_back(planeWall("floor", m, Vec3::Zero(), Vec3::UnitZ()));
  World saved(def);
  WallMassModel model;
  model.inverseMass = 0.25;
  model.referencePoint = Vec3(1, -2, 3);
  model.inverseInertia << 4, 1, 0, 1, 5, 2, 0, 2, 6;
  saved.setWallMassModel(WallId{0}, model);
  const std::vector<uint8_t> blob = saveWorldState(saved);
  World restored(def);
  restoreWorldState(restored, blob);
  const WallMassModel* back = restored.wallMassModel(WallId{0});
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(back->inverseMass, model.inverseMass);
  EXPECT_EQ(back->referencePoint, model.referencePoint);
  EXPECT_EQ(back->inverseInertia, model.inverseInertia);
  // And no model stays no model.
  World plain(def);
  World plainRestored(def);
  plainRestored.setWallMassModel(WallId{0}, model);
  restoreWorldState(plainRestored, saveWorldState(plain));
  EXPECT_EQ(plainRestored.wallMassModel(WallId{0}), nullptr);
}

}  // namespace
}  // namespace dem
