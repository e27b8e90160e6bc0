// Tests of the broadphase (dem/neighbor_grid.cpp): the lists with per-sphere margins and the
// grid bounded by the bulk's extent give the same states as lists rebuilt every step, a fast
// sphere does not expire everyone's lists every few steps, and a stray neither stretches the
// grid nor loses its contacts in the boundary cells it is clamped into.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/world_state.h"
#include "test_worlds.h"

namespace dem {
namespace {

using test::addRigidWallMaterial;
using test::addSphereTemplate;
using test::planeWall;
using test::singleMaterialDef;
using test::tiledSquare;

/// n x n x n spheres of radius r at rest, centres `spacing` apart, the lowest corner at `corner`.
void addLattice(WorldDef& def, int templateIndex, int n, double spacing, const Vec3& corner) {
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        def.particles.push_back(ParticleDef{templateIndex, corner + spacing * Vec3(x, y, z), Quat::Identity(),
                                            Vec3::Zero(), Vec3::Zero()});
}

/// A pile of spheres and two-sphere clumps falling onto a meshed floor under a descending lid
/// (a plane that moves, for the wall part of the criterion), a sphere shot along the floor (50 µm
/// above it) into the pile at 5 m/s, and a stray 20 m below falling at 50 m/s.
WorldDef pileWithFastSphereAndStray() {
  WorldDef def = singleMaterialDef(2650.0, 1e7, 0.25, 0.5, 0.4, 0.05);
  const int wall = addRigidWallMaterial(def, 0.5, 0.4, 0.05);
  const int sphere = addSphereTemplate(def, 0.002);
  def.templates.push_back(TemplateDef{"clump", {SphereDef{Vec3(-0.0015, 0, 0), 0.002}, SphereDef{Vec3(0.0015, 0, 0), 0.002}}, 0});
  const int clump = static_cast<int>(def.templates.size()) - 1;
  int k = 0;
  for (int z = 0; z < 4; ++z) {
    for (int y = 0; y < 5; ++y) {
      for (int x = 0; x < 5; ++x, ++k) {
        const Vec3 p(0.0075 * (x - 2), 0.0075 * (y - 2), 0.0025 + 0.0055 * z);
        // Small deterministic velocities, so that the pile is not a lattice when it lands.
        const Vec3 v(0.02 * ((k * 7) % 5 - 2), 0.02 * ((k * 3) % 5 - 2), -0.05 * (k % 3));
        def.particles.push_back(ParticleDef{k % 3 == 0 ? clump : sphere, p, Quat::Identity(), v, Vec3(0, 0, 3.0 * (k % 4))});
      }
    }
  }
  def.particles.push_back(ParticleDef{sphere, Vec3(-0.04, 0.001, 0.00205), Quat::Identity(), Vec3(5.0, 0, 0), Vec3::Zero()});
  def.particles.push_back(ParticleDef{sphere, Vec3(0.0, 0.0, -20.0), Quat::Identity(), Vec3(0, 0, -50.0), Vec3::Zero()});
  def.walls.push_back(tiledSquare("floor", wall, 0.12, 4));
  def.walls.push_back(planeWall("lid", wall, Vec3(0, 0, 0.0225), Vec3(0, 0, -1)));
  def.timeStep = 2e-6;
  def.skin = 2e-4;
  return def;
}

void moveLid(World& world, double speed) {
  const WallId lid = world.findWall("lid");
  Transform pose;
  pose.position = Vec3(0, 0, -speed * (world.time() + world.timeStep()));
  world.setWallState(lid, pose, Vec3(0, 0, -speed), Vec3::Zero());
}

/// The lists just built hold every sphere pair within r_i + r_j + h_i + h_j (not of one particle,
/// not bonded) and every (sphere, triangle or plane) within r_i + 2 h_i: checked by brute force.
void expectListsComplete(const WorldState& s, int step) {
  const int n = static_cast<int>(s.spherePos.size());
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      if (s.owner[i] == s.owner[j]) continue;
      const double reach = s.radius[i] + s.radius[j] + s.sphereMargin[i] + s.sphereMargin[j];
      if ((s.spherePos[j] - s.spherePos[i]).squaredNorm() >= reach * reach) continue;
      const auto begin = s.pairOther.begin() + s.pairStart[i], end = s.pairOther.begin() + s.pairStart[i + 1];
      EXPECT_TRUE(std::binary_search(begin, end, j)) << "pair " << i << " " << j << " missing at step " << step;
    }
    for (int w = 0; w < static_cast<int>(s.walls.size()); ++w) {
      const WallState& wall = s.walls[w];
      const int triangles = wall.isPlane ? 1 : static_cast<int>(wall.triangles.size());
      for (int t = 0; t < triangles; ++t) {
        const int tri = wall.isPlane ? -1 : t;
        const double reach = s.radius[i] + 2.0 * s.sphereMargin[i];
        Vec3 closest;
        if (wallFeatureDistanceSquared(wall, tri, s.spherePos[i], &closest) >= reach * reach) continue;
        bool listed = false;
        for (int k = s.wallCandStart[i]; k < s.wallCandStart[i + 1]; ++k)
          listed = listed || (s.wallCandWall[k] == w && s.wallCandTri[k] == tri);
        EXPECT_TRUE(listed) << "sphere " << i << " wall " << w << " triangle " << tri << " missing at step " << step;
      }
    }
  }
}

