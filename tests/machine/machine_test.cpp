// Machine: kinematic laws exact at sample times, drive work and load cell, free dynamic
// bodies, frames (part vs body pose), input errors.
#include "machine/machine.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "tests/machine/mesh_test_util.h"

namespace machine {
namespace {

// Kinematic poses come from closed forms of t; t itself is a running sum of dt, so the only
// error is round-off in t (~1e-13 s after 1e4 steps).
constexpr double kExact = 1e-12;

BodyDef kinematicBody(const KinematicMotionDef& motion, const Eigen::Vector3d& start) {
  BodyDef def;
  def.name = "tool";
  def.mesh = test::makeBox(0.05, 0.05, 0.01);
  def.pose.position = start;
  def.motion = MotionType::Kinematic;
  def.kinematic = motion;
  return def;
}

TEST(MachineKinematic, ConstantVelocityExactAndDriveWork) {
  // Crosshead at 200 mm/min down, pushed up by a constant 10 N reaction from the specimen.
  Machine machine;
  KinematicMotionDef motion;
  motion.velocity = Eigen::Vector3d(0, 0, -0.2 / 60.0);
  const Eigen::Vector3d start(0.1, 0.0, 0.3);
  const BodyIndex tool = machine.addBody(kinematicBody(motion, start));
  const Eigen::Vector3d reaction(0, 0, 10.0);
  const double dt = 1e-3;
  for (int n = 1; n <= 3000; ++n) {
    machine.applyForceTorque(tool, reaction, Eigen::Vector3d::Zero());
    machine.step(dt);
    if (n % 500 == 0) {
      const double t = n * dt;
      EXPECT_NEAR((machine.partPose(tool).position - (start + motion.velocity * t)).norm(), 0.0, kExact);
      EXPECT_NEAR((machine.linearVelocity(tool) - motion.velocity).norm(), 0.0, kExact);
      EXPECT_NEAR((machine.drivePosition(tool) - motion.velocity * t).norm(), 0.0, kExact);
      EXPECT_EQ(machine.lastAppliedForce(tool), reaction);
      // The drive pushes down against 10 N: W = 10 N * travel.
      EXPECT_NEAR(machine.driveWork(tool), 10.0 * 0.2 / 60.0 * t, 1e-12);
      EXPECT_NEAR(machine.drivePower(tool), 10.0 * 0.2 / 60.0, 1e-12);
    }
  }
  EXPECT_NEAR(machine.time(), 3.0, 1e-12);
  EXPECT_EQ(machine.kineticEnergy(tool), 0.0);
  // Without a new applyForceTorque the load cell reads zero after the next step.
  machine.step(dt);
  EXPECT_EQ(machine.lastAppliedForce(tool), Eigen::Vector3d::Zero());
}

TEST(MachineKinematic, PiecewiseLinearVelocity) {
  // Ramp from rest to -1 m/s over 1 s, then hold: x(t) = -t^2/2 for t <= 1, -0.5 - (t - 1) after.
  KinematicMotionDef motion;
  motion.type = KinematicMotionType::PiecewiseLinearVelocity;
  motion.times = {0.0, 1.0, 2.0};
  motion.values = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 0, -1)};
  Machine machine;
  const BodyIndex tool = machine.addBody(kinematicBody(motion, Eigen::Vector3d::Zero()));
  const double dt = 1e-3;
  for (int n = 1; n <= 3000; ++n) {
    machine.step(dt);
    const double t = n * dt;
    if (n % 250 != 0) continue;
    const double z = t <= 1.0 ? -0.5 * t * t : -0.5 - (t - 1.0);
    const double v = t <= 1.0 ? -t : -1.0;
    EXPECT_NEAR(machine.partPose(tool).position.z(), z, kExact) << "t = " << t;
    EXPECT_NEAR(machine.linearVelocity(tool).z(), v, kExact) << "t = " << t;
  }
}

