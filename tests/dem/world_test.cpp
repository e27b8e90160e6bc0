// World: integrator (free fall, order, rigid rotation), validation, step status, history
// across neighbour-list rebuilds, the stage timers, wall reactions.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <utility>

#include "dem/dem.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

using test::addRigidWallMaterial;
using test::addSphereTemplate;
using test::planeWall;
using test::singleMaterialDef;

TEST(World, FreeFallMatchesClosedForm) {
  // Velocity Verlet integrates constant acceleration exactly: x = x0 + v0 t + g t^2/2.
  WorldDef def = singleMaterialDef(2650.0, 1e5, 0.25, 0.5, 0.3);
  addSphereTemplate(def, 0.0025);
  const Vec3 x0(0.1, -0.2, 1.0), v0(0.3, 0.0, 2.0);
  def.particles.push_back(ParticleDef{0, x0, Quat::Identity(), v0, Vec3::Zero()});
  def.timeStep = 1e-4;
  World world(def);
  for (int k = 0; k < 5000; ++k) ASSERT_EQ(world.step(), kStepOk);
  const double t = world.time();
  EXPECT_NEAR(t, 0.5, 1e-12);
  const Vec3 x = x0 + v0 * t + 0.5 * def.gravity * t * t;
  const Vec3 v = v0 + def.gravity * t;
  EXPECT_LT((world.positions()[0] - x).norm(), 1e-12);
  EXPECT_LT((world.velocities()[0] - v).norm(), 1e-12);
}

TEST(World, SphereIntegratorMatchesGeneralLoop) {
  // Worlds of single spheres take the straight-loop integrator (sphereHalf1 ...), others the
  // general loop. A free sphere, tracked orientation, in both: the same trajectory to
  // round-off, and both on the closed forms (free fall; a free sphere's spin is constant, so
  // its orientation is exp(t w) q0). Spins of 0.002 and 0.02 rad per step: the series form, and
  // the exact one it hands over to.
  for (const double spin : {2e3, 2e4}) {
    WorldDef def = singleMaterialDef(2650.0, 1e5, 0.25, 0.5, 0.3);
    addSphereTemplate(def, 0.0025);
    def.trackSphereOrientation = true;
    def.timeStep = 1e-6;
    const Vec3 x0(0.1, -0.2, 1.0), v0(0.3, 0.0, 2.0), w = spin * Vec3(0.48, -0.6, 0.64);
    const Quat q0(Eigen::AngleAxisd(0.7, Vec3(0.0, 0.6, 0.8)));
    def.particles.push_back(ParticleDef{0, x0, q0, v0, w});
    World spheres(def);
    // The same sphere beside a two-sphere clump 10 m away (no contact): the general loop.
    WorldDef mixed = def;
    mixed.templates.push_back(TemplateDef{"pair", {SphereDef{Vec3(-0.001, 0, 0), 0.002}, SphereDef{Vec3(0.001, 0, 0), 0.002}}, 0});
    mixed.particles.push_back(ParticleDef{1, Vec3(10.0, 0, 0), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
    World general(mixed);
    for (int k = 0; k < 2000; ++k) {
      ASSERT_EQ(spheres.step(), kStepOk);
      ASSERT_EQ(general.step(), kStepOk);
    }
    EXPECT_LT((spheres.positions()[0] - general.positions()[0]).norm(), 1e-15) << spin;
    EXPECT_LT((spheres.velocities()[0] - general.velocities()[0]).norm(), 1e-14) << spin;
    EXPECT_LT((spheres.angularVelocities()[0] - general.angularVelocities()[0]).norm(), 1e-12 * spin) << spin;
    EXPECT_LT(spheres.orientations()[0].angularDistance(general.orientations()[0]), 1e-12) << spin;
    const double t = spheres.time();
    EXPECT_LT((spheres.positions()[0] - (x0 + v0 * t + 0.5 * def.gravity * t * t)).norm(), 1e-12) << spin;
    const Quat exact = Quat(Eigen::AngleAxisd(w.norm() * t, w.normalized())) * q0;
    EXPECT_LT(spheres.orientations()[0].angularDistance(exact), 1e-10) << spin;
    EXPECT_TRUE(spheres.angularVelocities()[0].isApprox(w, 1e-14)) << spin;
  }
}

/// A sphere held between two planes with a pre-overlap oscillates smoothly (always in
/// contact, no damping); returns its height after `duration` at step dt.
double squeezedSphereHeight(double dt, double duration) {
  WorldDef def = singleMaterialDef(2650.0, 1e8, 0.25, 1.0, 0.0);
  const int wall = addRigidWallMaterial(def, 1.0, 0.0);
  const double r = 0.005, preOverlap = 5e-5;
  addSphereTemplate(def, r);
  def.gravity.setZero();
  def.particles.push_back(ParticleDef{0, Vec3::Zero(), Quat::Identity(), Vec3(0, 0, 0.02), Vec3::Zero()});
  def.walls.push_back(planeWall("bottom", wall, Vec3(0, 0, -(r - preOverlap)), Vec3::UnitZ()));
  def.walls.push_back(planeWall("top", wall, Vec3(0, 0, r - preOverlap), -Vec3::UnitZ()));
  def.timeStep = dt;
  World world(def);
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k < steps; ++k) world.step();
  return world.positions()[0].z();
}

TEST(World, TranslationIsSecondOrder) {
  // Error against a 16x finer run; halving dt must divide it by about 4.
  const double duration = 2e-3;
  const double reference = squeezedSphereHeight(1e-7 / 16.0, duration);
  const double e1 = std::abs(squeezedSphereHeight(4e-7, duration) - reference);
  const double e2 = std::abs(squeezedSphereHeight(2e-7, duration) - reference);
  EXPECT_GT(e1, 0.0);
  EXPECT_NEAR(e1 / e2, 4.0, 0.4);
}

/// An asymmetric three-sphere clump spinning freely about a non-principal axis.
WorldDef tumblingClumpDef(double dt) {
  WorldDef def = singleMaterialDef(1000.0, 1e4, 0.25, 0.5, 0.3);  // soft: only for the dt check
  def.templates.push_back(TemplateDef{"tri", {SphereDef{Vec3(0, 0, 0), 0.01}, SphereDef{Vec3(0.012, 0, 0), 0.008},
                                              SphereDef{Vec3(0, 0.009, 0.002), 0.006}}, 0});
  def.gravity.setZero();
  def.timeStep = dt;
  def.particles.push_back(ParticleDef{0, Vec3::Zero(), Quat(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized())),
                                      Vec3::Zero(), Vec3(3.0, -5.0, 8.0)});
  return def;
}

