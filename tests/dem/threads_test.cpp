// Threads of the step (World::setThreadCount): every stage that runs on the threads (the
// integrator's loops and clump blocks, the pairs and their gather, the bond lanes, the wall
// chunks) must give the same bits for every thread count. Twin worlds on 1, 2 and 3 threads,
// compared bit for bit after every step of a case that exercises all of them: the study's
// bonded internode (two-sphere bark clumps, damped Timoshenko bonds, rolling friction) crushed
// between a mesh floor and a mesh press, so that contacts, wall contacts and breaks all occur;
// and a box of single spheres settling on a mesh floor (the straight-loop integrator and the
// single-sphere pair loop).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <span>
#include <vector>

#include "dem/dem.h"
#include "dem/specimen.h"
#include "dem/world_state.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

/// Bit-for-bit equality of two arrays of Eigen values (doubles compared as bits: -0.0 and 0.0,
/// or two NaNs, are told apart or alike as the bits say).
template <typename T>
bool sameBits(std::span<const T> a, std::span<const T> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Every particle state, every energy term, the bond breaks and the wall wrenches of `b` are
/// those of `a` to the bit; `what` names the first that is not ("" when all are).
std::string firstDifference(const World& a, const World& b) {
  if (!sameBits(a.positions(), b.positions())) return "positions";
  if (!sameBits(a.orientations(), b.orientations())) return "orientations";
  if (!sameBits(a.velocities(), b.velocities())) return "velocities";
  if (!sameBits(a.angularVelocities(), b.angularVelocities())) return "angular velocities";
  if (!sameBits(a.forces(), b.forces())) return "forces";
  if (!sameBits(a.torques(), b.torques())) return "torques";
  if (!sameBits(a.spherePositions(), b.spherePositions())) return "sphere positions";
  const EnergyTerms ea = a.energy(), eb = b.energy();
  const double termsA[] = {ea.contactNormalElastic, ea.contactTangentialElastic, ea.bondElastic,
                           ea.dissipatedNormalDamping, ea.dissipatedTangentialDamping, ea.dissipatedFriction,
                           ea.dissipatedRollingFriction, ea.dissipatedBondDamping, ea.lostBondBreakage,
                           ea.workByWalls};
  const double termsB[] = {eb.contactNormalElastic, eb.contactTangentialElastic, eb.bondElastic,
                           eb.dissipatedNormalDamping, eb.dissipatedTangentialDamping, eb.dissipatedFriction,
                           eb.dissipatedRollingFriction, eb.dissipatedBondDamping, eb.lostBondBreakage,
                           eb.workByWalls};
  for (size_t t = 0; t < std::size(termsA); ++t)
    if (!sameBits(termsA[t], termsB[t])) return "energy term " + std::to_string(t);
  if (!sameBits(ea.carriedOutOfDomain, eb.carriedOutOfDomain)) return "energy carried out of the domain";
  if (!sameBits(a.particleActive(), b.particleActive())) return "particles removed";
  if (a.intactBondCount() != b.intactBondCount()) return "intact bonds";
  const auto ha = a.bondBreakHistory(), hb = b.bondBreakHistory();
  for (size_t k = 0; k < std::min(ha.size(), hb.size()); ++k)
    if (ha[k].bondIndex != hb[k].bondIndex) return "break order";
  if (a.pairContactCount() != b.pairContactCount()) return "contact count";
  // The candidate pairs themselves, as built on the threads in chunks (dem/neighbor_grid.cpp).
  const WorldState &sa = a.stateUnchecked(), &sb = b.stateUnchecked();
  if (sa.pairStart != sb.pairStart || sa.pairOther != sb.pairOther) return "pair list";
  if (!sameBits<Vec3>(sa.pairShear, sb.pairShear)) return "pairs' tangential history";
  if (a.wallContactCount() != b.wallContactCount()) return "wall contact count";
  for (int w = 0; w < a.wallCount(); ++w) {
    const WallWrench &wa = a.wallWrench(WallId{w}), &wb = b.wallWrench(WallId{w});
    const double va[] = {wa.force.x(), wa.force.y(), wa.force.z(), wa.torque.x(), wa.torque.y(), wa.torque.z(), wa.power};
    const double vb[] = {wb.force.x(), wb.force.y(), wb.force.z(), wb.torque.x(), wb.torque.y(), wb.torque.z(), wb.power};
    for (size_t t = 0; t < std::size(va); ++t)
      if (!sameBits(va[t], vb[t])) return "wrench of wall " + std::to_string(w);
  }
  return "";
}

TEST(Threads, CrushedInternodeIsBitIdenticalOnOneTwoAndThreeThreads) {
  InternodeDef in;
  const InternodeModel model = buildInternode(in);
  WorldDef def = model.fragment;
  def.timeStep = 2.5e-6;
  // Floor and press: meshes of 8 x 8 cells under and over the stalk, steel-like.
  double zLow = 1e300, zHigh = -1e300;
  for (const ParticleDef& p : def.particles) {
    zLow = std::min(zLow, p.position.z());
    zHigh = std::max(zHigh, p.position.z());
  }
  const double r = in.sphereRadius;
  def.materials.push_back(MaterialDef{"steel", 7850.0, 7.9e10, 0.3});
  const int steel = static_cast<int>(def.materials.size()) - 1;
  for (int m = 0; m < steel; ++m) def.interactions.push_back(InteractionDef{m, steel, 0.5, 0.3, 0.01});
  // Both touch the stalk at the start (the outermost sphere centres are a radius away).
  WallDef floor = test::tiledSquare("floor", steel, 0.2, 8);
  floor.initialPose.position = Vec3(0.0, 0.0, zLow - 0.99 * r);
  WallDef press = test::tiledSquare("press", steel, 0.2, 8);
  press.initialPose.position = Vec3(0.0, 0.0, zHigh + 0.99 * r);
  press.initialPose.rotation = Quat(Eigen::AngleAxisd(M_PI, Vec3::UnitX()));  // facing down
  def.walls.push_back(floor);
  def.walls.push_back(press);

  std::vector<std::unique_ptr<World>> worlds;
  for (const int threads : {1, 2, 3}) {
    worlds.push_back(std::make_unique<World>(def));
    worlds.back()->setThreadCount(threads);
    worlds.back()->stateUnchecked().minimumParallelItems = 0;  // the threaded ways on this small world
    worlds.back()->stateUnchecked().pairListChunkRows = 37;     // ... the pair list built in chunks
    EXPECT_EQ(worlds.back()->threadCount(), threads);
  }
  const WallId pressId = worlds[0]->findWall("press");
  const double speed = 5.0;  // (unit: m/s) down: 2.5 mm over the run, breaks and contacts
  const int steps = 200;
  std::string difference;
  int differenceStep = -1;
  for (int k = 0; k < steps && difference.empty(); ++k) {
    for (auto& w : worlds) {
      Transform pose = press.initialPose;
      pose.position.z() -= speed * w->time();
      w->setWallState(pressId, pose, Vec3(0.0, 0.0, -speed), Vec3::Zero());
      ASSERT_EQ(w->step() & kStepNonFinite, 0u) << w->statusMessage();
    }
    for (size_t t = 1; t < worlds.size() && difference.empty(); ++t) {
      difference = firstDifference(*worlds[0], *worlds[t]);
      if (!difference.empty()) {
        difference += " (" + std::to_string(t + 1) + " threads)";
        differenceStep = k;
      }
    }
  }
  const World& w = *worlds[0];
  std::printf("crushed internode: %d particles, %d spheres, %d bonds (%d broken), %d contacts, %d wall contacts\n",
              w.particleCount(), w.sphereCount(), w.bondCount(), w.bondCount() - w.intactBondCount(),
              w.pairContactCount(), w.wallContactCount());
  EXPECT_EQ(difference, "") << "first difference at step " << differenceStep;
  // The case exercises every stage that runs on the threads.
  EXPECT_GT(w.bondCount() - w.intactBondCount(), 0);
  EXPECT_GT(w.pairContactCount(), 0);
  EXPECT_GT(w.wallContactCount(), 0);
}

TEST(Threads, SettlingSpheresAreBitIdenticalOnOneTwoAndThreeThreads) {
  WorldDef def = test::singleMaterialDef(2650.0, 1e7, 0.25, 0.5, 0.5, 0.02);
  const int wall = test::addRigidWallMaterial(def, 0.5, 0.5, 0.02);
  const double r = 1e-3;
  test::addSphereTemplate(def, r);
  // 10 x 10 x 8 spheres on a jittered lattice, falling onto a tiled floor.
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i) {
        const double jitter = 0.05 * r * static_cast<double>((i * 7 + j * 13 + k * 17) % 11 - 5);
        def.particles.push_back(ParticleDef{0, Vec3(2.1 * r * i + jitter, 2.1 * r * j, r + 2.05 * r * k + jitter),
                                            Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
      }
  WallDef floor = test::tiledSquare("floor", wall, 0.1, 8);
  floor.initialPose.position = Vec3(0.01, 0.01, -0.01 * r);
  def.walls.push_back(floor);
  def.timeStep = 2e-6;
  std::vector<std::unique_ptr<World>> worlds;
  for (const int threads : {1, 2, 3}) {
    worlds.push_back(std::make_unique<World>(def));
    worlds.back()->setThreadCount(threads);
    worlds.back()->stateUnchecked().minimumParallelItems = 0;
    worlds.back()->stateUnchecked().pairListChunkRows = 37;
  }
  std::string difference;
  int differenceStep = -1, mostContacts = 0, mostWallContacts = 0;
  for (int k = 0; k < 300 && difference.empty(); ++k) {
    for (auto& w : worlds) ASSERT_EQ(w->step() & kStepNonFinite, 0u) << w->statusMessage();
    for (size_t t = 1; t < worlds.size() && difference.empty(); ++t) {
      difference = firstDifference(*worlds[0], *worlds[t]);
      if (!difference.empty()) differenceStep = k;
    }
    mostContacts = std::max(mostContacts, worlds[0]->pairContactCount());
    mostWallContacts = std::max(mostWallContacts, worlds[0]->wallContactCount());
  }
  EXPECT_EQ(difference, "") << "first difference at step " << differenceStep;
  // The jittered lattice starts with overlaps (contacts in every chunk of the pair stage),
  // and the bottom layer touches the floor.
  EXPECT_GT(mostContacts, 500);
  EXPECT_GT(mostWallContacts, 20);
}

TEST(Threads, SpheresLeavingTheDomainAreBitIdenticalOnOneTwoAndThreeThreads) {
  // A jittered lattice (288 spheres) that starts with overlaps, each sphere thrown at up to 2 m/s, in a box
  // 0.2 r beyond the outermost centres: over the run many leave it (removed in the step's
  // chunked check) while the rest collide.
  const WorldDef def = test::spheresThrownOutOfATightDomain(6, 8, 6, true);
  std::vector<std::unique_ptr<World>> worlds;
  for (const int threads : {1, 2, 3}) {
    worlds.push_back(std::make_unique<World>(def));
    worlds.back()->setThreadCount(threads);
    worlds.back()->stateUnchecked().minimumParallelItems = 0;
    worlds.back()->stateUnchecked().pairListChunkRows = 37;
  }
  std::string difference;
  int differenceStep = -1, mostContacts = 0;
  for (int k = 0; k < 200 && difference.empty(); ++k) {
    for (auto& w : worlds) ASSERT_EQ(w->step() & kStepNonFinite, 0u) << w->statusMessage();
    for (size_t t = 1; t < worlds.size() && difference.empty(); ++t) {
      difference = firstDifference(*worlds[0], *worlds[t]);
      if (difference.empty() && worlds[0]->particleRemovalHistory().size() != worlds[t]->particleRemovalHistory().size())
        difference = "removal history";
      if (!difference.empty()) differenceStep = k;
    }
    mostContacts = std::max(mostContacts, worlds[0]->pairContactCount());
  }
  EXPECT_EQ(difference, "") << "first difference at step " << differenceStep;
  std::printf("spheres leaving the domain: %d of %d removed, %.6g J carried out\n", worlds[0]->removedParticleCount(),
              worlds[0]->particleCount(), worlds[0]->energy().carriedOutOfDomain);
  EXPECT_GT(worlds[0]->removedParticleCount(), 20);
  EXPECT_LT(worlds[0]->removedParticleCount(), 250);
  EXPECT_GT(mostContacts, 100);
}

}  // namespace
}  // namespace dem