TEST(NeighborGrid, StrayAndFastSphereGiveTheStatesOfListsRebuiltEveryStep) {
  const WorldDef def = pileWithFastSphereAndStray();
  World lists(def), everyStep(def);
  const int fast = lists.particleCount() - 2;
  bool sawWideSphere = false, sawLidContact = false;
  int rebuildsSeen = 0;
  constexpr int kSteps = 4000;
  for (int step = 1; step <= kSteps; ++step) {
    moveLid(lists, 0.5);
    moveLid(everyStep, 0.5);
    everyStep.stateUnchecked().needRebuild = true;
    ASSERT_EQ(lists.step(), kStepOk) << lists.statusMessage();
    ASSERT_EQ(everyStep.step(), kStepOk) << everyStep.statusMessage();
    const int rebuilds = lists.profile().rebuildCount;
    if (rebuilds != rebuildsSeen) {
      rebuildsSeen = rebuilds;
      expectListsComplete(lists.stateUnchecked(), step);
    }
    const auto& wide = lists.stateUnchecked().sphereWide;
    sawWideSphere = sawWideSphere || std::any_of(wide.begin(), wide.end(), [](uint8_t w) { return w != 0; });
    sawLidContact = sawLidContact || lists.wallWrench(lists.findWall("lid")).contactCount > 0;
    if (step % 100 != 0 && step != kSteps) continue;
    for (int p = 0; p < lists.particleCount(); ++p) {
      // Bit for bit: the candidate sets differ, the contacts and their order do not.
      ASSERT_EQ(lists.positions()[p], everyStep.positions()[p]) << "particle " << p << " step " << step;
      ASSERT_EQ(lists.velocities()[p], everyStep.velocities()[p]) << "particle " << p << " step " << step;
      ASSERT_EQ(lists.angularVelocities()[p], everyStep.angularVelocities()[p]) << "particle " << p << " step " << step;
      ASSERT_EQ(lists.orientations()[p].coeffs(), everyStep.orientations()[p].coeffs()) << "particle " << p;
    }
  }
  EXPECT_TRUE(sawWideSphere);
  EXPECT_EQ(everyStep.profile().rebuildCount, kSteps);
  EXPECT_LT(lists.profile().rebuildCount, kSteps / 4);
  // The fast sphere did run into the pile (else the test would show little), and the lid
  // reached it.
  EXPECT_LT(lists.velocities()[fast].x(), 4.0);
  EXPECT_TRUE(sawLidContact);
}

