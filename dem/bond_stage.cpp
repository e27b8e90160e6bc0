// The bond stage (computeBondForces, dem/bonds.h): per block of kBondBlockSize bonds, the
// gather of the ends' data, the lane kernels (bond_lanes.h), the scatter of the kept lanes'
// loads, and the hand-over of the other lanes to generalBond (bond_general.cpp).
#include <cmath>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "dem/bond_internal.h"
#include "dem/bond_lanes.h"
#include "dem/dem.h"
#include "dem/parallel.h"
#include "dem/world_state.h"

namespace dem {

namespace {

// The gather of the ends' data by groups of four lanes with AVX2 (GCC and Clang on x86-64):
// one load per particle vector, a 4 x 4 transpose, one store per row of four lanes, instead of
// a load and a store per coordinate and lane (12 % off the bond stage). A separate function
// with its own target (the hot functions' baseline build cannot hold AVX2 code), called where
// the processor has AVX2.
#if AGRIDEM_X86_AVX2

/// Rows x, y, z of four (x, y, z, *) vectors.
__attribute__((target("avx2"))) inline void storeRows3(__m256d d0, __m256d d1, __m256d d2, __m256d d3, double* rowX,
                                                        double* rowY, double* rowZ) {
  const __m256d xz01 = _mm256_unpacklo_pd(d0, d1), y01 = _mm256_unpackhi_pd(d0, d1);
  const __m256d xz23 = _mm256_unpacklo_pd(d2, d3), y23 = _mm256_unpackhi_pd(d2, d3);
  _mm256_storeu_pd(rowX, _mm256_permute2f128_pd(xz01, xz23, 0x20));
  _mm256_storeu_pd(rowY, _mm256_permute2f128_pd(y01, y23, 0x20));
  _mm256_storeu_pd(rowZ, _mm256_permute2f128_pd(xz01, xz23, 0x31));
}

/// The 3-vector at p as (x, y, z, *): with `Masked`, the fourth double is masked off (0), so
/// that nothing past the array's end is read; else it is the next vector's x (one plain load:
/// the masked load is the slower).
template <bool Masked>
__attribute__((target("avx2"))) inline __m256d load3(const double* p) {
  if constexpr (Masked) return _mm256_maskload_pd(p, _mm256_set_epi64x(0, -1, -1, -1));
  else return _mm256_loadu_pd(p);
}

/// Rows x, y, z of the four 3-vectors p[b[j]] - p[a[j]] (flat array p; a and b as offsets in
/// doubles, 3 times the particle index).
template <bool Masked>
__attribute__((target("avx2"))) inline void storeDifferenceRows(const double* p, const std::ptrdiff_t (&a)[4],
                                                                 const std::ptrdiff_t (&b)[4], double* rowX,
                                                                 double* rowY, double* rowZ) {
  storeRows3(_mm256_sub_pd(load3<Masked>(p + b[0]), load3<Masked>(p + a[0])),
             _mm256_sub_pd(load3<Masked>(p + b[1]), load3<Masked>(p + a[1])),
             _mm256_sub_pd(load3<Masked>(p + b[2]), load3<Masked>(p + a[2])),
             _mm256_sub_pd(load3<Masked>(p + b[3]), load3<Masked>(p + a[3])), rowX, rowY, rowZ);
}

/// Rows x, y, z of the four 3-vectors p[ends[j]] (offsets as above).
template <bool Masked>
__attribute__((target("avx2"))) inline void storeVectorRows(const double* p, const std::ptrdiff_t (&ends)[4],
                                                             double* rowX, double* rowY, double* rowZ) {
  storeRows3(load3<Masked>(p + ends[0]), load3<Masked>(p + ends[1]), load3<Masked>(p + ends[2]),
             load3<Masked>(p + ends[3]), rowX, rowY, rowZ);
}

/// Rows w, x, y, z (lanes c..c+3) of the four quaternions q[ends[j]] (flat array of Eigen's x, y,
/// z, w). The offsets 4 ends[j] in 64 bits (as int products, each took a sign extension of its
/// own), and the two ends by two calls rather than a loop over {a, b} (which kept its row
/// pointers in memory).
__attribute__((target("avx2"))) inline void storeQuatRows(const double* q, const int* ends,
                                                           double (&rows)[4][kBondBlockSize], int c) {
  const __m256d e0 = _mm256_loadu_pd(q + 4 * std::ptrdiff_t{ends[0]});
  const __m256d e1 = _mm256_loadu_pd(q + 4 * std::ptrdiff_t{ends[1]});
  const __m256d e2 = _mm256_loadu_pd(q + 4 * std::ptrdiff_t{ends[2]});
  const __m256d e3 = _mm256_loadu_pd(q + 4 * std::ptrdiff_t{ends[3]});
  const __m256d xz01 = _mm256_unpacklo_pd(e0, e1), yw01 = _mm256_unpackhi_pd(e0, e1);
  const __m256d xz23 = _mm256_unpacklo_pd(e2, e3), yw23 = _mm256_unpackhi_pd(e2, e3);
  _mm256_storeu_pd(rows[0] + c, _mm256_permute2f128_pd(yw01, yw23, 0x31));
  _mm256_storeu_pd(rows[1] + c, _mm256_permute2f128_pd(xz01, xz23, 0x20));
  _mm256_storeu_pd(rows[2] + c, _mm256_permute2f128_pd(yw01, yw23, 0x20));
  _mm256_storeu_pd(rows[3] + c, _mm256_permute2f128_pd(xz01, xz23, 0x31));
}

/// computeBondBlockLanes' gather for lanes [0, laneCount), laneCount a multiple of 4: x_B - x_A,
/// and with `spins` v_B - v_A, w_A, w_B, and with `quats` both orientations (flat arrays:
/// Vec3 three doubles, Quat x, y, z, w). `Masked` where an end is the last particle.
template <bool Masked>
__attribute__((target("avx2"))) void gatherFourLanesAvx2(const double* x, const double* v, const double* w,
                                                         const double* q, const int* endA, const int* endB,
                                                         int laneCount, bool spins, bool quats, BondGather& g) {
  for (int c = 0; c < laneCount; c += 4) {
    const int* a = endA + c;
    const int* b = endB + c;
    // The ends' offsets once for the three arrays (the index arithmetic per load was a third
    // of the gather's instructions).
    const std::ptrdiff_t offsetA[4] = {3 * std::ptrdiff_t{a[0]}, 3 * std::ptrdiff_t{a[1]}, 3 * std::ptrdiff_t{a[2]},
                                       3 * std::ptrdiff_t{a[3]}};
    const std::ptrdiff_t offsetB[4] = {3 * std::ptrdiff_t{b[0]}, 3 * std::ptrdiff_t{b[1]}, 3 * std::ptrdiff_t{b[2]},
                                       3 * std::ptrdiff_t{b[3]}};
    storeDifferenceRows<Masked>(x, offsetA, offsetB, g.dx + c, g.dy + c, g.dz + c);
    if (spins) {
      storeDifferenceRows<Masked>(v, offsetA, offsetB, g.dvx + c, g.dvy + c, g.dvz + c);
      storeVectorRows<Masked>(w, offsetA, g.wAx + c, g.wAy + c, g.wAz + c);
      storeVectorRows<Masked>(w, offsetB, g.wBx + c, g.wBy + c, g.wBz + c);
    }
    if (quats) {
      storeQuatRows(q, a, g.qA, c);
      storeQuatRows(q, b, g.qB, c);
    }
  }
}

/// Four lanes of rows x, y, z (from rowX ... + 0..3) as four (x, y, z, 0) vectors, lanes off
/// `mask` as zeros: the inverse of storeRows3.
__attribute__((target("avx2"))) inline void loadColumns3(const double* rowX, const double* rowY, const double* rowZ,
                                                          __m256d mask, __m256d (&v)[4]) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d rx = _mm256_and_pd(_mm256_loadu_pd(rowX), mask), ry = _mm256_and_pd(_mm256_loadu_pd(rowY), mask);
  const __m256d rz = _mm256_and_pd(_mm256_loadu_pd(rowZ), mask);
  const __m256d xy02 = _mm256_unpacklo_pd(rx, ry), xy13 = _mm256_unpackhi_pd(rx, ry);  // x0 y0 x2 y2, x1 y1 x3 y3
  const __m256d z02 = _mm256_unpacklo_pd(rz, zero), z13 = _mm256_unpackhi_pd(rz, zero);  // z0 0 z2 0, z1 0 z3 0
  v[0] = _mm256_permute2f128_pd(xy02, z02, 0x20);
  v[1] = _mm256_permute2f128_pd(xy13, z13, 0x20);
  v[2] = _mm256_permute2f128_pd(xy02, z02, 0x31);
  v[3] = _mm256_permute2f128_pd(xy13, z13, 0x31);
}

/// scatterBondBlock's scatter for lanes [0, laneCount), laneCount a multiple of 4: the loads
/// of the kept lanes (keep != 0) added to `sums` of their two ends, a vector load, add and
/// store per end and load (the other lanes add zeros); their strain energy and dashpot
/// dissipation (`power`, none if null) added to `elastic` and `damping`. Returns the number of
/// lanes kept.
__attribute__((target("avx2"))) int scatterFourLanesAvx2(const BondBlock& blk, const double* keep, const double* power,
                                                         int laneCount, EndLoadSum* sums, double* elastic,
                                                         double* damping) {
  const auto& f = blk.field;
  __m256d energySum = _mm256_setzero_pd(), powerSum = _mm256_setzero_pd();
  int keptCount = 0;
  for (int c = 0; c < laneCount; c += 4) {
    const __m256d mask = _mm256_cmp_pd(_mm256_loadu_pd(keep + c), _mm256_setzero_pd(), _CMP_NEQ_OQ);
    keptCount += __builtin_popcount(static_cast<unsigned>(_mm256_movemask_pd(mask)));
    energySum = _mm256_add_pd(energySum, _mm256_and_pd(_mm256_loadu_pd(f[kStrainEnergy] + c), mask));
    if (power) powerSum = _mm256_add_pd(powerSum, _mm256_and_pd(_mm256_loadu_pd(power + c), mask));
    __m256d forceOnB[4], torqueOnA[4], torqueOnB[4];
    loadColumns3(f[kForceOnBX] + c, f[kForceOnBX + 1] + c, f[kForceOnBX + 2] + c, mask, forceOnB);
    loadColumns3(f[kTorqueOnAX] + c, f[kTorqueOnAX + 1] + c, f[kTorqueOnAX + 2] + c, mask, torqueOnA);
    loadColumns3(f[kTorqueOnBX] + c, f[kTorqueOnBX + 1] + c, f[kTorqueOnBX + 2] + c, mask, torqueOnB);
    for (int j = 0; j < 4; ++j) {
      EndLoadSum& a = sums[blk.particleA[c + j]];
      EndLoadSum& b = sums[blk.particleB[c + j]];
      _mm256_store_pd(a.force, _mm256_sub_pd(_mm256_load_pd(a.force), forceOnB[j]));
      _mm256_store_pd(a.torque, _mm256_add_pd(_mm256_load_pd(a.torque), torqueOnA[j]));
      _mm256_store_pd(b.force, _mm256_add_pd(_mm256_load_pd(b.force), forceOnB[j]));
      _mm256_store_pd(b.torque, _mm256_add_pd(_mm256_load_pd(b.torque), torqueOnB[j]));
    }
  }
  alignas(32) double e[4], d[4];
  _mm256_store_pd(e, energySum);
  _mm256_store_pd(d, powerSum);
  *elastic += (e[0] + e[1]) + (e[2] + e[3]);
  *damping += (d[0] + d[1]) + (d[2] + d[3]);
  return keptCount;
}

/// Four (x, y, z, *) vectors as the twelve packed doubles of four 3-vectors.
__attribute__((target("avx2"))) inline void packFour3(__m256d r0, __m256d r1, __m256d r2, __m256d r3, __m256d& p0,
                                                       __m256d& p1, __m256d& p2) {
  // p0 = x0 y0 z0 x1, p1 = y1 z1 x2 y2, p2 = z2 x3 y3 z3.
  p0 = _mm256_blend_pd(r0, _mm256_permute4x64_pd(r1, 0x00), 0x8);
  p1 = _mm256_blend_pd(_mm256_permute4x64_pd(r1, 0x09), _mm256_permute4x64_pd(r2, 0x40), 0xc);
  p2 = _mm256_blend_pd(_mm256_permute4x64_pd(r2, 0x02), _mm256_permute4x64_pd(r3, 0x90), 0xe);
}

/// The vectorised scatter's sums added to the particles' loads (flat arrays of packed
/// 3-vectors), four particles at a time, and zeroed for the next step.
__attribute__((target("avx2"))) void addEndLoadSums(int particleCount, EndLoadSum* sums, double* force,
                                                    double* torque) {
  const __m256d zero = _mm256_setzero_pd();
  int i = 0;
  for (; i + 4 <= particleCount; i += 4) {
    EndLoadSum* q = sums + i;
    __m256d f0, f1, f2, t0, t1, t2;
    packFour3(_mm256_load_pd(q[0].force), _mm256_load_pd(q[1].force), _mm256_load_pd(q[2].force),
              _mm256_load_pd(q[3].force), f0, f1, f2);
    packFour3(_mm256_load_pd(q[0].torque), _mm256_load_pd(q[1].torque), _mm256_load_pd(q[2].torque),
              _mm256_load_pd(q[3].torque), t0, t1, t2);
    double* fp = force + 3 * i;
    double* tp = torque + 3 * i;
    _mm256_storeu_pd(fp, _mm256_add_pd(_mm256_loadu_pd(fp), f0));
    _mm256_storeu_pd(fp + 4, _mm256_add_pd(_mm256_loadu_pd(fp + 4), f1));
    _mm256_storeu_pd(fp + 8, _mm256_add_pd(_mm256_loadu_pd(fp + 8), f2));
    _mm256_storeu_pd(tp, _mm256_add_pd(_mm256_loadu_pd(tp), t0));
    _mm256_storeu_pd(tp + 4, _mm256_add_pd(_mm256_loadu_pd(tp + 4), t1));
    _mm256_storeu_pd(tp + 8, _mm256_add_pd(_mm256_loadu_pd(tp + 8), t2));
    for (int j = 0; j < 4; ++j) {
      _mm256_store_pd(q[j].force, zero);
      _mm256_store_pd(q[j].torque, zero);
    }
  }
  for (; i < particleCount; ++i) {
    EndLoadSum& sum = sums[i];
    for (int a = 0; a < 3; ++a) {
      force[3 * i + a] += sum.force[a];
      torque[3 * i + a] += sum.torque[a];
    }
    sum = EndLoadSum{};
  }
}
#endif

/// The first part of a block (blocks on the threads: it writes only its block): gather the
/// ends, run the lane kernels over the lanes in groups of Group (bond_lanes.h), and mark the
/// lanes they kept (BondBlock::keep). Inlined into computeBondBlockLanes and
/// computeBondBlockLanesInFours.
template <int Group>
AGRIDEM_ALWAYS_INLINE void blockLanes(WorldState& s, int blockIndex, bool anyDamped) {
  BondTable& bt = s.bonds;
  BondBlock& blk = bt.blocks[blockIndex];
  const int count = blk.laneCount;
  const Vec3* position = s.position.data();
  const Vec3* velocity = s.velocity.data();
  const Vec3* angularVelocity = s.angularVelocity.data();
  const Quat* orientation = s.orientation.data();
  BondGather g;
  const bool parallel = blk.parallelLaneCount > 0, timoshenko = blk.timoshenkoLaneCount > 0;
  // Gather. A lane of another kind (or broken) is computed from its particles' data as well
  // and dropped. Groups of four lanes by the AVX2 transpose where the processor has it, the
  // rest (and everything elsewhere) one lane at a time.
  const double* x = position->data();
  const double* v = velocity->data();
  const double* w = angularVelocity->data();
  const double* q = orientation->coeffs().data();  // x, y, z, w
  const bool spins = parallel || anyDamped;
  // The orientations: for the Timoshenko kernel's end frames, and to turn attachment points.
  const bool offsets = blk.offsetCount > 0;
  const bool quats = timoshenko || offsets;
  int gathered = 0;
#if AGRIDEM_X86_AVX2
  if (cpuHasAvx2()) {
    gathered = count - count % 4;
    if (blk.maxParticle + 1 < static_cast<int>(s.position.size()))
      gatherFourLanesAvx2<false>(x, v, w, q, blk.particleA, blk.particleB, gathered, spins, quats, g);
    else
      gatherFourLanesAvx2<true>(x, v, w, q, blk.particleA, blk.particleB, gathered, spins, quats, g);
  }
#endif
  for (int c = gathered; c < count; ++c) {
    const int a = 3 * blk.particleA[c], b = 3 * blk.particleB[c];
    g.dx[c] = x[b] - x[a];
    g.dy[c] = x[b + 1] - x[a + 1];
    g.dz[c] = x[b + 2] - x[a + 2];
    if (spins) {
      g.dvx[c] = v[b] - v[a];
      g.dvy[c] = v[b + 1] - v[a + 1];
      g.dvz[c] = v[b + 2] - v[a + 2];
      g.wAx[c] = w[a];
      g.wAy[c] = w[a + 1];
      g.wAz[c] = w[a + 2];
      g.wBx[c] = w[b];
      g.wBy[c] = w[b + 1];
      g.wBz[c] = w[b + 2];
    }
    if (quats) {
      const int qa = 4 * blk.particleA[c], qb = 4 * blk.particleB[c];
      for (int k = 0; k < 4; ++k) {
        // Rows w, x, y, z from Eigen's x, y, z, w.
        g.qA[k][c] = q[qa + (k + 3) % 4];
        g.qB[k][c] = q[qb + (k + 3) % 4];
      }
    }
  }
  // The lanes past the last bond, up to a whole group, get a copy of its data.
  g.laneCount = (count + Group - 1) / Group * Group;
  for (int c = count; c < g.laneCount; ++c) {
    for (double* row : {g.dx, g.dy, g.dz, g.dvx, g.dvy, g.dvz, g.wAx, g.wAy, g.wAz, g.wBx, g.wBy, g.wBz})
      row[c] = row[count - 1];
    for (int k = 0; k < 4; ++k) {
      g.qA[k][c] = g.qA[k][count - 1];
      g.qB[k][c] = g.qB[k][count - 1];
    }
  }
  const double dt = s.dt;
  // The kernels write every lane of their rows. Saved first: in a block of both laws, the
  // loads that the Timoshenko kernel overwrites in the lanes that the parallel one kept.
  constexpr int kLoadRows = kBondFieldCount - kForceOnBX;
  auto& f = blk.field;
  // g.keep and g.dampingPower end as the lanes kept by a lane kernel and their dashpot
  // dissipation: a kernel's own output in a block of one law; a block of both laws merges the
  // parallel kernel's into the Timoshenko kernel's.
  if (!parallel && !timoshenko) {
    for (int c = 0; c < count; ++c) g.keep[c] = 0.0;
  }
  if (parallel) {
    for (int c = 0; c < g.laneCount; ++c) g.keep[c] = blk.lane[c] == BondLane::ParallelLanes ? 1.0 : 0.0;
    // The history copy, the dashpots and the clumps' arms as template arguments (bond_lanes.h).
    const int variant = (bt.historyOffset == 0 ? 0 : 4) + (anyDamped ? 2 : 0) + (offsets ? 1 : 0);
    switch (variant) {
      case 0: parallelLanes<Group, 0, false, false>(blk, g, dt); break;
      case 1: parallelLanes<Group, 0, false, true>(blk, g, dt); break;
      case 2: parallelLanes<Group, 0, true, false>(blk, g, dt); break;
      case 3: parallelLanes<Group, 0, true, true>(blk, g, dt); break;
      case 4: parallelLanes<Group, kHistoryRows, false, false>(blk, g, dt); break;
      case 5: parallelLanes<Group, kHistoryRows, false, true>(blk, g, dt); break;
      case 6: parallelLanes<Group, kHistoryRows, true, false>(blk, g, dt); break;
      default: parallelLanes<Group, kHistoryRows, true, true>(blk, g, dt); break;
    }
  }
  if (timoshenko) {
    double savedLoads[kLoadRows][kBondBlockSize];
    // The dashpot loads that the parallel kernel wrote into the history copy of the step,
    // which the Timoshenko kernel overwrites too where damped (for the books only).
    constexpr int kDampingRows = 6;
    const int dampingRow = kDampingForceX + (kHistoryRows - bt.historyOffset);
    double savedDamping[kDampingRows][kBondBlockSize];
    double parallelKept[kBondBlockSize], parallelPower[kBondBlockSize];
    if (parallel) {
      for (int c = 0; c < count; ++c) {
        parallelKept[c] = g.keep[c];
        parallelPower[c] = anyDamped ? g.dampingPower[c] : 0.0;
      }
      for (int r = 0; r < kLoadRows; ++r)
        for (int c = 0; c < count; ++c) savedLoads[r][c] = f[kForceOnBX + r][c];
      if (anyDamped)
        for (int r = 0; r < kDampingRows; ++r)
          for (int c = 0; c < count; ++c) savedDamping[r][c] = f[dampingRow + r][c];
    }
    for (int c = 0; c < g.laneCount; ++c) g.keep[c] = blk.lane[c] == BondLane::TimoshenkoLanes ? 1.0 : 0.0;
    if (anyDamped) {
      if (bt.historyOffset == 0) {
        if (offsets) timoshenkoLanes<Group, 0, true, true>(blk, g, dt);
        else timoshenkoLanes<Group, 0, true, false>(blk, g, dt);
      } else {
        if (offsets) timoshenkoLanes<Group, kHistoryRows, true, true>(blk, g, dt);
        else timoshenkoLanes<Group, kHistoryRows, true, false>(blk, g, dt);
      }
    } else {  // no history read or written
      if (offsets) timoshenkoLanes<Group, 0, false, true>(blk, g, dt);
      else timoshenkoLanes<Group, 0, false, false>(blk, g, dt);
    }
    if (parallel) {
      // The Timoshenko kernel wrote the loads of every lane: the parallel ones kept get theirs back.
      for (int c = 0; c < count; ++c) {
        if (g.keep[c] != 0.0 || parallelKept[c] == 0.0) continue;
        g.keep[c] = 1.0;
        g.dampingPower[c] = parallelPower[c];
        for (int r = 0; r < kLoadRows; ++r) f[kForceOnBX + r][c] = savedLoads[r][c];
        if (anyDamped)
          for (int r = 0; r < kDampingRows; ++r) f[dampingRow + r][c] = savedDamping[r][c];
      }
    }
  }
  // The lanes kept and their dissipation, for scatterBondBlock.
  for (int c = 0; c < count; ++c) {
    blk.keep[c] = g.keep[c];
    blk.dampingPower[c] = anyDamped ? g.dampingPower[c] : 0.0;
  }
}

/// The first part of a block in groups of eight lanes (one AVX-512 vector; SSE2 loops in the
/// baseline build). Built for x86-64-v4 and x86-64-v3 besides the baseline
/// (AGRIDEM_HOT_CLONES): the lane loops then run eight bonds at a time, or four in each of two
/// iterations (the v3 build runs only where a test asks for groups of eight on a processor
/// without AVX-512; computeBondBlockLanesInFours runs there otherwise).
AGRIDEM_HOT_CLONES void computeBondBlockLanes(WorldState& s, int blockIndex, bool anyDamped) {
  blockLanes<kLaneGroup>(s, blockIndex, anyDamped);
}

#if AGRIDEM_LANE_GROUPS_OF_FOUR
/// The first part of a block in groups of four lanes, one AVX2 vector, for the processors
/// that run the x86-64-v3 build (a function of its own for that target, called instead of
/// computeBondBlockLanes, so that the other builds keep their code).
__attribute__((target("arch=x86-64-v3"), noinline)) void computeBondBlockLanesInFours(WorldState& s, int blockIndex,
                                                                                      bool anyDamped) {
  blockLanes<4>(s, blockIndex, anyDamped);
}
#endif

/// Test hook (setBondLaneGroupForTests): the lanes' group, 0 = the processor's.
int laneGroupForTests = 0;

#if AGRIDEM_LANE_GROUPS_OF_FOUR
/// Whether the blocks' first part runs in groups of four lanes (computeBondBlockLanesInFours).
bool laneGroupsOfFour() {
  return laneGroupForTests != 0 ? laneGroupForTests == 4 && cpuCanRunLaneGroupsOfFour() : cpuRunsX86_64V3Build();
}
#endif

/// The second part of a block (in block order, on one thread: it adds to the particles' loads
/// and may break bonds): the kept lanes' loads added to the particles, the others handed to
/// generalBond, in bond order.
void scatterBondBlock(WorldState& s, int blockIndex, bool anyDamped, BondTotals& totals) {
  BondTable& bt = s.bonds;
  BondBlock& blk = bt.blocks[blockIndex];
  const int count = blk.laneCount;
  const auto& f = blk.field;
  const double* kept = blk.keep;
  const double* power = anyDamped ? blk.dampingPower : nullptr;
  // Scatter: groups of four lanes into bt.endLoadSums where the processor has AVX2, the rest
  // one lane at a time into the same sums there (the same adds as the vector ones: a lane's
  // loads take one way wherever compactBondLanes puts it), and into the particles' loads
  // elsewhere. The energy and dissipation are summed locally: summed bond by bond into
  // `totals` (in memory), they made a chain of dependent adds through the loop.
  int vectorLanes = 0, keptCount = 0;
  double elastic = 0.0, damping = 0.0;
  bool intoSums = false;
#if AGRIDEM_X86_AVX2
  if (cpuHasAvx2()) {
    vectorLanes = count - count % 4;
    keptCount = scatterFourLanesAvx2(blk, kept, power, vectorLanes, bt.endLoadSums.data(), &elastic, &damping);
    intoSums = true;
  }
#endif
  Vec3* force = s.force.data();
  Vec3* torque = s.torque.data();
  for (int c = vectorLanes; c < count; ++c) {
    if (kept[c] == 0.0) continue;
    ++keptCount;
    elastic += f[kStrainEnergy][c];
    if (power) damping += power[c];
    const int a = blk.particleA[c], b = blk.particleB[c];
    if (intoSums) {
      EndLoadSum& sumA = bt.endLoadSums[static_cast<size_t>(a)];
      EndLoadSum& sumB = bt.endLoadSums[static_cast<size_t>(b)];
      for (int i = 0; i < 3; ++i) {
        sumA.force[i] -= f[kForceOnBX + i][c];
        sumA.torque[i] += f[kTorqueOnAX + i][c];
        sumB.force[i] += f[kForceOnBX + i][c];
        sumB.torque[i] += f[kTorqueOnBX + i][c];
      }
      continue;
    }
    const Vec3 forceOnB(f[kForceOnBX][c], f[kForceOnBX + 1][c], f[kForceOnBX + 2][c]);
    force[a] -= forceOnB;
    force[b] += forceOnB;
    torque[a] += Vec3(f[kTorqueOnAX][c], f[kTorqueOnAX + 1][c], f[kTorqueOnAX + 2][c]);
    torque[b] += Vec3(f[kTorqueOnBX][c], f[kTorqueOnBX + 1][c], f[kTorqueOnBX + 2][c]);
  }
  totals.elastic += elastic;
  totals.damping += damping;
  bt.laneBondSteps += keptCount;
  // The lanes that no lane kernel kept, to the general kernel (which may break a bond and
  // change the block's counts).
  if (keptCount != blk.parallelLaneCount + blk.timoshenkoLaneCount || blk.generalCount > 0) {
    for (int c = 0; c < count; ++c)
      if (kept[c] == 0.0 && blk.lane[c] != BondLane::Inactive) generalBond(s, blk.bond[c], blk, c, totals);
  }
}

}  // namespace

