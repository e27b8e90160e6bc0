// Narrowphase and forces of sphere-sphere contacts, over the half neighbour list. Each
// candidate pair keeps its tangential displacement in pairShear (reset to zero when the
// spheres are apart). Forces and torques go straight to the two owner particles.
#include <algorithm>
#include <cmath>

#include "dem/world_state.h"

namespace dem {

/// Largest rolling-friction torque that cannot reverse w in one step: |w| I_min / dt.
double maxRollingTorque(const WorldState& s, int body, double angularSpeed) {
  if (s.isotropic[body]) return angularSpeed / (s.invInertiaIso[body] * s.dt);
  const double largestInverse = s.invInertiaBody[body].diagonal().maxCoeff();
  return angularSpeed / (largestInverse * s.dt);
}

void computePairForces(WorldState& s) {
  const int sphereCount = static_cast<int>(s.spherePos.size());
  const int materialCount = s.materialCount;
  const double dt = s.dt;
  const bool allowAttractive = s.def.allowAttractiveNormalForce;
  int contactCount = 0;
  double maxStiffness = s.maxStiffnessPerMass, maxOverlapRatio = s.maxOverlapRatio;
  double normalElastic = 0.0, tangentialElastic = 0.0;
  double normalDamping = 0.0, tangentialDamping = 0.0, friction = 0.0, rolling = 0.0;
  HertzMindlinResult r;

  for (int i = 0; i < sphereCount; ++i) {
    const int kEnd = s.pairStart[i + 1];
    if (s.pairStart[i] == kEnd) continue;
    const Vec3 pi = s.spherePos[i];
    const double ri = s.radius[i];
    const int oi = s.owner[i];
    const int materialRow = s.sphereMaterial[i] * materialCount;
    for (int k = s.pairStart[i]; k < kEnd; ++k) {
      const int j = s.pairOther[k];
      const Vec3 d = s.spherePos[j] - pi;
      const double rj = s.radius[j];
      const double touch = ri + rj;
      const double dist2 = d.squaredNorm();
      if (dist2 >= touch * touch) {
        s.pairShear[k].setZero();  // apart: the tangential spring is released
        continue;
      }
      ++contactCount;
      const double dist = std::sqrt(dist2);
      const Vec3 n = d / dist;  // from i to j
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

      const MaterialPairParams& p = s.pairParams[materialRow + s.sphereMaterial[j]];
      const double effectiveRadius = ri * rj / touch;
      const double effectiveMass = 1.0 / (s.invMass[oi] + s.invMass[oj]);
      hertzMindlin(p, effectiveRadius, effectiveMass, overlap, normalSpeed, tangentialVelocity, n,
                   s.pairShear[k], dt, allowAttractive, r);

      // Equal and opposite forces at the contact point.
      const Vec3 forceOnJ = r.normalForce * n + r.tangentialForce;
      s.force[oj] += forceOnJ;
      s.force[oi] -= forceOnJ;
      s.torque[oj] += armJ.cross(forceOnJ);
      s.torque[oi] -= armI.cross(forceOnJ);

      // Rolling friction on each body, from its own angular velocity (EDEM type A).
      if (p.rollingFriction > 0.0) {
        const double fn = std::abs(r.normalForce);
        const double wi = s.angularVelocity[oi].norm(), wj = s.angularVelocity[oj].norm();
        const Vec3 tauI = rollingFrictionTorque(p.rollingFriction, fn, armI.norm(), s.angularVelocity[oi], maxRollingTorque(s, oi, wi));
        const Vec3 tauJ = rollingFrictionTorque(p.rollingFriction, fn, armJ.norm(), s.angularVelocity[oj], maxRollingTorque(s, oj, wj));
        s.torque[oi] += tauI;
        s.torque[oj] += tauJ;
        rolling -= (tauI.dot(s.angularVelocity[oi]) + tauJ.dot(s.angularVelocity[oj])) * dt;
      }

      normalElastic += r.normalElasticEnergy;
      tangentialElastic += r.tangentialElasticEnergy;
      normalDamping += r.normalDampingLoss;
      tangentialDamping += r.tangentialDampingLoss;
      friction += r.frictionLoss;
      maxStiffness = std::max(maxStiffness, r.stiffnessPerMass);
      maxOverlapRatio = std::max(maxOverlapRatio, overlap / std::min(ri, rj));
    }
  }
  s.pairContactCount = contactCount;
  s.maxStiffnessPerMass = maxStiffness;
  s.maxOverlapRatio = maxOverlapRatio;
  s.energy.contactNormalElastic += normalElastic;
  s.energy.contactTangentialElastic += tangentialElastic;
  s.energy.dissipatedNormalDamping += normalDamping;
  s.energy.dissipatedTangentialDamping += tangentialDamping;
  s.energy.dissipatedFriction += friction;
  s.energy.dissipatedRollingFriction += rolling;
}

}  // namespace dem
