// Narrowphase and forces of sphere-sphere contacts, over the half neighbour list. Each
// candidate pair keeps its tangential displacement in pairShear (reset to zero when the
// spheres are apart).
//
// Two ways to the particles' loads, with the same operations in the same order on every
// particle, so that they give the same bits (docs/dem.md, "Threads"):
//  * one thread: each contact's force and torques are added straight to its two owners, in
//    pair order;
//  * several: the rows of the list run on the threads and each contact's loads are kept in
//    its pair's slot (WorldState::pairLoad*), then each particle sums its own contacts, on the
//    threads, in pair order: first those where it is the second sphere (rows before its own),
//    then its own rows.
// The energy sums are taken per chunk of kPairChunkSpheres rows and added in chunk order, in
// both ways. Dashpots, friction and rolling friction are booked by the trapezoid rule over the
// step (dem/contact_ledger.h), with the last step's forces of each pair in pairLoadHistory.
#include <algorithm>
#include <cmath>

#include "dem/contact_ledger.h"
#include "dem/parallel.h"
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
  ContactDissipation dissipation;
};

/// v as the compiler must have it in memory: a product passed through here is not fused with
/// the add that takes it (FMA contraction, which GCC does by default), so that the one-thread
/// way rounds it as the deferred way does, which stores it first. Costs a store and a load.
AGRIDEM_ALWAYS_INLINE Vec3 materialised(Vec3 v) {
  asm("" : "+m"(v));
  return v;
}

/// Rolling friction of one contact on both bodies (EDEM type A: each from its own angular
/// velocity), then this contact's energy terms and checks into the totals. `rolling`: where
/// the deferred way keeps the two torques (null: added to the particles). `displacement`: dt
/// v_rel at the contact point (j relative to i), for the books; `history`: the pair's loads of
/// the last step.
AGRIDEM_ALWAYS_INLINE void finishContact(WorldState& s, const MaterialPairParams& p, const HertzMindlinResult& r,
                                         int oi, int oj, double armLengthI, double armLengthJ, double overlap,
                                         double minRadius, const Vec3& normal, const Vec3& displacement,
                                         ContactLoadHistory& history, PairTotals& t, Vec3* rollingOnI,
                                         Vec3* rollingOnJ) {
  if (p.rollingFriction > 0.0) {
    const Vec3& wi = s.angularVelocity[oi];
    const Vec3& wj = s.angularVelocity[oj];
    const double fn = r.elasticNormalForce;
    const Vec3 tauI = rollingFrictionTorque(p.rollingFriction, fn, armLengthI, wi, maxRollingTorque(s, oi, wi.norm()));
    const Vec3 tauJ = rollingFrictionTorque(p.rollingFriction, fn, armLengthJ, wj, maxRollingTorque(s, oj, wj.norm()));
    if (rollingOnI) {
      *rollingOnI = tauI;
      *rollingOnJ = tauJ;
    } else {
      s.torque[oi] += materialised(tauI);
      s.torque[oj] += materialised(tauJ);
    }
    bookRollingStep(tauI, wi, s.dt, history.rollingOnI, t.dissipation);
    bookRollingStep(tauJ, wj, s.dt, history.rollingOnJ, t.dissipation);
  }
  bookContactStep(r, normal, displacement, history, t.dissipation);
  t.normalElastic += r.normalElasticEnergy;
  t.tangentialElastic += r.tangentialElasticEnergy;
  // Time-step and overlap checks without a division per contact.
  t.maxStiffness = std::max(t.maxStiffness, r.normalStiffness * (s.invMass[oi] + s.invMass[oj]));
  if (overlap > kMaxOverlapRatio * minRadius) t.maxOverlapRatio = std::max(t.maxOverlapRatio, overlap / minRadius);
}

/// A pair that touched at the last step and is apart now (spheres i < j, pair k): the last
/// forces' half step (bookContactEnd), the contact point where the spheres would just touch.
/// Rare (a step per contact), so kept out of line.
[[gnu::noinline]] void bookPairSeparation(WorldState& s, int i, int j, int k, PairTotals& t) {
  const int oi = s.owner[i], oj = s.owner[j];
  const Vec3 d = s.spherePos[j] - s.spherePos[i];
  const Vec3 n = d / d.norm();
  const Vec3 contact = s.spherePos[i] + s.radius[i] * n;
  const Vec3 relVel = (s.velocity[oj] + s.angularVelocity[oj].cross(contact - s.position[oj])) -
                      (s.velocity[oi] + s.angularVelocity[oi].cross(contact - s.position[oi]));
  bookContactEnd(s.pairLoadHistory[k], s.dt * relVel, s.dt * s.angularVelocity[oi], s.dt * s.angularVelocity[oj],
                 t.dissipation);
  s.pairLoadHistory[k] = ContactLoadHistory{};
}

