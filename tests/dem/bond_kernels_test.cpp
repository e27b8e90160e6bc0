// The lane bond kernels of dem/bond_lanes.h (a block of bonds at a time, ends at the centres
// of mass or at points of clumps) against the general kernel (one bond at a time), which
// BondTable::generalKernelOnly forces on a twin World: same loads, trajectories and breaks,
// for both laws, both dashpot conventions, blocks that mix the laws, the bonds of clumps, and
// the states the lane kernels hand over (large turns in one step, large bends, breaks).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "dem/bond_internal.h"
#include "dem/bonds.h"
#include "dem/dem.h"
#include "dem/world_state.h"

namespace dem {
namespace {

constexpr double kR = 5e-3;  // sphere radius (m)

BondTypeDef bondType(BondLaw law, double damping = 0.0,
                     BondDampingConvention convention = BondDampingConvention::FractionOfCritical) {
  BondTypeDef b;
  b.name = "test";
  b.law = law;
  b.youngsModulus = 1e9;
  b.poissonRatio = 0.3;
  b.dampingCoefficient = damping;
  b.dampingConvention = convention;
  return b;
}

/// A block of nx x ny x nz touching spheres (spacing 2 kR), every lattice neighbour pair
/// bonded explicitly, bond m of type m % types.size(). With `clumps`, every seventh site is a
/// two-sphere clump (a second sphere sticking out along z), whose bonds attach at its first
/// sphere, off its centre of mass: general lanes inside the blocks.
WorldDef latticeDef(int nx, int ny, int nz, const std::vector<BondTypeDef>& types, bool clumps) {
  WorldDef def;
  def.materials.push_back(MaterialDef{"sphere", 1000.0, 1e9, 0.3});
  def.interactions.push_back(InteractionDef{0, 0, 0.5, 0.3, 0.0});
  def.templates.push_back(TemplateDef{"sphere", {SphereDef{Vec3::Zero(), kR}}, 0});
  def.templates.push_back(TemplateDef{"clump", {SphereDef{Vec3::Zero(), kR}, SphereDef{Vec3(0, 0, 0.8 * kR), 0.5 * kR}}, 0});
  auto site = [&](int i, int j, int k) { return (k * ny + j) * nx + i; };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int t = clumps && site(i, j, k) % 7 == 3 ? 1 : 0;
        def.particles.push_back(ParticleDef{t, 2.0 * kR * Vec3(i, j, k), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
      }
  int m = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int neighbours[3] = {i + 1 < nx ? site(i + 1, j, k) : -1, j + 1 < ny ? site(i, j + 1, k) : -1,
                                   k + 1 < nz ? site(i, j, k + 1) : -1};
        for (int other : neighbours) {
          if (other < 0) continue;
          def.bonds.push_back(BondDef{site(i, j, k), other, 0, 0, m % static_cast<int>(types.size())});
          ++m;
        }
      }
  def.bondTypes = types;
  def.gravity.setZero();
  def.timeStep = 2e-7;
  return def;
}

/// Gives every particle the same random velocity and angular velocity in both worlds.
void shake(World& a, World& b, double speed, double spin, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < a.particleCount(); ++i) {
    const Vec3 v = speed * Vec3(u(rng), u(rng), u(rng)), w = spin * Vec3(u(rng), u(rng), u(rng));
    a.setParticleVelocity(i, v, w);
    b.setParticleVelocity(i, v, w);
  }
}

/// Differences of two worlds' bond loads: per quantity (force on B, the two torques, the five
/// scalars) the largest value over the bonds of the first and the largest difference, kept
/// over the calls (a trajectory).
struct LoadComparison {
  static constexpr int kQuantities = 8;
  double scale[kQuantities] = {}, diff[kQuantities] = {};