/// Every (sphere, triangle or plane) within r_i + 2 h_i is a wall candidate: checked by brute
/// force, right after the wall candidates were built (with the whole lists or alone).
void expectWallListComplete(const WorldState& s, int step) {
  const int n = static_cast<int>(s.spherePos.size());
  for (int i = 0; i < n; ++i) {
    for (int w = 0; w < static_cast<int>(s.walls.size()); ++w) {
      const WallState& wall = s.walls[w];
      const int triangles = wall.isPlane ? 1 : static_cast<int>(wall.triangles.size());
      for (int t = 0; t < triangles; ++t) {
        const int tri = wall.isPlane ? -1 : t;
        const double reach = s.radius[i] + 2.0 * s.sphereMargin[i];
        Vec3 closest;
        if (wallFeatureDistanceSquared(wall, tri, s.spherePos[i], &closest) >= reach * reach) continue;
        bool listed = false;
        for (int k = s.wallCandStart[i]; k < s.wallCandStart[i + 1]; ++k)
          listed = listed || (s.wallCandWall[k] == w && s.wallCandTri[k] == tri);
        EXPECT_TRUE(listed) << "sphere " << i << " wall " << w << " triangle " << tri << " missing at step " << step;
      }
    }
  }
}

/// A lattice of spheres and two-sphere clumps at rest on a meshed floor, and a meshed ram that
/// comes down on it at 2 m/s (and 0.5 m/s sideways) while it turns about z at 10 rad/s: its
/// motion alone uses up the resting spheres' wall margins every 2 h0 / (v dt): its corners
/// move by 2.2 um a step, so about every 90 steps.
WorldDef latticeUnderFastRam() {
  WorldDef def = singleMaterialDef(2650.0, 1e7, 0.25, 0.5, 0.4);
  const int wall = addRigidWallMaterial(def, 0.5, 0.4);
  const int sphere = addSphereTemplate(def, 0.002);
  def.templates.push_back(TemplateDef{"clump", {SphereDef{Vec3(-0.0015, 0, 0), 0.002}, SphereDef{Vec3(0.0015, 0, 0), 0.002}}, 0});
  const int clump = static_cast<int>(def.templates.size()) - 1;
  int k = 0;
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x, ++k)
        def.particles.push_back(ParticleDef{k % 4 == 0 ? clump : sphere, Vec3(0.0085 * (x - 1.5), 0.0085 * (y - 1.5), 0.002 + 0.0045 * z),
                                            Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  def.walls.push_back(tiledSquare("floor", wall, 0.06, 3));
  WallDef ram = tiledSquare("ram", wall, 0.05, 5);
  ram.initialPose.position = Vec3(0, 0, 0.0144);  // 1.4 mm above the top spheres
  def.walls.push_back(ram);
  def.gravity = Vec3::Zero();
  def.timeStep = 1e-6;
  def.skin = 2e-4;
  return def;
}

void moveRam(World& world) {
  const double t = world.time() + world.timeStep();
  Transform pose;
  pose.position = Vec3(0.5 * t, 0, 0.0144 - 2.0 * t);
  pose.rotation = Quat(Eigen::AngleAxisd(10.0 * t, Vec3::UnitZ()));
  world.setWallState(world.findWall("ram"), pose, Vec3(0.5, 0, -2.0), Vec3(0, 0, 10.0));
}

TEST(NeighborGrid, FastWallRefreshesItsCandidatesAloneAndFindsEveryContact) {
  const WorldDef def = latticeUnderFastRam();
  World lists(def), everyStep(def);
  constexpr int kSteps = 1200;  // the ram 2.4 mm down: the layers' 1 mm of gaps closed
  int64_t refreshesSeen = 0;
  int rebuildsBeforeContact = -1;
  int64_t refreshesBeforeContact = -1;
  int mostRamContacts = 0;
  for (int step = 1; step <= kSteps; ++step) {
    moveRam(lists);
    moveRam(everyStep);
    everyStep.stateUnchecked().needRebuild = true;
    ASSERT_EQ(lists.step(), kStepOk) << lists.statusMessage();
    ASSERT_EQ(everyStep.step(), kStepOk) << everyStep.statusMessage();
    const WorldState& s = lists.stateUnchecked();
    if (s.wallListRefreshCount != refreshesSeen) {
      refreshesSeen = s.wallListRefreshCount;
      expectWallListComplete(s, step);
    }
    const int ramContacts = lists.wallWrench(lists.findWall("ram")).contactCount;
    ASSERT_EQ(ramContacts, everyStep.wallWrench(everyStep.findWall("ram")).contactCount) << "step " << step;
    ASSERT_EQ(lists.wallContactCount(), everyStep.wallContactCount()) << "step " << step;
    ASSERT_EQ(lists.pairContactCount(), everyStep.pairContactCount()) << "step " << step;
    if (ramContacts > 0 && rebuildsBeforeContact < 0) {
      rebuildsBeforeContact = lists.profile().rebuildCount;
      refreshesBeforeContact = s.wallListRefreshCount;
    }
    mostRamContacts = std::max(mostRamContacts, ramContacts);
    if (step % 50 != 0) continue;
    for (int p = 0; p < lists.particleCount(); ++p) {
      // Bit for bit: the candidate sets differ, the contacts and their order do not.
      ASSERT_EQ(lists.positions()[p], everyStep.positions()[p]) << "particle " << p << " step " << step;
      ASSERT_EQ(lists.velocities()[p], everyStep.velocities()[p]) << "particle " << p << " step " << step;
      ASSERT_EQ(lists.angularVelocities()[p], everyStep.angularVelocities()[p]) << "particle " << p << " step " << step;
    }
  }
  // The ram reached the top layer (about 700 steps in) and pressed many spheres.
  EXPECT_GT(rebuildsBeforeContact, 0);
  EXPECT_GE(mostRamContacts, 8);
  // Until it touched, nothing moved but the ram: one build of the whole lists, and the wall
  // candidates refreshed each time the ram had moved its 2 h0 = 0.2 mm (at most 2.2 um a
  // step, the turn included): at least (1.4 mm - 0.2 mm) / (0.2 mm + 2.2 um) = 5.9 times.
  EXPECT_EQ(rebuildsBeforeContact, 1);
  EXPECT_GE(refreshesBeforeContact, 5);
}

/// Two layers of 4 x 4 touching spheres, every touching pair bonded by weak bonds, on a floor,
/// and a plane ram coming down at 2 m/s: the bonds break, and the pairs of the broken bonds
/// meet through the contact law.
WorldDef bondedLayersUnderRam() {
  WorldDef def = singleMaterialDef(2650.0, 1e7, 0.25, 0.5, 0.4);
  const int wall = addRigidWallMaterial(def, 0.5, 0.4);
  const int sphere = addSphereTemplate(def, 0.002);
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x)
        def.particles.push_back(ParticleDef{sphere, Vec3(0.004 * x, 0.004 * y, 0.002 + 0.004 * z), Quat::Identity(),
                                            Vec3::Zero(), Vec3::Zero()});
  BondTypeDef bond;
  bond.name = "weak";
  bond.law = BondLaw::TimoshenkoBeam;
  bond.youngsModulus = 1e7;
  bond.poissonRatio = 0.3;
  bond.maxTensileStress = bond.maxCompressiveStress = bond.maxShearStress = 2e5;
  def.bondTypes.push_back(bond);
  def.bondTypeRules.push_back(BondTypeRuleDef{0, 0, 0});
  def.bondTouchingSpheres = true;
  def.walls.push_back(planeWall("floor", wall, Vec3::Zero(), Vec3::UnitZ()));
  def.walls.push_back(planeWall("ram", wall, Vec3(0, 0, 0.0085), -Vec3::UnitZ()));  // 0.5 mm above
  def.gravity = Vec3::Zero();
  def.timeStep = 1e-6;
  def.skin = 2e-4;
  return def;
}

