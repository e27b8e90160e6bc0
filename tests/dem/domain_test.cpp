// The domain box (WorldDef::domain, dem/domain.cpp): a particle whose centre of mass leaves it
// is taken out at the end of that step, its energy booked exactly (closed form of a throw in
// gravity; a twin world without the box), its bonds removed and counted apart from the breaks,
// no contact with it afterwards, the grid bounded by the box, and bad boxes refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "dem/dem.h"
#include "dem/world_state.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

using test::addSphereTemplate;
using test::singleMaterialDef;

DomainBox box(const Vec3& lo, const Vec3& hi) {
  DomainBox b;
  b.enabled = true;
  b.min = lo;
  b.max = hi;
  return b;
}

double storedEnergy(const EnergyTerms& e) {
  return e.kineticTranslational + e.kineticRotational + e.potentialGravity + e.contactNormalElastic +
         e.contactTangentialElastic + e.bondElastic;
}

TEST(Domain, SphereThrownOutOfTheBoxCarriesOutItsEnergyExactly) {
  // A sphere thrown up at v0 from z0 in gravity g leaves through the top face z = h. Velocity
  // Verlet integrates constant acceleration exactly: at step n, z_n = z0 + v0 t + g t^2/2 and
  // v_n = v0 + g t, so its energy 1/2 m v0^2 + m |g| z0 is carried out to round-off.
  WorldDef def = singleMaterialDef(2650.0, 1e8, 0.25, 0.5, 0.3);
  addSphereTemplate(def, 0.002);
  const double z0 = 0.01, v0 = 3.0, g = 9.81, h = 0.2, dt = 1e-5;
  def.particles.push_back(ParticleDef{0, Vec3(0.0, 0.0, z0), Quat::Identity(), Vec3(0.5, 0.0, v0), Vec3::Zero()});
  def.gravity = Vec3(0.0, 0.0, -g);
  def.timeStep = dt;
  def.domain = box(Vec3(-1.0, -1.0, -1.0), Vec3(1.0, 1.0, h));
  World world(def);
  const double m = world.particleMass(0);
  const double total0 = storedEnergy(world.energy());
  EXPECT_NEAR(total0, 0.5 * m * (v0 * v0 + 0.25) + m * g * z0, 1e-15);
  // The first step whose end has z above h.
  int expectedStep = 0;
  for (int n = 1;; ++n) {
    const double t = n * dt;
    if (z0 + v0 * t - 0.5 * g * t * t > h) {
      expectedStep = n;
      break;
    }
  }
  int removedAt = -1;
  for (int n = 1; n <= expectedStep + 5; ++n) {
    ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
    if (!world.particleRemovedEvents().empty()) {
      ASSERT_EQ(removedAt, -1) << "removed twice";
      removedAt = n;
    }
  }
  ASSERT_EQ(removedAt, expectedStep);
  ASSERT_EQ(world.particleRemovalHistory().size(), 1u);
  const ParticleRemovedEvent& e = world.particleRemovalHistory()[0];
  const double t = removedAt * dt;
  EXPECT_EQ(e.particle, 0);
  // To the round-off of some 7000 steps (the clock and the kicks add up one step at a time).
  EXPECT_NEAR(e.time, t, 1e-13);
  EXPECT_NEAR(e.position.z(), z0 + v0 * t - 0.5 * g * t * t, 1e-11);
  EXPECT_GT(e.position.z(), h);
  EXPECT_NEAR(e.velocity.z(), v0 - g * t, 1e-11);
  EXPECT_NEAR(e.kineticTranslational, 0.5 * m * (0.25 + (v0 - g * t) * (v0 - g * t)), 1e-12 * total0);
  EXPECT_NEAR(e.potential, m * g * (z0 + v0 * t - 0.5 * g * t * t), 1e-12 * total0);
  EXPECT_EQ(e.kineticRotational, 0.0);
  EXPECT_EQ(e.bondStrain, 0.0);
  EXPECT_NEAR(e.energy(), total0, 1e-12 * total0);
  // Booked, and gone from the stored terms; the particle rests where it left.
  const EnergyTerms after = world.energy();
  EXPECT_EQ(after.carriedOutOfDomain, e.energy());
  EXPECT_EQ(storedEnergy(after), 0.0);
  EXPECT_EQ(world.removedParticleCount(), 1);
  EXPECT_EQ(world.particleActive()[0], 0);
  EXPECT_EQ(world.positions()[0], e.position);
  EXPECT_EQ(world.velocities()[0], Vec3::Zero());
}

