// The spin of clumps (multi-sphere particles) in the integrator's two half steps, after the
// straight loops over the coordinates have done their translation (dem/world.cpp).
//
// Scheme (docs/dem.md, "Integration"): the angular momentum L is advanced in the world frame;
// the orientation by q = exp(dt w_mid) q0 with w_mid = I_world(q_mid)^-1 L_half and
// q_mid = exp(dt/2 w_mid) q0, solved by fixed-point iteration to round-off (the implicit
// midpoint rule: second order, time-reversible). I_world(q)^-1 v = q (I_body^-1 (q* v q)) q*.
//
// An axisymmetric clump (two equal principal moments, as every clump of spheres on one line:
// the study's two-sphere bark particles) instead takes the exact torque-free turn under the
// constant L_half: with I_perp, I_ax its moments and e its axis in the body frame,
// q = exp(dt L / I_perp) q0 exp(dt (1/I_ax - 1/I_perp) (a.L) e), a = q0 e q0* (the axis in the
// world frame; a.L is constant in the free motion). No iteration; the splitting (kick, exact
// free turn, kick) is second order and time-reversible as well, and exact for a free clump.
//
// The clumps run in blocks of kClumpBlock lanes (SoA rows gathered from the particle state),
// the lane loops written as straight code so that GCC runs four or eight clumps at once. Each
// lane iterates until its own w_mid has converged (a lane that has stops changing), so a
// clump's result does not depend on which clumps share its block. A lane whose turn in the
// step is 0.01 rad or more, where the series form of exp() would no longer be exact to
// round-off, is done again by the scalar form with the exact rotation (clumpTurnScalar).
#include <algorithm>
#include <cmath>

#include "dem/lane_math.h"
#include "dem/parallel.h"
#include "dem/world_state.h"