TEST(MachineKinematic, PiecewiseLinearPosition) {
  KinematicMotionDef motion;
  motion.type = KinematicMotionType::PiecewiseLinearPosition;
  motion.times = {0.0, 1.0, 3.0};
  motion.values = {Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.1, 0.2, 0)};
  Machine machine;
  const Eigen::Vector3d start(1, 2, 3);
  const BodyIndex tool = machine.addBody(kinematicBody(motion, start));
  const double dt = 1e-3;
  for (int n = 1; n <= 4000; ++n) {
    machine.step(dt);
    if (n % 250 != 0 || n == 1000 || n == 3000) continue;  // breakpoints: velocity jumps there
    const double t = n * dt;
    Eigen::Vector3d x, v;
    if (t < 1.0) {
      x = Eigen::Vector3d(0.1 * t, 0, 0), v = Eigen::Vector3d(0.1, 0, 0);
    } else if (t < 3.0) {
      x = Eigen::Vector3d(0.1, 0.1 * (t - 1.0), 0), v = Eigen::Vector3d(0, 0.1, 0);
    } else {
      x = Eigen::Vector3d(0.1, 0.2, 0), v = Eigen::Vector3d::Zero();
    }
    EXPECT_NEAR((machine.partPose(tool).position - (start + x)).norm(), 0.0, kExact) << "t = " << t;
    EXPECT_NEAR((machine.linearVelocity(tool) - v).norm(), 0.0, kExact) << "t = " << t;
  }
}

TEST(MachineKinematic, ConstantRotationAboutOffsetAxis) {
  // Part origin at (2, 0, 0) turning at 2 rad/s about the z axis through (1, 0, 0).
  KinematicMotionDef motion;
  motion.type = KinematicMotionType::ConstantRotation;
  motion.axis = Eigen::Vector3d(0, 0, 5);
  motion.point = Eigen::Vector3d(1, 0, 0);
  motion.angularSpeed = 2.0;
  Machine machine;
  const BodyIndex rotor = machine.addBody(kinematicBody(motion, Eigen::Vector3d(2, 0, 0)));
  const double dt = 1e-3;
  for (int n = 1; n <= 2000; ++n) {
    machine.step(dt);
    if (n % 200 != 0) continue;
    const double t = n * dt;
    const double a = 2.0 * t;
    const Pose pose = machine.partPose(rotor);
    EXPECT_NEAR((pose.position - Eigen::Vector3d(1 + std::cos(a), std::sin(a), 0)).norm(), 0.0, kExact);
    EXPECT_NEAR(pose.orientation.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()))),
                0.0, 1e-11);
    EXPECT_NEAR((machine.linearVelocity(rotor) - Eigen::Vector3d(-2 * std::sin(a), 2 * std::cos(a), 0)).norm(), 0.0,
                kExact);
    EXPECT_NEAR((machine.angularVelocity(rotor) - Eigen::Vector3d(0, 0, 2)).norm(), 0.0, kExact);
    EXPECT_NEAR(machine.driveAngle(rotor), a, kExact);
    // A mesh vertex placed from the part pose follows the same circle.
    std::vector<Eigen::Vector3d> world;
    machine.worldVertices(rotor, world);
    EXPECT_NEAR((world[1] - pose.transformPoint(machine.mesh(rotor).vertices[1])).norm(), 0.0, 1e-15);
  }
}

TEST(MachineDynamic, FreeFallIsSymplecticEuler) {
  // Bullet integrates v += g dt, then x += v dt: x_n = x0 + v0 t + g dt^2 n (n + 1) / 2.
  Machine machine;
  BodyDef def;
  def.name = "drop";
  def.mesh = test::makeBox(0.1, 0.1, 0.1);
  def.motion = MotionType::Dynamic;
  def.density = 1000.0;
  def.initialLinearVelocity = Eigen::Vector3d(1.0, 0, 0);
  const BodyIndex body = machine.addBody(def);
  EXPECT_NEAR(machine.mass(body), 1.0, 1e-12);
  const Eigen::Vector3d x0 = machine.centerOfMass(body);
  EXPECT_NEAR((x0 - Eigen::Vector3d(0.05, 0.05, 0.05)).norm(), 0.0, 1e-15);
  const double dt = 1e-3;
  const int steps = 1000;
  for (int n = 0; n < steps; ++n) machine.step(dt);
  const double g = 9.80665;
  const Eigen::Vector3d expected = x0 + Eigen::Vector3d(1.0 * steps * dt, 0, -g * dt * dt * steps * (steps + 1) / 2.0);
  EXPECT_NEAR((machine.centerOfMass(body) - expected).norm(), 0.0, 1e-12);
  EXPECT_NEAR(machine.linearVelocity(body).z(), -g * steps * dt, 1e-12);
}