TEST(World, FreeClumpKeepsAngularMomentumAndEnergy) {
  World world(tumblingClumpDef(1e-4));
  const Vec3 L0 = world.particleAngularMomentum(0);
  const double ke0 = world.energy().kineticRotational;
  double maxEnergyError = 0.0;
  for (int k = 0; k < 20000; ++k) {
    world.step();
    maxEnergyError = std::max(maxEnergyError, std::abs(world.energy().kineticRotational - ke0) / ke0);
  }
  // L is advanced in the world frame, so torque-free it is kept to round-off.
  EXPECT_LT((world.particleAngularMomentum(0) - L0).norm(), 1e-12 * L0.norm());
  // The implicit midpoint rotation keeps the energy within its O(dt^2) error, without drift:
  // |w| dt ~ 1e-3 here.
  EXPECT_LT(maxEnergyError, 1e-5);
}

Quat clumpOrientationAfter(double dt, double duration) {
  World world(tumblingClumpDef(dt));
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int k = 0; k < steps; ++k) world.step();
  return world.orientations()[0];
}

TEST(World, RotationIsSecondOrder) {
  const double duration = 0.5;
  const Quat reference = clumpOrientationAfter(1e-4 / 16.0, duration);
  const double e1 = reference.angularDistance(clumpOrientationAfter(4e-4, duration));
  const double e2 = reference.angularDistance(clumpOrientationAfter(2e-4, duration));
  EXPECT_GT(e1, 1e-10);
  EXPECT_NEAR(e1 / e2, 4.0, 0.4);
}

