// The general bond kernels (dem/bonds.h): the Timoshenko beam and the parallel bond through
// attachment points anywhere on the two bodies, with both damping conventions, the break test
// and the booking of a break. The lane kernels (bond_lanes.h) are their vectorised forms and
// hand the lanes they cannot take exactly to generalBond.
#include <algorithm>
#include <cmath>

#include "dem/bond_internal.h"
#include "dem/dem.h"
#include "dem/world_state.h"

namespace dem {

namespace {

/// Elastic loads of one bond in world frame: forces on the two ends, applied at pointA and
/// pointB (world), and moments (couples) on the two ends. Plus the stress measures.
struct BondKernelOut {
  Vec3 forceOnB = Vec3::Zero();
  Vec3 pointA = Vec3::Zero(), pointB = Vec3::Zero();  ///< where forceOnA = -forceOnB, forceOnB act
  Vec3 momentOnA = Vec3::Zero(), momentOnB = Vec3::Zero();
  double axial = 0.0, shear = 0.0, torsion = 0.0, bending = 0.0, energy = 0.0;
  // damping inputs
  Vec3 axis = Vec3::UnitX();   ///< unit, A -> B
  Vec3 dampingPoint = Vec3::Zero();
  Vec3 shearRate = Vec3::Zero();  ///< objective transverse rate at dampingPoint (unit: m/s)
  double axialRate = 0.0;         ///< (unit: m/s)
  /// B's material point relative to A's at dampingPoint (unit: m/s): times dt, the displacement
  /// the dashpot force's books take (docs/energy.md)
  Vec3 dampingPointRate = Vec3::Zero();
};

/// Timoshenko beam, total co-rotated formulation (header of dem/bonds.h).
void timoshenkoKernel(const WorldState& s, int k, const Vec3& pA, const Vec3& pB, BondKernelOut& out) {
  const BondTable& bt = s.bonds;
  const int a = bt.particleA[k], b = bt.particleB[k];
  const std::array<double, 6>& kk = bt.stiffness[k];
  const Vec3 d = pB - pA;
  const double l = d.norm();
  const Vec3 e1 = d / l;
  // End frames, their mean, and the element frame whose x axis is the chord.
  const Quat frameA = s.orientation[a] * bt.localFrameA[k];
  const Quat frameB = s.orientation[b] * bt.localFrameB[k];
  const Vec3 relative = rotationVectorFromQuat(frameA.conjugate() * frameB);
  const Quat mean = frameA * quatFromRotationVector(0.5 * relative);
  const Quat element = Quat::FromTwoVectors(mean * Vec3::UnitX(), e1) * mean;
  const Quat elementInv = element.conjugate();
  const Vec3 thA = rotationVectorFromQuat(elementInv * frameA);
  const Vec3 thB = rotationVectorFromQuat(elementInv * frameB);
  // Local loads: stretch, torsion, bending in the two planes (moments the bond exerts).
  const double u = l - bt.restLength[k];
  const double N = kk[0] * u;
  const double T = kk[3] * (thB.x() - thA.x());
  const double mAz = kk[4] * thA.z() + kk[5] * thB.z(), mBz = kk[5] * thA.z() + kk[4] * thB.z();
  const double mAy = kk[4] * thA.y() + kk[5] * thB.y(), mBy = kk[5] * thA.y() + kk[4] * thB.y();
  // Transverse end forces from moment equilibrium about the current chord (= the 12x12
  // values k3 (theta_A + theta_B) at l = L; exact sum F = 0 and sum M = 0 at any l).
  const double vyB = (mAz + mBz) / l, vzB = -(mAy + mBy) / l;
  const Mat3 R = element.toRotationMatrix();
  out.forceOnB = R * Vec3(-N, vyB, vzB);
  out.momentOnA = R * Vec3(T, -mAy, -mAz);
  out.momentOnB = R * Vec3(-T, -mBy, -mBz);
  out.pointA = pA;
  out.pointB = pB;
  out.axial = N;
  out.shear = std::sqrt(vyB * vyB + vzB * vzB);
  out.torsion = std::abs(T);
  out.bending = std::sqrt(std::max(mAy * mAy + mAz * mAz, mBy * mBy + mBz * mBz));
  out.energy = 0.5 * kk[0] * u * u + 0.5 * kk[3] * (thB.x() - thA.x()) * (thB.x() - thA.x()) +
               0.5 * (kk[4] * (thA.z() * thA.z() + thB.z() * thB.z()) + 2.0 * kk[5] * thA.z() * thB.z()) +
               0.5 * (kk[4] * (thA.y() * thA.y() + thB.y() * thB.y()) + 2.0 * kk[5] * thA.y() * thB.y());
  // Damping inputs at the chord mid-point: rates that vanish under rigid motion.
  out.axis = e1;
  out.dampingPoint = 0.5 * (pA + pB);
  const Vec3 vA = s.velocity[a] + s.angularVelocity[a].cross(pA - s.position[a]);
  const Vec3 vB = s.velocity[b] + s.angularVelocity[b].cross(pB - s.position[b]);
  const Vec3 meanSpin = 0.5 * (s.angularVelocity[a] + s.angularVelocity[b]);
  const Vec3 rate = (vB - vA) - meanSpin.cross(d);
  out.axialRate = (vB - vA).dot(e1);
  out.shearRate = rate - rate.dot(e1) * e1;
  out.dampingPointRate = rate;
}

/// Parallel bond, incremental (Potyondy & Cundall 2004), history re-projected each step. The
/// history lives in the bond's lane of its block.
void parallelBondKernel(WorldState& s, int k, BondBlock& blk, int lane, const Vec3& pA, const Vec3& pB,
                        BondKernelOut& out) {
  const BondTable& bt = s.bonds;
  const int a = bt.particleA[k], b = bt.particleB[k];
  const std::array<double, 6>& kk = bt.stiffness[k];
  // History: read from the current copy, written to the other.
  auto& f = blk.field;
  const int current = bt.historyOffset, next = kHistoryRows - bt.historyOffset;
  auto loadVec = [&](int row) { return Vec3(f[row + current][lane], f[row + current + 1][lane], f[row + current + 2][lane]); };
  auto storeVec = [&](int row, const Vec3& v) {
    for (int i = 0; i < 3; ++i) f[row + next + i][lane] = v[i];
  };
  const double dt = s.dt;
  const Vec3 d = pB - pA;
  const double l = d.norm();
  const Vec3 n = d / l;
  const Vec3 c = pA + bt.contactFraction[k] * d;
  const Vec3 meanSpin = 0.5 * (s.angularVelocity[a] + s.angularVelocity[b]);
  // Re-project the stored shear force and bending moment onto the current bond plane: turn
  // them with the normal (the smallest rotation from the last normal to this one) and about
  // the normal by the mean spin, then drop any normal part left by round-off.
  const Quat turn = quatFromRotationVector(meanSpin.dot(n) * dt * n) * shortestArc(loadVec(kNormalX), n);
  Vec3 fs = turn * loadVec(kShearForceX);
  Vec3 mb = turn * loadVec(kBendingMomentX);
  fs -= fs.dot(n) * n;
  mb -= mb.dot(n) * n;
  storeVec(kNormalX, n);
  // Increments from the relative motion of the two material points at the contact point.
  const Vec3 vA = s.velocity[a] + s.angularVelocity[a].cross(c - s.position[a]);
  const Vec3 vB = s.velocity[b] + s.angularVelocity[b].cross(c - s.position[b]);
  const Vec3 vRel = vB - vA;
  const Vec3 vShear = vRel - vRel.dot(n) * n;
  const Vec3 wRel = s.angularVelocity[b] - s.angularVelocity[a];
  const double wTwist = wRel.dot(n);
  const Vec3 wBend = wRel - wTwist * n;
  fs -= (kk[1] * dt) * vShear;
  mb -= (kk[4] * dt) * wBend;
  double mt = f[kTwistMoment + current][lane] - kk[3] * dt * wTwist;
  storeVec(kShearForceX, fs);
  storeVec(kBendingMomentX, mb);
  f[kTwistMoment + next][lane] = mt;
  // Normal force from the total stretch (the incremental sum of PFC, without its drift).
  const double N = kk[0] * (l - bt.restLength[k]);
  out.forceOnB = -N * n + fs;
  out.pointA = c;
  out.pointB = c;
  out.momentOnB = mb + mt * n;
  out.momentOnA = -out.momentOnB;
  out.axial = N;
  out.shear = fs.norm();
  out.torsion = std::abs(mt);
  out.bending = mb.norm();
  out.energy = 0.5 * (N * N / kk[0] + fs.squaredNorm() / kk[1] + mb.squaredNorm() / kk[4] + mt * mt / kk[3]);
  out.axis = n;
  out.dampingPoint = c;
  out.axialRate = vRel.dot(n);
  out.shearRate = vShear;
  out.dampingPointRate = vRel;
}

/// Breaks bond k (lane `lane` of `blk`) with its loads `out`: event, state, lane, the contact
/// exclusions of its two particles.
void breakBond(WorldState& s, int k, BondBlock& blk, int lane, const BondKernelOut& out, double worst, double ratioT,
               double ratioC, const Vec3& pA, const Vec3& pB, BondTotals& totals) {
  BondTable& bt = s.bonds;
  const int a = bt.particleA[k], b = bt.particleB[k];
  BondBrokenEvent e;
  e.bondIndex = k;
  e.particleA = a;
  e.particleB = b;
  e.mode = worst == ratioT ? BondBreakMode::Tension : (worst == ratioC ? BondBreakMode::Compression : BondBreakMode::Shear);
  e.time = s.time + s.dt;
  e.position = 0.5 * (pA + pB);
  e.strainEnergy = out.energy;
  e.stressRatio = worst;
  bt.events.push_back(e);
  bt.history.push_back(e);
  bt.state[k] = BondState::Broken;
  retireBondLane(bt, blk, lane);
  --bt.intactCount;
  // The books: the bond's strain energy leaves the stored terms at the step it last held,
  // U(t), while its loads of then kept working over the step to the break, which the
  // integrator applies as their half of the trapezoid, 1/2 W(t) (W: their work over the step's
  // displacement and turns). The break takes U(t) - 1/2 W(t) out of the books; taken here to
  // second order from the loads of now, U(t+dt) + 1/2 W(t+dt) (U(t) - U(t+dt) is the
  // trapezoid of the two works; the event keeps U(t+dt)). Docs/energy.md.
  const Vec3 vPointA = s.velocity[a] + s.angularVelocity[a].cross(out.pointA - s.position[a]);
  const Vec3 vPointB = s.velocity[b] + s.angularVelocity[b].cross(out.pointB - s.position[b]);
  const double loadsWork = (out.forceOnB.dot(vPointB - vPointA) + out.momentOnA.dot(s.angularVelocity[a]) +
                            out.momentOnB.dot(s.angularVelocity[b])) * s.dt;
  totals.breakage += out.energy + 0.5 * loadsWork;
  // From now on the two particles meet through the contact law: their sphere pairs leave the
  // exclusions and join the neighbour list (which leaves bonded pairs out), without a rebuild
  // (dem/neighbor_grid.cpp, insertUnbondedPair).
  for (int i = s.firstSphere[a]; i < s.firstSphere[a + 1]; ++i) {
    for (int j = s.firstSphere[b]; j < s.firstSphere[b + 1]; ++j) {
      auto it = std::lower_bound(s.excludedPairs.begin(), s.excludedPairs.end(), pairKey(i, j));
      if (it == s.excludedPairs.end() || *it != pairKey(i, j)) continue;
      s.excludedPairs.erase(it);
      insertUnbondedPair(s, i, j);
    }
  }
}

}  // namespace

/// One bond by the general kernels: attachment points anywhere on the bodies, both damping
/// conventions. Adds its loads to the particles and writes them to its lane, or breaks it.
/// The centred kernels below hand over the bonds they do not cover exactly (see there).
void generalBond(WorldState& s, int k, BondBlock& blk, int lane, BondTotals& totals) {
  BondTable& bt = s.bonds;
  const double dt = s.dt;
  const int a = bt.particleA[k], b = bt.particleB[k];
  const BondTypeDef& t = s.def.bondTypes[bt.type[k]];
  const Vec3 pA = s.position[a] + s.orientation[a] * bt.localAttachA[k];
  const Vec3 pB = s.position[b] + s.orientation[b] * bt.localAttachB[k];
  BondKernelOut out;
  if (t.law == BondLaw::ParallelBond) parallelBondKernel(s, k, blk, lane, pA, pB, out);
  else timoshenkoKernel(s, k, pA, pB, out);
  // The books of the dashpots: the trapezoid of their loads over the step's displacement
  // dt v_rel at the damping point and turn dt w_rel (docs/energy.md); the last step's loads
  // from the history copy read, this step's into the one written.
  auto& f = blk.field;
  const int current = bt.historyOffset, next = kHistoryRows - bt.historyOffset;
  const Vec3 wRelBooks = s.angularVelocity[b] - s.angularVelocity[a];
  const auto historyVec = [&](int row) { return Vec3(f[row][lane], f[row + 1][lane], f[row + 2][lane]); };
  const double lastDashpotWork = historyVec(kDampingForceX + current).dot(out.dampingPointRate) * dt +
                                 historyVec(kDampingMomentX + current).dot(wRelBooks) * dt;

  // Break test on the elastic loads (model.md §5), largest end values:
  // tension N/A + |M_b| r_b/I, compression -N/A + |M_b| r_b/I, shear |V|/A + |T| r_b/J,
  // each over its strength (scales precomputed in breakScale).
  const std::array<double, 6>& sc = bt.breakScale[k];
  const double ratioT = out.axial * sc[0] + out.bending * sc[1];
  const double ratioC = -out.axial * sc[2] + out.bending * sc[3];
  const double ratioS = out.shear * sc[4] + out.torsion * sc[5];
  const double worst = std::max({ratioT, ratioC, ratioS});
  if (worst >= 1.0) {
    // The last step's dashpot loads acted over this step too (their half of the trapezoid;
    // this step's loads are 0).
    totals.damping -= 0.5 * lastDashpotWork;
    breakBond(s, k, blk, lane, out, worst, ratioT, ratioC, pA, pB, totals);
    return;
  }

  // Damping per degree of freedom, on rates that vanish under rigid motion; applied at
  // the damping point (forces) and as couples (moments), so sum F = sum M = 0.
  Vec3 dampForceOnB = Vec3::Zero(), dampMomentOnB = Vec3::Zero();
  if (t.dampingCoefficient > 0.0) {
    const Vec3 wRel = s.angularVelocity[b] - s.angularVelocity[a];
    const double wTwist = wRel.dot(out.axis);
    const Vec3 wBend = wRel - wTwist * out.axis;
    if (t.dampingConvention == BondDampingConvention::FractionOfCritical) {
      const auto [cn, cs, ct, cb] = bt.dashpot[k];
      dampForceOnB = -cn * out.axialRate * out.axis - cs * out.shearRate;
      dampMomentOnB = -ct * wTwist * out.axis - cb * wBend;
    } else {
      // Local damping: alpha |elastic load| against the rate of each degree of freedom.
      const double alpha = t.dampingCoefficient;
      auto direction = [](const Vec3& v) { const double m = v.norm(); return m > 0.0 ? Vec3(v / m) : Vec3::Zero(); };
      const double sgnAxial = out.axialRate > 0.0 ? 1.0 : (out.axialRate < 0.0 ? -1.0 : 0.0);
      const double sgnTwist = wTwist > 0.0 ? 1.0 : (wTwist < 0.0 ? -1.0 : 0.0);
      dampForceOnB = -alpha * std::abs(out.axial) * sgnAxial * out.axis - alpha * out.shear * direction(out.shearRate);
      dampMomentOnB = -alpha * out.torsion * sgnTwist * out.axis - alpha * out.bending * direction(wBend);
    }
    const double dashpotWork =
        dampForceOnB.dot(out.dampingPointRate) * dt + dampMomentOnB.dot(wRelBooks) * dt;
    totals.damping -= 0.5 * (lastDashpotWork + dashpotWork);
  }
  for (int i = 0; i < 3; ++i) {
    f[kDampingForceX + next + i][lane] = dampForceOnB[i];
    f[kDampingMomentX + next + i][lane] = dampMomentOnB[i];
  }

  // Gather onto the two particles: torques about each centre of mass.
  const Vec3 forceOnB = out.forceOnB + dampForceOnB;
  const Vec3 torqueOnB = (out.pointB - s.position[b]).cross(out.forceOnB) + out.momentOnB +
                         (out.dampingPoint - s.position[b]).cross(dampForceOnB) + dampMomentOnB;
  const Vec3 torqueOnA = (out.pointA - s.position[a]).cross(-out.forceOnB) + out.momentOnA -
                         (out.dampingPoint - s.position[a]).cross(dampForceOnB) - dampMomentOnB;
  for (int i = 0; i < 3; ++i) {
    f[kForceOnBX + i][lane] = forceOnB[i];
    f[kTorqueOnAX + i][lane] = torqueOnA[i];
    f[kTorqueOnBX + i][lane] = torqueOnB[i];
  }
  f[kAxialForce][lane] = out.axial;
  f[kShearMagnitude][lane] = out.shear;
  f[kTorsion][lane] = out.torsion;
  f[kBendingMagnitude][lane] = out.bending;
  f[kStrainEnergy][lane] = out.energy;
  s.force[a] -= forceOnB;
  s.force[b] += forceOnB;
  s.torque[a] += torqueOnA;
  s.torque[b] += torqueOnB;
  totals.elastic += out.energy;
}

}  // namespace dem