TEST(MachineDynamic, AppliedForceAndFramesStayConsistent) {
  // Off-centre box (part origin at a corner), no gravity, spinning and pushed: the part pose
  // computed from the body pose places the mesh exactly.
  MachineDef world;
  world.gravity = Eigen::Vector3d::Zero();
  Machine machine(world);
  BodyDef def;
  def.name = "spinner";
  def.mesh = test::makeBox(0.3, 0.1, 0.05);
  def.pose.position = Eigen::Vector3d(1, 1, 1);
  def.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  def.motion = MotionType::Dynamic;
  def.density = 2000.0;
  def.initialAngularVelocity = Eigen::Vector3d(0, 0, 3.0);
  const BodyIndex body = machine.addBody(def);
  const double mass = machine.mass(body);
  const double e0 = machine.kineticEnergy(body);
  const double dt = 1e-4;
  const Eigen::Vector3d force(2.0, 0, 0);
  for (int n = 0; n < 1000; ++n) {
    machine.applyForceTorque(body, force, Eigen::Vector3d::Zero());
    machine.step(dt);
  }
  // Impulse F t changes the COM velocity by F t / m exactly (constant force).
  EXPECT_NEAR(machine.linearVelocity(body).x(), 2.0 * 0.1 / mass, 1e-12);
  // Rotational energy of the torque-free spin about its COM is kept (a principal axis is not
  // the spin axis here, so Bullet's implicit gyroscopic step is tested too), within 1e-6.
  const double translational = 0.5 * mass * machine.linearVelocity(body).squaredNorm();
  EXPECT_NEAR(machine.kineticEnergy(body) - translational, e0, 1e-6 * e0);
  const Pose part = machine.partPose(body);
  const Pose viaBody = machine.bodyPose(body) * machine.partInBody(body);
  EXPECT_NEAR((part.position - viaBody.position).norm(), 0.0, 1e-15);
  const Eigen::Vector3d comWorld = part.transformPoint(Eigen::Vector3d(0.15, 0.05, 0.025));
  EXPECT_NEAR((comWorld - machine.centerOfMass(body)).norm(), 0.0, 1e-12);
}

TEST(MachineErrors, OpenMeshForDensityBodyNamesTheBody) {
  Machine machine;
  BodyDef def;
  def.name = "arm";
  def.mesh = test::makeBox(1, 1, 1);
  def.mesh.triangles.pop_back();
  def.motion = MotionType::Dynamic;
  try {
    machine.addBody(def);
    FAIL();
  } catch (const MeshImportError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("body \"arm\": ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("not closed (3 boundary edges"), std::string::npos) << e.what();
  }
}

TEST(MachineErrors, BadDefinitions) {
  Machine machine;
  BodyDef def;
  def.name = "arm";
  def.motion = MotionType::Dynamic;
  def.massSource = MassSource::Given;
  def.mass = -1.0;
  try {
    machine.addBody(def);
    FAIL();
  } catch (const MachineError& e) {
    EXPECT_STREQ(e.what(), "body \"arm\": mass = -1 kg: must be finite and > 0");
  }
  def.mass = 1.0;
  def.inertiaAboutCom = Eigen::Vector3d(1.0, 1.0, 3.0).asDiagonal();
  EXPECT_THROW(machine.addBody(def), MachineError);  // I1 + I2 < I3
  def.inertiaAboutCom.setIdentity();
  def.joint = JointType::Hinge;
  def.hinge.axis.setZero();
  EXPECT_THROW(machine.addBody(def), MachineError);
  BodyDef tool;
  tool.name = "tool";
  tool.motion = MotionType::Kinematic;
  tool.kinematic.type = KinematicMotionType::PiecewiseLinearPosition;
  tool.kinematic.times = {0.0, 0.0};
  tool.kinematic.values = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  try {
    machine.addBody(tool);
    FAIL();
  } catch (const MachineError& e) {
    EXPECT_STREQ(e.what(), "body \"tool\": kinematic.times[1] = 0 s: must be greater than times[0] = 0 s");
  }
  EXPECT_EQ(machine.bodyCount(), 0);
  // A bad dt is ignored and counted, never thrown.
  machine.step(-1.0);
  EXPECT_EQ(machine.badStepCount(), 1);
  EXPECT_EQ(machine.stepCount(), 0);
}

}  // namespace
}  // namespace machine