TEST(World, RejectsInvalidDefinitionsNamingFieldAndValue) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.7, 1.5, 0.3);
  def.materials[0].name = "pith";
  def.templates.push_back(TemplateDef{"bad", {SphereDef{Vec3::Zero(), -0.001}}, 0});
  def.particles.push_back(ParticleDef{0, Vec3(std::nan(""), 0, 0), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  try {
    World world(def);
    FAIL() << "expected DefinitionError";
  } catch (const DefinitionError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("materials[0] 'pith': poissonRatio = 0.7: must be in (-1, 0.5)"), std::string::npos) << m;
    EXPECT_NE(m.find("interactions[0]: restitution = 1.5: must be in (0, 1]"), std::string::npos) << m;
    EXPECT_NE(m.find("templates[0] 'bad': spheres[0].radius = -0.001: must be finite and > 0 m"), std::string::npos) << m;
    EXPECT_NE(m.find("particles[0]: position = (nan, 0, 0): must be finite"), std::string::npos) << m;
    EXPECT_NE(m.find("4 problems"), std::string::npos) << m;
  }
}

TEST(World, RejectsMissingInteraction) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  def.materials.push_back(MaterialDef{"steel", 7850.0, 2.1e11, 0.3});
  addSphereTemplate(def, 0.0025);
  def.particles.push_back(ParticleDef{});
  def.walls.push_back(planeWall("floor", 1, Vec3::Zero(), Vec3::UnitZ()));
  try {
    World world(def);
    FAIL() << "expected DefinitionError";
  } catch (const DefinitionError& e) {
    EXPECT_NE(std::string(e.what()).find("no entry for materials 'grain' and 'steel'"), std::string::npos) << e.what();
  }
}

TEST(World, RejectsTimeStepAboveContactTimeLimit) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  addSphereTemplate(def, 0.0025);
  def.particles.push_back(ParticleDef{});
  def.timeStep = 1e-4;
  const TimeStepEstimate est = estimateTimeStep(def);
  EXPECT_GT(est.rayleighTime, 0.0);
  EXPECT_LT(est.recommended, est.rayleighTime);
  try {
    World world(def);
    FAIL() << "expected DefinitionError";
  } catch (const DefinitionError& e) {
    EXPECT_NE(std::string(e.what()).find("world: timeStep = 0.0001 s: must be <= 0.1 x the shortest Hertz contact time"),
              std::string::npos) << e.what();
  }
  // The Rayleigh time of the study's sphere (r = 2.57623 mm, rho = 2650, G = 1e8, nu = 0.25),
  // as the peers' README gives it: 4.5e-5 s.
  WorldDef study = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  addSphereTemplate(study, 2.57623e-3);
  study.particles.push_back(ParticleDef{});
  EXPECT_NEAR(estimateTimeStep(study).rayleighTime, 4.5e-5, 0.05e-5);
}

/// World::energy's particle terms as the plain loop over the particles adds them (through the
/// public views), for the bitwise check of World::energy.
EnergyTerms particleEnergiesOneByOne(const World& world, const WorldDef& def) {
  EnergyTerms e;
  for (int i = 0; i < world.particleCount(); ++i) {
    if (!world.particleActive()[i]) continue;
    const double m = world.particleMass(i);
    e.kineticTranslational += 0.5 * m * world.velocities()[i].squaredNorm();
    e.kineticRotational += 0.5 * world.particleAngularMomentum(i).dot(world.angularVelocities()[i]);
    e.potentialGravity -= m * def.gravity.dot(world.positions()[i]);
  }
  return e;
}

void expectSameBits(double a, double b, const char* what) {
  EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << what << ": " << a << " against " << b;
}