void computeBondForces(WorldState& s) {
  BondTable& bt = s.bonds;
  bt.events.clear();
  bt.loadsCurrent = false;
  s.energy.bondElastic = 0.0;
  if (bt.particleA.empty()) return;
  // Dashpots in any bond type: the Timoshenko lanes gather velocities only then.
  bool anyDamped = false;
  for (const BondTypeDef& t : s.def.bondTypes) anyDamped = anyDamped || t.dampingCoefficient > 0.0;
  compactBondLanes(bt);  // the broken bonds' lanes out, once a group of them has gathered
  BondTotals totals;
  const int blockCount = static_cast<int>(bt.blocks.size());
  if (bt.generalKernelOnly) {
    for (int i = 0; i < blockCount; ++i) {
      BondBlock& blk = bt.blocks[i];
      for (int c = 0; c < blk.laneCount; ++c)
        if (blk.lane[c] != BondLane::Inactive) generalBond(s, blk.bond[c], blk, c, totals);
    }
  } else {
    // The lane kernels of the blocks on the threads (each writes its block only), then the
    // adds to the particles and the hand-overs in block order on this thread: the same
    // operations in the same order for every thread count.
#if AGRIDEM_LANE_GROUPS_OF_FOUR
    if (laneGroupsOfFour()) {
      forEachChunk(blockCount, stageThreads(s, static_cast<int>(bt.particleA.size())),
                   [&](int i) { computeBondBlockLanesInFours(s, i, anyDamped); });
    } else
#endif
      forEachChunk(blockCount, stageThreads(s, static_cast<int>(bt.particleA.size())),
                   [&](int i) { computeBondBlockLanes(s, i, anyDamped); });
    for (int i = 0; i < blockCount; ++i) scatterBondBlock(s, i, anyDamped, totals);
  }
#if AGRIDEM_X86_AVX2
  if (cpuHasAvx2())
    addEndLoadSums(static_cast<int>(bt.endLoadSums.size()), bt.endLoadSums.data(), s.force.data()->data(),
                   s.torque.data()->data());
#endif
  bt.historyOffset = kHistoryRows - bt.historyOffset;  // this step's history is now current
  s.energy.bondElastic = totals.elastic;
  s.energy.dissipatedBondDamping += totals.damping;
  s.energy.lostBondBreakage += totals.breakage;
}

