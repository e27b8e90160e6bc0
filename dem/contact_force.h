// Pure functions for one contact: Hertz-Mindlin (no slip) with damping from restitution,
// Coulomb friction on a tangential spring kept in the current tangent plane, and EDEM's
// rolling friction ("type A"). The formulas are model.md §4 (docs/dem.md, "Contact law"):
//
//   1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j        1/R* = 1/R_i + 1/R_j   1/m* = 1/m_i + 1/m_j
//   1/G* = 2(2-nu_i)(1+nu_i)/E_i + 2(2-nu_j)(1+nu_j)/E_j
//   F_n  = 4/3 E* sqrt(R*) d^(3/2)    S_n = 2 E* sqrt(R* d)    S_t = 8 G* sqrt(R* d)
//   beta = ln e / sqrt(ln^2 e + pi^2)  F_nd = -2 sqrt(5/6) beta sqrt(S_n m*) v_n   (opposes v_n)
//   F_t  = -S_t s - 2 sqrt(5/6) beta sqrt(S_t m*) v_t,   |S_t s| <= mu |F_n|
//
// A rigid wall has 1/E = 0, R = infinity and m = infinity (its terms drop out).
// Sign convention: n points from body i to body j; v_n = (v_j - v_i) . n at the contact
// point, > 0 when separating; s is the tangential displacement of j relative to i. The
// forces returned act on j; i gets the opposite.
#pragma once

#include <algorithm>
#include <cmath>

#include "dem/math.h"