TEST(World, EnergySumsTheParticlesInTheirOrderBitForBit) {
  // World::energy's loop (over the arrays' raw pointers) must give the sums of the plain loop
  // over the public views to the bit: with clumps spinning (L.w of a non-isotropic body), and
  // with particles taken out of the domain (they add nothing).
  WorldDef spinning = singleMaterialDef(2650.0, 1e5, 0.25, 0.5, 0.3);
  addSphereTemplate(spinning, 0.002);
  spinning.templates.push_back(
      TemplateDef{"pair", {SphereDef{Vec3(-0.001, 0, 0), 0.0015}, SphereDef{Vec3(0.0015, 0, 0), 0.001}}, 0});
  spinning.timeStep = 1e-5;
  for (int i = 0; i < 150; ++i) {
    const double a = 0.37 * i;
    spinning.particles.push_back(ParticleDef{i % 3 == 0 ? 0 : 1, Vec3(0.01 * i, 0.02 * std::sin(a), 0.5 + 0.1 * std::cos(a)),
                                             Quat(Eigen::AngleAxisd(a, Vec3(0.6, 0.0, 0.8))),
                                             Vec3(std::cos(3 * a), 0.3, -std::sin(a)), Vec3(40 * std::sin(a), 90.0, -25.0 + i)});
  }
  World clumps(spinning);
  for (int k = 0; k < 50; ++k) ASSERT_EQ(clumps.step(), kStepOk);
  const WorldDef thrown = test::spheresThrownOutOfATightDomain(5, 5, 4, true);
  World domain(thrown);
  for (int k = 0; k < 400 && domain.removedParticleCount() < 5; ++k) domain.step();
  ASSERT_GE(domain.removedParticleCount(), 5);
  // One particle's terms alone (a sum of many rounds a term's last bit away): a clump given
  // 200 velocities and spins, a sphere at 40 places.
  WorldDef one = spinning;
  one.particles.assign(1, spinning.particles[1]);
  World clump(one);
  for (int i = 0; i < 200; ++i) {
    const double a = 0.731 * i;
    clump.setParticleVelocity(0, Vec3(std::cos(a), 0.3 + std::sin(2 * a), -std::sin(a)),
                              Vec3(40 * std::sin(a), 90.0 * std::cos(3 * a), -25.0 + i));
    const EnergyTerms summed = clump.energy(), plain = particleEnergiesOneByOne(clump, one);
    expectSameBits(summed.kineticTranslational, plain.kineticTranslational, "one clump: kinetic translational");
    expectSameBits(summed.kineticRotational, plain.kineticRotational, "one clump: kinetic rotational");
  }
  for (int i = 0; i < 40; ++i) {
    one.particles.assign(1, spinning.particles[3 * i % 150]);
    one.gravity = Vec3(0.3 * std::sin(i), -0.7, -9.81 + std::cos(i));
    const World sphere(one);
    expectSameBits(sphere.energy().potentialGravity, particleEnergiesOneByOne(sphere, one).potentialGravity,
                   "one sphere: potential gravity");
  }
  for (const auto& [world, def] : {std::pair<const World*, const WorldDef*>{&clumps, &spinning}, {&domain, &thrown}}) {
    const EnergyTerms summed = world->energy(), plain = particleEnergiesOneByOne(*world, *def);
    EXPECT_GT(summed.kineticRotational, 0.0);
    expectSameBits(summed.kineticTranslational, plain.kineticTranslational, "kinetic translational");
    expectSameBits(summed.kineticRotational, plain.kineticRotational, "kinetic rotational");
    expectSameBits(summed.potentialGravity, plain.potentialGravity, "potential gravity");
  }
}

TEST(World, NonFiniteStateStopsWithStatus) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  addSphereTemplate(def, 0.0025);
  def.particles.push_back(ParticleDef{});
  World world(def);
  world.setParticleVelocity(0, Vec3(std::nan(""), 0, 0), Vec3::Zero());
  EXPECT_TRUE(world.step() & kStepNonFinite);
  EXPECT_NE(world.statusMessage().find("NaN or infinite"), std::string::npos);
}

