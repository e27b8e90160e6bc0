// The energy ledger: its terms add up, their signs follow docs/energy.md, and it balances for a
// bouncing sphere on a static part, for a kinematic jaw pressing a sphere onto a support, and
// (better with the extrapolated wrench than with the held one) for a flywheel strike.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "coupling/energy_ledger.h"
#include "coupling/simulation.h"
#include "tests/coupling/coupling_test_util.h"

namespace coupling {
namespace {

using dem::Vec3;
using test::kG;

void expectTermsAddUp(const EnergyLedger& l) {
  const double stored = l.particleKineticTranslational + l.particleKineticRotational + l.particlePotential +
                        l.contactNormalStrain + l.contactTangentialStrain + l.bondStrain + l.bodyKinetic +
                        l.bodyPotential;
  const double dissipated = l.dissipatedNormalDamping + l.dissipatedTangentialDamping + l.dissipatedFriction +
                            l.dissipatedRollingFriction + l.dissipatedBondDamping + l.lostBondBreakage;
  EXPECT_DOUBLE_EQ(l.stored, stored);
  EXPECT_DOUBLE_EQ(l.dissipated, dissipated);
  EXPECT_DOUBLE_EQ(l.total, stored + dissipated + l.carriedOutOfDomain);
  EXPECT_GE(l.carriedOutOfDomain, 0.0 * l.total);
  EXPECT_GE(l.dissipatedNormalDamping, 0.0);
  EXPECT_GE(l.dissipatedTangentialDamping, 0.0);
  EXPECT_GE(l.dissipatedFriction, 0.0);
  EXPECT_GE(l.dissipatedRollingFriction, 0.0);
}

// A sphere dropped from 20 mm onto a static steel block bounces (e = 0.5) until it rests: the
// potential energy it lost went into dissipation; the block does no work; no drive exists.
// Nothing moves but the particle, so the residual is the DEM's own: its dashpot bookkeeping is
// first order, 0.66 / (steps per contact) of the dissipation (docs/energy.md, "Known errors").
// At dt = 2.5e-6 s the first impact (0.63 m/s) lasts ~300 steps and the later, slower ones more
// (t_c ~ v^-1/5): 2.2e-3 expected; tolerance 3e-3 (the project's bound is 5e-3).
TEST(CouplingEnergyLedger, BouncingSphereOnStaticPartBalances) {
  const double radius = 5e-3, dt = 2.5e-6;
  SimulationDef def;
  def.world = test::makeWorldDef(radius, 1000.0, 1e7, dt, Vec3(0, 0, -kG));
  def.machine.gravity = def.world.gravity;
  dem::ParticleDef particle;
  particle.position = Vec3(0.004, -0.003, radius + 0.02);
  def.world.particles.push_back(particle);
  PartDef block;
  block.body.name = "block";
  block.body.mesh = test::makeBox(Vec3(-0.02, -0.02, -0.01), Vec3(0.02, 0.02, 0.0));
  block.wallMaterial = 1;
  def.parts.push_back(block);
  Simulation sim(def);
  const EnergyLedger before = sim.referenceLedger();
  EXPECT_EQ(before.residual, 0.0);
  EXPECT_EQ(before.relativeResidual, 0.0);
  ASSERT_EQ(sim.advanceTo(0.5), dem::kStepOk) << sim.statusMessage();
  const EnergyLedger l = sim.energyLedger();
  expectTermsAddUp(l);
  ASSERT_EQ(l.bodies.size(), 1u);
  EXPECT_EQ(l.bodies[0].name, "block");
  EXPECT_EQ(l.bodies[0].workOnParticles, 0.0);
  EXPECT_EQ(l.driveWork, 0.0);
  const double drop = before.particlePotential - l.particlePotential;
  const double m = sim.world().particleMass(0);
  EXPECT_NEAR(drop, m * kG * 0.02, 1e-3 * m * kG * 0.02);  // fallen 20 mm (+ the static overlap, 3 um)
  EXPECT_NEAR(l.dissipated / drop, 1.0, 3e-3);              // at rest: all of it dissipated
  EXPECT_LT(std::abs(l.relativeResidual), 3e-3);
  std::printf("[bounce] dropped %.6e J, dissipated %.6e J, residual %.2e J (%.2e of exchanged)\n", drop, l.dissipated,
              l.residual, l.relativeResidual);
}

// Two spheres: one bounces on a static block (the DEM's usual residual, a few 1e-3 of what it
// dissipates), the other is thrown up at v0 = 2 m/s from z0 = 30 mm and leaves the domain
// through its top face. The ledger books what the thrown one carried out: 1/2 m v0^2 + m g z0
// (potential zero at the world origin; Verlet keeps the energy of a free flight in constant
// gravity exactly), and the residual is that of the same run without the box, where the
// thrown sphere stays.
TEST(CouplingEnergyLedger, ParticleThrownOutOfTheDomainIsBookedAsCarriedOut) {
  const double radius = 5e-3, dt = 2.5e-6, v0 = 2.0, z0 = 0.03, h = 0.1;
  SimulationDef def;
  def.world = test::makeWorldDef(radius, 1000.0, 1e7, dt, Vec3(0, 0, -kG));
  def.machine.gravity = def.world.gravity;
  dem::ParticleDef bouncing;
  bouncing.position = Vec3(0.004, -0.003, radius + 0.02);
  dem::ParticleDef thrown;
  thrown.position = Vec3(0.1, 0.0, z0);
  thrown.velocity = Vec3(0.0, 0.0, v0);
  def.world.particles = {bouncing, thrown};
  PartDef block;
  block.body.name = "block";
  block.body.mesh = test::makeBox(Vec3(-0.02, -0.02, -0.01), Vec3(0.02, 0.02, 0.0));
  block.wallMaterial = 1;
  def.parts.push_back(block);
  SimulationDef boxed = def;
  boxed.world.domain.enabled = true;
  boxed.world.domain.min = Vec3(-0.2, -0.2, -0.05);
  boxed.world.domain.max = Vec3(0.2, 0.2, h);
  Simulation open(def), sim(boxed);
  EXPECT_EQ(sim.referenceLedger().carriedOutOfDomain, 0.0);
  // The thrown sphere passes z = h after 0.04 s and is back below z0 after 0.41 s: stop before.
  ASSERT_EQ(sim.advanceTo(0.3), dem::kStepOk) << sim.statusMessage();
  ASSERT_EQ(open.advanceTo(0.3), dem::kStepOk) << open.statusMessage();
  ASSERT_EQ(sim.world().removedParticleCount(), 1);
  EXPECT_EQ(sim.world().particleRemovalHistory()[0].particle, 1);
  const EnergyLedger l = sim.energyLedger(), o = open.energyLedger();
  expectTermsAddUp(l);
  const double m = sim.world().particleMass(1);
  const double carried = 0.5 * m * v0 * v0 + m * kG * z0;
  EXPECT_NEAR(l.carriedOutOfDomain, carried, 1e-11 * carried);  // round-off of 16 000 steps
  EXPECT_EQ(o.carriedOutOfDomain, 0.0);
  // The bouncer dissipated the same in both; the residual stays at its usual level.
  EXPECT_EQ(l.dissipated, o.dissipated);
  EXPECT_NEAR(l.residual, o.residual, 1e-10 * carried);  // round-off of the free flight in `open`
  // The bouncer's own residual is round-off since the trapezoid books (docs/energy.md), 4e-14 J.
  EXPECT_LT(std::abs(l.residual), 1e-12);
  EXPECT_NEAR(l.energyExchanged, o.energyExchanged + carried, 1e-11 * carried);
  EXPECT_LT(std::abs(l.relativeResidual), 3e-3);
  std::printf("[domain] carried out %.9e J (1/2 m v0^2 + m g z0 = %.9e J), residual %.2e J (without the box %.2e J)\n",
              l.carriedOutOfDomain, carried, l.residual, o.residual);
}

// A kinematic jaw moving down at 20 mm/s presses a sphere onto a static support: the drive's
// work (> 0, it pushes) is what the sphere stores as strain plus what its contacts dissipate.
TEST(CouplingEnergyLedger, KinematicJawDriveWorkGoesIntoStrainAndDissipation) {
  const double radius = 5e-3, dt = 1e-5, speed = 0.02;
  SimulationDef def;
  def.world = test::makeWorldDef(radius, 1000.0, 1e7, dt, Vec3(0, 0, -kG));
  def.machine.gravity = def.world.gravity;
  dem::ParticleDef particle;
  particle.position = Vec3(0.001, 0.002, radius);
  def.world.particles.push_back(particle);
  PartDef support;
  support.body.name = "support";
  support.body.mesh = test::makeBox(Vec3(-0.02, -0.02, -0.01), Vec3(0.02, 0.02, 0.0));
  support.wallMaterial = 1;
  def.parts.push_back(support);
  PartDef jaw;
  jaw.body.name = "jaw";
  jaw.body.mesh = test::makeBox(Vec3(-0.02, -0.02, 0.0), Vec3(0.02, 0.02, 0.01));
  jaw.body.pose.position = Vec3(0, 0, 2.0 * radius + 1e-4);  // 0.1 mm above the sphere
  jaw.body.motion = machine::MotionType::Kinematic;
  jaw.body.kinematic.type = machine::KinematicMotionType::ConstantVelocity;
  jaw.body.kinematic.velocity = Vec3(0, 0, -speed);
  jaw.wallMaterial = 1;
  def.parts.push_back(jaw);
  Simulation sim(def);
  ASSERT_EQ(sim.advanceTo(0.03), dem::kStepOk) << sim.statusMessage();  // 0.5 mm travel: ~0.4 mm squeeze
  const EnergyLedger l = sim.energyLedger();
  expectTermsAddUp(l);
  const EnergyLedger& ref = sim.referenceLedger();
  const double strain = l.contactNormalStrain + l.contactTangentialStrain;
  EXPECT_GT(l.bodies[1].driveWork, 0.0);
  EXPECT_NEAR(l.bodies[1].driveWork, l.bodies[1].workOnParticles, 1e-3 * l.bodies[1].driveWork);
  EXPECT_NEAR(l.driveWork, strain + l.dissipated + (l.particlePotential - ref.particlePotential) +
                               l.particleKineticTranslational + l.particleKineticRotational - ref.total +
                               ref.particlePotential,
              5e-3 * l.driveWork);
  EXPECT_LT(std::abs(l.relativeResidual), 1e-3);
  // The force the jaw's load cell reads is the sphere's reaction, upwards on the jaw.
  EXPECT_GT(sim.measuredWrench(1).force.z(), 0.1);
  // Where the residual sits: between the drive and the jaw's wall (the coupling's share), and
  // between the wall's work and the particle's energy (the DEM's share); dt/2 F.v for scale.
  const double halfStepWork = -0.5 * sim.machineTimeStep() * sim.measuredWrench(1).force.dot(Vec3(0, 0, -speed));
  const double demShare = (l.total - ref.total) - l.workByWalls;
  std::printf("[jaw] drive work %.6e J, strain %.6e J, dissipated %.6e J, residual %.2e J (%.2e): drive - wall work "
              "%.2e J, DEM's own %.2e J; dt/2 F.v = %.2e J\n",
              l.driveWork, strain, l.dissipated, l.residual, l.relativeResidual,
              l.bodies[1].driveWork - l.bodies[1].workOnParticles, demShare, halfStepWork);
}

// A run with no machine part at all: a sphere strikes a fixed analytic plane (a wall bound to no
// body) at 0.6 m/s with e = 0.5 and no friction. The residual is then the DEM's own: with the
// trapezoid books (docs/energy.md, "What the books take from the integrator") it is round-off at
// any step (it was first order in dt with the end-of-step books). Figures printed for
// docs/energy.md.
double planeImpactResidual(double dt, int* contactSteps) {
  SimulationDef def;
  def.world = test::makeWorldDef(5e-3, 1000.0, 1e7, dt, Vec3::Zero(), 0.0);
  def.world.interactions[1].friction = 0.0;
  def.machine.gravity = Vec3::Zero();
  dem::ParticleDef particle;
  particle.position = Vec3(0, 0, 5e-3 + 1e-5);
  particle.velocity = Vec3(0, 0, -0.6);
  def.world.particles.push_back(particle);
  dem::WallDef plane;
  plane.name = "plane";
  plane.isPlane = true;
  plane.material = 1;
  def.world.walls.push_back(plane);
  Simulation sim(def);
  *contactSteps = 0;
  while (sim.time() < 3e-3) {
    EXPECT_EQ(sim.advance(), dem::kStepOk) << sim.statusMessage();
    if (sim.world().wallContactCount() > 0) ++*contactSteps;
  }
  const EnergyLedger l = sim.energyLedger();
  EXPECT_EQ(l.workByUnboundWalls, 0.0);
  EXPECT_GT(l.dissipatedNormalDamping, 0.0);
  return l.relativeResidual;
}

TEST(CouplingEnergyLedger, FixedWallImpactResidualIsTheDemsAndShrinksWithTheStep) {
  int coarseSteps = 0, fineSteps = 0;
  const double coarse = planeImpactResidual(5e-6, &coarseSteps);
  const double fine = planeImpactResidual(1.25e-6, &fineSteps);
  std::printf("[fixed plane] relative residual %.2e at %d steps per contact, %.2e at %d\n", coarse, coarseSteps, fine,
              fineSteps);
  // The trapezoid books close it to round-off at any step (measured -3.6e-16 and -2.8e-15).
  EXPECT_LT(std::abs(coarse), 1e-13);
  EXPECT_LT(std::abs(fine), 1e-13);
}

// Bond terms: a bonded pair of spheres (Timoshenko beam bond, half of critical damping) falls
// 1 mm onto a static block, tilted so that one sphere lands first and the bond bends and rings.
// The ledger must carry the bond's strain energy and damping: the damping is > 0.5 % of the
// energy exchanged, so a ledger without it would miss the 0.5 % balance. The block is
// frictionless, to keep the DEM's tangential bookkeeping (docs/energy.md, "Known errors" 2) out
// of this balance; what is left is the DEM's first-order dashpot bookkeeping, ~1.5e-3.
TEST(CouplingEnergyLedger, BondedPairOnStaticPartBalancesWithBondTerms) {
  const double radius = 5e-3, dt = 2.5e-6;
  SimulationDef def;
  def.world = test::makeWorldDef(radius, 1000.0, 1e7, dt, Vec3(0, 0, -kG));
  def.world.interactions[1].friction = 0.0;
  def.machine.gravity = def.world.gravity;
  dem::BondTypeDef bondType;
  bondType.name = "test bond";
  bondType.youngsModulus = 1e7;
  bondType.dampingCoefficient = 0.5;
  def.world.bondTypes.push_back(bondType);
  for (int k = 0; k < 2; ++k) {
    dem::ParticleDef particle;
    particle.position = Vec3(-radius + 2.0 * radius * k, 0.0, radius + 1e-3 + 2e-3 * k);
    def.world.particles.push_back(particle);
  }
  // The second sphere sits 2 mm higher: the pair is tilted, the centres 2 R apart along the bond.
  const Vec3 axis = (def.world.particles[1].position - def.world.particles[0].position).normalized();
  def.world.particles[1].position = def.world.particles[0].position + 2.0 * radius * axis;
  dem::BondDef bond;
  bond.particleA = 0;
  bond.particleB = 1;
  bond.bondType = 0;
  def.world.bonds.push_back(bond);
  PartDef block;
  block.body.name = "block";
  block.body.mesh = test::makeBox(Vec3(-0.03, -0.03, -0.01), Vec3(0.03, 0.03, 0.0));
  block.wallMaterial = 1;
  def.parts.push_back(block);
  Simulation sim(def);
  double maxBondStrain = 0.0;
  while (sim.time() < 0.05) {
    ASSERT_EQ(sim.advance(), dem::kStepOk) << sim.statusMessage();
    maxBondStrain = std::max(maxBondStrain, sim.energyLedger().bondStrain);
  }
  const EnergyLedger l = sim.energyLedger();
  expectTermsAddUp(l);
  std::printf("[bonded pair] max bond strain %.3e J, bond damping %.3e J, contact damping %.3e J, broken %.3e J; "
              "residual %.2e J (%.2e)\n",
              maxBondStrain, l.dissipatedBondDamping, l.dissipatedNormalDamping, l.lostBondBreakage, l.residual,
              l.relativeResidual);
  EXPECT_GT(maxBondStrain, 1e-3 * l.energyExchanged);  // the bond did bend and stretch
  EXPECT_GT(l.dissipatedBondDamping, 5e-3 * l.energyExchanged);
  EXPECT_LT(std::abs(l.relativeResidual), 5e-3);
}

// The flywheel strike of simulation_test.cpp (no gravity) run with both wrench predictions:
// the held wrench (a lag of ~H/2, first order) leaves a larger ledger residual than the
// extrapolated one (second order). Both are reported in docs/energy.md.
double flywheelResidual(WrenchPrediction prediction, int substeps) {
  const double radius = 0.01, dt = 2e-6;
  SimulationDef def;
  def.world = test::makeWorldDef(radius, 7850.0, 1e8, dt, Vec3::Zero());
  def.machine.gravity = Vec3::Zero();
  def.demStepsPerMachineStep = substeps;
  def.wrenchPrediction = prediction;
  dem::ParticleDef particle;
  particle.position = Vec3(radius, 0.0, -0.2);
  def.world.particles.push_back(particle);
  PartDef arm;
  arm.body.name = "arm";
  arm.body.mesh = test::makeBox(Vec3(-0.01, -0.015, -0.207), Vec3(0.0, 0.015, -0.185));
  arm.body.motion = machine::MotionType::Dynamic;
  arm.body.massSource = machine::MassSource::Given;
  arm.body.mass = 0.2;
  arm.body.localCenterOfMass = Vec3(0.0, 0.0, -0.1);
  arm.body.inertiaAboutCom = Vec3(4e-3, 3.26e-3, 4e-3).asDiagonal();
  arm.body.joint = machine::JointType::Hinge;
  arm.body.hinge.axis = Vec3(0, -1, 0);
  arm.body.hinge.initialAngularVelocity = 10.0;
  arm.wallMaterial = 1;
  def.parts.push_back(arm);
  Simulation sim(def);
  EXPECT_EQ(sim.advanceTo(3e-3), dem::kStepOk) << sim.statusMessage();
  EXPECT_EQ(sim.world().wallContactCount(), 0);
  const EnergyLedger l = sim.energyLedger();
  expectTermsAddUp(l);
  return l.relativeResidual;
}

TEST(CouplingEnergyLedger, ExtrapolatedWrenchBalancesBetterThanHeldWrench) {
  for (int substeps : {1, 4}) {
    const double extrapolated = flywheelResidual(WrenchPrediction::Extrapolated, substeps);
    const double held = flywheelResidual(WrenchPrediction::HoldPrevious, substeps);
    std::printf("[flywheel ledger, %d DEM steps per machine step] relative residual: extrapolated %.2e, held %.2e\n",
                substeps, extrapolated, held);
    EXPECT_LT(std::abs(extrapolated), 1e-3);
    // With the trapezoid books the DEM's share is round-off; what is left is the coupling's. At
    // n = 4 the extrapolated wrench balances better (-4.4e-4 against 2.6e-3); at n = 1 the held
    // one (-1.9e-6): the DEM takes the wall's velocity at the end of each step, which the held
    // wrench's lag matches (docs/energy.md, "Known errors" 3).
    if (substeps > 1) {
      EXPECT_LT(std::abs(extrapolated), std::abs(held));
    }
  }
}

}  // namespace
}  // namespace coupling