TEST(NeighborGrid, BrokenBondsJoinThePairListAsARebuildWouldHaveThem) {
  const WorldDef def = bondedLayersUnderRam();
  World lists(def), everyStep(def);
  ASSERT_GT(lists.bondCount(), 50);
  const WorldState& s0 = lists.stateUnchecked();
  constexpr int kSteps = 800;  // the ram 1.6 mm down: 1.1 mm into the two layers
  for (int step = 1; step <= kSteps; ++step) {
    for (World* w : {&lists, &everyStep}) {
      Transform pose;
      pose.position = Vec3(0, 0, -2.0 * (w->time() + w->timeStep()));
      w->setWallState(w->findWall("ram"), pose, Vec3(0, 0, -2.0), Vec3::Zero());
    }
    everyStep.stateUnchecked().needRebuild = true;
    lists.step();
    everyStep.step();
    ASSERT_EQ(lists.pairContactCount(), everyStep.pairContactCount()) << "step " << step;
    ASSERT_EQ(lists.intactBondCount(), everyStep.intactBondCount()) << "step " << step;
    // Every pair of the list is unbonded: the bonded ones are left out, a break puts its in.
    if (step % 50 != 0) continue;
    for (int i = 0; i + 1 < static_cast<int>(s0.pairStart.size()); ++i)
      for (int k = s0.pairStart[i]; k < s0.pairStart[i + 1]; ++k) {
        const uint64_t key = (static_cast<uint64_t>(i) << 32) | static_cast<uint32_t>(s0.pairOther[k]);
        ASSERT_FALSE(std::binary_search(s0.excludedPairs.begin(), s0.excludedPairs.end(), key)) << i;
      }
    for (int p = 0; p < lists.particleCount(); ++p) {
      ASSERT_EQ(lists.positions()[p], everyStep.positions()[p]) << "particle " << p << " step " << step;
      ASSERT_EQ(lists.velocities()[p], everyStep.velocities()[p]) << "particle " << p << " step " << step;
    }
  }
  // Bonds broke (16 of the 64 here), and pairs touch through the contact law (at the start
  // none did: every touching pair was bonded).
  EXPECT_LE(lists.intactBondCount(), lists.bondCount() - 10);
  EXPECT_GT(lists.pairContactCount(), 0);
  EXPECT_LT(lists.profile().rebuildCount, kSteps / 4);
}