/// Runs a sphere sliding and rolling over a bed of three fixed-ish spheres with a given
/// skin; returns the final state of the moving sphere.
Vec3 slidingSphereFinalPosition(double skin, int* rebuilds) {
  WorldDef def = singleMaterialDef(2650.0, 1e7, 0.25, 0.5, 0.4);
  const int wall = addRigidWallMaterial(def, 0.5, 0.4);
  addSphereTemplate(def, 0.002);
  def.skin = skin;
  for (int k = 0; k < 6; ++k)
    def.particles.push_back(ParticleDef{0, Vec3(0.004 * k, 0, 0.002), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.particles.push_back(ParticleDef{0, Vec3(0.0, 0.0, 0.0055), Quat::Identity(), Vec3(0.3, 0.01, 0), Vec3(0, 0, 20)});
  def.walls.push_back(planeWall("floor", wall, Vec3::Zero(), Vec3::UnitZ()));
  def.timeStep = 2e-6;
  World world(def);
  for (int k = 0; k < 20000; ++k) world.step();
  *rebuilds = world.profile().rebuildCount;
  return world.positions()[6];
}

TEST(World, TangentialHistorySurvivesNeighbourListRebuilds) {
  int rebuildsSmall = 0, rebuildsLarge = 0;
  const Vec3 a = slidingSphereFinalPosition(1e-5, &rebuildsSmall);
  const Vec3 b = slidingSphereFinalPosition(5e-2, &rebuildsLarge);
  EXPECT_GT(rebuildsSmall, 100);
  EXPECT_LT(rebuildsLarge, 10);
  EXPECT_LT((a - b).norm(), 1e-12) << a.transpose() << " vs " << b.transpose();
}

TEST(World, ProfileSecondsAddUpToTheElapsedTime) {
  // The stage timers count clock ticks (the time-stamp counter on x86-64) and World::profile
  // turns them into seconds by the clock's rate over the World's life: the stages of a run
  // must add up to the steady_clock time of its steps, less the little between the stages.
  WorldDef def = singleMaterialDef(2650.0, 1e7, 0.25, 0.5, 0.4);
  addSphereTemplate(def, 0.002);
  for (int k = 0; k < 200; ++k)
    def.particles.push_back(ParticleDef{0, Vec3(0.0041 * (k % 10), 0.0041 * (k / 10), 0.002), Quat::Identity(),
                                        Vec3(0.01 * (k % 3), 0, 0), Vec3::Zero()});
  World world(def);
  const auto begin = std::chrono::steady_clock::now();
  for (int k = 0; k < 2000; ++k) world.step();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  const StepProfile& p = world.profile();
  const double stages = p.integrate + p.walls + p.broadphase + p.pairForces + p.bondForces + p.wallForces;
  EXPECT_EQ(p.stepCount, 2000);
  EXPECT_GE(p.rebuildCount, 1);
  EXPECT_GT(p.integrate, 0.0);
  EXPECT_GT(p.pairForces, 0.0);
  EXPECT_LE(stages, 1.02 * elapsed + 1e-4) << "stages " << stages << " s, elapsed " << elapsed << " s";
  EXPECT_GE(stages, 0.5 * elapsed) << "stages " << stages << " s, elapsed " << elapsed << " s";
}

TEST(World, RestingSphereLoadsTheFloorWithItsWeight) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.3, 0.3);
  const int wall = addRigidWallMaterial(def, 0.3, 0.3);
  addSphereTemplate(def, 0.003);
  def.particles.push_back(ParticleDef{0, Vec3(0, 0, 0.00301), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.walls.push_back(planeWall("floor", wall, Vec3::Zero(), Vec3::UnitZ()));
  def.timeStep = 1e-6;
  World world(def);
  for (int k = 0; k < 100000; ++k) world.step();
  const double weight = world.particleMass(0) * 9.81;
  const WallWrench& w = world.wallWrench(world.findWall("floor"));
  EXPECT_EQ(w.contactCount, 1);
  EXPECT_NEAR(w.force.z(), -weight, 1e-6 * weight);
}

TEST(World, EnergyIsAccountedInAnElasticBounce) {
  // e = 1, no friction: kinetic + potential + stored stays constant through the impact.
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 1.0, 0.0);
  const int wall = addRigidWallMaterial(def, 1.0, 0.0);
  addSphereTemplate(def, 0.003);
  def.particles.push_back(ParticleDef{0, Vec3(0, 0, 0.0031), Quat::Identity(), Vec3(0, 0, -1.0), Vec3::Zero()});
  def.walls.push_back(planeWall("floor", wall, Vec3::Zero(), Vec3::UnitZ()));
  def.timeStep = 1e-7;
  World world(def);
  auto total = [&] {
    const EnergyTerms e = world.energy();
    return e.kineticTranslational + e.kineticRotational + e.potentialGravity + e.contactNormalElastic;
  };
  const double e0 = total();
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    world.step();
    worst = std::max(worst, std::abs(total() - e0));
  }
  EXPECT_LT(worst, 1e-4 * world.energy().kineticTranslational);
}

}  // namespace
}  // namespace dem
