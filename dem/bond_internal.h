// Internal declarations shared by the bond files of dem/ (not part of any facade):
//   bond_create.cpp   creation of the table from the defs, checks, the critical time step, views
//   bond_general.cpp  the general kernels of both laws, the break, generalBond
//   bond_lanes.h      the vectorised lane kernels (inlined into bond_stage.cpp)
//   bond_stage.cpp    the bond stage: gather, lane kernels, scatter, hand-over to generalBond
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

}  // namespace dem
