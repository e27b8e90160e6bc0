// Coupled runs against closed forms: a sphere carried by an accelerating kinematic plate, a
// flywheel blade striking a free particle (impulse-momentum about the hinge with restitution),
// the flywheel's energy loss against its blade's work and the whole ledger, and a free plate
// struck by a sphere (momentum, equal and opposite wrench, rigid-body response).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "coupling/simulation.h"
#include "tests/coupling/coupling_test_util.h"

namespace coupling {
namespace {

using dem::Vec3;
using test::kG;

// ---------------------------------------------------------------------------------------------
// (1) A sphere resting on a kinematic plate that accelerates upwards.
//
// Plate velocity (PiecewiseLinearVelocity): 0 until 0.05 s, rising linearly to 0.5 m/s at
// 0.15 s (a = 5 m/s^2 upwards), then constant. Once the contact's transient has died out the
// sphere moves with the plate and Newton's law alone fixes the contact force: m (g + a) while
// the plate accelerates, m g before and after. Transient: the contact is a Hertz spring with
// S_n = 2 E* sqrt(R d) ~ 2.6e3 N/m at the static overlap d ~ 3 um (m = 5.24e-4 kg), so
// omega_n ~ 2.2e3 rad/s, and its dashpot gives a damping ratio sqrt(5/6)|beta| = 0.197 at
// e = 0.5: amplitudes decay as exp(-440 t/s). The sampling windows start 40 ms after the start
// and 50 ms after each change of acceleration: the transient is below exp(-17) ~ 4e-8 of the
// load there. Velocity Verlet follows a constant acceleration exactly, so what is left is
// round-off: tolerance 1e-6 of m (g + a).
TEST(CouplingSimulation, KinematicPlateAcceleratingUpwardsCarriesSphereWithReactionMGPlusMA) {
  const double radius = 5e-3, density = 1000.0, dt = 1e-5, a = 5.0;
  SimulationDef def;
  def.world = test::makeWorldDef(radius, density, 1e7, dt, Vec3(0, 0, -kG));
  def.machine.gravity = Vec3(0, 0, -kG);
  dem::ParticleDef particle;
  particle.position = Vec3(0.004, -0.003, radius);  // touching the plate's top face, inside a triangle
  def.world.particles.push_back(particle);
  PartDef plate;
  plate.body.name = "plate";
  plate.body.mesh = test::makeBox(Vec3(-0.02, -0.02, -0.005), Vec3(0.02, 0.02, 0.0));
  plate.body.motion = machine::MotionType::Kinematic;
  plate.body.kinematic.type = machine::KinematicMotionType::PiecewiseLinearVelocity;
  plate.body.kinematic.times = {0.05, 0.15};
  plate.body.kinematic.values = {Vec3::Zero(), Vec3(0, 0, a * 0.10)};
  plate.wallMaterial = 1;
  def.parts.push_back(plate);

  Simulation sim(def);
  const double m = sim.world().particleMass(0);
  EXPECT_NEAR(m, test::sphereMass(radius, density), 1e-15);
  double worstRest = 0.0, worstAccel = 0.0, worstCruise = 0.0, worstLoadCell = 0.0;
  int restSamples = 0, accelSamples = 0, cruiseSamples = 0;
  while (sim.time() < 0.25 - 0.5 * dt) {
    ASSERT_EQ(sim.advance(), dem::kStepOk) << sim.statusMessage();
    const double t = sim.time();
    const double fz = sim.measuredWrench(0).force.z();  // particles on the plate: downwards
    if (t >= 0.04 && t < 0.049) {
      worstRest = std::max(worstRest, std::abs(-fz - m * kG) / (m * kG));
      ++restSamples;
    } else if (t >= 0.10 && t < 0.149) {
      worstAccel = std::max(worstAccel, std::abs(-fz - m * (kG + a)) / (m * (kG + a)));
      // The load cell (what the machine was handed) reads the same steady force.
      worstLoadCell = std::max(worstLoadCell,
                               std::abs(-sim.machine().lastAppliedForce(0).z() - m * (kG + a)) / (m * (kG + a)));
      ++accelSamples;
    } else if (t >= 0.20) {
      worstCruise = std::max(worstCruise, std::abs(-fz - m * kG) / (m * kG));
      ++cruiseSamples;
    }
    ASSERT_EQ(sim.world().wallContactCount(), 1) << "t = " << t;
  }
  EXPECT_EQ(sim.profile().advanceCount, 25000);
  EXPECT_GT(sim.profile().dem, 0.0);
  EXPECT_GT(sim.profile().machine, 0.0);
  EXPECT_GT(restSamples, 800);
  EXPECT_GT(accelSamples, 4800);
  EXPECT_GT(cruiseSamples, 4800);
  EXPECT_LT(worstRest, 1e-6);
  EXPECT_LT(worstAccel, 1e-6);
  EXPECT_LT(worstLoadCell, 1e-6);
  EXPECT_LT(worstCruise, 1e-6);
  // The sphere rides along: it has the plate's speed at the end.
  EXPECT_NEAR(sim.world().velocities()[0].z(), a * 0.10, 1e-6);

  // Ledger: the drive put in m g h + 1/2 m v^2 (+ what the contact dissipated); the residual
  // is a small part of it.
  const EnergyLedger l = sim.energyLedger();
  EXPECT_GT(l.driveWork, 0.0);
  EXPECT_NEAR(l.bodies[0].driveWork, l.bodies[0].workOnParticles, 1e-4 * l.driveWork);
  EXPECT_LT(std::abs(l.relativeResidual), 1e-4);
  std::printf("[plate] max rel. deviation of the reaction: rest %.2e, accelerating %.2e (load cell %.2e), "
              "cruise %.2e; ledger residual %.3e J of %.3e J exchanged (%.2e)\n",
              worstRest, worstAccel, worstLoadCell, worstCruise, l.residual, l.energyExchanged, l.relativeResidual);
}

// ---------------------------------------------------------------------------------------------
// The flywheel rig of tests (2) and (3). An arm on a hinge about -y through the origin (so a
// positive angular velocity moves its lower end towards +x), mass M = 0.2 kg with its centre of
// mass 0.1 m below the pivot and I_G = diag(4e-3, 3.26e-3, 4e-3) kg m^2 (part axes), so
// I_O = 3.26e-3 + 0.2 * 0.1^2 = 5.26e-3 kg m^2 about the hinge. Its blade is a 10 x 30 x 22 mm
// box whose front face x = 0 contains the hinge axis: a particle touching it at depth L = 0.2 m
// below the pivot is struck along the face normal +x, with lever arm L, and the effective mass
// of the arm at the contact is m_eff = I_O / L^2 = 0.1315 kg = 4.0 m for the steel-dense sphere
// (R = 10 mm, rho = 7850 kg/m^3, m = 32.9 g; E = 1e8 Pa keeps the contact ~1 ms long).
struct FlywheelRig {
  double radius = 0.01, density = 7850.0, youngs = 1e8;
  double strikeDepth = 0.2;       // L (unit: m)
  double bladeSpeed = 2.0;        // u = Omega L at the strike (unit: m/s)
  double rollingFriction = 0.01;  // mu_r (Table 3)
};

SimulationDef makeFlywheelDef(const FlywheelRig& rig, double dt, int substeps, bool gravity, double initialAngle) {
  const Vec3 g = gravity ? Vec3(0, 0, -kG) : Vec3::Zero();
  SimulationDef def;
  def.world = test::makeWorldDef(rig.radius, rig.density, rig.youngs, dt, g, rig.rollingFriction);
  // The rolling-friction torque on the particle acts, reversed, on the blade too: otherwise it
  // is an external torque and angular momentum about the hinge is not conserved (it changes
  // by mu_r R J ~ 1e-4 of it here). Energy balances either way (docs/energy.md).
  def.world.applyRollingTorqueToWalls = true;
  def.machine.gravity = g;
  def.demStepsPerMachineStep = substeps;
  dem::ParticleDef particle;
  particle.position = Vec3(rig.radius, 0.0, -rig.strikeDepth);  // touching the blade face (at angle 0)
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
  arm.body.hinge.pivot = Vec3::Zero();
  arm.body.hinge.axis = Vec3(0, -1, 0);
  arm.body.hinge.initialAngle = initialAngle;
  arm.body.hinge.initialAngularVelocity = rig.bladeSpeed / rig.strikeDepth;
  arm.wallMaterial = 1;
  def.parts.push_back(arm);
  if (gravity) {
    // A static support under the particle (its top at the particle's lowest point; the blade's
    // lowest corner passes 2.8 mm above it).
    PartDef support;
    support.body.name = "support";
    support.body.mesh = test::makeBox(Vec3(-0.05, -0.03, -0.23), Vec3(0.15, 0.03, -rig.strikeDepth - rig.radius));
    support.body.motion = machine::MotionType::Static;
    support.wallMaterial = 1;
    def.parts.push_back(support);
  }
  return def;
}

/// Angular momentum about the hinge axis a (through the origin) of the particle (unit: kg m^2/s).
double particleHingeMomentum(const dem::World& world, const Vec3& axis) {
  const Vec3 r = world.positions()[0];
  const Vec3 p = world.particleMass(0) * world.velocities()[0];
  return axis.dot(r.cross(p) + world.particleAngularMomentum(0));
}

// ---------------------------------------------------------------------------------------------
// (2) The flywheel's blade strikes a single free particle (no gravity, so the arm is a
// flywheel turning at constant speed before the strike).
//
// Closed form (derivation in docs/coupling.md, "Impact of a rigid pendulum"). Impulse J along
// the face normal at lever arm L from the hinge: particle m v' = J; arm I_O (Omega' - Omega) =
// -J L, i.e. the blade point speed u = Omega L drops by J / m_eff with m_eff = I_O / L^2.
// Restitution e on the normal relative speed: v' - u' = e u. Hence
//   J = (1 + e) mu u,  mu = m m_eff / (m + m_eff),
//   v' = (1 + e) u m_eff / (m + m_eff),  u' = u (m_eff - e m) / (m + m_eff),
//   angular momentum about the hinge I_O Omega = I_O Omega' + m v' L (conserved),
//   kinetic energy lost = 1/2 mu u^2 (1 - e^2).
// This test runs the old rule, WallDampingMass::Infinite (EDEM's): the DEM's dashpot is then
// calibrated with the particle mass alone (the wall has infinite mass in the contact law), so
// against the arm's finite m_eff it acts as if its beta were sqrt(m / mu) = sqrt(1 + m/m_eff)
// times larger: e_eff = 0.4586 here instead of 0.5 (test::effectiveRestitution). The coupling
// must reproduce e_eff, not e. The default rule, the body's mass in the damping, gives e itself
// (tests/coupling/restitution_test.cpp).
//
// Tolerances: e from the DEM is within 0.002 of the exact value at 200+ steps per contact
// (verification.md G3 gives 0.005 at 100 steps for e >= 0.5), i.e. 0.1 % in v' and u'; the arm
// turns 0.3 mrad during the contact, which tilts the normal and changes L by 5e-8 relative.
// Angular momentum about the hinge is conserved by the coupling to round-off once the contact is
// over (the angular impulses telescope like the forces, docs/coupling.md): 1e-12.
TEST(CouplingSimulation, FlywheelBladeStrikesFreeParticleAsRigidPendulumImpactWithRestitution) {
  // No rolling friction: the closed form has none (with it the blade's rotation against the
  // particle would cost mu_r F_n R times the relative spin, ~5e-5 J; see the next test).
  FlywheelRig rig;
  rig.rollingFriction = 0.0;
  const double dt = 2e-6;
  SimulationDef def = makeFlywheelDef(rig, dt, 1, /*gravity=*/false, 0.0);
  def.wallDampingMass = WallDampingMass::Infinite;
  Simulation sim(def);
  const machine::Machine& mach = sim.machine();
  const double m = sim.world().particleMass(0);
  const double inertia = mach.hingeMomentOfInertia(0);
  ASSERT_NEAR(inertia, 3.26e-3 + 0.2 * 0.01, 1e-12);
  const double mEff = inertia / (rig.strikeDepth * rig.strikeDepth);
  const double mu = m * mEff / (m + mEff);
  const double u = rig.bladeSpeed;
  const Vec3 axis(0, -1, 0);
  const double omega0 = mach.hingeAngularVelocity(0);
  const double momentum0 = inertia * omega0 + particleHingeMomentum(sim.world(), axis);
  const double energy0 = mach.kineticEnergy(0) + sim.world().energy().kineticTranslational;
  ASSERT_NEAR(omega0 * rig.strikeDepth, u, 1e-12);

  // Run through the contact until the particle has left the blade.
  // Once the contact is over the impulses have telescoped (docs/coupling.md, "Momentum"): the
  // machine gets the last extrapolated part of the wrench in the step after the DEM's last
  // contact step, so momentum is compared from the second contact-free step on.
  int contactSteps = 0, freeStepsAfter = 0;
  double worstMomentum = 0.0;
  while (sim.time() < 3e-3) {
    ASSERT_EQ(sim.advance(), dem::kStepOk) << sim.statusMessage();
    if (sim.world().wallContactCount() > 0) {
      ++contactSteps;
      freeStepsAfter = 0;
    } else if (contactSteps > 0) {
      ++freeStepsAfter;
    }
    const double momentum = inertia * mach.hingeAngularVelocity(0) + particleHingeMomentum(sim.world(), axis);
    if (freeStepsAfter >= 2) worstMomentum = std::max(worstMomentum, std::abs(momentum - momentum0));
  }
  ASSERT_GT(freeStepsAfter, 100);
  ASSERT_EQ(sim.world().wallContactCount(), 0);
  ASSERT_GT(contactSteps, 200);  // the contact is resolved by > 200 DEM steps

  const double e = 0.5;
  const double eEff = test::effectiveRestitution(e, m / mEff);
  EXPECT_NEAR(eEff, 0.4586, 5e-4);
  const double vExpected = (1.0 + eEff) * u * mEff / (m + mEff);
  const double uExpected = u * (mEff - eEff * m) / (m + mEff);
  const double vNaive = (1.0 + e) * u * mEff / (m + mEff);  // with the input e: what the coupling must NOT give
  const double v = sim.world().velocities()[0].x();
  const double uAfter = mach.hingeAngularVelocity(0) * rig.strikeDepth;
  const double eMeasured = (v - uAfter) / u;
  std::printf("[flywheel strike] %d contact steps; e_eff %.5f (input 0.5), measured %.5f; v' %.6f m/s (closed form "
              "%.6f, with e = 0.5: %.6f); u' %.6f m/s (closed form %.6f)\n",
              contactSteps, eEff, eMeasured, v, vExpected, vNaive, uAfter, uExpected);
  EXPECT_NEAR(eMeasured, eEff, 2e-3);
  EXPECT_NEAR(v / vExpected, 1.0, 1e-3);
  EXPECT_NEAR(uAfter / uExpected, 1.0, 1e-3);
  EXPECT_GT(std::abs(v - vNaive), 10.0 * 1e-3 * vExpected);  // the finite-mass effect is resolved

  // Angular momentum about the hinge, arm + particle.
  EXPECT_LT(worstMomentum / momentum0, 1e-12);
  const double momentumAfter = inertia * mach.hingeAngularVelocity(0) + particleHingeMomentum(sim.world(), axis);
  std::printf("[flywheel strike] angular momentum about the hinge: before %.9e, after %.9e kg m^2/s (rel. %.1e)\n",
              momentum0, momentumAfter, (momentumAfter - momentum0) / momentum0);

  // Energy: the loss is 1/2 mu u^2 (1 - e_eff^2), and it is what the contact dissipated.
  const EnergyLedger l = sim.energyLedger();
  const double energy1 = mach.kineticEnergy(0) + l.particleKineticTranslational + l.particleKineticRotational;
  const double lossExpected = 0.5 * mu * u * u * (1.0 - eEff * eEff);
  // Loss against the closed form: e within 2e-3 of e_eff moves 1 - e^2 by 2e-3 e/(1 - e^2) relative.
  EXPECT_NEAR((energy0 - energy1) / lossExpected, 1.0, 3e-3);
  // Loss against what the DEM booked as dissipated: the DEM's dashpot bookkeeping (F_d at the
  // step's end times the half-step velocity) is first order, measured 0.66 / (steps per contact)
  // of the dissipation for a DEM-only impact at e = 0.5 (docs/energy.md, "Known errors"):
  // 1.3e-3 at the ~500 steps here; tolerance 2e-3.
  EXPECT_NEAR(l.dissipated / (energy0 - energy1), 1.0, 2e-3);
  std::printf("[flywheel strike] energy lost %.6e J (closed form %.6e J), dissipated %.6e J\n", energy0 - energy1,
              lossExpected, l.dissipated);
}

// The rolling-friction flag: with applyRollingTorqueToWalls the rolling torque on the particle
// acts, reversed, on the blade, and angular momentum about the hinge is conserved to round-off;
// without it (the default, as in EDEM) it is an external torque of magnitude mu_r F_n R, which
// changes angular momentum by up to mu_r R J / (I_O Omega) ~ 1.5e-4 here. The ledger balances
// either way (< 1e-3 of the energy exchanged).
TEST(CouplingSimulation, RollingTorqueOnWallsDecidesAngularMomentumNotEnergy) {
  const FlywheelRig rig;
  for (bool onWalls : {false, true}) {
    SimulationDef def = makeFlywheelDef(rig, 2e-6, 1, /*gravity=*/false, 0.0);
    def.world.applyRollingTorqueToWalls = onWalls;
    Simulation sim(def);
    const Vec3 axis(0, -1, 0);
    const double inertia = sim.machine().hingeMomentOfInertia(0);
    const double momentum0 = inertia * sim.machine().hingeAngularVelocity(0) + particleHingeMomentum(sim.world(), axis);
    ASSERT_EQ(sim.advanceTo(3e-3), dem::kStepOk) << sim.statusMessage();
    ASSERT_EQ(sim.world().wallContactCount(), 0);
    const double momentum1 = inertia * sim.machine().hingeAngularVelocity(0) + particleHingeMomentum(sim.world(), axis);
    const EnergyLedger l = sim.energyLedger();
    std::printf("[rolling torque on walls: %s] angular momentum change %.2e (relative), rolling loss %.3e J, ledger %.2e\n",
                onWalls ? "yes" : "no", (momentum1 - momentum0) / momentum0, l.dissipatedRollingFriction, l.relativeResidual);
    EXPECT_GT(l.dissipatedRollingFriction, 0.0);
    EXPECT_LT(std::abs(l.relativeResidual), 1e-3);
    if (onWalls) {
      EXPECT_LT(std::abs(momentum1 - momentum0), 1e-12 * momentum0);
    } else {
      EXPECT_GT(std::abs(momentum1 - momentum0), 1e-7 * momentum0);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// (3) The flywheel under gravity strikes a particle lying on a static support: the arm's loss
// of kinetic + potential energy over the strike equals the work its blade did on the particle
// (tolerance 1e-3 relative), and the whole ledger (particle kinetic and potential, contact
// strain, every dissipation incl. friction and rolling friction on the support, arm kinetic and
// potential) balances to 0.5 % of the energy exchanged. Run with the machine stepped once per
// DEM step and sub-cycled (one machine step per 4 DEM steps).
class FlywheelEnergyTest : public ::testing::TestWithParam<int> {};

TEST_P(FlywheelEnergyTest, ArmEnergyLossEqualsBladeWorkAndLedgerBalances) {
  const int substeps = GetParam();
  const FlywheelRig rig;
  const double dt = 2e-6;
  // The blade starts 1 mm behind the particle (5 mrad back) and arrives after ~0.5 ms.
  Simulation sim(makeFlywheelDef(rig, dt, substeps, /*gravity=*/true, -0.005));
  const machine::Machine& mach = sim.machine();
  const WallBinding* blade = sim.bindingOf(0);
  ASSERT_NE(blade, nullptr);
  const double armEnergy0 = mach.kineticEnergy(0) + mach.potentialEnergy(0);

  bool struck = false;
  double worstResidual = 0.0;  // largest |residual| at any machine step (unit: J)
  while (sim.time() < 4e-3) {
    ASSERT_EQ(sim.advance(), dem::kStepOk) << sim.statusMessage();
    if (sim.world().wallWrench(blade->wall).contactCount > 0) struck = true;
    worstResidual = std::max(worstResidual, std::abs(sim.energyLedger().residual));
  }
  ASSERT_TRUE(struck);
  ASSERT_EQ(sim.world().wallWrench(blade->wall).contactCount, 0) << "the blade must have left the particle";

  const double armLoss = armEnergy0 - (mach.kineticEnergy(0) + mach.potentialEnergy(0));
  const double bladeWork = sim.world().wallWork(blade->wall);
  const EnergyLedger l = sim.energyLedger();
  const double worstRelative = worstResidual / l.energyExchanged;
  std::printf("[flywheel energy, %d DEM steps per machine step] arm loss %.6e J, blade work %.6e J (rel. diff. %.2e); "
              "ledger residual %.3e J of %.3e J exchanged (%.2e), worst |residual| during the run %.2e of it; dissipated: normal "
              "%.3e, tangential %.3e, friction %.3e, rolling %.3e J\n",
              substeps, armLoss, bladeWork, (armLoss - bladeWork) / bladeWork, l.residual, l.energyExchanged,
              l.relativeResidual, worstRelative, l.dissipatedNormalDamping, l.dissipatedTangentialDamping,
              l.dissipatedFriction, l.dissipatedRollingFriction);
  EXPECT_GT(bladeWork, 0.05);  // ~0.1 J went into the particle
  EXPECT_NEAR(armLoss / bladeWork, 1.0, 1e-3);
  EXPECT_LT(std::abs(l.relativeResidual), 5e-3);
  EXPECT_LT(worstRelative, 5e-3);  // at every step, against the energy exchanged by the end
  EXPECT_GT(l.dissipatedFriction + l.dissipatedTangentialDamping, 0.0);  // the support's tangential terms took part
  EXPECT_EQ(l.bodies[1].workOnParticles, 0.0);                           // a static wall does no work
}

INSTANTIATE_TEST_SUITE_P(CouplingSubCycling, FlywheelEnergyTest, ::testing::Values(1, 4),
                         [](const ::testing::TestParamInfo<int>& param) {
                           return "DemStepsPerMachineStep" + std::to_string(param.param);
                         });

// ---------------------------------------------------------------------------------------------
// (4) A coupled drop without gravity: a sphere strikes a free dynamic plate off-centre and
// obliquely. The wrench the DEM reports on the plate is equal and opposite to the contact force
// on the sphere (each DEM step); the machine's response to it is the rigid body's, M dV = H F;
// and total linear momentum is conserved: the impulses given to the plate telescope to the
// DEM's sum exactly once the contact is over (docs/coupling.md), so the tolerance is round-off,
// 1e-12 of the initial momentum. Angular momentum about the origin (sphere orbit + spin, plate
// orbit + I w) is conserved to O(H^2) by the coupling and by Bullet's rotation update; the
// rolling-friction torque reaches the plate only with applyRollingTorqueToWalls, which is on.
class FreePlateTest : public ::testing::TestWithParam<int> {};

TEST_P(FreePlateTest, SphereStrikesFreePlateMomentumConservedAndWrenchEqualAndOpposite) {
  const int substeps = GetParam();
  const double radius = 0.01, density = 7850.0, dt = 2e-6;
  SimulationDef def;
  def.world = test::makeWorldDef(radius, density, 1e8, dt, Vec3::Zero());
  def.world.applyRollingTorqueToWalls = true;
  def.machine.gravity = Vec3::Zero();
  def.demStepsPerMachineStep = substeps;
  dem::ParticleDef particle;
  particle.position = Vec3(0.015, 0.01, radius + 5e-4);
  particle.velocity = Vec3(0.3, 0.0, -2.0);
  particle.angularVelocity = Vec3(0.0, 0.0, 20.0);
  def.world.particles.push_back(particle);
  PartDef plate;
  plate.body.name = "plate";
  plate.body.mesh = test::makeBox(Vec3(-0.03, -0.03, -0.005), Vec3(0.03, 0.03, 0.0));
  plate.body.motion = machine::MotionType::Dynamic;
  plate.body.massSource = machine::MassSource::FromDensity;
  plate.body.density = 5000.0;  // M = 90 g, 2.7 m
  plate.wallMaterial = 1;
  def.parts.push_back(plate);

  Simulation sim(def);
  const machine::Machine& mach = sim.machine();
  const double m = sim.world().particleMass(0), bigM = mach.mass(0);
  ASSERT_NEAR(bigM, 5000.0 * 0.06 * 0.06 * 0.005, 1e-12);
  auto linearMomentum = [&] { return Vec3(m * sim.world().velocities()[0] + bigM * mach.linearVelocity(0)); };
  auto angularMomentum = [&] {
    const Vec3 r = sim.world().positions()[0], x = mach.centerOfMass(0);
    return Vec3(r.cross(m * sim.world().velocities()[0]) + sim.world().particleAngularMomentum(0) +
                x.cross(bigM * mach.linearVelocity(0)) + mach.inertiaAboutComWorld(0) * mach.angularVelocity(0));
  };
  const Vec3 p0 = linearMomentum(), l0 = angularMomentum();

  int contactSteps = 0;
  double worstOpposite = 0.0, worstResponse = 0.0;
  bool contactOver = false;
  while (sim.time() < 3e-3) {
    const Vec3 v0 = mach.linearVelocity(0);
    ASSERT_EQ(sim.advance(), dem::kStepOk) << sim.statusMessage();
    const Vec3 applied = sim.appliedWrench(0).force;
    // Rigid-body response to the wrench handed to the machine.
    worstResponse = std::max(worstResponse, (bigM * (mach.linearVelocity(0) - v0) - sim.machineTimeStep() * applied).norm());
    if (sim.world().wallContactCount() > 0) {
      ++contactSteps;
      if (substeps == 1) {
        // Equal and opposite: the particle's total force is its contact force (no gravity).
        const Vec3 onPlate = sim.measuredWrench(0).force, onSphere = sim.world().forces()[0];
        worstOpposite = std::max(worstOpposite, (onPlate + onSphere).norm() / onSphere.norm());
      }
    } else if (contactSteps > 0) {
      contactOver = true;
    }
  }
  ASSERT_TRUE(contactOver);
  ASSERT_GT(contactSteps, 100);
  const Vec3 p1 = linearMomentum(), l1 = angularMomentum();
  const EnergyLedger ledger = sim.energyLedger();
  std::printf("[free plate, %d DEM steps per machine step] %d contact steps; plate v = (%.6f, %.6f, %.6f) m/s; "
              "momentum error %.2e of |p0|, angular momentum error %.2e of |L0|; max |F_plate + F_sphere|/|F| %.1e; "
              "plate kinetic %.6e J, work of the particle on it %.6e J; ledger residual %.3e J of %.3e J (%.2e)\n",
              substeps, contactSteps, mach.linearVelocity(0).x(), mach.linearVelocity(0).y(), mach.linearVelocity(0).z(),
              (p1 - p0).norm() / p0.norm(), (l1 - l0).norm() / l0.norm(), worstOpposite, ledger.bodies[0].kinetic,
              -ledger.bodies[0].workOnParticles, ledger.residual,
              ledger.energyExchanged, ledger.relativeResidual);
  EXPECT_LT(mach.linearVelocity(0).z(), -0.5);  // the plate was knocked down
  EXPECT_LT((p1 - p0).norm(), 1e-12 * p0.norm());
  EXPECT_LT(worstResponse, 1e-12 * p0.norm());
  if (substeps == 1) {
    EXPECT_LT(worstOpposite, 1e-12);
  }
  EXPECT_LT((l1 - l0).norm(), 1e-3 * l0.norm());
  // Energy: the plate (at rest before) gained what the particle's contact did on it, -wallWork;
  // the coupling's share of the ledger. The DEM books the wall's work by the trapezoid of the
  // force (docs/energy.md, "What the books take from the integrator"), exact for the particle;
  // the semi-implicit Euler plate's own first-order error then shows: 4.1e-3 (n = 1 and 3). It
  // matched the end-of-step rule of the last version to 1e-6, an agreement of two first-order
  // rules (docs/energy.md, "Known errors" 5). The ledger's residual fell from 4.0e-3 to 1.45e-3,
  // and with the Mindlin spring's made energy counted as the contact law's (not left in the
  // residual, where it hid part of the plate's error) it is the plate's error alone:
  // -2.16e-3, of which the DEM's share is measured 2.5e-6 and 3.8e-6 (n = 1, 3).
  EXPECT_NEAR(ledger.bodies[0].kinetic, -ledger.bodies[0].workOnParticles, 5e-3 * ledger.bodies[0].kinetic);
  EXPECT_NEAR(ledger.residual, ledger.bodies[0].kinetic + ledger.bodies[0].workOnParticles,
              1e-5 * ledger.energyExchanged);
}

INSTANTIATE_TEST_SUITE_P(CouplingSubCycling, FreePlateTest, ::testing::Values(1, 3),
                         [](const ::testing::TestParamInfo<int>& param) {
                           return "DemStepsPerMachineStep" + std::to_string(param.param);
                         });

}  // namespace
}  // namespace coupling
