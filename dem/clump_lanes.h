// The clumps' lanes (dem/clump_integrator.cpp): the clumps in blocks of kClumpBlock, each block
// a set of SoA rows kept in the WorldState between the steps. What does not change in a run (the
// particle of each lane, the inertia, the spheres' body-frame centres) is laid out once by
// classifyClumps; a half step gathers only what changed (orientation, angular momentum, centre
// of mass), and the first half step leaves each axisymmetric clump's world axis for the second.
#pragma once

namespace dem {

inline constexpr int kClumpBlock = 32;  ///< clumps a block (also the unit of work of a thread)
inline constexpr int kClumpGroup = 8;   ///< lanes per group: one loop of fixed length (as the bond lanes)
/// Spheres a clump may have for its centres to be placed in the lanes; a block with a larger
/// clump places its spheres clump by clump (Eigen's rotation matrix, the same numbers).
inline constexpr int kClumpLaneSpheres = 4;

/// One block of clumps. The arrays are per lane; the lanes past the last clump up to a whole
/// group repeat it (computed and dropped).
struct ClumpLanes {
  // ---- laid out once (classifyClumps) ----
  int first = 0;      ///< the block's first clump (index into WorldState::clumpParticles)
  int count = 0;      ///< its clumps
  int laneCount = 0;  ///< whole groups
  int axisymmetricCount = 0;  ///< lanes whose clump is axisymmetric (ClumpAxis)
  /// Spheres of the largest clump in the block, or 0 where one has more than kClumpLaneSpheres.
  int sphereSlots = 0;
  int particle[kClumpBlock];
  bool axisymmetric[kClumpBlock];
  double ex[kClumpBlock], ey[kClumpBlock], ez[kClumpBlock];  ///< the axis e (body frame, unit)
  double invPerp[kClumpBlock], invAxExcess[kClumpBlock];      ///< 1/I_perp, 1/I_ax - 1/I_perp (1/(kg m^2))
  /// Body-frame I^-1 as xx, yy, zz, xy, xz, yz (1/(kg m^2)); zeros in the axisymmetric lanes
  /// (their lane functions do not read them).
  double inv[6][kClumpBlock];
  /// Per sphere slot: the sphere (WorldState::spherePos index; -1 where the clump has fewer)
  /// and its centre from the centre of mass (unit: m, body frame; zero where none).
  int sphere[kClumpLaneSpheres][kClumpBlock];
  double localX[kClumpLaneSpheres][kClumpBlock], localY[kClumpLaneSpheres][kClumpBlock],
      localZ[kClumpLaneSpheres][kClumpBlock];

  // ---- per half step ----
  double qw[kClumpBlock], qx[kClumpBlock], qy[kClumpBlock], qz[kClumpBlock];  ///< q0 in, q out
  double lx[kClumpBlock], ly[kClumpBlock], lz[kClumpBlock];  ///< L at the half step (kg m^2/s, world)
  double wx[kClumpBlock], wy[kClumpBlock], wz[kClumpBlock];  ///< guess of w_mid in, w out (rad/s)
  double scalar[kClumpBlock];  ///< out: 1 where the lane needs the exact form
  double px[kClumpBlock], py[kClumpBlock], pz[kClumpBlock];  ///< centre of mass (m, world)
  /// The sphere centres of the first half step (m, world), per slot.
  double sphereX[kClumpLaneSpheres][kClumpBlock], sphereY[kClumpLaneSpheres][kClumpBlock],
      sphereZ[kClumpLaneSpheres][kClumpBlock];
  /// The world axis a = q e q* of the axisymmetric lanes after the first half step, which the
  /// second reads (the orientation does not change between them). Valid in the blocks whose
  /// lanes are all axisymmetric.
  double ax[kClumpBlock], ay[kClumpBlock], az[kClumpBlock];
};

}  // namespace dem