namespace dem {

/// Contact parameters of one material pair, derived once from the defs.
struct MaterialPairParams {
  double effectiveYoungs = 0.0;   ///< E* (unit: Pa)
  double effectiveShear = 0.0;    ///< G* (unit: Pa)
  double dampingFactor = 0.0;     ///< 2 sqrt(5/6) |beta| (dimensionless)
  double sqrtShearToNormal = 0.0; ///< sqrt(S_t/S_n) = sqrt(4 G*/E*)
  double friction = 0.0;          ///< mu
  double rollingFriction = 0.0;   ///< mu_r
  double restitution = 1.0;       ///< e
  bool defined = false;           ///< an InteractionDef exists for the pair
};

/// 1/E* contribution of one body: (1 - nu^2)/E (unit: 1/Pa).
inline double youngsCompliance(double youngsModulus, double poissonRatio) {
  return (1.0 - poissonRatio * poissonRatio) / youngsModulus;
}
/// 1/G* contribution of one body: 2 (2 - nu)(1 + nu)/E (unit: 1/Pa).
inline double shearCompliance(double youngsModulus, double poissonRatio) {
  return 2.0 * (2.0 - poissonRatio) * (1.0 + poissonRatio) / youngsModulus;
}
/// beta = ln e / sqrt(ln^2 e + pi^2) (negative for e < 1, 0 for e = 1).
inline double dampingBeta(double restitution) {
  const double lnE = std::log(restitution);
  return lnE / std::sqrt(lnE * lnE + M_PI * M_PI);
}

/// Result of one Hertz-Mindlin evaluation, with this step's energy increments.
struct HertzMindlinResult {
  double normalForce = 0.0;        ///< on j along n, elastic + damping (unit: N); > 0 repulsive
  double elasticNormalForce = 0.0; ///< Hertz part alone, >= 0 (unit: N): the Coulomb and rolling limits
  Vec3 tangentialForce = Vec3::Zero(); ///< on j (unit: N, world)
  double normalStiffness = 0.0;    ///< S_n (unit: N/m), for the time-step check (S_n / m*)
  double normalElasticEnergy = 0.0;    ///< (8/15) E* sqrt(R*) d^(5/2) = 2/5 F_n,el d (unit: J)
  double tangentialElasticEnergy = 0.0;///< 1/2 S_t |s|^2 (unit: J)
  // The parts the energy books need (dem/contact_ledger.h); none of them changes a force.
  double normalDampingForce = 0.0;     ///< the dashpot's part of normalForce (on j along n, unit: N)
  Vec3 tangentialDampingForce = Vec3::Zero(); ///< the dashpot's part of tangentialForce (0 while sliding, unit: N)
  Vec3 slip = Vec3::Zero();            ///< while sliding: trial spring minus the capped one (unit: m; else 0)
  bool sliding = false;                ///< the Coulomb cap acted this step
};

/// x, as a value the compiler cannot see through. The energy books take products of values the
/// forces also use (v_n n, gamma_t v_t); the compiler would then compute the product once for
/// both, and the force's add, which it fuses with the product (FMA contraction) while the
/// product has one use, would round differently: the books must not change a force's bits.
/// Costs a store and a load.
AGRIDEM_ALWAYS_INLINE double opaqueToCompiler(double x) {
  asm("" : "+m"(x));
  return x;
}

/// Rotates the tangential spring s into the plane normal to n, keeping its length
/// (the contact frame turns with the bodies; the spring must not grow a normal part).
/// A normal part below 1e-7 of the length (a contact frame that turned by less than 1e-7
/// rad since the last step) is removed without the rescale, whose factor would differ from 1
/// by less than 1e-14.
AGRIDEM_ALWAYS_INLINE void rotateShearIntoPlane(Vec3& shear, const Vec3& normal) {
  const double length2 = shear.squaredNorm();
  if (length2 == 0.0) return;
  const double normalPart = shear.dot(normal);
  shear -= normalPart * normal;
  if (normalPart * normalPart <= 1e-14 * length2) return;
  const double projected2 = length2 - normalPart * normalPart;
  if (projected2 > 0.0) shear *= std::sqrt(length2 / projected2);
}

/// One contact with overlap > 0. `shear` is the tangential history: rotated into the current
/// plane, advanced by v_t dt; the total tangential force (spring and dashpot) is capped by
/// Coulomb, and while it is the spring carries the capped force alone. normalSpeed = v_n, tangentialVelocity = v_t (of j relative to i,
/// unit: m/s).
///
/// The Coulomb limit is mu F_n,el, the *elastic* part of the normal force (the contact
/// pressure), not mu |F_n|. Why: over a whole impact the normal dashpot's impulse is zero
/// (int gamma(d) v_n dt = int gamma(d) dd over a closed path in d), so int F_n,el dt is
/// exactly the normal impulse (1 + e) m* v_n, and a sphere sliding throughout gets the
/// tangential impulse mu (1 + e) m* v_n of rigid-body theory (docs/verification.md, "The closed forms"; G4, G5).
/// With mu |F_n| the dashpot's pull at the end of the contact (attractive force allowed)
/// and its push at the start would add friction that has no contact pressure behind it.
///
/// This form takes the two square roots of the normal part, sqrt(R* d) and sqrt(S_n m*),
/// computed by the caller (the pair loop computes them for a batch of contacts at once, where
/// they vectorise); hertzMindlin below computes them itself.
AGRIDEM_ALWAYS_INLINE void hertzMindlinWithRoots(const MaterialPairParams& p, double overlap, double sqrtRd,
                                                 double sqrtSnM, double normalSpeed, const Vec3& tangentialVelocity,
                                                 const Vec3& normal, Vec3& shear, double dt, bool allowAttractive,
                                                 HertzMindlinResult& out) {
  // Normal: elastic Hertz force and tangent stiffness.
  const double normalStiffness = 2.0 * p.effectiveYoungs * sqrtRd;       // S_n
  const double elasticNormal = (2.0 / 3.0) * normalStiffness * overlap;  // 4/3 E* sqrt(R*) d^1.5
  const double normalDamping = p.dampingFactor * sqrtSnM;                // gamma_n
  double normalForce = elasticNormal - normalDamping * normalSpeed;
  double dampingPart = -normalDamping * normalSpeed;
  if (!allowAttractive && normalForce < 0.0) {
    // Clipped: the dashpot does only the work that brings the force to zero.
    dampingPart = -elasticNormal;
    normalForce = 0.0;
  }
  out.normalForce = normalForce;
  out.elasticNormalForce = elasticNormal;
  out.normalStiffness = normalStiffness;
  out.normalElasticEnergy = 0.4 * elasticNormal * overlap;
  out.normalDampingForce = dampingPart;

  // Tangential: spring in the current tangent plane plus dashpot, total capped by Coulomb.
  const double tangentialStiffness = 8.0 * p.effectiveShear * sqrtRd;   // S_t = 8 G* sqrt(R* d)
  const double tangentialDamping = p.dampingFactor * p.sqrtShearToNormal * sqrtSnM;  // gamma_t
  rotateShearIntoPlane(shear, normal);
  shear += tangentialVelocity * dt;
  Vec3 tangentialForce = -tangentialStiffness * shear - tangentialDamping * tangentialVelocity;
  const double forceLength2 = tangentialForce.squaredNorm();
  const double coulombLimit = p.friction * elasticNormal;
  if (forceLength2 > coulombLimit * coulombLimit) {
    // Sliding: the force is scaled back to the limit, the spring carries all of it and the
    // dashpot is off (LIGGGHTS's `tangential history`). (Leaving the spring at what the capped
    // force and the dashpot leave, LAMMPS's rule, stores a spring pointing against the slip
    // while the dashpot dominates early in an impact; it then unloads the friction force
    // below the limit mid-contact: 1 % less tangential impulse in verification.md G5.)
    // The slip (trial spring minus the capped one) is what the friction books work on.
    tangentialForce *= coulombLimit / std::sqrt(forceLength2);
    const Vec3 trial = shear;
    shear = -tangentialForce / tangentialStiffness;
    out.tangentialElasticEnergy = 0.5 * tangentialStiffness * shear.squaredNorm();
    out.tangentialDampingForce.setZero();
    out.slip = trial - shear;
    out.sliding = true;
  } else {
    out.tangentialElasticEnergy = 0.5 * tangentialStiffness * shear.squaredNorm();
    out.tangentialDampingForce = -(opaqueToCompiler(tangentialDamping) * tangentialVelocity);
    out.slip.setZero();
    out.sliding = false;
  }
  out.tangentialForce = tangentialForce;
}

/// hertzMindlinWithRoots with its square roots: sqrt(R* d) and sqrt(S_n m*), S_n = 2 E* sqrt(R* d).
AGRIDEM_ALWAYS_INLINE void hertzMindlin(const MaterialPairParams& p, double effectiveRadius, double effectiveMass,
                                        double overlap, double normalSpeed, const Vec3& tangentialVelocity,
                                        const Vec3& normal, Vec3& shear, double dt, bool allowAttractive,
                                        HertzMindlinResult& out) {
  const double sqrtRd = std::sqrt(effectiveRadius * overlap);
  const double sqrtSnM = std::sqrt(2.0 * p.effectiveYoungs * sqrtRd * effectiveMass);
  hertzMindlinWithRoots(p, overlap, sqrtRd, sqrtSnM, normalSpeed, tangentialVelocity, normal, shear, dt,
                        allowAttractive, out);
}

/// EDEM rolling friction on a body: tau = -mu_r F_n R w/|w|, R from the body's centre of
/// mass to the contact point, F_n the elastic normal force (as for Coulomb, hertzMindlin). Capped so that it cannot reverse w within one step
/// (|tau| dt <= |w| / invInertia), which would make it chatter about w = 0.
inline Vec3 rollingFrictionTorque(double rollingFriction, double normalForceMagnitude,
                                  double leverArm, const Vec3& angularVelocity,
                                  double maxTorqueMagnitude) {
  const double w = angularVelocity.norm();
  if (w == 0.0 || rollingFriction == 0.0) return Vec3::Zero();
  const double magnitude =
      std::min(rollingFriction * normalForceMagnitude * leverArm, maxTorqueMagnitude);
  return (-magnitude / w) * angularVelocity;
}

}  // namespace dem
