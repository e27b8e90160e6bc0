// The vectorised bond kernels: one law a template, run lane by lane over the SoA rows of a
// BondBlock so that GCC runs four or eight bonds at once. Inlined into computeBondBlockLanes
// (dem/bond_stage.cpp), the only includer; see there for the gather and the scatter.
#pragma once

#include <cmath>

#include "dem/bond_internal.h"
#include "dem/lane_math.h"

namespace dem {

// ---- The lane kernels ----
//
// Bonds without local damping: the same formulation as the general kernels, written for
// p_A = x_A, p_B = x_B lane by lane over the SoA rows of a block, so that the compiler runs four
// or eight bonds at once; the bonds of clumps (attachment points off the centres of mass) have
// their chord and rates moved to the attachment points in the same loop (attachmentArms). Per
// lane they read the end particles' data gathered into a
// BondGather, and write the lane's loads (and history) only where they keep the lane. They hand
// a lane to generalBond (which recomputes it from the unchanged inputs) where their short
// forms of a rotation are not exact to round-off (a turn of more than 0.01 rad in a step, a
// bend of more than 0.1 rad, an end rotated more than 90 degrees from the chord) and where the
// bond breaks, so that every break is booked by one piece of code.

AGRIDEM_ALWAYS_INLINE V3 row3(const double (&f)[kBondFieldCount][kBondBlockSize], int row, int c) {
  return {f[row][c], f[row + 1][c], f[row + 2][c]};
}
AGRIDEM_ALWAYS_INLINE void setRow3(double (&f)[kBondFieldCount][kBondBlockSize], int row, int c, const V3& v) {
  f[row][c] = v.x;
  f[row + 1][c] = v.y;
  f[row + 2][c] = v.z;
}

/// Rotation vector of the quaternion q (any positive multiple of a unit one) with q.w > 0 and
/// t^2 = |q.v|^2 / q.w^2 < 1e-2 (an angle below 0.2 rad), given 1/q.w and t^2: angle/sin(angle/2)
/// times the unit v is (2/w) atan(t)/t v, by the series of atan(t)/t to t^16 (the first omitted
/// term, t^18/19, is below 6e-21: exact to round-off), without atan2 and sqrt.
AGRIDEM_ALWAYS_INLINE V3 smallRotationVector(const Q4& q, double invW, double t2) {
  // Estrin's scheme (pairs of terms in t^2, then t^4 and t^8): four dependent multiply-adds
  // instead of Horner's nine, on the kernel's longest dependency chain.
  const double t4 = t2 * t2, t8 = t4 * t4;
  const double p0 = 1.0 - t2 * (1.0 / 3.0), p1 = 1.0 / 5.0 - t2 * (1.0 / 7.0);
  const double p2 = 1.0 / 9.0 - t2 * (1.0 / 11.0), p3 = 1.0 / 13.0 - t2 * (1.0 / 15.0);
  const double series = (p0 + t4 * p1) + t8 * ((p2 + t4 * p3) + t8 * (1.0 / 17.0));
  const double scale = 2.0 * invW * series;
  return {scale * q.x, scale * q.y, scale * q.z};
}

/// The kernels run over groups of lanes (their template argument Group): a loop of fixed
/// length inside the loop over the groups, which GCC vectorises with one base address for all
/// the block's rows where the group is one vector (over the lanes as one loop, it kept a
/// pointer per row and spilled them). kLaneGroup, eight lanes, is one AVX-512 vector; on AVX2
/// (four lanes a vector) a group of eight was a loop of two iterations, for which GCC again
/// kept a pointer per row (about 60 of them loaded from the stack in each iteration and 150
/// instructions of set-up per group), so there the group is four lanes (bond_stage.cpp).
/// A lane's arithmetic is the same whatever the group; only the padding past a block's last
/// bond (dropped) depends on it. kBondBlockSize is a multiple of both.
inline constexpr int kLaneGroup = 8;
static_assert(kBondBlockSize % kLaneGroup == 0 && kLaneGroup % 4 == 0);

/// Groups of four lanes where the x86-64-v3 (AVX2) build of the stage runs: built in a function
/// of its own for that target (bond_stage.cpp), so that the other builds keep their code as
/// it was (inlined there, a second group size changed how GCC scheduled the first).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define AGRIDEM_LANE_GROUPS_OF_FOUR 1
#else
#define AGRIDEM_LANE_GROUPS_OF_FOUR 0
#endif

/// Whether the processor runs the x86-64-v3 build of the hot functions (AGRIDEM_HOT_CLONES):
/// AVX2 and FMA without AVX-512.
inline bool cpuRunsX86_64V3Build() {
#if AGRIDEM_LANE_GROUPS_OF_FOUR
  static const bool runs = __builtin_cpu_supports("x86-64-v3") && !__builtin_cpu_supports("x86-64-v4");
  return runs;
#else
  return false;
#endif
}

/// Whether a group of four lanes can run here (the x86-64-v3 function needs AVX2 and FMA).
inline bool cpuCanRunLaneGroupsOfFour() {
#if AGRIDEM_LANE_GROUPS_OF_FOUR
  static const bool can = __builtin_cpu_supports("x86-64-v3");
  return can;
#else
  return false;
#endif
}

/// The end particles' data of a block's lanes (world frame).
struct BondGather {
  /// Lanes the kernels compute: the block's, rounded up to whole groups; the gather fills the
  /// ones past the last bond with a copy of its data (finite, and dropped).
  int laneCount = 0;
  double dx[kBondBlockSize], dy[kBondBlockSize], dz[kBondBlockSize];     ///< x_B - x_A (unit: m)
  double dvx[kBondBlockSize], dvy[kBondBlockSize], dvz[kBondBlockSize];  ///< v_B - v_A (unit: m/s)
  double wAx[kBondBlockSize], wAy[kBondBlockSize], wAz[kBondBlockSize];  ///< w_A (unit: rad/s)
  double wBx[kBondBlockSize], wBy[kBondBlockSize], wBz[kBondBlockSize];  ///< w_B
  double qA[4][kBondBlockSize], qB[4][kBondBlockSize];                  ///< orientations as w, x, y, z
  double keep[kBondBlockSize];     ///< 1: the lane is of the kernel's kind (in); kept by it (out)
  /// dashpot dissipation of the lane in the step (unit: J); written only where a bond type is damped
  double dampingPower[kBondBlockSize];
};

/// Bonds of clumps (ends attached off the centres of mass), inside the kernels' loops where
/// the block has such a lane (Offsets): the attachment points' offsets in the world frame,
/// r = q a q*, and the gathered chord and relative velocity turned into those of the two
/// points, d = (x_B - x_A) + (r_B - r_A) and (v_B - v_A) + w_B x r_B - w_A x r_A, which is what
/// the general kernels compute from p = x + r (to round-off). The kernels then run as for
/// centred ends and give the torques about the attachment points; about the centres of mass
/// they are T_B + r_B x F and T_A - r_A x F (F the total force on B, dashpots included: the
/// elastic force acts at p_B or the contact point, the dashpot force at the chord's mid-point,
/// and the kernels' torques already hold those points' arms from the attachment points). A
/// centred lane of the block has a = 0 and keeps its data. (Once passes of their own over the
/// block's rows: the chord, the rates and the loads went through memory and back.)
struct AttachmentArms {
  V3 rA{0.0, 0.0, 0.0}, rB{0.0, 0.0, 0.0};
};
template <bool Offsets>
AGRIDEM_ALWAYS_INLINE AttachmentArms attachmentArms(const BondBlock& blk, const BondGather& g, int c) {
  AttachmentArms arms;
  if constexpr (Offsets) {
    const auto& f = blk.field;
    const Q4 qa{g.qA[0][c], g.qA[1][c], g.qA[2][c], g.qA[3][c]}, qb{g.qB[0][c], g.qB[1][c], g.qB[2][c], g.qB[3][c]};
    arms.rA = rotate(qa, row3(f, kAttachAX, c));
    arms.rB = rotate(qb, row3(f, kAttachBX, c));
  }
  return arms;
}
/// The chord moved to the attachment points.
template <bool Offsets>
AGRIDEM_ALWAYS_INLINE V3 attachedChord(const BondGather& g, const AttachmentArms& arms, int c) {
  const V3 d{g.dx[c], g.dy[c], g.dz[c]};
  if constexpr (Offsets) return d + (arms.rB - arms.rA);
  else return d;
}
/// The relative velocity of the attachment points, from the spins wA and wB.
template <bool Offsets>
AGRIDEM_ALWAYS_INLINE V3 attachedVelocity(const BondGather& g, const AttachmentArms& arms, const V3& wA, const V3& wB,
                                          int c) {
  const V3 dv{g.dvx[c], g.dvy[c], g.dvz[c]};
  if constexpr (Offsets) return dv + (cross(wB, arms.rB) - cross(wA, arms.rA));
  else return dv;
}

/// Parallel bond of two centred ends (parallelBondKernel with p = x, c = x_A + f d). The
/// re-projection of the history: the smallest rotation from n0 to n, R v = v + k x v +
/// k x (k x v) / (1 + n0.n) with k = n0 x n, is for a vector v in the old bond plane (v.n0 = 0,
/// as the stored shear force and bending moment are) R v = v - (n.v) (n0 + n) / (1 + n0.n):
/// 7 multiplies instead of 15, and no part along n to drop (a round-off part along n0 is not
/// carried over). Then the turn about n by phi = (w_A + w_B)/2 . n dt: cos(phi) v +
/// sin(phi) n x v, the two from their series to phi^6 (|phi| < 0.01; first omitted terms below
/// 3e-21). The kernel runs on a hot stage: without bond damping (Damped false) the dashpot
/// terms are left out, the increments' stiffnesses are taken times dt from the block, and the
/// torque on B is the sum's complement.
template <int Group, int Current, bool Damped, bool Offsets>
AGRIDEM_ALWAYS_INLINE void parallelLanes(BondBlock& blk, BondGather& g, double dt) {
  // The history copy read (Current) and written (Next), known at compile time: the vectoriser
  // then sees that the rows written are not the rows read.
  constexpr int Next = kHistoryRows - Current;
  auto& f = blk.field;
  const double halfDt = 0.5 * dt;
  for (int c0 = 0; c0 < g.laneCount; c0 += Group)  // groups of lanes (Group), one body:
  for (int c = c0; c < c0 + Group; ++c) {
    const AttachmentArms arms = attachmentArms<Offsets>(blk, g, c);
    const V3 d = attachedChord<Offsets>(g, arms, c);
    const V3 wA{g.wAx[c], g.wAy[c], g.wAz[c]}, wB{g.wBx[c], g.wBy[c], g.wBz[c]};
    const double l = std::sqrt(dot(d, d));
    const V3 n = (1.0 / l) * d;
    const double fraction = f[kContactFraction][c];
    // Turn with the normal.
    const V3 n0 = row3(f, kNormalX + Current, c);
    const double cosTurn = dot(n0, n);
    const double arcScale = 1.0 / (1.0 + cosTurn);
    const V3 arcAxis = n0 + n;
    const V3 fs0 = row3(f, kShearForceX + Current, c), mb0 = row3(f, kBendingMomentX + Current, c);
    V3 fs = fs0 - (arcScale * dot(n, fs0)) * arcAxis;
    V3 mb = mb0 - (arcScale * dot(n, mb0)) * arcAxis;
    // Turn about the normal.
    const double phi = dot(wA + wB, n) * halfDt, phi2 = phi * phi;
    const double cosPhi = 1.0 - phi2 * (1.0 / 2.0 - phi2 * (1.0 / 24.0 - phi2 * (1.0 / 720.0)));
    const double sinPhi = phi * (1.0 - phi2 * (1.0 / 6.0 - phi2 * (1.0 / 120.0 - phi2 * (1.0 / 5040.0))));
    fs = cosPhi * fs + sinPhi * cross(n, fs);
    mb = cosPhi * mb + sinPhi * cross(n, mb);
    // Increments from the relative motion of the material points at the contact point:
    // v_B + w_B x (c - x_B) - v_A - w_A x (c - x_A), with c - x_A = f d, c - x_B = (f - 1) d,
    // so the spin term is ((f - 1) w_B - f w_A) x d = (f (w_B - w_A) - w_B) x d.
    const V3 wRel = wB - wA;
    const V3 vRel = attachedVelocity<Offsets>(g, arms, wA, wB, c) + cross(fraction * wRel - wB, d);
    const double axialRate = dot(vRel, n);
    const V3 vShear = vRel - axialRate * n;
    const double wTwist = dot(wRel, n);
    const V3 wBend = wRel - wTwist * n;
    fs = fs - f[kShearStepStiffness][c] * vShear;
    mb = mb - f[kBendStepStiffness][c] * wBend;
    const double mt = f[kTwistMoment + Current][c] - f[kTwistStepStiffness][c] * wTwist;
    const double stretch = l - f[kRestLength][c];
    const double N = f[kAxialStiffness][c] * stretch;
    const V3 force = fs - N * n;
    const V3 moment = mb + mt * n;
    const double shear2 = dot(fs, fs), bending2 = dot(mb, mb);
    // N^2 / k_n = N u, and the compliances for the rest.
    const double energy = 0.5 * (N * stretch + shear2 * f[kShearCompliance][c] + bending2 * f[kBendCompliance][c] +
                                 mt * mt * f[kTwistCompliance][c]);
    const double shear = std::sqrt(shear2), bending = std::sqrt(bending2), torsion = std::abs(mt);
    // Break test (generalBond books the breaks).
    const double ratioT = N * f[kBreakScale0][c] + bending * f[kBreakScale0 + 1][c];
    const double ratioC = -N * f[kBreakScale0 + 2][c] + bending * f[kBreakScale0 + 3][c];
    const double ratioS = shear * f[kBreakScale0 + 4][c] + torsion * f[kBreakScale0 + 5][c];
    const double worst = larger(ratioT, larger(ratioC, ratioS));
    // Torques about the centres: (c - x_B) x F + M and (c - x_A) x (-F) - M.
    V3 totalForce = force, totalMoment = moment;
    double power = 0.0;
    if constexpr (Damped) {
      // Dashpots at the contact point.
      const double cn = f[kDashpotAxial][c], cs = f[kDashpotAxial + 1][c], ct = f[kDashpotAxial + 2][c],
                   cb = f[kDashpotAxial + 3][c];
      totalForce = force - (cn * axialRate) * n - cs * vShear;
      totalMoment = moment - (ct * wTwist) * n - cb * wBend;
      // The books: the trapezoid of the dashpot loads over the step's displacement dt vRel and
      // turn dt wRel (docs/energy.md), this step's half from the power, the last step's from
      // its loads. The dashpot loads are kept as the totals less the elastic loads, so that no
      // product of the forces gains a use (which could change how they are fused and rounded).
      const V3 lastForce = row3(f, kDampingForceX + Current, c), lastMoment = row3(f, kDampingMomentX + Current, c);
      const double dashpotPower = cn * axialRate * axialRate + cs * dot(vShear, vShear) + ct * wTwist * wTwist +
                                  cb * dot(wBend, wBend);
      power = 0.5 * (dashpotPower - dot(lastForce, vRel) - dot(lastMoment, wRel)) * dt;
      setRow3(f, kDampingForceX + Next, c, totalForce - force);
      setRow3(f, kDampingMomentX + Next, c, totalMoment - moment);
    }
    // Their sum is -d x F (no multiplies for the second).
    const V3 dCrossF = cross(d, totalForce);
    V3 torqueOnA = -(fraction * dCrossF) - totalMoment;
    V3 torqueOnB = -dCrossF - torqueOnA;
    if constexpr (Offsets) {  // about the centres of mass
      torqueOnA = torqueOnA - cross(arms.rA, totalForce);
      torqueOnB = torqueOnB + cross(arms.rB, totalForce);
    }
    // Written in every lane (a conditional store would keep a branch in the loop body, which
    // must stay straight to vectorise): the history into the copy that the step writes, the
    // loads over what a lane of another kind had (generalBond rewrites the lanes dropped). &
    // and not &&, likewise. A lane whose normal turned by 60 degrees or more in the step goes
    // to the general kernel too (1 / (1 + n0.n) would lose digits).
    const bool keep = (g.keep[c] != 0.0) & (worst < 1.0) & (phi2 < 1e-4) & (cosTurn > 0.5);
    setRow3(f, kNormalX + Next, c, n);
    setRow3(f, kShearForceX + Next, c, fs);
    setRow3(f, kBendingMomentX + Next, c, mb);
    f[kTwistMoment + Next][c] = mt;
    setRow3(f, kForceOnBX, c, totalForce);
    setRow3(f, kTorqueOnAX, c, torqueOnA);
    setRow3(f, kTorqueOnBX, c, torqueOnB);
    // Not the magnitudes of the shear force and moments: updateBondLoads takes them from the
    // history (three stores fewer per bond: the bond stage 1.03x, docs/performance.md §6.4).
    f[kAxialForce][c] = N;
    f[kStrainEnergy][c] = energy;
    if constexpr (Damped) g.dampingPower[c] = power;
    g.keep[c] = keep ? 1.0 : 0.0;
  }
}

/// Timoshenko beam of two centred ends (timoshenkoKernel with p = x). With the end frames
/// E_A, E_B, the relative rotation q = E_A^-1 E_B and its half h = sqrt(q) (the mean frame
/// E_m = E_A h), and a the smallest rotation from x to the chord in the mean frame, E_m^-1 e1:
/// the element frame is E = E_m a, and the end rotations are theta_A = log(E^-1 E_A) =
/// log(a^-1 h^-1), theta_B = log(E^-1 E_B) = log(a^-1 h). The same quantities as
/// timoshenkoKernel's, without its atan2, its general two-vector arc, and without normalising
/// h, a and E: each is kept as a multiple of the unit quaternion, which every step below
/// allows (a rotation vector depends on v/w only, a sandwich q v q* is |q|^2 R v), so that the
/// loop has one square root (the length) and three divisions on its dependency chain.
template <int Group, int Current, bool Damped, bool Offsets>
AGRIDEM_ALWAYS_INLINE void timoshenkoLanes(BondBlock& blk, BondGather& g, double dt) {
  constexpr int Next = kHistoryRows - Current;  // the dashpot loads' copies, as in parallelLanes
  auto& f = blk.field;
  for (int c0 = 0; c0 < g.laneCount; c0 += Group)  // groups of lanes (Group), one body:
  for (int c = c0; c < c0 + Group; ++c) {
    const AttachmentArms arms = attachmentArms<Offsets>(blk, g, c);
    const V3 d = attachedChord<Offsets>(g, arms, c);
    const double l = std::sqrt(dot(d, d)), invL = 1.0 / l;  // 1/l: off the chain to the arc
    const V3 e1 = invL * d;
    const Q4 frameA = Q4{g.qA[0][c], g.qA[1][c], g.qA[2][c], g.qA[3][c]} *
                      Q4{f[kFrameAW][c], f[kFrameAW + 1][c], f[kFrameAW + 2][c], f[kFrameAW + 3][c]};
    const Q4 frameB = Q4{g.qB[0][c], g.qB[1][c], g.qB[2][c], g.qB[3][c]} *
                      Q4{f[kFrameBW][c], f[kFrameBW + 1][c], f[kFrameBW + 2][c], f[kFrameBW + 3][c]};
    // Half the relative rotation, of the shorter of q and -q: sqrt(q) = (1 + w, v) / norm.
    Q4 relative = conj(frameA) * frameB;
    const double sign = relative.w < 0.0 ? -1.0 : 1.0;
    const Q4 half{1.0 + sign * relative.w, sign * relative.x, sign * relative.y, sign * relative.z};
    const Q4 mean = frameA * half;  // |mean|^2 = m
    const double m = mean.w * mean.w + mean.x * mean.x + mean.y * mean.y + mean.z * mean.z;
    // The chord in the mean frame times m l: mean* d mean = (w^2 - |v|^2) d + 2 (v.d) v - 2 w v x d
    // (from d, not e1 = d / l: the division stays off the dependency chain).
    const V3 meanV{mean.x, mean.y, mean.z};
    const V3 chord = (mean.w * mean.w - dot(meanV, meanV)) * d + (2.0 * dot(meanV, d)) * meanV -
                     (2.0 * mean.w) * cross(meanV, d);
    // The smallest rotation from x to it: (1 + x.e, x x e) = (1 + e.x, 0, -e.z, e.y) with
    // e = chord / (m l), times m l.
    const Q4 arc{m * l + chord.x, 0.0, -chord.z, chord.y};
    // toA = arc* half* and toB = arc* half share their products (arc.x = 0): with p = arc*,
    // p h = (p_w h_w - p.h, p_w h + h_w p + p x h) and p h* = (p_w h_w + p.h, -p_w h + h_w p - p x h).
    const double pw = arc.w, py = -arc.y, pz = -arc.z;
    const double ww0 = pw * half.w, pDotH = py * half.y + pz * half.z;
    const V3 pwH{pw * half.x, pw * half.y, pw * half.z};
    const V3 hwP{0.0, half.w * py, half.w * pz};
    const V3 pCrossH{py * half.z - pz * half.y, pz * half.x, -py * half.x};
    const Q4 toB{ww0 - pDotH, pwH.x + hwP.x + pCrossH.x, pwH.y + hwP.y + pCrossH.y, pwH.z + hwP.z + pCrossH.z};
    const Q4 toA{ww0 + pDotH, hwP.x - pwH.x - pCrossH.x, hwP.y - pwH.y - pCrossH.y, hwP.z - pwH.z - pCrossH.z};
    const double invWA = 1.0 / toA.w, invWB = 1.0 / toB.w;
    const double tA2 = (toA.x * toA.x + toA.y * toA.y + toA.z * toA.z) * invWA * invWA;
    const double tB2 = (toB.x * toB.x + toB.y * toB.y + toB.z * toB.z) * invWB * invWB;
    const V3 thA = smallRotationVector(toA, invWA, tA2), thB = smallRotationVector(toB, invWB, tB2);
    // Local loads (timoshenkoKernel).
    const double k1 = f[kAxialStiffness][c], k4 = f[kTwistStiffness][c], k5 = f[kBendStiffness][c],
                 k6 = f[kBendCoupling][c];
    const double u = l - f[kRestLength][c];
    const double N = k1 * u;
    const double twist = thB.x - thA.x;
    const double T = k4 * twist;
    const double mAz = k5 * thA.z + k6 * thB.z, mBz = k6 * thA.z + k5 * thB.z;
    const double mAy = k5 * thA.y + k6 * thB.y, mBy = k6 * thA.y + k5 * thB.y;
    const double vyB = (mAz + mBz) * invL, vzB = -(mAy + mBy) * invL;
    // Element frame E = E_m a as a rotation matrix (the sandwich e v e* over |e|^2), and the
    // loads in world. Its x axis is the chord e1 (a turns x onto the chord in the mean frame),
    // so only the y and z columns are formed.
    const Q4 e = mean * arc;
    const double ww = e.w * e.w, xx = e.x * e.x, yy = e.y * e.y, zz = e.z * e.z, xy = e.x * e.y, xz = e.x * e.z,
                 yz = e.y * e.z, wx = e.w * e.x, wy = e.w * e.y, wz = e.w * e.z;
    const double invE2 = 1.0 / (ww + xx + yy + zz), twoInvE2 = 2.0 * invE2;
    const V3 axisY{(xy - wz) * twoInvE2, (ww - xx + yy - zz) * invE2, (yz + wx) * twoInvE2};
    const V3 axisZ{(xz + wy) * twoInvE2, (yz - wx) * twoInvE2, (ww - xx - yy + zz) * invE2};
    const V3 force = -N * e1 + vyB * axisY + vzB * axisZ;
    const V3 momentOnA = T * e1 - mAy * axisY - mAz * axisZ;
    const V3 momentOnB = -T * e1 - mBy * axisY - mBz * axisZ;
    const double shear = std::sqrt(vyB * vyB + vzB * vzB), torsion = std::abs(T);
    const double bending = std::sqrt(larger(mAy * mAy + mAz * mAz, mBy * mBy + mBz * mBz));
    // Half the deformations times the loads (the element's energy, theta . K theta / 2).
    const double energy = 0.5 * (N * u + T * twist + mAy * thA.y + mBy * thB.y + mAz * thA.z + mBz * thB.z);
    const double ratioT = N * f[kBreakScale0][c] + bending * f[kBreakScale0 + 1][c];
    const double ratioC = -N * f[kBreakScale0 + 2][c] + bending * f[kBreakScale0 + 3][c];
    const double ratioS = shear * f[kBreakScale0 + 4][c] + torsion * f[kBreakScale0 + 5][c];
    const double worst = larger(ratioT, larger(ratioC, ratioS));
    V3 totalForce = force, torqueOnA = momentOnA, torqueOnB = momentOnB;
    double power = 0.0;
    if constexpr (Damped) {
      // Dashpots at the chord mid-point on rates that vanish under rigid motion.
      const V3 wA{g.wAx[c], g.wAy[c], g.wAz[c]}, wB{g.wBx[c], g.wBy[c], g.wBz[c]};
      const V3 dv = attachedVelocity<Offsets>(g, arms, wA, wB, c);
      const V3 rate = dv - cross(0.5 * (wA + wB), d);
      const double axialRate = dot(dv, e1);
      const V3 shearRate = rate - dot(rate, e1) * e1;
      const V3 wRel = wB - wA;
      const double wTwist = dot(wRel, e1);
      const V3 wBend = wRel - wTwist * e1;
      const double cn = f[kDashpotAxial][c], cs = f[kDashpotAxial + 1][c], ct = f[kDashpotAxial + 2][c],
                   cb = f[kDashpotAxial + 3][c];
      const V3 dampForce = -(cn * axialRate) * e1 - cs * shearRate;
      const V3 dampMoment = -(ct * wTwist) * e1 - cb * wBend;
      // The books: the trapezoid of the dashpot loads, as in parallelLanes (the displacement of
      // the mid-point dt rate, the turn dt wRel).
      const V3 lastForce = row3(f, kDampingForceX + Current, c), lastMoment = row3(f, kDampingMomentX + Current, c);
      const double dashpotPower = cn * axialRate * axialRate + cs * dot(shearRate, shearRate) + ct * wTwist * wTwist +
                                  cb * dot(wBend, wBend);
      power = 0.5 * (dashpotPower - dot(lastForce, rate) - dot(lastMoment, wRel)) * dt;
      setRow3(f, kDampingForceX + Next, c, dampForce);
      setRow3(f, kDampingMomentX + Next, c, dampMoment);
      // Torques of the dashpot force at the mid-point: (mid - x_B) x F_d = -d/2 x F_d, and
      // -(mid - x_A) x F_d = -d/2 x F_d.
      const V3 halfDCrossF = cross(0.5 * d, dampForce);
      totalForce = force + dampForce;
      torqueOnB = momentOnB - halfDCrossF + dampMoment;
      torqueOnA = momentOnA - halfDCrossF - dampMoment;
    }
    if constexpr (Offsets) {  // about the centres of mass
      torqueOnA = torqueOnA - cross(arms.rA, totalForce);
      torqueOnB = torqueOnB + cross(arms.rB, totalForce);
    }
    // Written in every lane, as in parallelLanes.
    const bool keep = (g.keep[c] != 0.0) & (worst < 1.0) & (chord.x > 0.0) & (toA.w > 0.0) & (toB.w > 0.0) &
                      (tA2 < 1e-2) & (tB2 < 1e-2);
    setRow3(f, kForceOnBX, c, totalForce);
    setRow3(f, kTorqueOnAX, c, torqueOnA);
    setRow3(f, kTorqueOnBX, c, torqueOnB);
    f[kAxialForce][c] = N;
    f[kShearMagnitude][c] = shear;
    f[kTorsion][c] = torsion;
    f[kBendingMagnitude][c] = bending;
    f[kStrainEnergy][c] = energy;
    if constexpr (Damped) g.dampingPower[c] = power;
    g.keep[c] = keep ? 1.0 : 0.0;
  }
}

}  // namespace dem