/// Rebuilds of 2000 steps of a lattice at rest with one sphere passing far above at 50 m/s.
int rebuildsWithOneFastSphere(double maxSkinFactor, double* travel) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  const int sphere = addSphereTemplate(def, 0.002);
  addLattice(def, sphere, 8, 0.006, Vec3::Zero());
  def.particles.push_back(ParticleDef{sphere, Vec3(0, 0, 1.0), Quat::Identity(), Vec3(50.0, 0, 0), Vec3::Zero()});
  def.gravity = Vec3::Zero();
  def.timeStep = 1e-6;
  def.skin = 1e-3;
  def.maxSkinFactor = maxSkinFactor;
  World world(def);
  constexpr int kSteps = 2000;
  for (int k = 0; k < kSteps; ++k) world.step();
  // Only the fast sphere gets a margin of its own: the lattice at rest keeps the base one.
  const auto& wide = world.stateUnchecked().sphereWide;
  EXPECT_EQ(std::count(wide.begin(), wide.end(), 1), maxSkinFactor > 1.0 ? 1 : 0);
  EXPECT_EQ(wide.back(), maxSkinFactor > 1.0 ? 1 : 0);
  *travel = 50.0 * kSteps * def.timeStep;
  return world.profile().rebuildCount;
}

TEST(NeighborGrid, AFastSphereDoesNotExpireEveryonesListEveryFewSteps) {
  double travel = 0.0;
  const double baseMargin = 0.5e-3, stepTravel = 50.0 * 1e-6;  // skin / 2, v dt (m)
  // With one skin for all, the fast sphere expires the lists whenever it has moved more than
  // skin/2 (at most one step more).
  const int oneSkin = rebuildsWithOneFastSphere(1.0, &travel);
  EXPECT_GE(oneSkin, static_cast<int>(travel / (baseMargin + stepTravel)));
  // With a skin of its own (16 times the skin), 16 times fewer: the first build, then one
  // each time it has moved its own margin.
  const int ownSkin = rebuildsWithOneFastSphere(16.0, &travel);
  EXPECT_LE(ownSkin, 2 + static_cast<int>(travel / (16.0 * baseMargin)));
  EXPECT_GE(ownSkin, static_cast<int>(travel / (16.0 * baseMargin + stepTravel)));
}

/// The grid after one step of a lattice with a stray `distance` below it.
struct GridShape {
  std::array<int, 3> dims{};
  double cellSize = 0.0;
  Vec3 origin = Vec3::Zero();
};
GridShape gridWithStrayAt(double distance) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  const int sphere = addSphereTemplate(def, 0.002);
  addLattice(def, sphere, 8, 0.006, Vec3::Zero());
  def.particles.push_back(ParticleDef{sphere, Vec3(0.01, 0.02, -distance), Quat::Identity(), Vec3(0, 0, -50.0), Vec3::Zero()});
  def.gravity = Vec3::Zero();
  def.timeStep = 1e-6;
  def.skin = 1e-3;
  World world(def);
  world.step();
  const WorldState& s = world.stateUnchecked();
  return {s.gridDims, s.cellSize, s.gridOrigin};
}