TEST(Domain, ARemovedParticleTakesNoContacts) {
  // A leaves through the face x = 0.1 at once and rests just outside it; B follows along the
  // same line at 1 m/s and passes through A's place (without the removal it would strike A
  // while its own centre is still inside), then leaves too.
  WorldDef def = singleMaterialDef(2650.0, 1e8, 0.25, 0.5, 0.3);
  const double r = 0.002, xmax = 0.1;
  addSphereTemplate(def, r);
  def.particles.push_back(ParticleDef{0, Vec3(xmax - 1e-6, 0, 0), Quat::Identity(), Vec3(1.0, 0, 0), Vec3::Zero()});
  def.particles.push_back(ParticleDef{0, Vec3(xmax - 5 * r, 0, 0), Quat::Identity(), Vec3(1.0, 0, 0), Vec3::Zero()});
  def.gravity = Vec3::Zero();
  def.timeStep = 1e-6;
  def.domain = box(Vec3(-1, -1, -1), Vec3(xmax, 1, 1));
  World world(def);
  int contacts = 0;
  bool bRemoved = false;
  for (int n = 0; n < 20000 && !bRemoved; ++n) {
    ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
    contacts += world.pairContactCount();
    if (world.particleActive()[1]) {
      EXPECT_EQ(world.velocities()[1], Vec3(1.0, 0, 0));
    }
    bRemoved = world.particleActive()[1] == 0;
  }
  EXPECT_EQ(world.particleActive()[0], 0);
  EXPECT_TRUE(bRemoved);
  EXPECT_EQ(contacts, 0);
  EXPECT_EQ(world.removedParticleCount(), 2);
}