namespace dem {

namespace {

constexpr int kClumpBlock = 32;  ///< clumps a block (also the unit of work of a thread)
constexpr int kClumpGroup = 8;  ///< lanes per group: one loop of fixed length (as the bond lanes)
static_assert(kClumpBlock % kClumpGroup == 0);
constexpr int kMaxSpinIterations = 6;
/// Convergence of w_mid: |w_k+1 - w_k|^2 <= this times (1 + |w_k+1|^2) (unit: 1, with w in rad/s).
constexpr double kSpinTolerance = 1e-28;
/// Largest squared rotation angle (rad^2) of exp() by its series (to a^4; quatFromRotationVector).
constexpr double kSeriesAngle2 = 1e-4;

/// I^-1 v for a symmetric inverse inertia given as xx, yy, zz, xy, xz, yz.
AGRIDEM_ALWAYS_INLINE V3 applySymmetric(const double (&m)[6], const V3& v) {
  return {m[0] * v.x + m[3] * v.y + m[4] * v.z, m[3] * v.x + m[1] * v.y + m[5] * v.z,
          m[4] * v.x + m[5] * v.y + m[2] * v.z};
}

/// exp(phi) as a quaternion by quatFromRotationVector's series (|phi|^2 < kSeriesAngle2).
AGRIDEM_ALWAYS_INLINE Q4 seriesExp(const V3& phi) {
  const double angle2 = dot(phi, phi);
  const double c = 1.0 - angle2 * (1.0 / 8.0) + angle2 * angle2 * (1.0 / 384.0);
  const double k = 0.5 - angle2 * (1.0 / 48.0) + angle2 * angle2 * (1.0 / 3840.0);
  return {c, k * phi.x, k * phi.y, k * phi.z};
}

/// The clump data of a block's lanes.
struct ClumpGather {
  int laneCount = 0;  ///< whole groups; the lanes past the last clump repeat it (dropped)
  double qw[kClumpBlock], qx[kClumpBlock], qy[kClumpBlock], qz[kClumpBlock];  ///< q0 in, q out
  double lx[kClumpBlock], ly[kClumpBlock], lz[kClumpBlock];  ///< L at the half step (kg m^2/s, world)
  double wx[kClumpBlock], wy[kClumpBlock], wz[kClumpBlock];  ///< guess of w_mid in, w out (rad/s)
  double inv[6][kClumpBlock];     ///< body-frame I^-1 as xx, yy, zz, xy, xz, yz (1/(kg m^2))
  double scalar[kClumpBlock];     ///< out: 1 where the lane needs the exact form
  /// The lanes' ClumpAxis (WorldState::clumpAxes), and how many lanes are axisymmetric.
  int axisymmetricCount = 0;
  bool axisymmetric[kClumpBlock] = {};  // initialised: the struct is copied whole (a block of both kinds)
  double ex[kClumpBlock], ey[kClumpBlock], ez[kClumpBlock];  ///< the axis e (body frame)
  double invPerp[kClumpBlock], invAxExcess[kClumpBlock];      ///< 1/I_perp, 1/I_ax - 1/I_perp
};

/// Relative spread of moments, and of products of inertia against the largest moment, below
/// which a clump counts as axisymmetric. The template's quadrature (dem/templates.cpp) gives a
/// union of spheres on one line its two equal moments to about 1e-14 and its products of
/// inertia to about 1e-19 of the moments (round-off of the grid sums); the axisymmetric turn
/// then takes the two moments' mean: a change of the inertia far below the quadrature's own
/// error (about 1e-5).
constexpr double kAxisymmetricTolerance = 1e-12;

/// The ClumpAxis of a body-frame inverse inertia m: axisymmetric where m is diagonal with two
/// equal entries (to kAxisymmetricTolerance), the axis that of the third (z for three equal).
ClumpAxis clumpAxisOf(const Mat3& m) {
  ClumpAxis out;
  const double largest = m.diagonal().cwiseAbs().maxCoeff();
  const double offDiagonal = std::max({std::abs(m(0, 1)), std::abs(m(0, 2)), std::abs(m(1, 2))});
  if (!(largest > 0.0) || offDiagonal > kAxisymmetricTolerance * largest) return out;
  for (int k = 2; k >= 0; --k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    if (std::abs(m(i, i) - m(j, j)) > kAxisymmetricTolerance * largest) continue;
    out.axisymmetric = true;
    out.axis = Vec3::Unit(k);
    out.invPerp = 0.5 * (m(i, i) + m(j, j));
    out.invAxExcess = m(k, k) - out.invPerp;
    return out;
  }
  return out;
}

AGRIDEM_ALWAYS_INLINE Q4 laneQuat(const ClumpGather& g, int c) { return {g.qw[c], g.qx[c], g.qy[c], g.qz[c]}; }
AGRIDEM_ALWAYS_INLINE V3 laneL(const ClumpGather& g, int c) { return {g.lx[c], g.ly[c], g.lz[c]}; }
AGRIDEM_ALWAYS_INLINE void laneInverse(const ClumpGather& g, int c, double (&m)[6]) {
  for (int r = 0; r < 6; ++r) m[r] = g.inv[r][c];
}

/// The turn of a block's lanes (integrateClumpsHalf1): w_mid by fixed-point iteration, then
/// q = normalise(exp(dt w_mid) q0) and w = I_world(q)^-1 L. Built for x86-64-v4 and -v3 too.
AGRIDEM_HOT_CLONES void turnClumpLanes(ClumpGather& g, double dt) {
  const double halfDt = 0.5 * dt;
  double open[kClumpBlock];  // 1 while the lane's w_mid has not converged
  for (int c = 0; c < g.laneCount; ++c) {
    open[c] = 1.0;
    g.scalar[c] = 0.0;
  }
  for (int iteration = 0; iteration < kMaxSpinIterations; ++iteration) {
    int openCount = 0;  // an integer sum: a floating-point max would keep the loop scalar
    for (int c0 = 0; c0 < g.laneCount; c0 += kClumpGroup)
    for (int c = c0; c < c0 + kClumpGroup; ++c) {
      const V3 w{g.wx[c], g.wy[c], g.wz[c]};
      const V3 half = halfDt * w;
      const Q4 mid = seriesExp(half) * laneQuat(g, c);
      double m[6];
      laneInverse(g, c, m);
      const V3 next = rotate(mid, applySymmetric(m, rotate(conj(mid), laneL(g, c))));
      const V3 change = next - w;
      const bool active = open[c] != 0.0;
      // A converged lane keeps its w_mid (selects, no branch: the loop stays vectorised).
      g.wx[c] = active ? next.x : w.x;
      g.wy[c] = active ? next.y : w.y;
      g.wz[c] = active ? next.z : w.z;
      const bool done = dot(change, change) <= kSpinTolerance * (1.0 + dot(next, next));
      const bool stillOpen = active & !done;
      open[c] = stillOpen ? 1.0 : 0.0;
      g.scalar[c] = (g.scalar[c] != 0.0) | (active & (dot(half, half) >= kSeriesAngle2)) ? 1.0 : 0.0;
      openCount += stillOpen;
    }
    if (openCount == 0) break;
  }
  for (int c0 = 0; c0 < g.laneCount; c0 += kClumpGroup)
  for (int c = c0; c < c0 + kClumpGroup; ++c) {
    const V3 turn = dt * V3{g.wx[c], g.wy[c], g.wz[c]};
    const Q4 q = seriesExp(turn) * laneQuat(g, c);
    const double invNorm = 1.0 / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    const Q4 unit{invNorm * q.w, invNorm * q.x, invNorm * q.y, invNorm * q.z};
    double m[6];
    laneInverse(g, c, m);
    const V3 w = rotate(unit, applySymmetric(m, rotate(conj(unit), laneL(g, c))));
    g.qw[c] = unit.w;
    g.qx[c] = unit.x;
    g.qy[c] = unit.y;
    g.qz[c] = unit.z;
    g.wx[c] = w.x;
    g.wy[c] = w.y;
    g.wz[c] = w.z;
    g.scalar[c] = (g.scalar[c] != 0.0) | (dot(turn, turn) >= kSeriesAngle2) ? 1.0 : 0.0;
  }
}

/// I_world(q)^-1 L of an axisymmetric lane: L / I_perp + (1/I_ax - 1/I_perp) (a.L) a with
/// a = q e q* (one turn of a vector instead of applySymmetric between two).
AGRIDEM_ALWAYS_INLINE V3 axisymmetricSpin(const ClumpGather& g, int c, const Q4& q, const V3& L) {
  const V3 a = rotate(q, V3{g.ex[c], g.ey[c], g.ez[c]});
  return g.invPerp[c] * L + (g.invAxExcess[c] * dot(a, L)) * a;
}

/// The exact free turn of a block's axisymmetric lanes (integrateClumpsHalf1): q =
/// normalise(exp(dt L/I_perp) q0 exp(dt (1/I_ax - 1/I_perp) (a.L) e)), then w = I_world(q)^-1 L
/// (axisymmetricSpin). Built for x86-64-v4 and -v3 too.
AGRIDEM_HOT_CLONES void turnAxisymmetricLanes(ClumpGather& g, double dt) {
  for (int c0 = 0; c0 < g.laneCount; c0 += kClumpGroup)
  for (int c = c0; c < c0 + kClumpGroup; ++c) {
    const Q4 q0 = laneQuat(g, c);
    const V3 L = laneL(g, c), e{g.ex[c], g.ey[c], g.ez[c]};
    const V3 worldTurn = (dt * g.invPerp[c]) * L;
    const V3 bodyTurn = (dt * g.invAxExcess[c] * dot(rotate(q0, e), L)) * e;
    const Q4 q = seriesExp(worldTurn) * q0 * seriesExp(bodyTurn);
    const double invNorm = 1.0 / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    const Q4 unit{invNorm * q.w, invNorm * q.x, invNorm * q.y, invNorm * q.z};
    const V3 w = axisymmetricSpin(g, c, unit, L);
    g.qw[c] = unit.w;
    g.qx[c] = unit.x;
    g.qy[c] = unit.y;
    g.qz[c] = unit.z;
    g.wx[c] = w.x;
    g.wy[c] = w.y;
    g.wz[c] = w.z;
    g.scalar[c] = (dot(worldTurn, worldTurn) >= kSeriesAngle2) | (dot(bodyTurn, bodyTurn) >= kSeriesAngle2) ? 1.0 : 0.0;
  }
}

/// w = I_world(q)^-1 L of a block's lanes (integrateClumpsHalf2).
AGRIDEM_HOT_CLONES void spinClumpLanes(ClumpGather& g) {
  for (int c0 = 0; c0 < g.laneCount; c0 += kClumpGroup)
  for (int c = c0; c < c0 + kClumpGroup; ++c) {
    const Q4 q = laneQuat(g, c);
    double m[6];
    laneInverse(g, c, m);
    const V3 w = rotate(q, applySymmetric(m, rotate(conj(q), laneL(g, c))));
    g.wx[c] = w.x;
    g.wy[c] = w.y;
    g.wz[c] = w.z;
  }
}

/// w = I_world(q)^-1 L of a block's axisymmetric lanes (integrateClumpsHalf2).
AGRIDEM_HOT_CLONES void spinAxisymmetricLanes(ClumpGather& g) {
  for (int c0 = 0; c0 < g.laneCount; c0 += kClumpGroup)
  for (int c = c0; c < c0 + kClumpGroup; ++c) {
    const V3 w = axisymmetricSpin(g, c, laneQuat(g, c), laneL(g, c));
    g.wx[c] = w.x;
    g.wy[c] = w.y;
    g.wz[c] = w.z;
  }
}

/// Clumps [first, first + count) of s.clumpParticles into the lanes, with `guess` as the first
/// w (null: the particles' angular velocity); the lanes past `count` up to a whole group
/// repeat the last clump. With their ClumpAxis: the axisymmetric lanes' I^-1 rows are zeros
/// (their lane functions do not read them; in a block of both kinds the other lane function
/// computes them and drops them).
void gatherClumps(const WorldState& s, int first, int count, const Vec3* guess, ClumpGather& g) {
  g.laneCount = (count + kClumpGroup - 1) / kClumpGroup * kClumpGroup;
  g.axisymmetricCount = 0;
  for (int c = 0; c < g.laneCount; ++c) {
    const int j = first + (c < count ? c : count - 1);
    const int i = s.clumpParticles[j];
    const Quat& q = s.orientation[i];
    const Vec3& L = s.angularMomentum[i];
    const Vec3& w = guess ? guess[j] : s.angularVelocity[i];
    g.qw[c] = q.w();
    g.qx[c] = q.x();
    g.qy[c] = q.y();
    g.qz[c] = q.z();
    g.lx[c] = L.x();
    g.ly[c] = L.y();
    g.lz[c] = L.z();
    g.wx[c] = w.x();
    g.wy[c] = w.y();
    g.wz[c] = w.z();
    const ClumpAxis& axis = s.clumpAxes[j];
    g.axisymmetric[c] = axis.axisymmetric;
    g.axisymmetricCount += axis.axisymmetric ? 1 : 0;
    g.ex[c] = axis.axis.x();
    g.ey[c] = axis.axis.y();
    g.ez[c] = axis.axis.z();
    g.invPerp[c] = axis.invPerp;
    g.invAxExcess[c] = axis.invAxExcess;
    if (axis.axisymmetric) {
      for (int r = 0; r < 6; ++r) g.inv[r][c] = 0.0;
      continue;
    }
    const Mat3& m = s.invInertiaBody[i];
    const double inv[6] = {m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(0, 2), m(1, 2)};
    for (int r = 0; r < 6; ++r) g.inv[r][c] = inv[r];
  }
}

/// The sphere centres of clump i from its position and orientation.
void placeClumpSpheres(WorldState& s, int i) {
  const Mat3 r = s.orientation[i].toRotationMatrix();
  for (int k = s.firstSphere[i]; k < s.firstSphere[i + 1]; ++k) s.spherePos[k] = s.position[i] + r * s.sphereLocal[k];
}

/// The scheme of the file header for one clump, with Eigen and the exact rotation of
/// quatFromRotationVector: the lanes that turn too far for the series.
void clumpTurnScalar(WorldState& s, int i, const ClumpAxis& axis, Vec3 wMid) {
  const double dt = s.dt, halfDt = 0.5 * s.dt;
  const Quat q0 = s.orientation[i];
  const Vec3& L = s.angularMomentum[i];
  const Mat3& invInertiaBody = s.invInertiaBody[i];
  if (axis.axisymmetric) {
    const Vec3 bodyTurn = (dt * axis.invAxExcess * (q0 * axis.axis).dot(L)) * axis.axis;
    s.orientation[i] =
        (quatFromRotationVector((dt * axis.invPerp) * L) * q0 * quatFromRotationVector(bodyTurn)).normalized();
    const Vec3 a = s.orientation[i] * axis.axis;  // w as axisymmetricSpin
    s.angularVelocity[i] = axis.invPerp * L + (axis.invAxExcess * a.dot(L)) * a;
    return;
  }
  for (int iteration = 0; iteration < kMaxSpinIterations; ++iteration) {
    const Mat3 r = (quatFromRotationVector(halfDt * wMid) * q0).toRotationMatrix();
    const Vec3 wNext = r * (invInertiaBody * (r.transpose() * L));
    const double change = (wNext - wMid).squaredNorm();
    wMid = wNext;
    if (change <= kSpinTolerance * (1.0 + wMid.squaredNorm())) break;
  }
  s.orientation[i] = (quatFromRotationVector(dt * wMid) * q0).normalized();
  const Mat3 r = s.orientation[i].toRotationMatrix();
  s.angularVelocity[i] = r * (invInertiaBody * (r.transpose() * L));
}

}  // namespace

void classifyClumps(WorldState& s) {
  s.clumpAxes.clear();
  for (int i : s.clumpParticles) s.clumpAxes.push_back(clumpAxisOf(s.invInertiaBody[i]));
}

bool integrateClumpsHalf1(WorldState& s, const Vec3* guess) {
  const int clumpCount = static_cast<int>(s.clumpParticles.size());
  const int blockCount = (clumpCount + kClumpBlock - 1) / kClumpBlock;
  std::vector<uint8_t>& finite = s.clumpBlockFinite;
  finite.assign(static_cast<size_t>(blockCount), 1);
  // Blocks on the threads: a clump's result is its own (see the file header).
  forEachChunk(blockCount, stageThreads(s, clumpCount), [&](int block) {
    const int first = block * kClumpBlock;
    const int count = std::min(kClumpBlock, clumpCount - first);
    ClumpGather g, axisymmetricTurn;
    gatherClumps(s, first, count, guess, g);
    // Blocks of one kind run one lane function; a block of both kinds runs both and takes
    // each lane from its own.
    const bool anyAxisymmetric = g.axisymmetricCount > 0, allAxisymmetric = g.axisymmetricCount == g.laneCount;
    if (anyAxisymmetric && !allAxisymmetric) axisymmetricTurn = g;
    if (allAxisymmetric) turnAxisymmetricLanes(g, s.dt);
    else turnClumpLanes(g, s.dt);
    if (anyAxisymmetric && !allAxisymmetric) turnAxisymmetricLanes(axisymmetricTurn, s.dt);
    Vec3 checksum = Vec3::Zero();
    for (int c = 0; c < count; ++c) {
      const int i = s.clumpParticles[first + c];
      const ClumpGather& lanes = g.axisymmetric[c] && !allAxisymmetric ? axisymmetricTurn : g;
      if (lanes.scalar[c] != 0.0) {
        clumpTurnScalar(s, i, s.clumpAxes[first + c], guess ? guess[first + c] : s.angularVelocity[i]);
      } else {
        s.orientation[i] = Quat(lanes.qw[c], lanes.qx[c], lanes.qy[c], lanes.qz[c]);
        s.angularVelocity[i] = Vec3(lanes.wx[c], lanes.wy[c], lanes.wz[c]);
      }
      placeClumpSpheres(s, i);
      checksum += s.angularVelocity[i];
    }
    finite[block] = checksum.allFinite() ? 1 : 0;
  });
  return std::all_of(finite.begin(), finite.end(), [](uint8_t f) { return f != 0; });
}

bool integrateClumpsHalf2(WorldState& s) {
  const int clumpCount = static_cast<int>(s.clumpParticles.size());
  const int blockCount = (clumpCount + kClumpBlock - 1) / kClumpBlock;
  std::vector<uint8_t>& finite = s.clumpBlockFinite;
  finite.assign(static_cast<size_t>(blockCount), 1);
  forEachChunk(blockCount, stageThreads(s, clumpCount), [&](int block) {
    const int first = block * kClumpBlock;
    const int count = std::min(kClumpBlock, clumpCount - first);
    ClumpGather g, axisymmetricSpins;
    gatherClumps(s, first, count, nullptr, g);
    // As in integrateClumpsHalf1: one lane function a block of one kind, both for both kinds.
    const bool anyAxisymmetric = g.axisymmetricCount > 0, allAxisymmetric = g.axisymmetricCount == g.laneCount;
    if (anyAxisymmetric && !allAxisymmetric) axisymmetricSpins = g;
    if (allAxisymmetric) spinAxisymmetricLanes(g);
    else spinClumpLanes(g);
    if (anyAxisymmetric && !allAxisymmetric) spinAxisymmetricLanes(axisymmetricSpins);
    Vec3 checksum = Vec3::Zero();
    for (int c = 0; c < count; ++c) {
      const int i = s.clumpParticles[first + c];
      const ClumpGather& lanes = g.axisymmetric[c] && !allAxisymmetric ? axisymmetricSpins : g;
      s.angularVelocity[i] = Vec3(lanes.wx[c], lanes.wy[c], lanes.wz[c]);
      checksum += s.angularVelocity[i];
    }
    finite[block] = checksum.allFinite() ? 1 : 0;
  });
  return std::all_of(finite.begin(), finite.end(), [](uint8_t f) { return f != 0; });
}

}  // namespace dem
