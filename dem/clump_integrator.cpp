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
// The clumps run in blocks of kClumpBlock lanes (SoA rows: dem/clump_lanes.h, kept between the
// steps, their constants laid out once by classifyClumps), the lane loops written as straight
// code so that GCC runs four or eight clumps at once. Each lane iterates until its own w_mid has
// converged (a lane that has stops changing), so a clump's result does not depend on which
// clumps share its block. A lane whose turn in the step is 0.01 rad or more, where the series
// form of exp() would no longer be exact to round-off, is done again by the scalar form with
// the exact rotation (clumpTurnScalar).
#include <algorithm>
#include <cmath>

#include "dem/clump_lanes.h"
#include "dem/lane_math.h"
#include "dem/parallel.h"
#include "dem/world_state.h"

namespace dem {

namespace {

static_assert(kClumpBlock % kClumpGroup == 0);

/// A function built for AVX without FMA besides the baseline (see placeLaneSpheres).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define AGRIDEM_CLONES_WITHOUT_FMA __attribute__((target_clones("avx", "default")))
#else
#define AGRIDEM_CLONES_WITHOUT_FMA
#endif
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

AGRIDEM_ALWAYS_INLINE Q4 laneQuat(const ClumpLanes& g, int c) { return {g.qw[c], g.qx[c], g.qy[c], g.qz[c]}; }
AGRIDEM_ALWAYS_INLINE V3 laneL(const ClumpLanes& g, int c) { return {g.lx[c], g.ly[c], g.lz[c]}; }
AGRIDEM_ALWAYS_INLINE void laneInverse(const ClumpLanes& g, int c, double (&m)[6]) {
  for (int r = 0; r < 6; ++r) m[r] = g.inv[r][c];
}

/// The turn of a block's lanes (integrateClumpsHalf1): w_mid by fixed-point iteration, then
/// q = normalise(exp(dt w_mid) q0) and w = I_world(q)^-1 L. Built for x86-64-v4 and -v3 too.
AGRIDEM_HOT_CLONES void turnClumpLanes(ClumpLanes& g, double dt) {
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
AGRIDEM_ALWAYS_INLINE V3 worldAxis(const ClumpLanes& g, int c, const Q4& q) {
  return rotate(q, V3{g.ex[c], g.ey[c], g.ez[c]});
}
AGRIDEM_ALWAYS_INLINE V3 axisymmetricSpin(const ClumpLanes& g, int c, const Q4& q, const V3& L) {
  const V3 a = worldAxis(g, c, q);
  return g.invPerp[c] * L + (g.invAxExcess[c] * dot(a, L)) * a;
}

/// The exact free turn of a block's axisymmetric lanes (integrateClumpsHalf1): q =
/// normalise(exp(dt L/I_perp) q0 exp(dt (1/I_ax - 1/I_perp) (a.L) e)), then w = I_world(q)^-1 L
/// (axisymmetricSpin). Built for x86-64-v4 and -v3 too.
AGRIDEM_HOT_CLONES void turnAxisymmetricLanes(ClumpLanes& g, double dt) {
  for (int c0 = 0; c0 < g.laneCount; c0 += kClumpGroup)
  for (int c = c0; c < c0 + kClumpGroup; ++c) {
    const Q4 q0 = laneQuat(g, c);
    const V3 L = laneL(g, c), e{g.ex[c], g.ey[c], g.ez[c]};
    const V3 worldTurn = (dt * g.invPerp[c]) * L;
    const V3 bodyTurn = (dt * g.invAxExcess[c] * dot(rotate(q0, e), L)) * e;
    const Q4 q = seriesExp(worldTurn) * q0 * seriesExp(bodyTurn);
    const double invNorm = 1.0 / std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    const Q4 unit{invNorm * q.w, invNorm * q.x, invNorm * q.y, invNorm * q.z};
    const V3 a = worldAxis(g, c, unit);
    const V3 w = g.invPerp[c] * L + (g.invAxExcess[c] * dot(a, L)) * a;  // axisymmetricSpin
    g.ax[c] = a.x;
    g.ay[c] = a.y;
    g.az[c] = a.z;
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
AGRIDEM_HOT_CLONES void spinClumpLanes(ClumpLanes& g) {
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
AGRIDEM_HOT_CLONES void spinAxisymmetricLanes(ClumpLanes& g) {
  for (int c0 = 0; c0 < g.laneCount; c0 += kClumpGroup)
  for (int c = c0; c < c0 + kClumpGroup; ++c) {
    const V3 w = axisymmetricSpin(g, c, laneQuat(g, c), laneL(g, c));
    g.wx[c] = w.x;
    g.wy[c] = w.y;
    g.wz[c] = w.z;
  }
}

/// The state of a block's clumps into its lanes: orientation and angular momentum, with
/// `centres` the centre of mass, with `guess` the first w_mid (clump j's at guess[j]).
void gatherClumps(const WorldState& s, const Vec3* guess, bool centres, ClumpLanes& g) {
  for (int c = 0; c < g.laneCount; ++c) {
    const int i = g.particle[c];
    const Quat& q = s.orientation[i];
    const Vec3& L = s.angularMomentum[i];
    g.qw[c] = q.w();
    g.qx[c] = q.x();
    g.qy[c] = q.y();
    g.qz[c] = q.z();
    g.lx[c] = L.x();
    g.ly[c] = L.y();
    g.lz[c] = L.z();
    if (centres) {
      const Vec3& p = s.position[i];
      g.px[c] = p.x();
      g.py[c] = p.y();
      g.pz[c] = p.z();
    }
    if (guess) {
      const Vec3& w = guess[g.first + std::min(c, g.count - 1)];
      g.wx[c] = w.x();
      g.wy[c] = w.y();
      g.wz[c] = w.z();
    }
  }
}

/// The sphere centres of a block's lanes, position + R(q) local, with R as Eigen's
/// Quaternion::toRotationMatrix and the product's sums in the order of Eigen's 3x3 by 3
/// product (rows x and y as (r0 l0 + r1 l1) + r2 l2, row z as r0 l0 + (r1 l1 + r2 l2)): the
/// centres of placeClumpSpheres bit for bit (ClumpIntegrator.LaneSphereCentresAreEigensBitForBit).
/// Built for AVX without FMA (target "avx" has none) besides the baseline: four lanes at once,
/// the products rounded as in the Eigen code of placeClumpSpheres (an FMA would not).
AGRIDEM_CLONES_WITHOUT_FMA void placeLaneSpheres(ClumpLanes& g) {
  double r[9][kClumpBlock];
  for (int c0 = 0; c0 < g.laneCount; c0 += kClumpGroup)
  for (int c = c0; c < c0 + kClumpGroup; ++c) {
    const double w = g.qw[c], x = g.qx[c], y = g.qy[c], z = g.qz[c];
    const double tx = 2.0 * x, ty = 2.0 * y, tz = 2.0 * z;
    const double twx = tx * w, twy = ty * w, twz = tz * w;
    const double txx = tx * x, txy = ty * x, txz = tz * x;
    const double tyy = ty * y, tyz = tz * y, tzz = tz * z;
    r[0][c] = 1.0 - (tyy + tzz);
    r[1][c] = txy - twz;
    r[2][c] = txz + twy;
    r[3][c] = txy + twz;
    r[4][c] = 1.0 - (txx + tzz);
    r[5][c] = tyz - twx;
    r[6][c] = txz - twy;
    r[7][c] = tyz + twx;
    r[8][c] = 1.0 - (txx + tyy);
  }
  for (int m = 0; m < g.sphereSlots; ++m) {
    for (int c0 = 0; c0 < g.laneCount; c0 += kClumpGroup)
    for (int c = c0; c < c0 + kClumpGroup; ++c) {
      const double lx = g.localX[m][c], ly = g.localY[m][c], lz = g.localZ[m][c];
      g.sphereX[m][c] = g.px[c] + ((r[0][c] * lx + r[1][c] * ly) + r[2][c] * lz);
      g.sphereY[m][c] = g.py[c] + ((r[3][c] * lx + r[4][c] * ly) + r[5][c] * lz);
      g.sphereZ[m][c] = g.pz[c] + (r[6][c] * lx + (r[7][c] * ly + r[8][c] * lz));
    }
  }
}

/// The world axis of an axisymmetric clump from its stored orientation, as worldAxis in the
/// lane functions (built as the same clones: the same contractions, the same bits).
AGRIDEM_HOT_CLONES V3 worldAxisOf(double w, double x, double y, double z, double ex, double ey, double ez) {
  return rotate(Q4{w, x, y, z}, V3{ex, ey, ez});
}

/// w = I_world^-1 L of a block whose lanes are all axisymmetric (integrateClumpsHalf2), from
/// the world axes of the first half step: one clump after another, no gather. Built as the
/// lane functions (the same expression as axisymmetricSpin, the same contractions). Returns
/// 1 if a spin is not finite.
AGRIDEM_HOT_CLONES int spinAxisymmetricBlock(const ClumpLanes& g, const Vec3* __restrict angularMomentum,
                                             Vec3* __restrict angularVelocity) {
  V3 checksum{0.0, 0.0, 0.0};  // as the other blocks' check (integrateClumpsHalf2)
  for (int c = 0; c < g.count; ++c) {
    const int i = g.particle[c];
    const V3 L{angularMomentum[i].x(), angularMomentum[i].y(), angularMomentum[i].z()};
    const V3 a{g.ax[c], g.ay[c], g.az[c]};
    const V3 w = g.invPerp[c] * L + (g.invAxExcess[c] * dot(a, L)) * a;
    angularVelocity[i] = Vec3(w.x, w.y, w.z);
    checksum = checksum + w;
  }
  return std::isfinite(checksum.x) && std::isfinite(checksum.y) && std::isfinite(checksum.z) ? 0 : 1;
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
  // The blocks' constants (dem/clump_lanes.h).
  const int clumpCount = static_cast<int>(s.clumpParticles.size());
  const int blockCount = (clumpCount + kClumpBlock - 1) / kClumpBlock;
  s.clumpLanes.assign(static_cast<size_t>(blockCount), ClumpLanes{});
  for (int block = 0; block < blockCount; ++block) {
    ClumpLanes& g = s.clumpLanes[block];
    g.first = block * kClumpBlock;
    g.count = std::min(kClumpBlock, clumpCount - g.first);
    g.laneCount = (g.count + kClumpGroup - 1) / kClumpGroup * kClumpGroup;
    g.axisymmetricCount = 0;
    g.sphereSlots = 0;
    for (int c = 0; c < g.laneCount; ++c) {
      const int j = g.first + std::min(c, g.count - 1);
      const int i = s.clumpParticles[j];
      g.particle[c] = i;
      const ClumpAxis& axis = s.clumpAxes[j];
      g.axisymmetric[c] = axis.axisymmetric;
      g.axisymmetricCount += axis.axisymmetric ? 1 : 0;
      g.ex[c] = axis.axis.x();
      g.ey[c] = axis.axis.y();
      g.ez[c] = axis.axis.z();
      g.invPerp[c] = axis.invPerp;
      g.invAxExcess[c] = axis.invAxExcess;
      const Mat3& m = s.invInertiaBody[i];
      const double inv[6] = {m(0, 0), m(1, 1), m(2, 2), m(0, 1), m(0, 2), m(1, 2)};
      for (int r = 0; r < 6; ++r) g.inv[r][c] = axis.axisymmetric ? 0.0 : inv[r];
      const int spheres = s.firstSphere[i + 1] - s.firstSphere[i];
      g.sphereSlots = std::max(g.sphereSlots, spheres);
      for (int k = 0; k < kClumpLaneSpheres; ++k) {
        const bool slot = k < spheres && c < g.count;  // the repeated lanes place no sphere
        g.sphere[k][c] = slot ? s.firstSphere[i] + k : -1;
        const Vec3 local = k < spheres ? s.sphereLocal[s.firstSphere[i] + k] : Vec3::Zero();
        g.localX[k][c] = local.x();
        g.localY[k][c] = local.y();
        g.localZ[k][c] = local.z();
      }
    }
    if (g.sphereSlots > kClumpLaneSpheres) g.sphereSlots = 0;
  }
}

bool clumpsNeedSpinGuess(const WorldState& s) {
  return std::any_of(s.clumpLanes.begin(), s.clumpLanes.end(),
                     [](const ClumpLanes& g) { return g.axisymmetricCount < g.laneCount; });
}

namespace {

/// integrateClumpsHalf1 for a block whose lanes are of one kind: the lane function of the
/// kind, the sphere centres in the lanes, the lanes' results written back (the scalar form for
/// a lane that turned too far). Returns false if a spin is not finite.
bool clumpBlockHalf1(WorldState& s, const Vec3* guess, ClumpLanes& g) {
  const bool allAxisymmetric = g.axisymmetricCount == g.laneCount;
  gatherClumps(s, allAxisymmetric ? nullptr : guess, g.sphereSlots > 0, g);  // the exact turn needs no guess
  if (allAxisymmetric) turnAxisymmetricLanes(g, s.dt);
  else turnClumpLanes(g, s.dt);
  if (g.sphereSlots > 0) placeLaneSpheres(g);
  Vec3 checksum = Vec3::Zero();
  for (int c = 0; c < g.count; ++c) {
    const int i = g.particle[c];
    if (g.scalar[c] != 0.0) {
      const ClumpAxis& axis = s.clumpAxes[g.first + c];
      clumpTurnScalar(s, i, axis, guess && !allAxisymmetric ? guess[g.first + c] : s.angularVelocity[i]);
      placeClumpSpheres(s, i);
      if (allAxisymmetric) {  // the world axis of the second half step, from the orientation kept
        const Quat& q = s.orientation[i];
        const V3 a = worldAxisOf(q.w(), q.x(), q.y(), q.z(), g.ex[c], g.ey[c], g.ez[c]);
        g.ax[c] = a.x;
        g.ay[c] = a.y;
        g.az[c] = a.z;
      }
    } else {
      s.orientation[i] = Quat(g.qw[c], g.qx[c], g.qy[c], g.qz[c]);
      s.angularVelocity[i] = Vec3(g.wx[c], g.wy[c], g.wz[c]);
      if (g.sphereSlots == 0) {
        placeClumpSpheres(s, i);
      } else {
        for (int k = 0; k < g.sphereSlots; ++k) {
          const int sphere = g.sphere[k][c];
          if (sphere >= 0) s.spherePos[sphere] = Vec3(g.sphereX[k][c], g.sphereY[k][c], g.sphereZ[k][c]);
        }
      }
    }
    checksum += s.angularVelocity[i];
  }
  return checksum.allFinite();
}

/// integrateClumpsHalf1 for a block of both kinds: both lane functions, each lane taken from
/// its own, the sphere centres clump by clump.
bool mixedClumpBlockHalf1(WorldState& s, const Vec3* guess, ClumpLanes& g) {
  gatherClumps(s, guess, false, g);
  ClumpLanes axisymmetricTurn = g;
  turnClumpLanes(g, s.dt);
  turnAxisymmetricLanes(axisymmetricTurn, s.dt);
  Vec3 checksum = Vec3::Zero();
  for (int c = 0; c < g.count; ++c) {
    const int i = g.particle[c];
    const ClumpLanes& lanes = g.axisymmetric[c] ? axisymmetricTurn : g;
    if (lanes.scalar[c] != 0.0) {
      clumpTurnScalar(s, i, s.clumpAxes[g.first + c], guess[g.first + c]);
    } else {
      s.orientation[i] = Quat(lanes.qw[c], lanes.qx[c], lanes.qy[c], lanes.qz[c]);
      s.angularVelocity[i] = Vec3(lanes.wx[c], lanes.wy[c], lanes.wz[c]);
    }
    placeClumpSpheres(s, i);
    checksum += s.angularVelocity[i];
  }
  return checksum.allFinite();
}

}  // namespace

bool integrateClumpsHalf1(WorldState& s, const Vec3* guess) {
  const int clumpCount = static_cast<int>(s.clumpParticles.size());
  const int blockCount = static_cast<int>(s.clumpLanes.size());
  std::vector<uint8_t>& finite = s.clumpBlockFinite;
  finite.assign(static_cast<size_t>(blockCount), 1);
  // Blocks on the threads: a clump's result is its own (see the file header).
  forEachChunk(blockCount, stageThreads(s, clumpCount), [&](int block) {
    ClumpLanes& g = s.clumpLanes[block];
    const bool mixed = g.axisymmetricCount > 0 && g.axisymmetricCount < g.laneCount;
    finite[block] = (mixed ? mixedClumpBlockHalf1(s, guess, g) : clumpBlockHalf1(s, guess, g)) ? 1 : 0;
  });
  return std::all_of(finite.begin(), finite.end(), [](uint8_t f) { return f != 0; });
}

bool integrateClumpsHalf2(WorldState& s) {
  const int clumpCount = static_cast<int>(s.clumpParticles.size());
  const int blockCount = static_cast<int>(s.clumpLanes.size());
  std::vector<uint8_t>& finite = s.clumpBlockFinite;
  finite.assign(static_cast<size_t>(blockCount), 1);
  forEachChunk(blockCount, stageThreads(s, clumpCount), [&](int block) {
    ClumpLanes& g = s.clumpLanes[block];
    const bool anyAxisymmetric = g.axisymmetricCount > 0, allAxisymmetric = g.axisymmetricCount == g.laneCount;
    if (allAxisymmetric) {  // from the world axes of the first half step
      finite[block] = spinAxisymmetricBlock(g, s.angularMomentum.data(), s.angularVelocity.data()) == 0 ? 1 : 0;
      return;
    }
    gatherClumps(s, nullptr, false, g);
    // One lane function a block of one kind, both for a block of both kinds.
    if (anyAxisymmetric) {
      ClumpLanes axisymmetricSpins = g;
      spinClumpLanes(g);
      spinAxisymmetricLanes(axisymmetricSpins);
      for (int c = 0; c < g.count; ++c) {
        if (g.axisymmetric[c]) {
          g.wx[c] = axisymmetricSpins.wx[c];
          g.wy[c] = axisymmetricSpins.wy[c];
          g.wz[c] = axisymmetricSpins.wz[c];
        }
      }
    } else {
      spinClumpLanes(g);
    }
    Vec3 checksum = Vec3::Zero();
    for (int c = 0; c < g.count; ++c) {
      const int i = g.particle[c];
      s.angularVelocity[i] = Vec3(g.wx[c], g.wy[c], g.wz[c]);
      checksum += s.angularVelocity[i];
    }
    finite[block] = checksum.allFinite() ? 1 : 0;
  });
  return std::all_of(finite.begin(), finite.end(), [](uint8_t f) { return f != 0; });
}

}  // namespace dem
