// dem::World checkpoint (dem/world_checkpoint.h): a World stepped N steps, saved, and restored
// into a fresh World of the same definition steps on bit-identically to one that ran straight
// through, on one and two threads, through several save/restore cycles; the case is the
// bonded internode (two-sphere bark clumps, Timoshenko bonds, rolling friction) crushed
// between two mesh walls, with bonds breaking after the restore points, and a box of single
// spheres settling on a mesh floor. A checkpoint that does not fit the World is refused and
// leaves it as it was.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dem/dem.h"
#include "dem/specimen.h"
#include "dem/world_checkpoint.h"
#include "dem/world_state.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

template <typename T>
bool sameBits(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// The first of the World's reported figures in which `b` differs from `a` in a bit ("" when
/// none): particle and sphere states, forces, energy terms, counters, bond breaks and loads,
/// wall wrenches and work.
std::string firstDifference(const World& a, const World& b) {
  if (a.stepCount() != b.stepCount()) return "step count";
  if (!sameBits(a.time(), b.time())) return "time";
  if (!sameBits(a.positions(), b.positions())) return "positions";
  if (!sameBits(a.orientations(), b.orientations())) return "orientations";
  if (!sameBits(a.velocities(), b.velocities())) return "velocities";
  if (!sameBits(a.angularVelocities(), b.angularVelocities())) return "angular velocities";
  for (int i = 0; i < a.particleCount(); ++i) {
    const Vec3 la = a.particleAngularMomentum(i), lb = b.particleAngularMomentum(i);
    if (std::memcmp(la.data(), lb.data(), sizeof(double) * 3) != 0) return "angular momentum";
  }
  if (!sameBits(a.forces(), b.forces())) return "forces";
  if (!sameBits(a.torques(), b.torques())) return "torques";
  if (!sameBits(a.spherePositions(), b.spherePositions())) return "sphere positions";
  const EnergyTerms ea = a.energy(), eb = b.energy();
  const double termsA[] = {ea.kineticTranslational, ea.kineticRotational, ea.potentialGravity,
                           ea.contactNormalElastic, ea.contactTangentialElastic, ea.bondElastic,
                           ea.dissipatedNormalDamping, ea.dissipatedTangentialDamping, ea.dissipatedFriction,
                           ea.dissipatedRollingFriction, ea.dissipatedBondDamping, ea.lostBondBreakage,
                           ea.workByWalls};
  const double termsB[] = {eb.kineticTranslational, eb.kineticRotational, eb.potentialGravity,
                           eb.contactNormalElastic, eb.contactTangentialElastic, eb.bondElastic,
                           eb.dissipatedNormalDamping, eb.dissipatedTangentialDamping, eb.dissipatedFriction,
                           eb.dissipatedRollingFriction, eb.dissipatedBondDamping, eb.lostBondBreakage,
                           eb.workByWalls};
  for (size_t t = 0; t < std::size(termsA); ++t)
    if (!sameBits(termsA[t], termsB[t])) return "energy term " + std::to_string(t);
  if (a.intactBondCount() != b.intactBondCount()) return "intact bonds";
  const auto ha = a.bondBreakHistory(), hb = b.bondBreakHistory();
  if (ha.size() != hb.size()) return "break count";
  for (size_t k = 0; k < ha.size(); ++k)
    if (ha[k].bondIndex != hb[k].bondIndex || !sameBits(ha[k].time, hb[k].time) ||
        !sameBits(ha[k].strainEnergy, hb[k].strainEnergy))
      return "break " + std::to_string(k);
  const auto la = a.bondLoads(), lb = b.bondLoads();
  if (la.size() != lb.size()) return "bond load count";
  for (size_t k = 0; k < la.size(); ++k) {
    const double va[] = {la[k].forceOnB.x(), la[k].forceOnB.y(), la[k].forceOnB.z(), la[k].torqueOnA.x(),
                         la[k].torqueOnB.z(), la[k].axialForce, la[k].shearForce, la[k].bendingMoment,
                         la[k].strainEnergy};
    const double vb[] = {lb[k].forceOnB.x(), lb[k].forceOnB.y(), lb[k].forceOnB.z(), lb[k].torqueOnA.x(),
                         lb[k].torqueOnB.z(), lb[k].axialForce, lb[k].shearForce, lb[k].bendingMoment,
                         lb[k].strainEnergy};
    for (size_t t = 0; t < std::size(va); ++t)
      if (!sameBits(va[t], vb[t])) return "loads of bond " + std::to_string(k);
  }
  if (a.pairContactCount() != b.pairContactCount()) return "contact count";
  if (a.wallContactCount() != b.wallContactCount()) return "wall contact count";
  if (a.profile().rebuildCount != b.profile().rebuildCount) return "neighbour list rebuilds";
  for (int w = 0; w < a.wallCount(); ++w) {
    const WallWrench &wa = a.wallWrench(WallId{w}), &wb = b.wallWrench(WallId{w});
    const double va[] = {wa.force.x(), wa.force.y(), wa.force.z(), wa.torque.x(), wa.torque.y(),
                         wa.torque.z(), wa.power, a.wallWork(WallId{w})};
    const double vb[] = {wb.force.x(), wb.force.y(), wb.force.z(), wb.torque.x(), wb.torque.y(),
                         wb.torque.z(), wb.power, b.wallWork(WallId{w})};
    for (size_t t = 0; t < std::size(va); ++t)
      if (!sameBits(va[t], vb[t])) return "wrench or work of wall " + std::to_string(w);
  }
  return "";
}

/// The study's internode between a mesh floor and a mesh press, both touching it at the start;
/// its bonds of law `law`.
WorldDef crushedInternodeDef(BondLaw law = BondLaw::TimoshenkoBeam) {
  InternodeDef in;
  const InternodeModel model = buildInternode(in);
  WorldDef def = model.fragment;
  for (BondTypeDef& t : def.bondTypes) t.law = law;
  def.timeStep = 2.5e-6;
  double zLow = 1e300, zHigh = -1e300;
  for (const ParticleDef& p : def.particles) {
    zLow = std::min(zLow, p.position.z());
    zHigh = std::max(zHigh, p.position.z());
  }
  const double r = in.sphereRadius;
  def.materials.push_back(MaterialDef{"steel", 7850.0, 7.9e10, 0.3});
  const int steel = static_cast<int>(def.materials.size()) - 1;
  for (int m = 0; m < steel; ++m) def.interactions.push_back(InteractionDef{m, steel, 0.5, 0.3, 0.01});
  WallDef floor = test::tiledSquare("floor", steel, 0.2, 8);
  floor.initialPose.position = Vec3(0.0, 0.0, zLow - 0.99 * r);
  WallDef press = test::tiledSquare("press", steel, 0.2, 8);
  press.initialPose.position = Vec3(0.0, 0.0, zHigh + 0.99 * r);
  press.initialPose.rotation = Quat(Eigen::AngleAxisd(M_PI, Vec3::UnitX()));  // facing down
  def.walls.push_back(floor);
  def.walls.push_back(press);
  return def;
}

constexpr double kPressSpeed = 5.0;  // (unit: m/s) down: 2.5 mm over 200 steps, contacts and breaks

std::unique_ptr<World> makeWorld(const WorldDef& def, int threads) {
  auto w = std::make_unique<World>(def);
  w->setThreadCount(threads);
  w->stateUnchecked().minimumParallelItems = 0;  // the threaded ways on this small world
  return w;
}

/// Steps `world` `steps` times, the press (if any) driven down from its initial pose by the
/// World's own clock, as a caller that resumes would drive it.
void advance(World& world, const WorldDef& def, int steps) {
  const WallId press = world.findWall("press");
  for (int k = 0; k < steps; ++k) {
    if (press.isValid()) {
      Transform pose = def.walls[static_cast<size_t>(press.index)].initialPose;
      pose.position.z() -= kPressSpeed * world.time();
      world.setWallState(press, pose, Vec3(0.0, 0.0, -kPressSpeed), Vec3::Zero());
    }
    ASSERT_EQ(world.step() & kStepNonFinite, 0u) << world.statusMessage();
  }
}

/// Runs `def` straight through `total` steps on one thread, and again on `threads` threads
/// with a save and a restore into a fresh World at each step of `restorePoints` (ascending);
/// expects the two bit-identical at the end and after every restore's first step.
void expectResumedRunIdentical(const WorldDef& def, int total, const std::vector<int>& restorePoints, int threads) {
  auto straight = makeWorld(def, 1);
  auto resumed = makeWorld(def, threads);
  int done = 0;
  for (const int point : restorePoints) {
    advance(*resumed, def, point - done);
    advance(*straight, def, point - done);
    done = point;
    const std::vector<uint8_t> blob = saveWorldState(*resumed);
    auto fresh = makeWorld(def, threads);
    restoreWorldState(*fresh, blob);
    // The restored World holds what was saved: saving it again gives the same bytes.
    EXPECT_EQ(saveWorldState(*fresh), blob) << "at step " << point;
    resumed = std::move(fresh);
    EXPECT_EQ(firstDifference(*straight, *resumed), "") << "right after the restore at step " << point;
    advance(*resumed, def, 1);
    advance(*straight, def, 1);
    ++done;
    EXPECT_EQ(firstDifference(*straight, *resumed), "") << "one step after the restore at step " << point;
  }
  advance(*resumed, def, total - done);
  advance(*straight, def, total - done);
  EXPECT_EQ(firstDifference(*straight, *resumed), "") << "at the end, " << threads << " threads";
}

/// The crushed internode has contacts, wall contacts and bond breaks after each restore point
/// (the breaks the restored bond states must carry), and clumps.
void expectInternodeCaseExercised(const WorldDef& def, int total, const std::vector<int>& restorePoints) {
  auto probe = makeWorld(def, 1);
  advance(*probe, def, restorePoints.front());
  const size_t brokenAtFirstPoint = probe->bondBreakHistory().size();
  advance(*probe, def, restorePoints.back() - restorePoints.front());
  const size_t brokenAtLastPoint = probe->bondBreakHistory().size();
  advance(*probe, def, total - restorePoints.back());
  EXPECT_GT(brokenAtLastPoint, brokenAtFirstPoint);
  EXPECT_GT(probe->bondBreakHistory().size(), brokenAtLastPoint);
  EXPECT_GT(probe->pairContactCount(), 0);
  EXPECT_GT(probe->wallContactCount(), 0);
  bool clumps = false;
  for (int i = 1; i < probe->sphereCount(); ++i)
    clumps = clumps || probe->sphereOwners()[static_cast<size_t>(i)] == probe->sphereOwners()[static_cast<size_t>(i - 1)];
  EXPECT_TRUE(clumps) << "the internode's bark particles are clumps";
}

TEST(WorldCheckpoint, CrushedInternodeResumedTwiceIsBitIdenticalOnOneAndTwoThreads) {
  const WorldDef def = crushedInternodeDef();
  const int total = 200;
  const std::vector<int> restorePoints = {60, 130};
  expectInternodeCaseExercised(def, total, restorePoints);
  for (const int threads : {1, 2}) expectResumedRunIdentical(def, total, restorePoints, threads);
}

TEST(WorldCheckpoint, ParallelBondHistoryTravelsWithTheCheckpoint) {
  // The parallel bond accumulates its shear force and moments step by step (two copies,
  // BondTable::historyOffset says which is current): a restore must carry both.
  const WorldDef def = crushedInternodeDef(BondLaw::ParallelBond);
  const int total = 200;
  const std::vector<int> restorePoints = {61, 130};
  expectInternodeCaseExercised(def, total, restorePoints);
  // One thread: the threads' part is the Timoshenko case's (above); this one is about the history.
  expectResumedRunIdentical(def, total, restorePoints, 1);
}

TEST(WorldCheckpoint, CompactedBondLanesTravelWithTheCheckpoint) {
  // compactBondLanes takes broken bonds' lanes out of the blocks: a restore must carry the
  // shrunk blocks, the bonds' lanes and the broken lanes not yet taken out, and go on to the
  // same bits (the crushed internode: the lanes are compacted before the first restore point,
  // and broken lanes wait at the second).
  const WorldDef def = crushedInternodeDef();
  const int total = 200;
  const std::vector<int> restorePoints = {100, 150};
  auto probe = makeWorld(def, 1);
  const size_t blocksAtStart = probe->stateUnchecked().bonds.blocks.size();
  advance(*probe, def, restorePoints[0]);
  int gone = 0;
  for (const int lane : probe->stateUnchecked().bonds.slotOfBond) gone += lane < 0 ? 1 : 0;
  EXPECT_GT(gone, 0) << "compacted before the first restore";
  EXPECT_LT(probe->stateUnchecked().bonds.blocks.size(), blocksAtStart);
  advance(*probe, def, restorePoints[1] - restorePoints[0]);
  EXPECT_GT(probe->stateUnchecked().bonds.inactiveLanes, 0) << "broken lanes waiting at the second";
  expectResumedRunIdentical(def, total, restorePoints, 1);
}

TEST(WorldCheckpoint, SettlingSpheresResumedAreBitIdentical) {
  WorldDef def = test::singleMaterialDef(2650.0, 1e7, 0.25, 0.5, 0.5, 0.02);
  const int wall = test::addRigidWallMaterial(def, 0.5, 0.5, 0.02);
  const double r = 1e-3;
  test::addSphereTemplate(def, r);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) {
        const double jitter = 0.05 * r * static_cast<double>((i * 7 + j * 13 + k * 17) % 11 - 5);
        def.particles.push_back(ParticleDef{0, Vec3(2.1 * r * i + jitter, 2.1 * r * j, r + 2.05 * r * k + jitter),
                                            Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
      }
  WallDef floor = test::tiledSquare("floor", wall, 0.1, 8);
  floor.initialPose.position = Vec3(0.01, 0.01, -0.01 * r);
  def.walls.push_back(floor);
  def.timeStep = 2e-6;
  for (const int threads : {1, 2}) expectResumedRunIdentical(def, 300, {150}, threads);
}

TEST(WorldCheckpoint, ParticlesLeavingTheDomainAcrossTheRestoreAreBitIdentical) {
  // Spheres thrown out of a tight domain box (as in threads_test.cpp): some leave before the
  // restore point, some after; the active flags, the removal history and the carried-out energy
  // travel with the checkpoint.
  const WorldDef def = test::spheresThrownOutOfATightDomain(6, 6, 4, false);
  const int total = 200, restorePoint = 80;
  auto probe = makeWorld(def, 1);
  advance(*probe, def, restorePoint);
  const int removedAtRestore = probe->removedParticleCount();
  advance(*probe, def, total - restorePoint);
  EXPECT_GT(removedAtRestore, 0) << "some leave before the restore";
  EXPECT_GT(probe->removedParticleCount(), removedAtRestore) << "and some after it";
  for (const int threads : {1, 2}) {
    auto straight = makeWorld(def, 1);
    auto resumed = makeWorld(def, threads);
    advance(*straight, def, restorePoint);
    advance(*resumed, def, restorePoint);
    auto fresh = makeWorld(def, threads);
    restoreWorldState(*fresh, saveWorldState(*resumed));
    advance(*straight, def, total - restorePoint);
    advance(*fresh, def, total - restorePoint);
    EXPECT_EQ(firstDifference(*straight, *fresh), "") << threads << " threads";
    EXPECT_EQ(fresh->removedParticleCount(), straight->removedParticleCount());
    EXPECT_EQ(fresh->particleRemovalHistory().size(), straight->particleRemovalHistory().size());
    EXPECT_TRUE(sameBits(fresh->energy().carriedOutOfDomain, straight->energy().carriedOutOfDomain));
  }
}

TEST(WorldCheckpoint, ExternalLoadsAndWallStateTravelWithTheCheckpoint) {
  // A load set before the save acts after the restore without being set again.
  const WorldDef def = crushedInternodeDef();
  auto straight = makeWorld(def, 1);
  auto saved = makeWorld(def, 1);
  for (World* w : {straight.get(), saved.get()}) w->setParticleLoad(0, Vec3(0.0, 0.0, 0.5), Vec3(0.0, 1e-4, 0.0));
  advance(*straight, def, 20);
  advance(*saved, def, 20);
  auto fresh = makeWorld(def, 1);
  restoreWorldState(*fresh, saveWorldState(*saved));
  // Both step on without setting the press: its pose and velocity come from the checkpoint.
  for (World* w : {straight.get(), fresh.get()})
    for (int k = 0; k < 20; ++k) ASSERT_EQ(w->step() & kStepNonFinite, 0u);
  EXPECT_EQ(firstDifference(*straight, *fresh), "");
  EXPECT_TRUE(sameBits(straight->wallPose(straight->findWall("press")).position.z(),
                       fresh->wallPose(fresh->findWall("press")).position.z()));
}

/// restoreWorldState's refusal of `blob`: the message, and that the World was left as it was.
std::string refusal(World& world, std::span<const uint8_t> blob) {
  const std::vector<uint8_t> before = saveWorldState(world);
  std::string message;
  try {
    restoreWorldState(world, blob);
  } catch (const CheckpointError& e) {
    message = e.what();
  }
  EXPECT_EQ(saveWorldState(world), before) << "a refused checkpoint changed the world";
  return message;
}

TEST(WorldCheckpoint, RefusesCheckpointsThatDoNotFitAndLeavesTheWorldAsItWas) {
  const WorldDef def = crushedInternodeDef();
  auto source = makeWorld(def, 1);
  advance(*source, def, 10);
  const std::vector<uint8_t> blob = saveWorldState(*source);
  auto target = makeWorld(def, 1);
  advance(*target, def, 3);

  // Another world: one particle fewer (and its bonds).
  WorldDef smaller = test::singleMaterialDef(2650.0, 1e7, 0.25, 0.5, 0.5);
  test::addSphereTemplate(smaller, 1e-3);
  smaller.particles.push_back(ParticleDef{0, Vec3::Zero(), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  smaller.timeStep = 1e-6;
  World other(smaller);
  const std::string otherMessage = refusal(other, blob);
  EXPECT_NE(otherMessage.find("another world: particles"), std::string::npos) << otherMessage;

  // Another time step, same counts.
  WorldDef otherStep = def;
  otherStep.timeStep = 2e-6;
  World stepWorld(otherStep);
  EXPECT_NE(refusal(stepWorld, blob).find("time step"), std::string::npos);

  // A flipped bit in the state, a truncated blob, and a blob that is not a checkpoint.
  std::vector<uint8_t> flipped = blob;
  flipped[flipped.size() / 2] ^= 0x10;
  EXPECT_NE(refusal(*target, flipped).find("checksum"), std::string::npos);
  const std::vector<uint8_t> truncated(blob.begin(), blob.begin() + static_cast<std::ptrdiff_t>(blob.size() / 3));
  EXPECT_NE(refusal(*target, truncated).find("checksum"), std::string::npos);
  const std::vector<uint8_t> tiny(blob.begin(), blob.begin() + 6);
  EXPECT_NE(refusal(*target, tiny).find("too short"), std::string::npos);
  std::vector<uint8_t> notOne = blob;
  notOne[0] = 'X';
  EXPECT_NE(refusal(*target, notOne).find("not a dem world checkpoint"), std::string::npos);
  std::vector<uint8_t> newerVersion = blob;
  newerVersion[8] ^= 0x7;  // the format version follows the 8-byte magic
  EXPECT_NE(refusal(*target, newerVersion).find("format version"), std::string::npos);

  // And the intact blob is taken.
  restoreWorldState(*target, blob);
  EXPECT_EQ(firstDifference(*source, *target), "");
}

}  // namespace
}  // namespace dem