/// A contact's loads on its two owners: added to them (one thread), or kept in the pair's
/// slot (several) as the terms the gather adds: +F and the torque on j to particle j, -F and the
/// torque on i to particle i (x - y and x + (-y) are the same double).
template <bool Deferred>
AGRIDEM_ALWAYS_INLINE void applyContactLoads(WorldState& s, int k, int oi, int oj, const Vec3& forceOnJ,
                                             const Vec3& torqueOnI, const Vec3& torqueOnJ) {
  if constexpr (Deferred) {
    s.pairLoadForceOnJ[k] = forceOnJ;
    s.pairLoadTorqueOnI[k] = torqueOnI;
    s.pairLoadTorqueOnJ[k] = torqueOnJ;
    s.pairTouching[k] = 1;
  } else {
    const Vec3 force = materialised(forceOnJ);
    s.force[oj] += force;
    s.force[oi] -= force;
    s.torque[oj] += materialised(torqueOnJ);
    s.torque[oi] += materialised(torqueOnI);
  }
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
template <bool Deferred>
AGRIDEM_ALWAYS_INLINE void singleSphereBatch(WorldState& s, ContactBatch& b, PairTotals& t) {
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
  ContactLoadHistory* pairHistory = s.pairLoadHistory.data();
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
    applyContactLoads<Deferred>(s, k, i, j, forceOnJ, -(armLengthI * nCrossF), -(armLengthJ * nCrossF));
    finishContact(s, p, r, i, j, armLengthI, armLengthJ, overlap, std::min(ri, rj), n,
                  dt * (opaqueToCompiler(normalSpeed) * n + tangentialVelocity), pairHistory[k], t,
                  Deferred ? &s.pairLoadRollingOnI[k] : nullptr, Deferred ? &s.pairLoadRollingOnJ[k] : nullptr);
  }
  t.contactCount += b.count;
  b.count = 0;
}

AGRIDEM_HOT_CLONES void processSingleSphereBatch(WorldState& s, ContactBatch& b, PairTotals& t) {
  singleSphereBatch<false>(s, b, t);
}
AGRIDEM_HOT_CLONES void processSingleSphereBatchDeferred(WorldState& s, ContactBatch& b, PairTotals& t) {
  singleSphereBatch<true>(s, b, t);
}

/// The pair loop over the rows [rowBegin, rowEnd) when every particle is one sphere:
/// narrowphase into batches.
template <bool Deferred>
void singleSpherePairRows(WorldState& s, int rowBegin, int rowEnd, PairTotals& t) {
  const Vec3* spherePos = s.spherePos.data();
  const double* radius = s.radius.data();
  const int* pairStart = s.pairStart.data();
  const int* pairOther = s.pairOther.data();
  Vec3* pairShear = s.pairShear.data();
  ContactBatch batch;
  for (int i = rowBegin; i < rowEnd; ++i) {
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
        if (s.pairLoadHistory[k].set) bookPairSeparation(s, i, j, k, t);
        if constexpr (Deferred) s.pairTouching[k] = 0;
        continue;
      }
      const int c = batch.count++;
      batch.pair[c] = k;
      batch.first[c] = i;
      batch.dist2[c] = dist2;
      batch.touch[c] = touch;
      batch.effRadius[c] = s.pairEffRadius[k];
      batch.twoEffYoungsEffMass[c] = 2.0 * s.pairParams[materialRow + s.sphereMaterial[j]].effectiveYoungs * s.pairEffMass[k];
      if (batch.count == ContactBatch::kCapacity) {
        if constexpr (Deferred) processSingleSphereBatchDeferred(s, batch, t);
        else processSingleSphereBatch(s, batch, t);
      }
    }
  }
  if constexpr (Deferred) processSingleSphereBatchDeferred(s, batch, t);
  else processSingleSphereBatch(s, batch, t);
}

