// Narrowphase and forces of sphere-sphere contacts, over the half neighbour list. Each
// candidate pair keeps its tangential displacement in pairShear (reset to zero when the
// spheres are apart). Forces and torques go straight to the two owner particles.
#include <algorithm>
#include <cmath>

#include "dem/validate.h"
#include "dem/world_state.h"

namespace dem {

/// Largest rolling-friction torque that cannot reverse w in one step: |w| I_min / dt.
double maxRollingTorque(const WorldState& s, int body, double angularSpeed) {
  if (s.isotropic[body]) return angularSpeed / (s.invInertiaIso[body] * s.dt);
  const double largestInverse = s.invInertiaBody[body].diagonal().maxCoeff();
  return angularSpeed / (largestInverse * s.dt);
}

namespace {

/// Energy sums and extremes of one pass over the pairs.
struct PairTotals {
  int contactCount = 0;
  double maxStiffness = 0.0, maxOverlapRatio = 0.0;
  double normalElastic = 0.0, tangentialElastic = 0.0;
  double normalDamping = 0.0, tangentialDamping = 0.0, friction = 0.0, rolling = 0.0;
};

/// Rolling friction of one contact on both bodies (EDEM type A: each from its own angular
/// velocity), then this contact's energy terms and checks into the totals.
AGRIDEM_ALWAYS_INLINE void finishContact(WorldState& s, const MaterialPairParams& p, const HertzMindlinResult& r,
                                         int oi, int oj, double armLengthI, double armLengthJ, double overlap,
                                         double minRadius, PairTotals& t) {
  if (p.rollingFriction > 0.0) {
    const Vec3& wi = s.angularVelocity[oi];
    const Vec3& wj = s.angularVelocity[oj];
    const double fn = r.elasticNormalForce;
    const Vec3 tauI = rollingFrictionTorque(p.rollingFriction, fn, armLengthI, wi, maxRollingTorque(s, oi, wi.norm()));
    const Vec3 tauJ = rollingFrictionTorque(p.rollingFriction, fn, armLengthJ, wj, maxRollingTorque(s, oj, wj.norm()));
    s.torque[oi] += tauI;
    s.torque[oj] += tauJ;
    t.rolling -= (tauI.dot(wi) + tauJ.dot(wj)) * s.dt;
  }
  t.normalElastic += r.normalElasticEnergy;
  t.tangentialElastic += r.tangentialElasticEnergy;
  t.normalDamping += r.normalDampingLoss;
  t.tangentialDamping += r.tangentialDampingLoss;
  t.friction += r.frictionLoss;
  // Time-step and overlap checks without a division per contact.
  t.maxStiffness = std::max(t.maxStiffness, r.normalStiffness * (s.invMass[oi] + s.invMass[oj]));
  if (overlap > kMaxOverlapRatio * minRadius) t.maxOverlapRatio = std::max(t.maxOverlapRatio, overlap / minRadius);
}

/// Contacts found but not yet computed, for the single-sphere loop: the square roots of a
/// whole batch are taken in one simple loop, which the compiler vectorises, instead of one
/// dependent chain (distance, sqrt(R* d), sqrt(S_n m*)) per contact.
struct ContactBatch {
  static constexpr int kCapacity = 128;
  int count = 0;
  int pair[kCapacity];          ///< candidate-pair index k
  int first[kCapacity];         ///< sphere i
  double dist2[kCapacity];      ///< squared centre distance (m^2)
  double touch[kCapacity];      ///< r_i + r_j (m)
  double effRadius[kCapacity];  ///< R* (m)
  double twoEffYoungsEffMass[kCapacity];  ///< 2 E* m* (Pa kg)
  double dist[kCapacity];       ///< centre distance (m)
  double sqrtRd[kCapacity];     ///< sqrt(R* d) (m)
  double sqrtSnM[kCapacity];    ///< sqrt(S_n m*) (kg/s)
};

/// Forces of a batch of sphere-sphere contacts between single-sphere particles (sphere i is
/// particle i, its centre the centre of mass, both lever arms along the normal). Built for
/// x86-64-v4, x86-64-v3 and the baseline (AGRIDEM_HOT_CLONES), and picked at load time for the
/// processor: the batch's square roots then run four or eight at a time (15 % of the packed
/// benchmark).
AGRIDEM_HOT_CLONES void processSingleSphereBatch(WorldState& s, ContactBatch& b, PairTotals& t) {
  for (int c = 0; c < b.count; ++c) {
    b.dist[c] = std::sqrt(b.dist2[c]);
    b.sqrtRd[c] = std::sqrt(b.effRadius[c] * (b.touch[c] - b.dist[c]));
    b.sqrtSnM[c] = std::sqrt(b.twoEffYoungsEffMass[c] * b.sqrtRd[c]);
  }
  const double dt = s.dt;
  const bool allowAttractive = s.def.allowAttractiveNormalForce;
  // Raw pointers: the stores to forces cannot then make the compiler reload every array.
  const Vec3* spherePos = s.spherePos.data();
  const double* radius = s.radius.data();
  const int* pairOther = s.pairOther.data();
  const int* sphereMaterial = s.sphereMaterial.data();
  const MaterialPairParams* pairParams = s.pairParams.data();
  const int materialCount = s.materialCount;
  const Vec3* velocity = s.velocity.data();
  const Vec3* angularVelocity = s.angularVelocity.data();
  Vec3* pairShear = s.pairShear.data();
  Vec3* force = s.force.data();
  Vec3* torque = s.torque.data();
  HertzMindlinResult r;
  for (int c = 0; c < b.count; ++c) {
    const int k = b.pair[c], i = b.first[c], j = pairOther[k];
    const double ri = radius[i], rj = radius[j];
    const Vec3 n = (spherePos[j] - spherePos[i]) * (1.0 / b.dist[c]);  // from i to j
    const double overlap = b.touch[c] - b.dist[c];
    const MaterialPairParams& p = pairParams[sphereMaterial[i] * materialCount + sphereMaterial[j]];
    // Both arms lie along n (contact point at the middle of the overlap): armI = a_i n,
    // armJ = -a_j n. The spin terms of the relative velocity and the torques then need one
    // cross product each, and the spin part is normal to n (v_n is the centres' alone).
    const double armLengthI = ri - 0.5 * overlap, armLengthJ = rj - 0.5 * overlap;
    const Vec3 deltaV = velocity[j] - velocity[i];
    const double normalSpeed = deltaV.dot(n);
    const Vec3 tangentialVelocity =
        deltaV - normalSpeed * n - (armLengthJ * angularVelocity[j] + armLengthI * angularVelocity[i]).cross(n);
    hertzMindlinWithRoots(p, overlap, b.sqrtRd[c], b.sqrtSnM[c], normalSpeed, tangentialVelocity, n, pairShear[k],
                          dt, allowAttractive, r);
    // Equal and opposite forces at the contact point; torque arm x F = -a (n x F_t).
    const Vec3 forceOnJ = r.normalForce * n + r.tangentialForce;
    const Vec3 nCrossF = n.cross(r.tangentialForce);
    force[j] += forceOnJ;
    force[i] -= forceOnJ;
    torque[j] -= armLengthJ * nCrossF;
    torque[i] -= armLengthI * nCrossF;
    finishContact(s, p, r, i, j, armLengthI, armLengthJ, overlap, std::min(ri, rj), t);
  }
  t.contactCount += b.count;
  b.count = 0;
}

/// The pair loop when every particle is one sphere: narrowphase into batches.
void singleSpherePairLoop(WorldState& s, PairTotals& t) {
  const int sphereCount = static_cast<int>(s.spherePos.size());
  const Vec3* spherePos = s.spherePos.data();
  const double* radius = s.radius.data();
  const int* pairStart = s.pairStart.data();
  const int* pairOther = s.pairOther.data();
  Vec3* pairShear = s.pairShear.data();
  ContactBatch batch;
  for (int i = 0; i < sphereCount; ++i) {
    const int kEnd = pairStart[i + 1];
    if (pairStart[i] == kEnd) continue;
    const Vec3 pi = spherePos[i];
    const double ri = radius[i];
    const int materialRow = s.sphereMaterial[i] * s.materialCount;
    for (int k = pairStart[i]; k < kEnd; ++k) {
      const int j = pairOther[k];
      const double touch = ri + radius[j];
      const double dist2 = (spherePos[j] - pi).squaredNorm();
      if (dist2 >= touch * touch) {
        // Apart: the tangential spring is released (written only when it holds something).
        Vec3& shear = pairShear[k];
        if (shear.x() != 0.0 || shear.y() != 0.0 || shear.z() != 0.0) shear.setZero();
        continue;
      }
      const int c = batch.count++;
      batch.pair[c] = k;
      batch.first[c] = i;
      batch.dist2[c] = dist2;
      batch.touch[c] = touch;
      batch.effRadius[c] = s.pairEffRadius[k];
      batch.twoEffYoungsEffMass[c] = 2.0 * s.pairParams[materialRow + s.sphereMaterial[j]].effectiveYoungs * s.pairEffMass[k];
      if (batch.count == ContactBatch::kCapacity) processSingleSphereBatch(s, batch, t);
    }
  }
  processSingleSphereBatch(s, batch, t);
}

/// The pair loop in general (clumps): owners looked up, lever arms from their centres of mass.
void generalPairLoop(WorldState& s, PairTotals& t) {
  const int sphereCount = static_cast<int>(s.spherePos.size());
  const double dt = s.dt;
  const bool allowAttractive = s.def.allowAttractiveNormalForce;
  HertzMindlinResult r;
  for (int i = 0; i < sphereCount; ++i) {
    const Vec3 pi = s.spherePos[i];
    const double ri = s.radius[i];
    const int oi = s.owner[i];
    for (int k = s.pairStart[i]; k < s.pairStart[i + 1]; ++k) {
      const int j = s.pairOther[k];
      const Vec3 d = s.spherePos[j] - pi;
      const double rj = s.radius[j];
      const double touch = ri + rj;
      const double dist2 = d.squaredNorm();
      if (dist2 >= touch * touch) {
        s.pairShear[k].setZero();  // apart: the tangential spring is released
        continue;
      }
      ++t.contactCount;
      const double dist = std::sqrt(dist2);
      const Vec3 n = d * (1.0 / dist);  // from i to j
      const double overlap = touch - dist;
      const int oj = s.owner[j];
      // Contact point: the middle of the overlap. Lever arms from each owner's COM.
      const Vec3 contact = pi + (ri - 0.5 * overlap) * n;
      const Vec3 armI = contact - s.position[oi];
      const Vec3 armJ = contact - s.position[oj];
      const Vec3 relVel = (s.velocity[oj] + s.angularVelocity[oj].cross(armJ)) -
                          (s.velocity[oi] + s.angularVelocity[oi].cross(armI));
      const double normalSpeed = relVel.dot(n);
      const Vec3 tangentialVelocity = relVel - normalSpeed * n;
      const MaterialPairParams& p = s.pairParams[s.sphereMaterial[i] * s.materialCount + s.sphereMaterial[j]];
      hertzMindlin(p, s.pairEffRadius[k], s.pairEffMass[k], overlap, normalSpeed, tangentialVelocity, n,
                   s.pairShear[k], dt, allowAttractive, r);
      // Equal and opposite forces at the contact point.
      const Vec3 forceOnJ = r.normalForce * n + r.tangentialForce;
      s.force[oj] += forceOnJ;
      s.force[oi] -= forceOnJ;
      s.torque[oj] += armJ.cross(forceOnJ);
      s.torque[oi] -= armI.cross(forceOnJ);
      finishContact(s, p, r, oi, oj, armI.norm(), armJ.norm(), overlap, std::min(ri, rj), t);
    }
  }
}

}  // namespace

void computePairForces(WorldState& s) {
  PairTotals t;
  t.maxStiffness = s.maxStiffnessPerMass;
  t.maxOverlapRatio = s.maxOverlapRatio;
  if (s.allSingleSpheres) {
    singleSpherePairLoop(s, t);
  } else {
    generalPairLoop(s, t);
  }
  s.pairContactCount = t.contactCount;
  s.maxStiffnessPerMass = t.maxStiffness;
  s.maxOverlapRatio = t.maxOverlapRatio;
  s.energy.contactNormalElastic += t.normalElastic;
  s.energy.contactTangentialElastic += t.tangentialElastic;
  s.energy.dissipatedNormalDamping += t.normalDamping;
  s.energy.dissipatedTangentialDamping += t.tangentialDamping;
  s.energy.dissipatedFriction += t.friction;
  s.energy.dissipatedRollingFriction += t.rolling;
}

}  // namespace dem