/// Three spheres bonded in a row along x; the last one pulled away at `pull` m/s.
WorldDef bondedRow(double pull) {
  WorldDef def = singleMaterialDef(1000.0, 1e9, 0.3, 0.5, 0.3);
  const double r = 5e-3;
  addSphereTemplate(def, r);
  for (int i = 0; i < 3; ++i)
    def.particles.push_back(ParticleDef{0, Vec3(2 * r * i, 0, 0), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.particles[2].velocity = Vec3(pull, 0.0, 0.2);
  BondTypeDef b;
  b.name = "test";
  b.youngsModulus = 1e7;
  b.poissonRatio = 0.3;
  def.bondTypes.push_back(b);
  def.bondTypeRules.push_back(BondTypeRuleDef{0, 0, 0});
  def.bondTouchingSpheres = true;
  def.gravity = Vec3(0.0, 0.0, -9.81);
  def.timeStep = 1e-6;
  return def;
}

TEST(Domain, BondsGoWithTheParticleAsRemovedNotBroken) {
  // The box's face x = 4r + 20 um: the pulled sphere leaves after about 20 steps, its bond
  // stretched. A twin world without the box has the same state up to that step's end, so the
  // difference of their stored energies is what was carried out.
  const double r = 5e-3;
  WorldDef def = bondedRow(1.0);
  WorldDef boxed = def;
  boxed.domain = box(Vec3(-0.1, -0.1, -0.1), Vec3(4 * r + 2e-5, 0.1, 0.1));
  World free(def), world(boxed);
  ASSERT_EQ(world.bondCount(), 2);
  int step = 0;
  while (world.removedParticleCount() == 0 && step < 10000) {
    ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
    ASSERT_EQ(free.step(), kStepOk) << free.statusMessage();
    ++step;
  }
  ASSERT_EQ(world.removedParticleCount(), 1);
  const ParticleRemovedEvent& e = world.particleRemovalHistory()[0];
  EXPECT_EQ(e.particle, 2);
  EXPECT_EQ(e.bondsRemoved, 1);
  EXPECT_GT(e.bondStrain, 0.0);
  // Bond 1 (particles 1-2) as the twin has it in that step.
  EXPECT_EQ(e.bondStrain, free.bondLoads()[1].strainEnergy);
  const EnergyTerms ef = free.energy(), eb = world.energy();
  EXPECT_EQ(e.position, free.positions()[2]);
  EXPECT_EQ(e.velocity, free.velocities()[2]);
  EXPECT_EQ(e.kineticTranslational, 0.5 * free.particleMass(2) * free.velocities()[2].squaredNorm());
  EXPECT_NEAR(storedEnergy(ef), storedEnergy(eb) + eb.carriedOutOfDomain, 1e-12 * storedEnergy(ef));
  EXPECT_NEAR(eb.bondElastic, ef.bondElastic - e.bondStrain, 1e-15);
  // Removed, not broken: the two counts apart.
  EXPECT_EQ(world.bondsRemovedWithParticles(), 1);
  EXPECT_EQ(world.brokenBondCount(), 0);
  EXPECT_TRUE(world.bondBreakHistory().empty());
  EXPECT_EQ(world.intactBondCount(), 1);
  EXPECT_FALSE(world.bondInfo(1).intact);
  EXPECT_TRUE(world.bondInfo(0).intact);
  // The rest goes on: the remaining bond still acts, and the books stay balanced. No damping:
  // only Verlet's energy wobble, (w dt)^2 / 8 = 4e-5 of the vibration energy for the axial
  // mode (w = sqrt(k/m*) = 1.7e4 rad/s, dt = 1e-6 s). The bond's half kick left over on the
  // sphere that stays would be 2 % of the strain carried out.
  const double total = storedEnergy(eb) + eb.carriedOutOfDomain;
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
    const EnergyTerms later = world.energy();
    worst = std::max(worst, std::abs(storedEnergy(later) + later.carriedOutOfDomain - total));
  }
  std::printf("bond strain carried out %.6e J, worst imbalance after %.3e J\n", e.bondStrain, worst);
  EXPECT_LT(worst, 2e-4 * e.bondStrain);
  EXPECT_EQ(world.bondLoads()[1].strainEnergy, 0.0);
  EXPECT_EQ(world.removedParticleCount(), 1);
}

TEST(Domain, SpinningClumpCarriesOutItsRotationalEnergy) {
  WorldDef def = singleMaterialDef(1000.0, 1e8, 0.25, 0.5, 0.3);
  const double r = 0.002;
  def.templates.push_back(TemplateDef{"pair", {SphereDef{Vec3(-0.5 * r, 0, 0), r}, SphereDef{Vec3(0.5 * r, 0, 0), r}}, 0});
  def.particles.push_back(ParticleDef{0, Vec3::Zero(), Quat::Identity(), Vec3(2.0, 0, 0), Vec3(0, 30.0, 40.0)});
  def.gravity = Vec3(0.0, -9.81, 0.0);
  def.timeStep = 1e-6;
  WorldDef boxed = def;
  boxed.domain = box(Vec3(-0.01, -0.01, -0.01), Vec3(0.01, 0.01, 0.01));
  World free(def), world(boxed);
  while (world.removedParticleCount() == 0 && world.stepCount() < 20000) {
    ASSERT_EQ(world.step(), kStepOk);
    ASSERT_EQ(free.step(), kStepOk);
  }
  ASSERT_EQ(world.removedParticleCount(), 1);
  const ParticleRemovedEvent& e = world.particleRemovalHistory()[0];
  const EnergyTerms ef = free.energy();
  EXPECT_GT(e.kineticRotational, 0.0);
  EXPECT_EQ(e.kineticRotational, ef.kineticRotational);
  EXPECT_EQ(e.kineticTranslational, ef.kineticTranslational);
  EXPECT_EQ(e.potential, ef.potentialGravity);
  EXPECT_NEAR(e.position.x(), 0.01, 2.0 * 1e-6 * 2.0);
  // At rest where it left: no turn, no fall.
  const Quat q = world.orientations()[0];
  for (int k = 0; k < 100; ++k) ASSERT_EQ(world.step(), kStepOk);
  EXPECT_EQ(world.orientations()[0].coeffs(), q.coeffs());
  EXPECT_EQ(world.positions()[0], e.position);
  EXPECT_EQ(storedEnergy(world.energy()), 0.0);
}

/// The neighbour grid of a world.
struct Grid {
  std::array<int, 3> dims{};
  double cellSize = 0.0;
  Vec3 origin = Vec3::Zero();
};
Grid gridOf(const World& w) {
  const WorldState& s = w.stateUnchecked();
  return {s.gridDims, s.cellSize, s.gridOrigin};
}

TEST(Domain, AStrayLeavingTheBoxNeitherStretchesTheGridNorRebuildsTheLists) {
  // 20 spheres at rest in a row, and a stray that starts among them and runs off at 200 m/s.
  // 20 spheres are too few for the grid's robust extent (it leaves out 1 % at each end), so
  // without a box the stray stretches the cells to its place and, much faster than the rest,
  // expires the lists every 40 steps or so (its own margin is 16 skins). With the box it is
  // taken out when it crosses the face y = 0.05 m, and the grid is the bulk's again.
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  const double r = 0.002;
  addSphereTemplate(def, r);
  for (int i = 0; i < 20; ++i)
    def.particles.push_back(ParticleDef{0, Vec3(3 * r * i, 0, 0), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.gravity = Vec3::Zero();
  def.timeStep = 1e-6;
  def.skin = 1e-3;
  def.domain = box(Vec3(-0.05, -0.05, -0.05), Vec3(0.2, 0.05, 0.05));
  WorldDef withStray = def;
  withStray.particles.push_back(ParticleDef{0, Vec3(0.0, 0.04, 0.0), Quat::Identity(), Vec3(0, 200.0, 0), Vec3::Zero()});
  WorldDef unboxed = withStray;
  unboxed.domain = DomainBox{};
  World bulk(def), world(withStray), stretched(unboxed);
  ASSERT_EQ(bulk.step(), kStepOk);
  for (int k = 0; k < 10000; ++k) {
    ASSERT_EQ(world.step(), kStepOk) << world.statusMessage();
    ASSERT_EQ(stretched.step(), kStepOk) << stretched.statusMessage();
    // Every grid lies within the box.
    const Grid g = gridOf(world);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(g.origin[a], def.domain.min[a]);
      EXPECT_LE(g.origin[a] + (g.dims[a] - 1) * g.cellSize, def.domain.max[a]);
    }
  }
  ASSERT_EQ(world.removedParticleCount(), 1);
  EXPECT_EQ(world.particleRemovalHistory()[0].particle, 20);
  EXPECT_EQ(world.stateUnchecked().sphereCell[20], -1);  // in no cell
  const Grid after = gridOf(world), b = gridOf(bulk), u = gridOf(stretched);
  EXPECT_EQ(after.dims, b.dims);
  EXPECT_EQ(after.cellSize, b.cellSize);
  EXPECT_EQ(after.origin, b.origin);
  std::printf("cell size: bulk %.4g m, with the stray in no box %.4g m\n", b.cellSize, u.cellSize);
  EXPECT_GT(u.cellSize, 4.0 * b.cellSize);  // the stray, 2 m away, stretched the cells
  // From here on the boxed world does not rebuild at all (the bulk is at rest); the other one
  // every few dozen steps.
  const int rebuilds = world.profile().rebuildCount, stretchedRebuilds = stretched.profile().rebuildCount;
  for (int k = 0; k < 1000; ++k) {
    ASSERT_EQ(world.step(), kStepOk);
    ASSERT_EQ(stretched.step(), kStepOk);
  }
  std::printf("rebuilds over 1000 steps: %d with the box, %d without\n", world.profile().rebuildCount - rebuilds,
              stretched.profile().rebuildCount - stretchedRebuilds);
  EXPECT_EQ(world.profile().rebuildCount, rebuilds);
  EXPECT_GE(stretched.profile().rebuildCount - stretchedRebuilds, 10);
}

TEST(Domain, BadBoxesAndParticlesOutsideAreRefused) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  addSphereTemplate(def, 0.002);
  def.particles.push_back(ParticleDef{0, Vec3(0.0, 0.0, 0.0), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.particles.push_back(ParticleDef{0, Vec3(0.5, 0.0, 0.0), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.timeStep = 1e-6;
  WorldDef inverted = def;
  inverted.domain = box(Vec3(-1, -1, -1), Vec3(1, -2, 1));
  try {
    World w(inverted);
    FAIL() << "accepted";
  } catch (const DefinitionError& e) {
    EXPECT_NE(std::string(e.what()).find("domain"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("min must be < max"), std::string::npos) << e.what();
  }
  WorldDef small = def;
  small.domain = box(Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.1));
  try {
    World w(small);
    FAIL() << "accepted";
  } catch (const DefinitionError& e) {
    EXPECT_NE(std::string(e.what()).find("particles[1]: centre of mass = (0.5, 0, 0) m: must be inside"),
              std::string::npos)
        << e.what();
    EXPECT_EQ(std::string(e.what()).find("particles[0]"), std::string::npos) << e.what();
  }
  // No box: the library's default, nothing removed however far a particle goes.
  World open(def);
  EXPECT_FALSE(def.domain.enabled);
  open.setParticleVelocity(1, Vec3(1e3, 0, 0), Vec3::Zero());
  for (int k = 0; k < 100; ++k) ASSERT_EQ(open.step(), kStepOk);
  EXPECT_EQ(open.removedParticleCount(), 0);
}

}  // namespace
}  // namespace dem