/// The pair loop in general (clumps) over the rows [rowBegin, rowEnd): owners looked up, lever
/// arms from their centres of mass.
template <bool Deferred>
void generalPairRows(WorldState& s, int rowBegin, int rowEnd, PairTotals& t) {
  const double dt = s.dt;
  const bool allowAttractive = s.def.allowAttractiveNormalForce;
  // Raw pointers: the stores to the loads and the totals cannot then make the compiler reload
  // the arrays' addresses at every row and pair.
  const int* pairStart = s.pairStart.data();
  const int* pairOther = s.pairOther.data();
  const Vec3* spherePos = s.spherePos.data();
  const double* radius = s.radius.data();
  HertzMindlinResult r;
  // Most rows are empty in a bonded specimen (its bonded pairs are not in the list: the
  // Charpy cut has about 80 pairs in its 475 rows): a row's centre, radius and owner are
  // loaded only when it has pairs, and its first pair is the last row's end.
  int kBegin = pairStart[rowBegin];
  for (int i = rowBegin; i < rowEnd; ++i) {
    const int kEnd = pairStart[i + 1];
    if (kBegin == kEnd) continue;
    const Vec3 pi = spherePos[i];
    const double ri = radius[i];
    const int oi = s.owner[i];
    for (int k = kBegin; k < kEnd; ++k) {
      const int j = pairOther[k];
      const Vec3 d = spherePos[j] - pi;
      const double rj = radius[j];
      const double touch = ri + rj;
      const double dist2 = d.squaredNorm();
      if (dist2 >= touch * touch) {
        s.pairShear[k].setZero();  // apart: the tangential spring is released
        if (s.pairLoadHistory[k].set) bookPairSeparation(s, i, j, k, t);
        if constexpr (Deferred) s.pairTouching[k] = 0;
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
      applyContactLoads<Deferred>(s, k, oi, oj, forceOnJ, -armI.cross(forceOnJ), armJ.cross(forceOnJ));
      finishContact(s, p, r, oi, oj, armI.norm(), armJ.norm(), overlap, std::min(ri, rj), n, dt * relVel,
                    s.pairLoadHistory[k], t, Deferred ? &s.pairLoadRollingOnI[k] : nullptr,
                    Deferred ? &s.pairLoadRollingOnJ[k] : nullptr);
    }
    kBegin = kEnd;
  }
}

template <bool Deferred>
void pairRows(WorldState& s, int rowBegin, int rowEnd, PairTotals& t) {
  if (s.allSingleSpheres) singleSpherePairRows<Deferred>(s, rowBegin, rowEnd, t);
  else generalPairRows<Deferred>(s, rowBegin, rowEnd, t);
}

/// The pairs where a sphere of the particle is the second one, per particle in pair order
/// (CSR: pairIncomingStart, pairIncoming), for the gather of the deferred way.
void buildIncomingPairs(WorldState& s) {
  const int particleCount = static_cast<int>(s.position.size());
  const int pairCount = static_cast<int>(s.pairOther.size());
  s.pairIncomingStart.assign(static_cast<size_t>(particleCount) + 1, 0);
  for (int k = 0; k < pairCount; ++k) ++s.pairIncomingStart[s.owner[s.pairOther[k]] + 1];
  for (int p = 0; p < particleCount; ++p) s.pairIncomingStart[p + 1] += s.pairIncomingStart[p];
  s.pairIncoming.resize(static_cast<size_t>(pairCount));
  std::vector<int> cursor(s.pairIncomingStart.begin(), s.pairIncomingStart.end() - 1);
  for (int k = 0; k < pairCount; ++k) s.pairIncoming[cursor[s.owner[s.pairOther[k]]]++] = k;
}

/// The deferred way's gather: particles [begin, end) add their contacts' loads, in pair
/// order (the one-thread way's order: a particle's incoming pairs have smaller pair indices
/// than its own rows).
void gatherPairLoads(WorldState& s, int begin, int end, bool rolling) {
  for (int p = begin; p < end; ++p) {
    Vec3 force = s.force[p], torque = s.torque[p];
    for (int m = s.pairIncomingStart[p]; m < s.pairIncomingStart[p + 1]; ++m) {
      const int k = s.pairIncoming[m];
      if (!s.pairTouching[k]) continue;
      force += s.pairLoadForceOnJ[k];
      torque += s.pairLoadTorqueOnJ[k];
      if (rolling) torque += s.pairLoadRollingOnJ[k];
    }
    const int kEnd = s.pairStart[s.firstSphere[p + 1]];
    for (int k = s.pairStart[s.firstSphere[p]]; k < kEnd; ++k) {
      if (!s.pairTouching[k]) continue;
      force -= s.pairLoadForceOnJ[k];
      torque += s.pairLoadTorqueOnI[k];
      if (rolling) torque += s.pairLoadRollingOnI[k];
    }
    s.force[p] = force;
    s.torque[p] = torque;
  }
}

/// Adds chunk c's sums and extremes to the stage's.
void addChunkTotals(const PairTotals& c, PairTotals& t) {
  t.contactCount += c.contactCount;
  t.maxStiffness = std::max(t.maxStiffness, c.maxStiffness);
  t.maxOverlapRatio = std::max(t.maxOverlapRatio, c.maxOverlapRatio);
  t.normalElastic += c.normalElastic;
  t.tangentialElastic += c.tangentialElastic;
  t.dissipation.normalDamping += c.dissipation.normalDamping;
  t.dissipation.tangentialDamping += c.dissipation.tangentialDamping;
  t.dissipation.friction += c.dissipation.friction;
  t.dissipation.rolling += c.dissipation.rolling;
  t.dissipation.elasticWork += c.dissipation.elasticWork;
}

}  // namespace