TEST(NeighborGrid, GridSizeDoesNotDependOnAStraysDistance) {
  const GridShape near = gridWithStrayAt(1.0);
  // The cells keep the interaction size 2 r + skin: not stretched by the stray.
  EXPECT_EQ(near.cellSize, 2 * 0.002 + 1e-3);
  // 1e12 m: the cell coordinate of the stray would not fit an int before clamping.
  for (double distance : {1e3, 1e6, 1e12}) {
    const GridShape far = gridWithStrayAt(distance);
    EXPECT_EQ(far.dims, near.dims) << distance;
    EXPECT_EQ(far.cellSize, near.cellSize) << distance;
    EXPECT_EQ(far.origin, near.origin) << distance;
  }
}

/// Two spheres approaching each other at 1 m/s and a third falling onto a meshed floor, all
/// at `offset`; with a lattice of 512 spheres at the origin or without it. Returns the three
/// final velocities and whether the pair and the floor contact were seen.
struct StrayOutcome {
  std::vector<Vec3> velocity;
  bool sawPairContact = false;
  bool sawWallContact = false;
};
StrayOutcome straysAt(const Vec3& offset, bool withLattice) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  const int wall = addRigidWallMaterial(def, 0.5, 0.3);
  const int sphere = addSphereTemplate(def, 0.002);
  if (withLattice) addLattice(def, sphere, 8, 0.006, Vec3::Zero());
  const int first = static_cast<int>(def.particles.size());
  def.particles.push_back(ParticleDef{sphere, offset + Vec3(-0.00225, 0, 0.01), Quat::Identity(), Vec3(1, 0, 0), Vec3::Zero()});
  def.particles.push_back(ParticleDef{sphere, offset + Vec3(0.00225, 0, 0.01), Quat::Identity(), Vec3(-1, 0, 0), Vec3::Zero()});
  def.particles.push_back(ParticleDef{sphere, offset + Vec3(0, 0.01, 0.0025), Quat::Identity(), Vec3(0, 0, -1), Vec3::Zero()});
  WallDef floor = tiledSquare("floor", wall, 0.05, 2);
  floor.initialPose.position = offset;
  def.walls.push_back(floor);
  def.gravity = Vec3::Zero();
  def.timeStep = 1e-6;
  def.skin = 1e-3;
  World world(def);
  StrayOutcome out;
  for (int k = 0; k < 3000; ++k) {
    EXPECT_EQ(world.step(), kStepOk) << world.statusMessage();
    out.sawPairContact = out.sawPairContact || world.pairContactCount() > 0;
    out.sawWallContact = out.sawWallContact || world.wallContactCount() > 0;
  }
  for (int p = first; p < first + 3; ++p) out.velocity.push_back(world.velocities()[p]);
  return out;
}

TEST(NeighborGrid, StraysClampedIntoBoundaryCellsKeepTheirContacts) {
  // Alone, the three spheres are the bulk; beside the lattice, 1 km away, they are strays in
  // the grid's boundary cells. Their collisions must be the same to the bit.
  const Vec3 far(300.0, -400.0, -1000.0);
  const StrayOutcome alone = straysAt(far, false);
  const StrayOutcome strays = straysAt(far, true);
  EXPECT_TRUE(strays.sawPairContact);
  EXPECT_TRUE(strays.sawWallContact);
  // Both bounced (e = 0.5): the velocities turned.
  EXPECT_LT(strays.velocity[0].x(), 0.0);
  EXPECT_GT(strays.velocity[2].z(), 0.0);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(strays.velocity[k], alone.velocity[k]) << k;
}

TEST(NeighborGrid, MaxSkinFactorBelowOneIsRefused) {
  WorldDef def = singleMaterialDef(2650.0, 2.5e8, 0.25, 0.5, 0.3);
  addSphereTemplate(def, 0.002);
  def.particles.push_back(ParticleDef{});
  def.maxSkinFactor = 0.5;
  try {
    World world(def);
    FAIL() << "maxSkinFactor 0.5 accepted";
  } catch (const DefinitionError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("maxSkinFactor"), std::string::npos) << message;
    EXPECT_NE(message.find(">= 1"), std::string::npos) << message;
  }
}

