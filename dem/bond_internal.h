// Internal declarations shared by the bond files of dem/ (not part of any facade):
//   bond_create.cpp   creation of the table from the defs, checks, the critical time step, views
//   bond_general.cpp  the general kernels of both laws, the break, generalBond
//   bond_lanes.h      the vectorised lane kernels (inlined into bond_stage.cpp)
//   bond_stage.cpp    the bond stage: gather, lane kernels, scatter, hand-over to generalBond
//   bond_compact.cpp  the broken bonds' lanes out of the blocks
#pragma once

#include <algorithm>
#include <cstdint>

#include "dem/bonds.h"
#include "dem/math.h"
#include "dem/world_state.h"

namespace dem {

/// Key of an unordered index pair (sphere or particle indices): lo << 32 | hi.
inline uint64_t pairKey(int i, int j) {
  const int lo = std::min(i, j), hi = std::max(i, j);
  return (static_cast<uint64_t>(lo) << 32) | static_cast<uint32_t>(hi);
}

/// Rotation taking the unit vector u to the unit vector v by the shortest arc:
/// normalise(1 + u.v, u x v). (Eigen's FromTwoVectors normalises both inputs again.) u and v
/// are bond normals one step apart, never opposite.
inline Quat shortestArc(const Vec3& u, const Vec3& v) {
  const Vec3 axis = u.cross(v);
  return Quat(1.0 + u.dot(v), axis.x(), axis.y(), axis.z()).normalized();
}

/// Sums of the stage over the bonds.
struct BondTotals {
  double elastic = 0.0, damping = 0.0, breakage = 0.0;
};

/// One bond by the general kernels: attachment points anywhere on the bodies, both damping
/// conventions. Adds its loads to the particles and writes them to its lane, or breaks it.
/// The lane kernels (bond_lanes.h) hand over the bonds they do not cover exactly.
void generalBond(WorldState& s, int k, BondBlock& blk, int lane, BondTotals& totals);

/// The block of bond k's lane (an intact bond's, or a broken one's not yet taken out), and the
/// lane in it.
inline BondBlock& blockOfBond(BondTable& bt, int k, int* lane) {
  const int slot = bt.slotOfBond[static_cast<size_t>(k)];
  *lane = slot % kBondBlockSize;
  return bt.blocks[static_cast<size_t>(slot / kBondBlockSize)];
}

/// A bond that breaks or leaves with its particle: its lane Inactive, off its kind's count, and
/// counted for compactBondLanes.
void retireBondLane(BondTable& bt, BondBlock& blk, int lane);

/// Takes the broken bonds' lanes out of the blocks once kBondCompactionLanes of them have
/// gathered (bond_compact.cpp): the later lanes move down in bond order, so that the blocks
/// stay full and every particle's loads are summed in the same order as before. Called by
/// computeBondForces before the lane kernels (on one thread).
void compactBondLanes(BondTable& bt);

/// Test hook: the lane kernels' group of lanes in every World's bond stage from now on (4 or
/// 8; 0, the default, the processor's: four where the x86-64-v3 build runs, else eight;
/// bond_lanes.h), so that tests can compare the two. Four is taken only where the processor
/// has AVX2 and FMA.
void setBondLaneGroupForTests(int group);

/// Broken lanes that make compactBondLanes run: a group of the lane kernels (kLaneGroup, so
/// that a compaction saves at least one group a step). A dead lane costs a step about 280
/// instructions on the Charpy cut; a compaction moves at most every lane once (about 100
/// doubles each), so it pays for itself within a few hundred steps.
inline constexpr int kBondCompactionLanes = 8;

}  // namespace dem
