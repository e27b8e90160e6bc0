// G13 (docs/verification.md): a Charpy-type pendulum on a hinge, free swing. Period against
// the elliptic-integral closed form, energy drift per swing, striking speed from the release
// angle. Also measures Bullet's own btHingeConstraint for docs/machine.md.
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "machine/machine.h"

namespace machine {
namespace {

// G13 inputs.
constexpr double kMass = 20.0;         // m (unit: kg)
constexpr double kPivotToCom = 0.75;   // d (unit: m)
constexpr double kInertiaCom = 1.0;    // I_G about the axis (unit: kg m^2)
constexpr double kStriker = 0.80;      // l_s (unit: m)
constexpr double kGravity = 9.80665;   // g (unit: m/s^2)
constexpr double kDegree = std::numbers::pi / 180.0;

// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
double ellipticK(double k) {
  double a = 1.0;
  double b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 30; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return std::numbers::pi / (2.0 * a);
}

// The pendulum drawn hanging: COM straight below the pivot (origin), axis y, gravity -z.
BodyDef pendulumDef(double releaseAngle, HingeIntegrator integrator) {
  BodyDef def;
  def.name = "flywheel arm";
  def.pose.position = Eigen::Vector3d(0, 0, -kPivotToCom);
  def.motion = MotionType::Dynamic;
  def.massSource = MassSource::Given;
  def.mass = kMass;
  def.inertiaAboutCom = kInertiaCom * Eigen::Matrix3d::Identity();
  def.joint = JointType::Hinge;
  def.hinge.pivot = Eigen::Vector3d::Zero();
  def.hinge.axis = Eigen::Vector3d::UnitY();
  def.hinge.initialAngle = releaseAngle;
  def.hinge.integrator = integrator;
  return def;
}

// Results of a free swing: periods from successive downward zero crossings of the angle.
struct SwingRecord {
  std::vector<double> crossingTimes;   // (unit: s)
  std::vector<double> crossingEnergy;  // total energy at each crossing (unit: J)
  std::vector<double> crossingOmega;   // |angular velocity| at each crossing (unit: rad/s)
  std::vector<double> riseAngles;      // max angle of each swing to positive angles (unit: rad)
  double initialEnergy = 0.0;          // (unit: J)
  double maxEnergyError = 0.0;         // max |E - E0| over every step (unit: J)
};

SwingRecord swing(Machine& machine, BodyIndex arm, double dt, int crossings) {
  SwingRecord record;
  const auto energy = [&] { return machine.kineticEnergy(arm) + machine.potentialEnergy(arm); };
  record.initialEnergy = energy();
  double previous = machine.hingeAngle(arm);
  double previousOmega = machine.hingeAngularVelocity(arm);
  double rise = 0.0;
  const long long maxSteps = static_cast<long long>(crossings * 4.0 / dt);
  for (long long n = 0; n < maxSteps && static_cast<int>(record.crossingTimes.size()) < crossings; ++n) {
    machine.step(dt);
    const double angle = machine.hingeAngle(arm);
    const double omega = machine.hingeAngularVelocity(arm);
    record.maxEnergyError = std::max(record.maxEnergyError, std::abs(energy() - record.initialEnergy));
    rise = std::max(rise, angle);
    if (previous > 0.0 && angle <= 0.0) {
      // Linear interpolation inside the step: the angle is nearly linear at the bottom.
      const double s = previous / (previous - angle);
      record.crossingTimes.push_back(machine.time() - dt + s * dt);
      record.crossingOmega.push_back(std::abs(previousOmega + s * (omega - previousOmega)));
      record.crossingEnergy.push_back(energy());
      record.riseAngles.push_back(rise);
      rise = 0.0;
    }
    previous = angle;
    previousOmega = omega;
  }
  return record;
}

Machine makeMachine() {
  MachineDef def;
  def.gravity = Eigen::Vector3d(0, 0, -kGravity);
  return Machine(def);
}

TEST(Verification, G13_PendulumFreeSwing) {
  Machine machine = makeMachine();
  const double alpha = 150.0 * kDegree;
  const BodyIndex arm = machine.addBody(pendulumDef(alpha, HingeIntegrator::Exact));
  const double inertiaPivot = machine.hingeMomentOfInertia(arm);
  EXPECT_NEAR(inertiaPivot, 12.25, 1e-12);
  EXPECT_NEAR(machine.hingePivotToCom(arm), kPivotToCom, 1e-15);

  // Potential energy above the bottom: m g d (1 - cos alpha) = 274.49 J.
  const double bottomPotential = kMass * kGravity * -kPivotToCom;
  EXPECT_NEAR(machine.potentialEnergy(arm) - bottomPotential, 274.49, 0.005);

  // Closed forms: T0 = 2 pi sqrt(I_O / (m g d)) = 1.8132 s; T = 4 sqrt(.) K(sin(alpha/2)).
  const double root = std::sqrt(inertiaPivot / (kMass * kGravity * kPivotToCom));
  EXPECT_NEAR(2.0 * std::numbers::pi * root, 1.8132, 5e-5);
  const double periodExpected = 4.0 * root * ellipticK(std::sin(alpha / 2.0));
  EXPECT_NEAR(periodExpected, 3.1952, 5e-5);

  // Ten swings at dt = 1e-4 s (a DEM step is smaller still, so this is the hard case).
  const double dt = 1e-4;
  const SwingRecord r = swing(machine, arm, dt, 11);
  ASSERT_EQ(r.crossingTimes.size(), 11u);
  EXPECT_NEAR(r.crossingOmega.front(), 6.6944, 5e-4);
  double worstPeriodError = 0.0;
  double worstDriftPerSwing = 0.0;
  for (std::size_t k = 1; k < r.crossingTimes.size(); ++k) {
    const double period = r.crossingTimes[k] - r.crossingTimes[k - 1];
    worstPeriodError = std::max(worstPeriodError, std::abs(period / periodExpected - 1.0));
    const double drift = std::abs(r.crossingEnergy[k] - r.initialEnergy) / r.initialEnergy;
    worstDriftPerSwing = std::max(worstDriftPerSwing, drift / static_cast<double>(k));
  }
  // Energy measured against the 274.49 J swing energy (the total includes m g h of the bottom).
  const double swingEnergy = r.initialEnergy - bottomPotential;
  const double driftTotal = std::abs(r.crossingEnergy.back() - r.initialEnergy) / swingEnergy;
  const double maxRiseError = [&] {
    double worst = 0.0;
    for (double rise : r.riseAngles) worst = std::max(worst, std::abs(rise - alpha));
    return worst;
  }();
  std::printf("G13 exact hinge, dt = %g s: period error %.3e, energy drift after 10 swings %.3e "
              "(of 274.49 J), max energy error %.3e J, rise angle error %.3e deg, omega_bottom %.5f rad/s\n",
              dt, worstPeriodError, driftTotal, r.maxEnergyError, maxRiseError / kDegree, r.crossingOmega.front());
  RecordProperty("period_error", std::to_string(worstPeriodError));
  RecordProperty("energy_drift_10_swings", std::to_string(driftTotal));
  EXPECT_LE(worstPeriodError, 0.002);                  // G13: period +-0.2 %
  EXPECT_LE(driftTotal, 10 * 0.0005);                  // G13: <= 0.05 % per swing
  EXPECT_LE(worstDriftPerSwing * r.initialEnergy, 0.0005 * swingEnergy);
  EXPECT_LE(r.maxEnergyError, 0.0005 * swingEnergy);   // bounded, not only at crossings
  EXPECT_LE(maxRiseError, 0.1 * kDegree);              // G13: rise angle 150 deg within 0.1 deg
}

TEST(Verification, G13_SmallAnglePeriod) {
  Machine machine = makeMachine();
  const BodyIndex arm = machine.addBody(pendulumDef(1.0 * kDegree, HingeIntegrator::Exact));
  const SwingRecord r = swing(machine, arm, 1e-4, 3);
  ASSERT_EQ(r.crossingTimes.size(), 3u);
  EXPECT_NEAR((r.crossingTimes[2] - r.crossingTimes[0]) / 2.0, 1.8132, 0.002 * 1.8132);
}

TEST(Verification, G13_StrikeSpeedFromReleaseAngle) {
  // alpha = 77.49 deg gives 3.47 m/s at l_s = 0.80 m (kinetic energy 115.24 J).
  const double alpha = pendulumReleaseAngle(12.25, kMass, kPivotToCom, kGravity, 3.47, kStriker);
  EXPECT_NEAR(alpha / kDegree, 77.49, 0.005);
  Machine machine = makeMachine();
  const BodyIndex arm = machine.addBody(pendulumDef(77.49 * kDegree, HingeIntegrator::Exact));
  const SwingRecord r = swing(machine, arm, 1e-4, 1);
  ASSERT_EQ(r.crossingOmega.size(), 1u);
  EXPECT_NEAR(r.crossingOmega[0] * kStriker, 3.47, 0.005);
  EXPECT_NEAR(0.5 * 12.25 * r.crossingOmega[0] * r.crossingOmega[0], 115.24, 0.1);
  // Started at the bottom with the tip speed instead: same kinetic energy.
  BodyDef started = pendulumDef(0.0, HingeIntegrator::Exact);
  started.hinge.initialAngularVelocity = -pendulumAngularSpeedForTipSpeed(3.47, kStriker);
  Machine second = makeMachine();
  const BodyIndex arm2 = second.addBody(started);
  EXPECT_NEAR(second.kineticEnergy(arm2), 0.5 * 12.25 * std::pow(3.47 / kStriker, 2), 1e-9);
  EXPECT_NEAR((second.pointVelocity(arm2, Eigen::Vector3d(0, 0, -kStriker))).norm(), 3.47, 1e-12);
}

TEST(MachineHinge, AppliedWrenchDrivesTheAngleExactly) {
  // No gravity; a force at the COM gives a torque about the axis (r x F) plus an applied torque.
  // Constant torque: velocity Verlet is exact, w = tau t / I_O, and the work tau * angle equals
  // the kinetic energy gained (the flywheel's energy balance of model.md section 8).
  MachineDef def;
  def.gravity = Eigen::Vector3d::Zero();
  Machine machine(def);
  const BodyIndex arm = machine.addBody(pendulumDef(0.0, HingeIntegrator::Exact));
  const double dt = 1e-4;
  const Eigen::Vector3d torque(0, 2.0, 0);  // about +y (unit: N m)
  for (int n = 0; n < 1000; ++n) {
    machine.applyForceTorque(arm, Eigen::Vector3d::Zero(), torque);
    machine.step(dt);
  }
  EXPECT_NEAR(machine.hingeAngularVelocity(arm), 2.0 * 0.1 / 12.25, 1e-12);
  EXPECT_NEAR(machine.kineticEnergy(arm), 2.0 * machine.hingeAngle(arm), 1e-12);
  EXPECT_NEAR(machine.hingeAngle(arm), 0.5 * 2.0 / 12.25 * 0.1 * 0.1, 1e-12);
  // The COM stays on its circle about the pivot.
  EXPECT_NEAR(machine.centerOfMass(arm).norm(), kPivotToCom, 1e-14);
}

// Bullet's btHingeConstraint on the same pendulum: measured, reported, loosely bounded. The
// figures go to docs/machine.md; the Exact integrator is the default because of them.
TEST(Verification, G13_BulletHingeConstraintMeasured) {
  struct Setting {
    const char* label;
    int iterations;
    double erp;
    bool splitImpulse;
    double dt;
    HingeIntegrator integrator;
  };
  const HingeIntegrator bullet = HingeIntegrator::BulletConstraint;
  for (const Setting& s : {Setting{"Bullet, 10 it, erp 0.2", 10, 0.2, true, 1e-4, bullet},
                           Setting{"Bullet, 50 it, erp 0.2", 50, 0.2, true, 1e-4, bullet},
                           Setting{"Bullet, 50 it, erp 0.8, no split", 50, 0.8, false, 1e-4, bullet},
                           Setting{"Bullet, 50 it, erp 0.2", 50, 0.2, true, 1e-3, bullet},
                           Setting{"Exact", 50, 0.2, true, 1e-3, HingeIntegrator::Exact}}) {
    MachineDef def;
    def.gravity = Eigen::Vector3d(0, 0, -kGravity);
    def.solverIterations = s.iterations;
    def.jointErp = s.erp;
    def.splitImpulse = s.splitImpulse;
    Machine machine(def);
    const BodyIndex arm = machine.addBody(pendulumDef(150.0 * kDegree, s.integrator));
    const double dt = s.dt;
    const SwingRecord r = swing(machine, arm, dt, 11);
    const double swingEnergy = r.initialEnergy - kMass * kGravity * -kPivotToCom;
    const double period = r.crossingTimes.size() >= 2
                              ? (r.crossingTimes.back() - r.crossingTimes.front()) /
                                    static_cast<double>(r.crossingTimes.size() - 1)
                              : 0.0;
    const double drift = r.crossingEnergy.empty() ? 1.0
                             : (r.crossingEnergy.back() - r.initialEnergy) / swingEnergy /
                                   static_cast<double>(std::max<std::size_t>(1, r.crossingEnergy.size() - 1));
    std::printf("G13 hinge (%s), dt = %g s: %zu crossings, mean period %.5f s "
                "(expected 3.1952), energy drift per swing %.3e, max energy error %.3e J\n",
                s.label, dt, r.crossingTimes.size(), period, drift, r.maxEnergyError);
    EXPECT_TRUE(std::isfinite(drift));
  }
}

}  // namespace
}  // namespace machine