  void add(const World& a, const World& b) {
    const auto la = a.bondLoads(), lb = b.bondLoads();
    for (size_t k = 0; k < la.size(); ++k) {
      const BondLoads &x = la[k], &y = lb[k];
      const double values[kQuantities][2] = {
          {x.forceOnB.norm(), (x.forceOnB - y.forceOnB).norm()},
          {x.torqueOnA.norm(), (x.torqueOnA - y.torqueOnA).norm()},
          {x.torqueOnB.norm(), (x.torqueOnB - y.torqueOnB).norm()},
          {std::abs(x.axialForce), std::abs(x.axialForce - y.axialForce)},
          {x.shearForce, std::abs(x.shearForce - y.shearForce)},
          {x.torsion, std::abs(x.torsion - y.torsion)},
          {x.bendingMoment, std::abs(x.bendingMoment - y.bendingMoment)},
          {x.strainEnergy, std::abs(x.strainEnergy - y.strainEnergy)}};
      for (int q = 0; q < kQuantities; ++q) {
        scale[q] = std::max(scale[q], values[q][0]);
        diff[q] = std::max(diff[q], values[q][1]);
      }
    }
  }
  /// The largest difference relative to its quantity's largest value.
  double worst() const {
    double w = 0.0;
    for (int q = 0; q < kQuantities; ++q) w = std::max(w, diff[q] / std::max(scale[q], 1e-300));
    return w;
  }
};

struct Config {
  const char* name;
  std::vector<BondTypeDef> types;
  bool clumps;
  double tolerance;  ///< of LoadComparison::worst
};

std::vector<Config> configs() {
  const BondLaw P = BondLaw::ParallelBond, T = BondLaw::TimoshenkoBeam;
  const auto local = BondDampingConvention::LocalForceFraction;
  return {
      {"parallel, undamped", {bondType(P)}, false, 1e-9},
      {"Timoshenko, undamped", {bondType(T)}, false, 1e-9},
      {"parallel, dashpots", {bondType(P, 0.3)}, false, 1e-9},
      {"Timoshenko, dashpots", {bondType(T, 0.3)}, false, 1e-9},
      {"parallel, dashpots, clumps", {bondType(P, 0.3)}, true, 1e-9},
      {"Timoshenko, dashpots, clumps", {bondType(T, 0.3)}, true, 1e-9},
      {"Timoshenko, undamped, clumps", {bondType(T)}, true, 1e-9},
      {"both laws, dashpots, clumps", {bondType(P), bondType(T, 0.3), bondType(P, 0.3), bondType(T)}, true, 1e-9},
      // Local damping (general lanes in both worlds) turns the round-off of rates near zero
      // into differences of their direction, alpha |load| (rate / |rate|): 1e-9 to 1e-8 of the
      // torques. An error in mixing the lanes would be of order 1.
      {"both laws, both conventions, clumps", {bondType(P), bondType(T, 0.3), bondType(P, 0.3), bondType(T, 0.2, local)},
       true, 1e-7},
  };
}

TEST(BondKernels, LaneKernelsMatchGeneralKernelOverATrajectory) {
  // 4 x 4 x 5 spheres (184 bonds: three blocks, the last one partly filled), shaken at random
  // and left to ring for 400 steps. The two kernels differ by the order of their operations
  // only: the positions agree to round-off (1e-17 m) at the end, and the loads to round-off
  // at every step. Round-off here: N = k1 (l - L) with k1 = 8e6 N/m turns 1e-17 m into 1e-10
  // N, and l - L is 1e-4 l (the forces are 1e-10 of the largest, the torques 1e-11).
  for (const Config& config : configs()) {
    const WorldDef def = latticeDef(4, 4, 5, config.types, config.clumps);
    World centred(def), general(def);
    general.stateUnchecked().bonds.generalKernelOnly = true;
    ASSERT_EQ(centred.bondCount(), 184);
    shake(centred, general, 0.05, 30.0, 11);
    LoadComparison loads;
    for (int step = 0; step < 400; ++step) {
      ASSERT_EQ(centred.step(), kStepOk) << config.name;
      ASSERT_EQ(general.step(), kStepOk) << config.name;
      loads.add(centred, general);
    }
    const double worst = loads.worst(), largestLoad = loads.scale[0];
    double positionDiff = 0.0;
    for (int i = 0; i < centred.particleCount(); ++i)
      positionDiff = std::max(positionDiff, (centred.positions()[i] - general.positions()[i]).norm());
    const EnergyTerms ec = centred.energy(), eg = general.energy();
    std::printf("%s: largest bond force %.3e N, load difference %.2e (relative), position difference %.2e m\n",
                config.name, largestLoad, worst, positionDiff);
    EXPECT_GT(largestLoad, 1e-2) << config.name;  // the bonds are loaded
    EXPECT_LT(worst, config.tolerance) << config.name;
    EXPECT_LT(positionDiff, 1e-14) << config.name;
    EXPECT_NEAR(ec.bondElastic, eg.bondElastic, 1e-9 * eg.bondElastic) << config.name;
    EXPECT_NEAR(ec.dissipatedBondDamping, eg.dissipatedBondDamping, 1e-9 * eg.dissipatedBondDamping + 1e-300)
        << config.name;
    // Each world took its own kernel: the lane kernels every bond-step of every bond but the
    // locally damped ones (clumps included; the motion is too gentle for a hand-over), the
    // general one in the twin.
    int64_t laneBonds = 0;
    for (const BondDef& b : def.bonds) {
      const BondTypeDef& t = def.bondTypes[b.bondType];
      laneBonds += t.dampingCoefficient > 0.0 && t.dampingConvention == BondDampingConvention::LocalForceFraction ? 0 : 1;
    }
    EXPECT_EQ(centred.stateUnchecked().bonds.laneBondSteps, 400 * laneBonds) << config.name;
    EXPECT_EQ(general.stateUnchecked().bonds.laneBondSteps, 0) << config.name;
  }
}

TEST(BondKernels, BreaksAreTheSameEvents) {
  // Weak bonds shaken hard: the same bonds break in the same step, mode and order.
  std::vector<BondTypeDef> types = {bondType(BondLaw::ParallelBond, 0.1), bondType(BondLaw::TimoshenkoBeam, 0.1)};
  for (BondTypeDef& t : types) t.maxTensileStress = t.maxCompressiveStress = t.maxShearStress = 4e5;
  const WorldDef def = latticeDef(4, 4, 5, types, true);
  World centred(def), general(def);
  general.stateUnchecked().bonds.generalKernelOnly = true;
  shake(centred, general, 0.3, 100.0, 5);
  for (int step = 0; step < 400; ++step) {
    centred.step();
    general.step();
  }
  const auto hc = centred.bondBreakHistory(), hg = general.bondBreakHistory();
  std::printf("breaks: %zu of %d bonds\n", hc.size(), centred.bondCount());
  EXPECT_GT(hc.size(), 10u);
  EXPECT_LT(hc.size(), 150u);
  ASSERT_EQ(hc.size(), hg.size());
  for (size_t e = 0; e < hc.size(); ++e) {
    EXPECT_EQ(hc[e].bondIndex, hg[e].bondIndex) << e;
    EXPECT_EQ(hc[e].mode, hg[e].mode) << e;
    EXPECT_EQ(hc[e].time, hg[e].time) << e;
    EXPECT_NEAR(hc[e].strainEnergy, hg[e].strainEnergy, 1e-9 * hg[e].strainEnergy) << e;
  }
  EXPECT_EQ(centred.intactBondCount(), general.intactBondCount());
  // Broken bonds report zero loads.
  for (const BondBrokenEvent& e : hc) EXPECT_EQ(centred.bondLoads()[e.bondIndex].forceOnB, Vec3::Zero());
  LoadComparison loads;
  loads.add(centred, general);
  EXPECT_LT(loads.worst(), 1e-9);
}

/// Sets bond 0's parallel-bond history (the copy the next step reads): the last normal n0, a
/// shear force and a bending moment in its plane, and a twisting moment.
void setParallelHistory(WorldState& s, const Vec3& n0, double twist) {
  auto& f = s.bonds.blocks[0].field;
  const int h = s.bonds.historyOffset;
  const Vec3 shear = n0.cross(Vec3(0.2, 1.0, 0.3)) * 0.05, bend = n0.cross(Vec3(-0.4, 0.1, 1.0)) * 2e-4;
  for (int i = 0; i < 3; ++i) {
    f[kNormalX + h + i][0] = n0[i];
    f[kShearForceX + h + i][0] = shear[i];
    f[kBendingMomentX + h + i][0] = bend[i];
  }
  f[kTwistMoment + h][0] = twist;
}

/// |a - b| of two bonds' loads (the force, and the torques over kR) relative to a's size,
/// which must not be zero.
double relativeLoadDifference(const BondLoads& a, const BondLoads& b) {
  const double scale = a.forceOnB.norm() + a.torqueOnA.norm() / kR + a.torqueOnB.norm() / kR;
  EXPECT_GT(scale, 0.0);
  return ((a.forceOnB - b.forceOnB).norm() + (a.torqueOnA - b.torqueOnA).norm() / kR +
          (a.torqueOnB - b.torqueOnB).norm() / kR) / scale;
}

TEST(BondKernels, LargeStepRotationsAreHandedOverExactly) {
  // One bond, one step from set states: the second end turned by `angle` about a skew axis
  // (bends and twists beyond the centred kernels' series) and spinning at `spin` (a turn of
  // spin * dt about the normal in the step: beyond 0.01 rad the parallel bond's series stops).
  // The centred World must give the general kernel's loads, and take it where it should.
  struct Case { double angle, spin; bool centredExpected; };
  // (Series up to an end rotation of 0.2 rad from the element frame, whose x axis stays on the
  // chord: here end B's whole bend.)
  const Case cases[] = {{0.01, 0.0, true}, {0.15, 0.0, true}, {0.3, 0.0, false}, {0.5, 0.0, false},
                        {1.5, 0.0, false}, {2.5, 0.0, false}, {0.0, 5e3, true}, {0.0, 2e4, false},
                        {0.0, 3e6, false}};
  const Vec3 axis = Vec3(0.3, -0.8, 0.5).normalized();
  for (BondLaw law : {BondLaw::TimoshenkoBeam, BondLaw::ParallelBond}) {
    for (const Case& c : cases) {
      WorldDef def = latticeDef(2, 1, 1, {bondType(law)}, false);
      def.timeStep = 1e-6;
      World centred(def), general(def);
      general.stateUnchecked().bonds.generalKernelOnly = true;
      for (World* w : {&centred, &general}) {
        WorldState& s = w->stateUnchecked();
        s.orientation[1] = Quat(Eigen::AngleAxisd(c.angle, axis)) * s.orientation[1];
        s.angularVelocity[0] = c.spin * Vec3::UnitX();
        s.angularVelocity[1] = c.spin * Vec3::UnitX() + Vec3(0.0, 3.0, -2.0);
        s.velocity[1] = Vec3(1e-3, 2e-3, -1e-3);
        s.position[1] += Vec3(1e-9, -2e-9, 3e-9);
        // A parallel-bond history to turn: last normal slightly off the chord, loads in its plane.
        setParallelHistory(s, Vec3(1.0, 2e-4, -1e-4).normalized(), 1e-4);
        computeBondForces(s);
      }
      const bool parallelTurnsOnly = law == BondLaw::ParallelBond && c.spin == 0.0;
      const bool timoshenkoSpinOnly = law == BondLaw::TimoshenkoBeam && c.angle == 0.0;
      // The parallel bond reads no orientation, the Timoshenko beam no spin (undamped).
      const bool expected = parallelTurnsOnly || timoshenkoSpinOnly ? true : c.centredExpected;
      EXPECT_EQ(centred.stateUnchecked().bonds.laneBondSteps, expected ? 1 : 0)
          << "law " << static_cast<int>(law) << " angle " << c.angle << " spin " << c.spin;
      const BondLoads& a = centred.bondLoads()[0];
      const BondLoads& b = general.bondLoads()[0];
      EXPECT_LE(relativeLoadDifference(a, b), 1e-12)
          << "law " << static_cast<int>(law) << " angle " << c.angle << " spin " << c.spin;
      EXPECT_NEAR(a.strainEnergy, b.strainEnergy, 1e-12 * b.strainEnergy);
    }
  }
}

/// A clumped lattice with weak bonds of both laws and a locally damped general type, for the
/// twin worlds that are shaken until many bonds break.
WorldDef weakBondsOfEveryKind() {
  std::vector<BondTypeDef> types = {bondType(BondLaw::ParallelBond, 0.1), bondType(BondLaw::TimoshenkoBeam, 0.1),
                                    bondType(BondLaw::TimoshenkoBeam, 0.2, BondDampingConvention::LocalForceFraction)};
  for (BondTypeDef& t : types) t.maxTensileStress = t.maxCompressiveStress = t.maxShearStress = 4e5;
  return latticeDef(4, 4, 5, types, true);
}

/// Whether two arrays (of 3-vectors, quaternions, bond loads) hold the same bits.
template <typename Array>
bool sameBits(const Array& a, const Array& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

TEST(BondKernels, CompactedLanesGiveTheSameBits) {
  // Weak bonds of both laws shaken hard (clumps, dashpots, a locally damped type for the
  // general lanes): many break. One world takes the broken lanes out of its blocks
  // (compactBondLanes), its twin keeps them: the particles' states, loads and every bond's
  // loads are the same to the bit at every step, the same bonds break in the same steps, and
  // the compacted world computes fewer lanes. Only the energy sums regroup (round-off).
  const WorldDef def = weakBondsOfEveryKind();
  World compacted(def), kept(def);
  kept.stateUnchecked().bonds.compactLanes = false;
  shake(compacted, kept, 0.3, 100.0, 5);
  const size_t blocksAtStart = compacted.stateUnchecked().bonds.blocks.size();
  ASSERT_EQ(blocksAtStart, 3u);
  int compactions = 0;
  for (int step = 0; step < 400; ++step) {
    const size_t blocksBefore = compacted.stateUnchecked().bonds.blocks.size();
    const int deadBefore = compacted.stateUnchecked().bonds.inactiveLanes;
    ASSERT_EQ(compacted.step() & kStepNonFinite, 0u);
    ASSERT_EQ(kept.step() & kStepNonFinite, 0u);
    const WorldState &a = compacted.stateUnchecked(), &b = kept.stateUnchecked();
    if (a.bonds.inactiveLanes < deadBefore || a.bonds.blocks.size() < blocksBefore) ++compactions;
    ASSERT_TRUE(sameBits(a.position, b.position)) << "step " << step;
    ASSERT_TRUE(sameBits(a.orientation, b.orientation)) << "step " << step;
    ASSERT_TRUE(sameBits(a.velocity, b.velocity)) << "step " << step;
    ASSERT_TRUE(sameBits(a.angularVelocity, b.angularVelocity)) << "step " << step;
    ASSERT_TRUE(sameBits(a.force, b.force)) << "step " << step;
    ASSERT_TRUE(sameBits(a.torque, b.torque)) << "step " << step;
    ASSERT_TRUE(sameBits(compacted.bondLoads(), kept.bondLoads())) << "step " << step;
    ASSERT_EQ(compacted.bondBreakHistory().size(), kept.bondBreakHistory().size()) << "step " << step;
    EXPECT_NEAR(a.energy.bondElastic, b.energy.bondElastic, 1e-12 * b.energy.bondElastic + 1e-300) << step;
    EXPECT_NEAR(a.energy.dissipatedBondDamping, b.energy.dissipatedBondDamping,
                1e-12 * b.energy.dissipatedBondDamping + 1e-300) << step;
  }
  const auto hc = compacted.bondBreakHistory(), hk = kept.bondBreakHistory();
  std::printf("breaks: %zu of %d bonds, %d compactions\n", hc.size(), compacted.bondCount(), compactions);
  ASSERT_GT(hc.size(), 2u * kBondBlockSize) << "the case breaks enough bonds to drop blocks";
  for (size_t e = 0; e < hc.size(); ++e) {
    EXPECT_EQ(hc[e].bondIndex, hk[e].bondIndex) << e;
    EXPECT_EQ(hc[e].time, hk[e].time) << e;
    EXPECT_EQ(hc[e].mode, hk[e].mode) << e;
  }
  // The layout: full blocks of intact bonds in bond order (but for fewer than a group of
  // broken ones not yet taken out), each bond's slot naming its lane, the broken ones' gone.
  const BondTable& bt = compacted.stateUnchecked().bonds;
  EXPECT_GT(compactions, 1);
  EXPECT_LT(bt.inactiveLanes, 8);
  const int intact = compacted.intactBondCount();
  EXPECT_EQ(static_cast<int>(bt.blocks.size()), (intact + bt.inactiveLanes + kBondBlockSize - 1) / kBondBlockSize);
  EXPECT_LT(bt.blocks.size(), blocksAtStart);
  EXPECT_EQ(kept.stateUnchecked().bonds.blocks.size(), blocksAtStart);
  int previousBond = -1, slot = 0, intactSeen = 0;
  for (const BondBlock& blk : bt.blocks) {
    if (&blk != &bt.blocks.back()) {
      EXPECT_EQ(blk.laneCount, kBondBlockSize);
    }
    int timoshenko = 0, parallel = 0, general = 0;
    for (int c = 0; c < blk.laneCount; ++c, ++slot) {
      const int k = blk.bond[c];
      EXPECT_GT(k, previousBond) << "bond order";
      previousBond = k;
      EXPECT_EQ(bt.slotOfBond[static_cast<size_t>(k)], slot);
      EXPECT_EQ(blk.particleA[c], bt.particleA[static_cast<size_t>(k)]);
      EXPECT_EQ(blk.particleB[c], bt.particleB[static_cast<size_t>(k)]);
      EXPECT_EQ(blk.field[kRestLength][c], bt.restLength[static_cast<size_t>(k)]);
      const bool intactBond = bt.state[static_cast<size_t>(k)] == BondState::Intact;
      EXPECT_EQ(intactBond, blk.lane[c] != BondLane::Inactive);
      intactSeen += intactBond ? 1 : 0;
      timoshenko += blk.lane[c] == BondLane::TimoshenkoLanes ? 1 : 0;
      parallel += blk.lane[c] == BondLane::ParallelLanes ? 1 : 0;
      general += blk.lane[c] == BondLane::TimoshenkoGeneral || blk.lane[c] == BondLane::ParallelGeneral ? 1 : 0;
    }
    EXPECT_EQ(blk.timoshenkoLaneCount, timoshenko);
    EXPECT_EQ(blk.parallelLaneCount, parallel);
    EXPECT_EQ(blk.generalCount, general);
  }
  EXPECT_EQ(intactSeen, intact);
  int gone = 0;
  for (const int lane : bt.slotOfBond) gone += lane < 0 ? 1 : 0;
  EXPECT_EQ(gone + slot, compacted.bondCount());
}

TEST(BondKernels, LaneGroupsGiveTheSameBits) {
  // The lane kernels run in groups of four lanes where the x86-64-v3 (AVX2) build runs and of
  // eight elsewhere (bond_lanes.h): a lane's arithmetic is the same in both, so twin worlds
  // with the two groups (both laws, clumps, dashpots, locally damped general lanes, breaks and
  // compactions) have the same bits at every step: the particles' states and loads, every
  // bond's loads, the energy sums, the breaks, and every lane of every block in use (only the
  // padding past a block's last bond, which is dropped, differs).
  const WorldDef def = weakBondsOfEveryKind();
  World four(def), eight(def);
  shake(four, eight, 0.3, 100.0, 5);
  // The hook back to the processor's group whatever way the test ends.
  struct ProcessorGroupAtExit {
    ~ProcessorGroupAtExit() { setBondLaneGroupForTests(0); }
  } restore;
  int64_t laneBondSteps = 0;
  for (int step = 0; step < 400; ++step) {
    setBondLaneGroupForTests(4);
    ASSERT_EQ(four.step() & kStepNonFinite, 0u);
    setBondLaneGroupForTests(8);
    ASSERT_EQ(eight.step() & kStepNonFinite, 0u);
    const WorldState &a = four.stateUnchecked(), &b = eight.stateUnchecked();
    ASSERT_TRUE(sameBits(a.position, b.position)) << "step " << step;
    ASSERT_TRUE(sameBits(a.orientation, b.orientation)) << "step " << step;
    ASSERT_TRUE(sameBits(a.velocity, b.velocity)) << "step " << step;
    ASSERT_TRUE(sameBits(a.angularVelocity, b.angularVelocity)) << "step " << step;
    ASSERT_TRUE(sameBits(a.force, b.force)) << "step " << step;
    ASSERT_TRUE(sameBits(a.torque, b.torque)) << "step " << step;
    ASSERT_TRUE(sameBits(four.bondLoads(), eight.bondLoads())) << "step " << step;
    ASSERT_EQ(std::memcmp(&a.energy.bondElastic, &b.energy.bondElastic, sizeof(double)), 0) << "step " << step;
    ASSERT_EQ(std::memcmp(&a.energy.dissipatedBondDamping, &b.energy.dissipatedBondDamping, sizeof(double)), 0)
        << "step " << step;
    ASSERT_EQ(four.bondBreakHistory().size(), eight.bondBreakHistory().size()) << "step " << step;
    ASSERT_EQ(a.bonds.blocks.size(), b.bonds.blocks.size()) << "step " << step;
    for (size_t i = 0; i < a.bonds.blocks.size(); ++i) {
      const BondBlock &x = a.bonds.blocks[i], &y = b.bonds.blocks[i];
      ASSERT_EQ(x.laneCount, y.laneCount);
      for (int r = 0; r < kBondFieldCount; ++r)
        ASSERT_EQ(std::memcmp(x.field[r], y.field[r], sizeof(double) * static_cast<size_t>(x.laneCount)), 0)
            << "step " << step << " block " << i << " row " << r;
    }
    laneBondSteps = a.bonds.laneBondSteps;
    ASSERT_EQ(laneBondSteps, b.bonds.laneBondSteps);
  }
  EXPECT_GT(four.bondBreakHistory().size(), static_cast<size_t>(kBondBlockSize)) << "the case breaks bonds";
  EXPECT_GT(laneBondSteps, 0) << "the lane kernels ran";
}

TEST(BondKernels, ParallelBondNormalThatTurnedFarIsHandedOver) {
  // One parallel bond whose stored normal (with shear and bending in its plane) lies `angle`
  // off the chord, one step: the centred kernel's in-plane form of the turn must give the
  // general kernel's loads, and hand the bond over from a turn of 60 degrees on.
  struct Case { double angle; bool centredExpected; };
  const Case cases[] = {{1e-4, true}, {0.3, true}, {1.0, true}, {1.1, false}, {2.5, false}};
  for (const Case& c : cases) {
    WorldDef def = latticeDef(2, 1, 1, {bondType(BondLaw::ParallelBond)}, false);
    def.timeStep = 1e-6;
    World centred(def), general(def);
    general.stateUnchecked().bonds.generalKernelOnly = true;
    for (World* w : {&centred, &general}) {
      WorldState& s = w->stateUnchecked();
      s.angularVelocity[1] = Vec3(0.5, 3.0, -2.0);
      s.velocity[1] = Vec3(1e-3, 2e-3, -1e-3);
      setParallelHistory(s, Eigen::AngleAxisd(c.angle, Vec3(0.0, 0.6, 0.8)) * Vec3::UnitX(), 0.0);
      computeBondForces(s);
    }
    EXPECT_EQ(centred.stateUnchecked().bonds.laneBondSteps, c.centredExpected ? 1 : 0) << "angle " << c.angle;
    EXPECT_LE(relativeLoadDifference(centred.bondLoads()[0], general.bondLoads()[0]), 1e-12) << "angle " << c.angle;
  }
}

}  // namespace
}  // namespace dem
