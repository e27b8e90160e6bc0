// Restitution against machine bodies of finite mass (docs/coupling.md, "Restitution against a
// body of finite mass"): a pendulum striking a free sphere at four mass ratios and a free body
// striking one at three mass ratios (and once off its centre of mass), against the
// impulse-momentum closed form, with the contact's damping mass the reduced mass of sphere and
// body (WallDampingMass::Body, the default) and with the old infinite wall mass
// (WallDampingMass::Infinite, EDEM's reading). No gravity, no friction, no rolling friction.
//
// The yardstick: the DEM's Hertz contact with the study's damping rule gives the restitution e
// to within a discretisation error that depends on the steps per contact. It is measured first,
// for each case, between two free spheres whose contact is the same one (the same R*, E*,
// reduced mass and approach speed, so the same relative motion and the same steps). The
// coupled strike must give that same e: within the two spheres' error again (the coupling's
// timing, and the blade's turn during the contact, add errors of second order, below it).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "coupling/simulation.h"
#include "coupling/wall_binding.h"
#include "tests/coupling/coupling_test_util.h"

namespace coupling {
namespace {

using dem::Vec3;

constexpr double kRadius = 0.01;      // the struck sphere (unit: m)
constexpr double kDensity = 7850.0;   // (unit: kg/m^3): m = 32.9 g
constexpr double kYoungs = 1e8;       // (unit: Pa): a contact of about 1 ms at 2 m/s
constexpr double kRestitution = 0.5;  // Table 3
constexpr double kSpeed = 2.0;        // the striking point's speed along the normal (unit: m/s)
constexpr double kDt = 2.5e-7;        // DEM step (unit: s): 1650-4300 steps per contact

/// The sphere's world: particle and steel materials, e = 0.5, no friction or rolling friction.
dem::WorldDef frictionlessWorld() {
  dem::WorldDef w = test::makeWorldDef(kRadius, kDensity, kYoungs, kDt, Vec3::Zero(), 0.0);
  for (dem::InteractionDef& i : w.interactions) i.friction = 0.0;
  return w;
}

/// The restitution the old rule gives (infinite wall mass against a body of effective mass mWall:
/// the dashpot too strong by sqrt(m / mu)), test::effectiveRestitution.
double oldRuleRestitution(double m, double mWall) { return test::effectiveRestitution(kRestitution, m / mWall); }

// ---------------------------------------------------------------------------------------------
// The yardstick: two free spheres, the same contact. Sphere 1 has the struck sphere's mass m,
// sphere 2 the body's effective mass mWall; both of radius 2 r (R* = r, as sphere against a
// face), sphere 1 of the particle material, sphere 2 of steel (the same E*). Sphere 2 approaches
// at kSpeed. Returns e = (v1' - v2') / kSpeed.
double twoSphereRestitution(double m, double mWall, int* contactSteps) {
  const double r2 = 2.0 * kRadius;
  const double volume = 4.0 / 3.0 * std::numbers::pi * r2 * r2 * r2;
  dem::WorldDef w;
  w.materials.push_back(dem::MaterialDef{"particle", m / volume, kYoungs, 0.25});
  w.materials.push_back(dem::MaterialDef{"steel", mWall / volume, 2.1e11, 0.3});
  w.interactions.push_back(dem::InteractionDef{0, 1, kRestitution, 0.0, 0.0});
  w.interactions.push_back(dem::InteractionDef{0, 0, kRestitution, 0.0, 0.0});
  w.interactions.push_back(dem::InteractionDef{1, 1, kRestitution, 0.0, 0.0});
  for (int k = 0; k < 2; ++k) {
    dem::TemplateDef t;
    t.name = k == 0 ? "particle" : "body";
    t.spheres.push_back(dem::SphereDef{Vec3::Zero(), r2});
    t.material = k;
    w.templates.push_back(t);
  }
  w.gravity = Vec3::Zero();
  w.timeStep = kDt;
  w.skin = 0.2 * kRadius;
  w.expectedImpactSpeed = 3.0;
  w.particles.push_back(dem::ParticleDef{0, Vec3(0, 0, 0), dem::Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  w.particles.push_back(
      dem::ParticleDef{1, Vec3(-2.0 * r2, 0, 0), dem::Quat::Identity(), Vec3(kSpeed, 0, 0), Vec3::Zero()});
  dem::World world(w);
  *contactSteps = 0;
  for (int step = 0; step < 20000; ++step) {
    EXPECT_EQ(world.step(), dem::kStepOk) << world.statusMessage();
    if (world.pairContactCount() > 0) ++*contactSteps;
    else if (*contactSteps > 0) break;
  }
  EXPECT_GT(*contactSteps, 100);
  return (world.velocities()[0].x() - world.velocities()[1].x()) / kSpeed;
}

/// What a coupled strike gave.
struct Strike {
  double massRatio = 0.0;     ///< m / m_w (m l^2 / I for the pendulum, m / M for a central strike)
  double sphereSpeed = 0.0;   ///< v, the sphere's exit speed along the normal (unit: m/s)
  double bodySpeed = 0.0;     ///< the body's striking point after, along the normal (unit: m/s)
  double restitution = 0.0;   ///< (v - bodySpeed) / kSpeed
  double closedSpeed = 0.0;   ///< (1 + e) kSpeed / (1 + m / m_w)
  double closedBodySpeed = 0.0;
  double energyLost = 0.0;    ///< kinetic energy of body and sphere, before - after (unit: J)
  double dissipated = 0.0;    ///< the ledger's dissipation (unit: J)
  double ledgerResidual = 0.0;///< relative (coupling/energy_ledger.h)
  int contactSteps = 0;
};

/// Advances `sim` until the contact is over (and two machine steps more).
void runThroughTheContact(Simulation& sim, int* contactSteps) {
  int freeAfter = 0;
  *contactSteps = 0;
  while (sim.time() < 6e-3 && freeAfter < 2) {
    ASSERT_EQ(sim.advance(), dem::kStepOk) << sim.statusMessage();
    if (sim.world().wallContactCount() > 0) ++*contactSteps;
    else if (*contactSteps > 0) ++freeAfter;
  }
  ASSERT_EQ(freeAfter, 2) << "the contact did not end";
}

// ---------------------------------------------------------------------------------------------
// The pendulum: an arm on a hinge about -y through the origin, its blade's face x = 0 containing
// the axis, striking the sphere at rest at depth l = 1 m below the axis along +x, blade speed
// w0 l = kSpeed. The arm's moment about the hinge is I = m l^2 / ratio (its mass M = I / (2 d^2)
// at d = 0.5 m below the pivot, I_G = I / 2 about the axis). The arm turns by w0 t_c = 2 mrad
// during the contact (t_c about 1 ms): the closed form, which takes the strike as an impulse,
// is then off by terms of order (w0 t_c)^2 = 4e-6 (at l = 0.2 m, 10 mrad, they were 3e-4 in e).
// Closed form (impulse-momentum about the hinge, restitution e on the normal relative speed):
//   v = (1 + e) w0 l / (1 + m l^2 / I),   w1 = w0 - m v l / I.
Strike pendulumStrike(double ratio, WallDampingMass damping) {
  const double l = 1.0, d = 0.5;
  const double m = test::sphereMass(kRadius, kDensity);
  const double inertia = m * l * l / ratio;
  SimulationDef def;
  def.world = frictionlessWorld();
  def.machine.gravity = Vec3::Zero();
  def.wallDampingMass = damping;
  dem::ParticleDef particle;
  particle.position = Vec3(kRadius, 0.0, -l);  // touching the blade's face
  def.world.particles.push_back(particle);
  PartDef arm;
  arm.body.name = "arm";
  arm.body.mesh = test::makeBox(Vec3(-0.01, -0.015, -l - 0.007), Vec3(0.0, 0.015, -l + 0.015));
  arm.body.motion = machine::MotionType::Dynamic;
  arm.body.massSource = machine::MassSource::Given;
  arm.body.mass = 0.5 * inertia / (d * d);
  arm.body.localCenterOfMass = Vec3(0.0, 0.0, -d);
  arm.body.inertiaAboutCom = (0.5 * inertia * Vec3::Ones()).asDiagonal();
  arm.body.joint = machine::JointType::Hinge;
  arm.body.hinge.axis = Vec3(0, -1, 0);
  arm.body.hinge.initialAngularVelocity = kSpeed / l;
  arm.wallMaterial = 1;
  def.parts.push_back(arm);

  Simulation sim(def);
  const machine::Machine& mach = sim.machine();
  EXPECT_NEAR(mach.hingeMomentOfInertia(0), inertia, 1e-12 * inertia);
  Strike out;
  out.massRatio = m * l * l / mach.hingeMomentOfInertia(0);
  const double w0 = mach.hingeAngularVelocity(0);
  const double energy0 = mach.kineticEnergy(0);
  runThroughTheContact(sim, &out.contactSteps);
  const double w1 = mach.hingeAngularVelocity(0);
  out.sphereSpeed = sim.world().velocities()[0].x();
  out.bodySpeed = w1 * l;
  out.restitution = (out.sphereSpeed - out.bodySpeed) / (w0 * l);
  out.closedSpeed = (1.0 + kRestitution) * w0 * l / (1.0 + out.massRatio);
  out.closedBodySpeed = (w0 - m * out.closedSpeed * l / mach.hingeMomentOfInertia(0)) * l;
  const EnergyLedger ledger = sim.energyLedger();
  out.energyLost =
      energy0 - mach.kineticEnergy(0) - ledger.particleKineticTranslational - ledger.particleKineticRotational;
  out.dissipated = ledger.dissipated;
  out.ledgerResidual = ledger.relativeResidual;
  return out;
}

// ---------------------------------------------------------------------------------------------
// The free body: a steel bar of mass M (given, inertia about its COM a full tensor in its part
// axes, so its principal axes are turned against the world's) moving at kSpeed along +x onto the
// sphere at rest. Its face x = 0, 0.7 m tall; its COM at (-0.001, 0, 0), near the face, so that
// the bar's turn moves the struck point little across the face. `offset`: the sphere's height z
// above the COM, the lever of the strike. The inertia, M (0.3 m)^2 about y, keeps the turn during
// the contact small (2 mrad at offset 0.3 m) while the lever still halves m_w. The body's
// effective mass along n = +x at the contact point p: 1/m_w = 1/M + (r x n) . I^-1 (r x n),
// r = p - COM. Closed form:
//   v = (1 + e) u / (1 + m / m_w),   u1 = u - m v / m_w   (u1: p's speed along n after).
Strike freeBodyStrike(double massOverSphere, double offset, WallDampingMass damping) {
  const double m = test::sphereMass(kRadius, kDensity);
  SimulationDef def;
  def.world = frictionlessWorld();
  def.machine.gravity = Vec3::Zero();
  def.wallDampingMass = damping;
  dem::ParticleDef particle;
  particle.position = Vec3(kRadius, 0.0, offset);
  def.world.particles.push_back(particle);
  PartDef box;
  box.body.name = "box";
  box.body.mesh = test::makeBox(Vec3(-0.02, -0.015, -0.35), Vec3(0.0, 0.015, 0.35));
  box.body.motion = machine::MotionType::Dynamic;
  box.body.massSource = machine::MassSource::Given;
  box.body.mass = massOverSphere * m;
  box.body.localCenterOfMass = Vec3(-0.001, 0.0, 0.0);
  // Its yy entry M (0.3 m)^2, with products of inertia.
  const double scale = box.body.mass * 0.09 / 1.5;
  dem::Mat3 inertia;
  inertia << 2.0, 0.3, 0.2, 0.3, 1.5, -0.4, 0.2, -0.4, 1.2;
  box.body.inertiaAboutCom = scale * inertia;
  box.body.joint = machine::JointType::Free;
  box.body.initialLinearVelocity = Vec3(kSpeed, 0.0, 0.0);
  box.wallMaterial = 1;
  def.parts.push_back(box);

  Simulation sim(def);
  const machine::Machine& mach = sim.machine();
  const Vec3 point0(0.0, 0.0, offset);  // the contact point on the face at the start
  const Vec3 arm = point0 - mach.centerOfMass(0);
  const Vec3 rn = arm.cross(Vec3::UnitX());
  const double inverseWall = 1.0 / mach.mass(0) + rn.dot(mach.inertiaAboutComWorld(0).inverse() * rn);
  Strike out;
  out.massRatio = m * inverseWall;
  const machine::Pose bodyPose0 = mach.bodyPose(0);
  const Vec3 pointInBody = bodyPose0.inverse().transformPoint(point0);
  const double energy0 = mach.kineticEnergy(0);
  runThroughTheContact(sim, &out.contactSteps);
  out.sphereSpeed = sim.world().velocities()[0].x();
  out.bodySpeed = mach.pointVelocity(0, mach.bodyPose(0).transformPoint(pointInBody)).x();
  out.restitution = (out.sphereSpeed - out.bodySpeed) / kSpeed;
  out.closedSpeed = (1.0 + kRestitution) * kSpeed / (1.0 + out.massRatio);
  out.closedBodySpeed = kSpeed - m * out.closedSpeed * inverseWall;
  const EnergyLedger ledger = sim.energyLedger();
  out.energyLost =
      energy0 - mach.kineticEnergy(0) - ledger.particleKineticTranslational - ledger.particleKineticRotational;
  out.dissipated = ledger.dissipated;
  out.ledgerResidual = ledger.relativeResidual;
  return out;
}

/// The tolerance on e (and, divided by 1 + e, on the exit speeds relative): 5e-5. Two free
/// spheres with the contact of each case give e to within 4.5e-5 at this step (1650-4300 steps
/// per contact; measured by twoSphereRestitution, and checked below in every case); a coupled
/// strike with the body's mass in the damping must give the e asked for as well as that. The
/// closed form's neglect of the body's turn during the contact is of order (w t_c)^2 = 4e-6,
/// and the coupling's timing of the body's wrench is second order in the step: both below it.
constexpr double kTolerance = 5e-5;

/// The checks of one case: the two spheres' e within kTolerance; the new rule's e, exit speed and
/// the body's speed after against the closed form within `tolerance`; the old rule's e at the
/// closed form of its too strong dashpot (test::effectiveRestitution), and off the e asked for by
/// more than ten tolerances; the ledger closed, the dashpot's booked work the kinetic energy lost.
void checkCase(const char* what, const Strike& body, const Strike& old, double twoSpheres, int twoSphereSteps,
               double tolerance) {
  const double m = test::sphereMass(kRadius, kDensity);
  const double mWall = m / body.massRatio;
  const double oldPredicted = oldRuleRestitution(m, mWall);
  std::printf("[%s] m/m_w %.4f: two spheres e %.6f (%d steps, error %.1e); body rule e %.6f (%d steps, error %.1e), "
              "v %.6f m/s against %.6f (%.1e), body after %.6f against %.6f; infinite rule e %.6f (error %.1e, "
              "its closed form %.6f); ledger %.1e, dissipated / lost - 1 = %.1e\n",
              what, body.massRatio, twoSpheres, twoSphereSteps, twoSpheres - kRestitution, body.restitution,
              body.contactSteps, body.restitution - kRestitution, body.sphereSpeed, body.closedSpeed,
              body.sphereSpeed / body.closedSpeed - 1.0, body.bodySpeed, body.closedBodySpeed, old.restitution,
              old.restitution - kRestitution, oldPredicted, body.ledgerResidual,
              body.dissipated / body.energyLost - 1.0);
  EXPECT_NEAR(twoSpheres, kRestitution, kTolerance) << what << ": the yardstick";
  EXPECT_NEAR(body.restitution, kRestitution, tolerance) << what;
  EXPECT_NEAR(body.sphereSpeed / body.closedSpeed, 1.0, tolerance / (1.0 + kRestitution)) << what;
  EXPECT_NEAR(body.bodySpeed, body.closedBodySpeed, tolerance * kSpeed) << what;
  EXPECT_NEAR(old.restitution, oldPredicted, tolerance) << what << ": the old rule's own closed form";
  EXPECT_GT(std::abs(old.restitution - kRestitution), 10.0 * tolerance) << what << ": the old rule misses e";
  // The ledger. The DEM books the contact exactly (the trapezoid: docs/energy.md); what is left
  // is the coupling's first-order error for a body whose velocity changes during the contact
  // (the machine integrates a predicted wrench with semi-implicit Euler: docs/energy.md, "Known
  // errors" 3 and 5), which grows with the particle-to-body mass ratio: measured 2.3e-6 of the
  // energy exchanged at m/m_w = 0.01, 2.1e-4 at 1, 5.4e-4 at 3, 1.2e-3 at 10. Bound: 2e-4 (1 + m/m_w).
  // (With the end-of-step booking of the last version the two first-order errors cancelled to
  // 3e-5 here, while a heavy flywheel's blade work missed its loss by 4.5e-4; now 3e-6.)
  EXPECT_LT(std::abs(body.ledgerResidual), 2e-4 * (1.0 + body.massRatio)) << what;
  EXPECT_NEAR(body.dissipated / body.energyLost, 1.0, 1.0 / body.contactSteps) << what;
  // And the loss is the closed form's, 1/2 mu u^2 (1 - e^2), mu = m m_w / (m + m_w).
  const double mu = m * mWall / (m + mWall);
  const double lossClosed = 0.5 * mu * kSpeed * kSpeed * (1.0 - kRestitution * kRestitution);
  EXPECT_NEAR(body.energyLost / lossClosed, 1.0, 2.0 * kRestitution * tolerance / (1.0 - kRestitution * kRestitution))
      << what;
}

TEST(CouplingRestitution, PendulumStrikesFreeSphereWithTheRestitutionAskedFor) {
  std::vector<double> olds;  // the old rule's miss, by mass ratio
  for (const double ratio : {0.01, 0.3, 1.0, 3.0}) {
    const double m = test::sphereMass(kRadius, kDensity);
    int steps = 0;
    const double twoSpheres = twoSphereRestitution(m, m / ratio, &steps);
    const Strike body = pendulumStrike(ratio, WallDampingMass::Body);
    const Strike old = pendulumStrike(ratio, WallDampingMass::Infinite);
    checkCase("pendulum", body, old, twoSpheres, steps, kTolerance);
    olds.push_back(std::abs(old.restitution - kRestitution));
  }
  // The old rule's miss grows with the mass ratio (0.0018, 0.049, 0.13, 0.28).
  for (size_t k = 1; k < olds.size(); ++k) EXPECT_GT(olds[k], olds[k - 1]);
}

TEST(CouplingRestitution, FreeBodyStrikesFreeSphereWithTheRestitutionAskedFor) {
  for (const double massOverSphere : {0.1, 1.0, 10.0}) {
    const double m = test::sphereMass(kRadius, kDensity);
    int steps = 0;
    const double twoSpheres = twoSphereRestitution(m, massOverSphere * m, &steps);
    const Strike body = freeBodyStrike(massOverSphere, 0.0, WallDampingMass::Body);
    const Strike old = freeBodyStrike(massOverSphere, 0.0, WallDampingMass::Infinite);
    checkCase("free body", body, old, twoSpheres, steps, kTolerance);
  }
  // Off the centre of mass: the inertia term (the turned principal axes) in the effective mass.
  // The bar turns by 2 mrad during the contact, about the axis I^-1 (r x n), which the products
  // of inertia tilt off y: the closed form, an impulse at a fixed point, is off by the second-order
  // terms of that turn, measured 1e-4 in e (the same at dt / 4: not the step); tolerance 2e-4,
  // still a thousandth of the old rule's miss (0.23).
  const double m = test::sphereMass(kRadius, kDensity);
  const Strike body = freeBodyStrike(1.0, 0.3, WallDampingMass::Body);
  const Strike old = freeBodyStrike(1.0, 0.3, WallDampingMass::Infinite);
  int steps = 0;
  const double twoSpheres = twoSphereRestitution(m, m / body.massRatio, &steps);
  checkCase("free body off centre", body, old, twoSpheres, steps, 2e-4);
}

// What the coupling hands the DEM: a hinge's model (pivot, unit axis, 1/I_a: the machine's
// hinge accessors), a free body's (1/M, the COM, R I^-1 R^T, the inverse of the machine's world
// inertia), none for kinematic and static bodies, and none at all with WallDampingMass::Infinite.
TEST(CouplingRestitution, SimulationGivesEachDynamicBodysWallItsMassModel) {
  for (const WallDampingMass damping : {WallDampingMass::Body, WallDampingMass::Infinite}) {
    SimulationDef def;
    def.world = frictionlessWorld();
    def.machine.gravity = Vec3::Zero();
    def.wallDampingMass = damping;
    dem::ParticleDef particle;
    particle.position = Vec3(0.5, 0.5, 0.5);
    def.world.particles.push_back(particle);
    PartDef arm;
    arm.body.name = "arm";
    arm.body.mesh = test::makeBox(Vec3(-0.01, -0.015, -0.3), Vec3(0.0, 0.015, -0.2));
    arm.body.motion = machine::MotionType::Dynamic;
    arm.body.massSource = machine::MassSource::Given;
    arm.body.mass = 2.0;
    arm.body.localCenterOfMass = Vec3(0.0, 0.0, -0.25);
    arm.body.inertiaAboutCom = Vec3(0.01, 0.02, 0.03).asDiagonal();
    arm.body.joint = machine::JointType::Hinge;
    arm.body.hinge.pivot = Vec3(0.1, 0.0, 0.2);
    arm.body.hinge.axis = Vec3(0, -3, 0);
    arm.body.hinge.initialAngle = 0.3;
    arm.wallMaterial = 1;
    def.parts.push_back(arm);
    PartDef box = arm;
    box.body.name = "box";
    box.body.joint = machine::JointType::Free;
    box.body.inertiaAboutCom << 0.02, 0.003, 0.0, 0.003, 0.01, 0.001, 0.0, 0.001, 0.015;
    box.body.pose.orientation = dem::Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
    def.parts.push_back(box);
    PartDef press = arm;
    press.body.name = "press";
    press.body.motion = machine::MotionType::Kinematic;
    press.body.kinematic.velocity = Vec3(0, 0, -0.1);
    def.parts.push_back(press);
    PartDef floor = press;
    floor.body.name = "floor";
    floor.body.motion = machine::MotionType::Static;
    def.parts.push_back(floor);

    Simulation sim(def);
    const machine::Machine& mach = sim.machine();
    EXPECT_EQ(mach.hingeAxis(0), Vec3(0, -1, 0));
    EXPECT_EQ(mach.hingePivot(0), Vec3(0.1, 0.0, 0.2));
    EXPECT_EQ(mach.hingeAxis(1), Vec3::Zero());  // not hinged
    const dem::World& world = sim.world();
    if (damping == WallDampingMass::Infinite) {
      for (const WallBinding& b : sim.bindings()) EXPECT_EQ(world.wallMassModel(b.wall), nullptr) << b.body;
      continue;
    }
    const dem::WallMassModel* hinge = world.wallMassModel(sim.bindingOf(0)->wall);
    ASSERT_NE(hinge, nullptr);
    EXPECT_EQ(hinge->inverseMass, 0.0);
    EXPECT_EQ(hinge->referencePoint, Vec3(0.1, 0.0, 0.2));
    const double iHinge = mach.hingeMomentOfInertia(0);
    EXPECT_NEAR(iHinge, 0.02 + 2.0 * (0.1 * 0.1 + 0.45 * 0.45), 1e-12);  // I_G,yy + M |r_perp|^2
    EXPECT_LT((hinge->inverseInertia - Vec3(0, 1.0 / iHinge, 0).asDiagonal().toDenseMatrix()).norm(), 1e-15);

    // The free body's model, after a step (its wall placed at the end of the step).
    ASSERT_EQ(sim.advance(), dem::kStepOk);
    const dem::WallMassModel* free = world.wallMassModel(sim.bindingOf(1)->wall);
    ASSERT_NE(free, nullptr);
    EXPECT_NEAR(free->inverseMass, 0.5, 1e-15);
    EXPECT_LT((free->referencePoint - mach.centerOfMass(1)).norm(), 1e-15);
    const dem::Mat3 expected = mach.inertiaAboutComWorld(1).inverse();
    EXPECT_LT((free->inverseInertia - expected).norm(), 1e-12 * expected.norm());
    EXPECT_EQ(world.wallMassModel(sim.bindingOf(2)->wall), nullptr);  // kinematic
    EXPECT_EQ(world.wallMassModel(sim.bindingOf(3)->wall), nullptr);  // static
  }
}

}  // namespace
}  // namespace coupling