void computePairForces(WorldState& s) {
  const int sphereCount = static_cast<int>(s.spherePos.size());
  const int chunkCount = (sphereCount + kPairChunkSpheres - 1) / kPairChunkSpheres;
  auto rowsOf = [&](int chunk, int* begin, int* end) {
    *begin = chunk * kPairChunkSpheres;
    *end = std::min(sphereCount, *begin + kPairChunkSpheres);
  };
  PairTotals t;
  s.pairLoadHistory.resize(s.pairOther.size());  // sized by the list (dem/neighbor_grid.cpp carries it)
  t.maxStiffness = s.maxStiffnessPerMass;
  t.maxOverlapRatio = s.maxOverlapRatio;
  const int threads = stageThreads(s, sphereCount);
  if (threads <= 1) {
    // Each chunk's sums added as soon as it is done: the order of the several threads' way,
    // without a vector of chunk sums per step.
    for (int c = 0; c < chunkCount; ++c) {
      int begin = 0, end = 0;
      rowsOf(c, &begin, &end);
      PairTotals chunk;
      pairRows<false>(s, begin, end, chunk);
      addChunkTotals(chunk, t);
    }
  } else {
    std::vector<PairTotals> chunkTotals(static_cast<size_t>(chunkCount));
    const size_t pairCount = s.pairOther.size();
    s.pairTouching.resize(pairCount);
    s.pairLoadForceOnJ.resize(pairCount);
    s.pairLoadTorqueOnI.resize(pairCount);
    s.pairLoadTorqueOnJ.resize(pairCount);
    bool rolling = false;
    for (const MaterialPairParams& p : s.pairParams) rolling = rolling || p.rollingFriction > 0.0;
    // Sized even without rolling friction: the rows take the slots' addresses.
    s.pairLoadRollingOnI.resize(pairCount);
    s.pairLoadRollingOnJ.resize(pairCount);
    if (s.pairIncomingVersion != s.pairListVersion) {
      buildIncomingPairs(s);
      s.pairIncomingVersion = s.pairListVersion;
    }
    forEachChunk(chunkCount, threads, [&](int c) {
      int begin = 0, end = 0;
      rowsOf(c, &begin, &end);
      pairRows<true>(s, begin, end, chunkTotals[c]);
    });
    const int particleCount = static_cast<int>(s.position.size());
    const int parts = std::max(1, std::min(threads, particleCount / kParticlesPerThreadPart));
    forEachChunk(parts, threads, [&](int part) {
      int begin = 0, end = 0;
      splitRange(particleCount, parts, part, 1, &begin, &end);
      gatherPairLoads(s, begin, end, rolling);
    });
    for (const PairTotals& c : chunkTotals) addChunkTotals(c, t);
  }
  s.pairContactCount = t.contactCount;
  s.maxStiffnessPerMass = t.maxStiffness;
  s.maxOverlapRatio = t.maxOverlapRatio;
  s.energy.contactNormalElastic += t.normalElastic;
  s.energy.contactTangentialElastic += t.tangentialElastic;
  s.energy.dissipatedNormalDamping += t.dissipation.normalDamping;
  s.energy.dissipatedTangentialDamping += t.dissipation.tangentialDamping;
  s.energy.dissipatedFriction += t.dissipation.friction;
  s.energy.dissipatedRollingFriction += t.dissipation.rolling;
  s.energy.contactElasticWork += t.dissipation.elasticWork;
}

}  // namespace dem