void setBondLaneGroupForTests(int group) { laneGroupForTests = group; }

void updateBondLoads(WorldState& s) {
  BondTable& bt = s.bonds;
  if (bt.loadsCurrent) return;
  const int n = static_cast<int>(bt.particleA.size());
  for (int k = 0; k < n; ++k) {
    BondLoads& L = bt.loads[k];
    if (bt.state[k] != BondState::Intact) {
      L = BondLoads{};
      continue;
    }
    int c = 0;
    const auto& f = blockOfBond(bt, k, &c).field;
    L.forceOnB = Vec3(f[kForceOnBX][c], f[kForceOnBX + 1][c], f[kForceOnBX + 2][c]);
    L.forceOnA = -L.forceOnB;
    L.torqueOnA = Vec3(f[kTorqueOnAX][c], f[kTorqueOnAX + 1][c], f[kTorqueOnAX + 2][c]);
    L.torqueOnB = Vec3(f[kTorqueOnBX][c], f[kTorqueOnBX + 1][c], f[kTorqueOnBX + 2][c]);
    L.axialForce = f[kAxialForce][c];
    if (s.def.bondTypes[bt.type[k]].law == BondLaw::ParallelBond) {
      // The parallel bond's elastic shear force and moments are its history of the step.
      const int h = bt.historyOffset;
      const auto norm3 = [&](int row) {
        return std::sqrt(f[row][c] * f[row][c] + f[row + 1][c] * f[row + 1][c] + f[row + 2][c] * f[row + 2][c]);
      };
      L.shearForce = norm3(kShearForceX + h);
      L.bendingMoment = norm3(kBendingMomentX + h);
      L.torsion = std::abs(f[kTwistMoment + h][c]);
    } else {
      L.shearForce = f[kShearMagnitude][c];
      L.torsion = f[kTorsion][c];
      L.bendingMoment = f[kBendingMagnitude][c];
    }
    L.strainEnergy = f[kStrainEnergy][c];
  }
  bt.loadsCurrent = true;
}

void applyParticleLoads(WorldState& s) {
  if (s.loadForce.empty()) return;
  const size_t n = s.position.size();
  for (size_t i = 0; i < n; ++i) {
    s.force[i] += s.loadForce[i];
    s.torque[i] += s.loadTorque[i];
  }
}

}  // namespace dem
