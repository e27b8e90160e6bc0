// Machine::saveState / restoreState: a machine of every kind of body (a pendulum on Bullet's
// hinge constraint, one on the exact hinge, a free spinning box pushed about, a kinematic
// crosshead against a load cell) run N + M steps straight through equals, to the bit, one run
// N steps, saved, restored into a fresh Machine built from the same definitions, and run M
// more; the wrench applied before the save acts in the restored machine's next step. Blobs
// that do not fit are refused and leave the Machine as it was.
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "machine/machine.h"
#include "tests/machine/mesh_test_util.h"

namespace machine {
namespace {

constexpr double kDt = 1e-4;  // (unit: s)

BodyDef pendulum(const std::string& name, HingeIntegrator integrator, double offsetX) {
  BodyDef def;
  def.name = name;
  def.pose.position = Eigen::Vector3d(offsetX, 0, -0.75);
  def.motion = MotionType::Dynamic;
  def.massSource = MassSource::Given;
  def.mass = 20.0;
  def.inertiaAboutCom = Eigen::Vector3d(1.0, 1.3, 0.7).asDiagonal();
  def.joint = JointType::Hinge;
  def.hinge.pivot = Eigen::Vector3d(offsetX, 0, 0);
  def.hinge.axis = Eigen::Vector3d(0.1, 1.0, 0.0);
  def.hinge.initialAngle = 2.0;  // (unit: rad) a large swing
  def.hinge.integrator = integrator;
  return def;
}

/// Adds the four bodies; the same definitions give the same machine.
Machine buildMachine() {
  MachineDef world;
  world.gravity = Eigen::Vector3d(0, 0, -9.80665);
  Machine machine(world);
  machine.addBody(pendulum("bullet arm", HingeIntegrator::BulletConstraint, 0.0));
  machine.addBody(pendulum("exact arm", HingeIntegrator::Exact, 2.0));
  BodyDef box;
  box.name = "spinner";
  box.mesh = test::makeBox(0.3, 0.1, 0.05);
  box.pose.position = Eigen::Vector3d(1, 1, 1);
  box.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  box.motion = MotionType::Dynamic;
  box.density = 2000.0;
  box.initialAngularVelocity = Eigen::Vector3d(0.5, 0, 3.0);  // not about a principal axis
  machine.addBody(box);
  BodyDef tool;
  tool.name = "crosshead";
  tool.mesh = test::makeBox(0.05, 0.05, 0.01);
  tool.pose.position = Eigen::Vector3d(0, 2, 0.3);
  tool.motion = MotionType::Kinematic;
  tool.kinematic.velocity = Eigen::Vector3d(0, 0, -0.01);
  machine.addBody(tool);
  return machine;
}

/// The wrenches of one step, from the state (as the coupling's wall reactions would be).
void applyLoads(Machine& machine) {
  for (BodyIndex b = 0; b < machine.bodyCount(); ++b) {
    const Eigen::Vector3d x = machine.centerOfMass(b);
    machine.applyForceTorque(b, Eigen::Vector3d(-3.0 * x.x(), 2.0 * std::sin(7.0 * machine.time()), 1.0),
                             Eigen::Vector3d(0.01, 0.2 * x.z(), -0.05));
  }
}

void advance(Machine& machine, int steps) {
  for (int k = 0; k < steps; ++k) {
    applyLoads(machine);
    machine.step(kDt);
  }
}

bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
}
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// The first reported figure in which `b` differs from `a` in a bit ("" when none).
std::string firstDifference(const Machine& a, const Machine& b) {
  if (a.stepCount() != b.stepCount() || !sameBits(a.time(), b.time())) return "time";
  for (BodyIndex i = 0; i < a.bodyCount(); ++i) {
    const std::string body = " of " + a.bodyName(i);
    const Pose pa = a.bodyPose(i), pb = b.bodyPose(i);
    if (!sameBits(pa.position, pb.position)) return "position" + body;
    if (std::memcmp(pa.orientation.coeffs().data(), pb.orientation.coeffs().data(), 4 * sizeof(double)) != 0)
      return "orientation" + body;
    if (!sameBits(a.linearVelocity(i), b.linearVelocity(i))) return "velocity" + body;
    if (!sameBits(a.angularVelocity(i), b.angularVelocity(i))) return "angular velocity" + body;
    if (!sameBits(a.lastAppliedForce(i), b.lastAppliedForce(i))) return "last force" + body;
    if (!sameBits(a.lastAppliedTorque(i), b.lastAppliedTorque(i))) return "last torque" + body;
    const double va[] = {a.hingeAngle(i), a.hingeAngularVelocity(i), a.driveWork(i), a.drivePower(i),
                         a.kineticEnergy(i)};
    const double vb[] = {b.hingeAngle(i), b.hingeAngularVelocity(i), b.driveWork(i), b.drivePower(i),
                         b.kineticEnergy(i)};
    for (std::size_t t = 0; t < std::size(va); ++t)
      if (!sameBits(va[t], vb[t])) return "hinge, drive or energy figure " + std::to_string(t) + body;
  }
  return "";
}

TEST(MachineCheckpoint, ResumedMachineIsBitIdenticalThroughTwoRestores) {
  Machine straight = buildMachine();
  Machine resumed = buildMachine();
  int done = 0;
  for (const int point : {700, 1500}) {
    advance(straight, point - done);
    advance(resumed, point - done);
    done = point;
    // Saved between the loads of the next step and the step itself: they travel along.
    applyLoads(straight);
    applyLoads(resumed);
    const std::vector<uint8_t> blob = resumed.saveState();
    Machine fresh = buildMachine();
    fresh.restoreState(blob);
    EXPECT_EQ(fresh.saveState(), blob) << "at step " << point;
    resumed = std::move(fresh);
    straight.step(kDt);
    resumed.step(kDt);
    ++done;
    EXPECT_EQ(firstDifference(straight, resumed), "") << "one step after the restore at step " << point;
  }
  advance(straight, 2500 - done);
  advance(resumed, 2500 - done);
  EXPECT_EQ(firstDifference(straight, resumed), "");
  // The case moves: both arms fell from 2 rad by more than 0.3 rad, the crosshead travelled.
  EXPECT_LT(straight.hingeAngle(0), 1.7);
  EXPECT_LT(straight.hingeAngle(1), 1.7);
  EXPECT_GT(straight.drivePosition(3).norm(), 2e-3);
}

TEST(MachineCheckpoint, RefusesBlobsThatDoNotFitAndLeavesTheMachineAsItWas) {
  Machine source = buildMachine();
  advance(source, 50);
  const std::vector<uint8_t> blob = source.saveState();
  Machine target = buildMachine();
  advance(target, 20);
  const std::vector<uint8_t> before = target.saveState();
  const auto refusal = [&](Machine& machine, const std::vector<uint8_t>& bytes) {
    const std::vector<uint8_t> was = machine.saveState();
    std::string message;
    try {
      machine.restoreState(bytes);
    } catch (const MachineError& e) {
      message = e.what();
    }
    EXPECT_EQ(machine.saveState(), was) << "a refused checkpoint changed the machine";
    return message;
  };
  // Fewer bodies; the same count but another body; a flipped bit; truncated; not one.
  MachineDef world;
  Machine smaller(world);
  smaller.addBody(pendulum("bullet arm", HingeIntegrator::BulletConstraint, 0.0));
  EXPECT_NE(refusal(smaller, blob).find("bodies: 4 in the checkpoint, 1 in this machine"), std::string::npos);
  Machine renamed(world);
  renamed.addBody(pendulum("bullet arm", HingeIntegrator::BulletConstraint, 0.0));
  renamed.addBody(pendulum("exact arm", HingeIntegrator::Exact, 2.0));
  renamed.addBody(pendulum("another arm", HingeIntegrator::Exact, 1.0));
  renamed.addBody(pendulum("fourth arm", HingeIntegrator::Exact, 3.0));
  EXPECT_NE(refusal(renamed, blob).find("body 2 is \"spinner\""), std::string::npos) << refusal(renamed, blob);
  std::vector<uint8_t> flipped = blob;
  flipped[flipped.size() / 2] ^= 0x01;
  EXPECT_NE(refusal(target, flipped).find("checksum"), std::string::npos);
  EXPECT_NE(refusal(target, std::vector<uint8_t>(blob.begin(), blob.begin() + 40)).find("checksum"), std::string::npos);
  EXPECT_NE(refusal(target, std::vector<uint8_t>(blob.begin(), blob.begin() + 5)).find("truncated"), std::string::npos);
  std::vector<uint8_t> notOne = blob;
  notOne[1] = 'x';
  EXPECT_NE(refusal(target, notOne).find("not a machine checkpoint"), std::string::npos);
  EXPECT_EQ(target.saveState(), before);
  target.restoreState(blob);
  EXPECT_EQ(firstDifference(source, target), "");
}

}  // namespace
}  // namespace machine
