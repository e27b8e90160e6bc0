// Simulation::saveState / restoreState: a coupled run saved between two advance() calls and
// restored into a fresh Simulation of the same definition advances on bit-identically to the
// run that went straight through (particles, bodies, measured and applied wrenches, energy
// ledger with its reference), through two restores, one of them during a contact. Cases: a
// flywheel arm on the exact hinge, sub-cycled (4 DEM steps per machine step), striking a
// particle on a static support; and a sphere striking a free plate that Bullet integrates.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "coupling/simulation.h"
#include "dem/world_checkpoint.h"
#include "tests/coupling/coupling_test_util.h"

namespace coupling {
namespace {

using dem::Vec3;

template <typename T>
bool sameBits(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}
bool sameBits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0; }
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool sameLedger(const EnergyLedger& a, const EnergyLedger& b) {
  const double va[] = {a.time, a.particleKineticTranslational, a.particleKineticRotational, a.particlePotential,
                       a.contactNormalStrain, a.contactTangentialStrain, a.dissipatedNormalDamping,
                       a.dissipatedTangentialDamping, a.dissipatedFriction, a.dissipatedRollingFriction,
                       a.workByWalls, a.bodyKinetic, a.bodyPotential, a.driveWork, a.total, a.referenceTotal,
                       a.residual, a.energyExchanged};
  const double vb[] = {b.time, b.particleKineticTranslational, b.particleKineticRotational, b.particlePotential,
                       b.contactNormalStrain, b.contactTangentialStrain, b.dissipatedNormalDamping,
                       b.dissipatedTangentialDamping, b.dissipatedFriction, b.dissipatedRollingFriction,
                       b.workByWalls, b.bodyKinetic, b.bodyPotential, b.driveWork, b.total, b.referenceTotal,
                       b.residual, b.energyExchanged};
  for (size_t k = 0; k < std::size(va); ++k)
    if (!sameBits(va[k], vb[k])) return false;
  if (a.bodies.size() != b.bodies.size()) return false;
  for (size_t k = 0; k < a.bodies.size(); ++k)
    if (!sameBits(a.bodies[k].workOnParticles, b.bodies[k].workOnParticles)) return false;
  return true;
}

/// The first figure in which `b` differs from `a` in a bit ("" when none).
std::string firstDifference(const Simulation& a, const Simulation& b) {
  if (!sameBits(a.time(), b.time()) || a.world().stepCount() != b.world().stepCount()) return "time";
  const dem::World &wa = a.world(), &wb = b.world();
  if (!sameBits(wa.positions(), wb.positions())) return "particle positions";
  if (!sameBits(wa.velocities(), wb.velocities())) return "particle velocities";
  if (!sameBits(wa.angularVelocities(), wb.angularVelocities())) return "particle angular velocities";
  if (!sameBits(wa.forces(), wb.forces())) return "particle forces";
  if (wa.wallContactCount() != wb.wallContactCount()) return "wall contacts";
  const machine::Machine &ma = a.machine(), &mb = b.machine();
  for (machine::BodyIndex i = 0; i < ma.bodyCount(); ++i) {
    if (!sameBits(ma.centerOfMass(i), mb.centerOfMass(i))) return "body position " + std::to_string(i);
    if (!sameBits(ma.linearVelocity(i), mb.linearVelocity(i))) return "body velocity " + std::to_string(i);
    if (!sameBits(ma.angularVelocity(i), mb.angularVelocity(i))) return "body angular velocity " + std::to_string(i);
    if (!sameBits(a.measuredWrench(i).force, b.measuredWrench(i).force) ||
        !sameBits(a.measuredWrench(i).torque, b.measuredWrench(i).torque))
      return "measured wrench " + std::to_string(i);
    if (!sameBits(a.appliedWrench(i).force, b.appliedWrench(i).force) ||
        !sameBits(a.appliedWrench(i).torque, b.appliedWrench(i).torque))
      return "applied wrench " + std::to_string(i);
  }
  if (!sameLedger(a.referenceLedger(), b.referenceLedger())) return "reference ledger";
  if (!sameLedger(a.energyLedger(), b.energyLedger())) return "energy ledger";
  if (a.profile().advanceCount != b.profile().advanceCount) return "advance count";
  return "";
}

/// Advances `def` `total` times straight through, and again with a save and a restore into a
/// fresh Simulation after each count of `restorePoints` (ascending); expects both equal to the
/// bit after each restore's next advance and at the end. Returns how many restores happened
/// while a particle touched a wall.
int expectResumedRunIdentical(const SimulationDef& def, int total, const std::vector<int>& restorePoints) {
  Simulation straight(def);
  auto resumed = std::make_unique<Simulation>(def);
  int done = 0, inContact = 0;
  for (const int point : restorePoints) {
    for (; done < point; ++done) {
      EXPECT_EQ(straight.advance(), dem::kStepOk) << straight.statusMessage();
      EXPECT_EQ(resumed->advance(), dem::kStepOk) << resumed->statusMessage();
    }
    if (resumed->world().wallContactCount() > 0) ++inContact;
    const std::vector<uint8_t> blob = resumed->saveState();
    auto fresh = std::make_unique<Simulation>(def);
    fresh->restoreState(blob);
    EXPECT_EQ(fresh->saveState(), blob) << "after advance " << point;
    resumed = std::move(fresh);
    EXPECT_EQ(firstDifference(straight, *resumed), "") << "right after the restore after advance " << point;
    straight.advance();
    resumed->advance();
    ++done;
    EXPECT_EQ(firstDifference(straight, *resumed), "") << "one advance after the restore after advance " << point;
  }
  for (; done < total; ++done) {
    straight.advance();
    resumed->advance();
  }
  EXPECT_EQ(firstDifference(straight, *resumed), "") << "at the end";
  EXPECT_GT(straight.world().energy().dissipatedNormalDamping, 0.0) << "the case has contacts";
  return inContact;
}

/// The flywheel rig of simulation_test.cpp: an arm on the exact hinge, its blade 1 mm behind a
/// steel-dense sphere on a static support, under gravity.
SimulationDef flywheelDef(int substeps) {
  const double radius = 0.01, depth = 0.2;
  const Vec3 g(0, 0, -test::kG);
  SimulationDef def;
  def.world = test::makeWorldDef(radius, 7850.0, 1e8, 2e-6, g);
  def.world.applyRollingTorqueToWalls = true;
  def.machine.gravity = g;
  def.demStepsPerMachineStep = substeps;
  dem::ParticleDef particle;
  particle.position = Vec3(radius, 0.0, -depth);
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
  arm.body.hinge.initialAngle = -0.005;
  arm.body.hinge.initialAngularVelocity = 2.0 / depth;
  arm.wallMaterial = 1;
  def.parts.push_back(arm);
  PartDef support;
  support.body.name = "support";
  support.body.mesh = test::makeBox(Vec3(-0.05, -0.03, -0.23), Vec3(0.15, 0.03, -depth - radius));
  support.body.motion = machine::MotionType::Static;
  support.wallMaterial = 1;
  def.parts.push_back(support);
  return def;
}

TEST(SimulationCheckpoint, SubCycledFlywheelStrikeResumedTwiceIsBitIdentical) {
  // H = 8 us; the blade meets the particle after about 0.5 ms (advance 62) and leaves it
  // about 1 ms later: the first restore is in the contact.
  const int inContact = expectResumedRunIdentical(flywheelDef(4), 500, {100, 300});
  EXPECT_GE(inContact, 1);
}

TEST(SimulationCheckpoint, SphereOnFreeBulletPlateResumedIsBitIdentical) {
  const double radius = 0.01;
  SimulationDef def;
  def.world = test::makeWorldDef(radius, 7850.0, 1e8, 2e-6, Vec3::Zero());
  def.machine.gravity = Vec3::Zero();
  dem::ParticleDef particle;
  particle.position = Vec3(0.015, 0.01, radius + 5e-4);
  particle.velocity = Vec3(0.3, 0.0, -2.0);
  particle.angularVelocity = Vec3(0.0, 0.0, 20.0);
  def.world.particles.push_back(particle);
  PartDef plate;
  plate.body.name = "plate";
  plate.body.mesh = test::makeBox(Vec3(-0.03, -0.03, -0.005), Vec3(0.03, 0.03, 0.0));
  plate.body.motion = machine::MotionType::Dynamic;
  plate.body.density = 5000.0;
  plate.wallMaterial = 1;
  def.parts.push_back(plate);
  // The contact starts after 0.25 ms (advance 125) and lasts about 0.4 ms.
  const int inContact = expectResumedRunIdentical(def, 700, {200, 400});
  EXPECT_GE(inContact, 1);
}

TEST(SimulationCheckpoint, RefusesBlobsThatDoNotFitAndLeavesTheSimulationAsItWas) {
  const SimulationDef def = flywheelDef(4);
  Simulation source(def);
  for (int k = 0; k < 80; ++k) source.advance();
  const std::vector<uint8_t> blob = source.saveState();
  Simulation target(def);
  for (int k = 0; k < 10; ++k) target.advance();
  const auto refusal = [](Simulation& sim, const std::vector<uint8_t>& bytes) {
    const std::vector<uint8_t> before = sim.saveState();
    std::string message;
    try {
      sim.restoreState(bytes);
    } catch (const std::exception& e) {
      message = e.what();
    }
    EXPECT_EQ(sim.saveState(), before) << "a refused checkpoint changed the simulation";
    return message;
  };
  SimulationDef otherSubsteps = def;
  otherSubsteps.demStepsPerMachineStep = 2;
  Simulation other(otherSubsteps);
  EXPECT_NE(refusal(other, blob).find("demStepsPerMachineStep = 4 in the checkpoint"), std::string::npos);
  // The DEM part fits, the machine's does not (a third body): the world is put back.
  SimulationDef morePart = def;
  PartDef counterweight;
  counterweight.body.name = "counterweight";
  counterweight.body.motion = machine::MotionType::Static;
  counterweight.coupled = false;
  morePart.parts.push_back(counterweight);
  Simulation larger(morePart);
  for (int k = 0; k < 5; ++k) larger.advance();
  EXPECT_NE(refusal(larger, blob).find("bodies: 2 in the checkpoint, 3 in this machine"), std::string::npos);
  std::vector<uint8_t> flipped = blob;
  flipped[flipped.size() - 20] ^= 0x04;
  EXPECT_NE(refusal(target, flipped).find("checksum"), std::string::npos);
  EXPECT_NE(refusal(target, std::vector<uint8_t>(blob.begin(), blob.begin() + 100)).find("checksum"),
            std::string::npos);
  EXPECT_NE(refusal(target, std::vector<uint8_t>(blob.begin(), blob.begin() + 10)).find("too short"),
            std::string::npos);
  target.restoreState(blob);
  EXPECT_EQ(firstDifference(source, target), "");
}

}  // namespace
}  // namespace coupling