/// The wall candidates just built are exactly the (sphere, triangle or plane) pairs within
/// r_i + 2 h_i at the build (the spheres at spherePosAtWallBuild, the walls at their vertices
/// of then): none missing and none more, so the box and plane pretests, the culling of the
/// triangles far from the spheres and the wide spheres' box drop nothing and add nothing.
/// Returns the number of candidates.
size_t expectWallListExact(const WorldState& s, int step) {
  const int n = static_cast<int>(s.spherePos.size());
  size_t expected = 0;
  for (int w = 0; w < static_cast<int>(s.walls.size()); ++w) {
    WallState wall = s.walls[w];
    wall.vertices = wall.verticesAtBuild;  // the triangles where the build saw them
    const int triangles = wall.isPlane ? 1 : static_cast<int>(wall.triangles.size());
    for (int i = 0; i < n; ++i) {
      if (!s.sphereActive[i]) continue;
      const Vec3& p = s.spherePosAtWallBuild[i];
      const double reach = s.radius[i] + 2.0 * s.sphereMargin[i];
      for (int t = 0; t < triangles; ++t) {
        const int tri = wall.isPlane ? -1 : t;
        // The build's own tests: |h| < reach for a plane, d^2 < reach^2 for a triangle.
        double d2 = 0.0;
        bool within = false;
        if (wall.isPlane) {
          const double h = std::abs((p - wall.planePointAtBuild).dot(wall.planeNormalAtBuild));
          d2 = h * h;
          within = h < reach;
        } else {
          Vec3 closest;
          d2 = wallFeatureDistanceSquared(wall, tri, p, &closest);
          within = d2 < reach * reach;
        }
        int listed = 0;
        for (int k = s.wallCandStart[i]; k < s.wallCandStart[i + 1]; ++k)
          listed += s.wallCandWall[k] == w && s.wallCandTri[k] == tri;
        EXPECT_EQ(listed, within ? 1 : 0) << "sphere " << i << " wall " << w << " triangle " << tri << " at step "
                                          << step << ": distance " << std::sqrt(d2) << " m, reach " << reach << " m";
        expected += within ? 1 : 0;
      }
    }
  }
  EXPECT_EQ(s.wallCandTri.size(), expected) << "step " << step;
  return expected;
}

TEST(NeighborGrid, WallCandidatesAreExactlyThoseWithinReachAtTheirBuild) {
  // A turning meshed ram over a lattice (refreshes of the wall list alone) and a pile with a
  // fast sphere and a stray over a meshed floor (wide spheres, whole rebuilds).
  int builds = 0;
  size_t mostCandidates = 0;
  {
    World lists(latticeUnderFastRam());
    int64_t refreshesSeen = 0;
    for (int step = 1; step <= 1200; ++step) {
      moveRam(lists);
      ASSERT_EQ(lists.step(), kStepOk) << lists.statusMessage();
      const WorldState& s = lists.stateUnchecked();
      if (s.wallListRefreshCount == refreshesSeen) continue;
      refreshesSeen = s.wallListRefreshCount;
      mostCandidates = std::max(mostCandidates, expectWallListExact(s, step));
      ++builds;
    }
  }
  bool sawWide = false;
  {
    World lists(pileWithFastSphereAndStray());
    int rebuildsSeen = 0;
    for (int step = 1; step <= 1500; ++step) {
      moveLid(lists, 0.5);
      ASSERT_EQ(lists.step(), kStepOk) << lists.statusMessage();
      const WorldState& s = lists.stateUnchecked();
      if (lists.profile().rebuildCount == rebuildsSeen) continue;
      rebuildsSeen = lists.profile().rebuildCount;
      mostCandidates = std::max(mostCandidates, expectWallListExact(s, step));
      sawWide = sawWide || std::any_of(s.sphereWide.begin(), s.sphereWide.end(), [](uint8_t w) { return w != 0; });
      ++builds;
    }
  }
  EXPECT_GE(builds, 10);
  EXPECT_GE(mostCandidates, 50u);  // the checks saw lists of some size
  EXPECT_TRUE(sawWide);
}

}  // namespace
}  // namespace dem
