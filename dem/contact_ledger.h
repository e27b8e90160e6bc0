// The energy books of one contact, exact for the integrator (docs/energy.md, "What the books
// take from the integrator").
//
// Velocity Verlet moves a particle over a step by dx = dt v(t + dt/2) and changes its kinetic
// energy by 1/2 (F(t) + F(t + dt)) . dx (plus dt^2/(8 m) (|F(t+dt)|^2 - |F(t)|^2), which
// telescopes over the run). The work a contact's loads do on its two bodies over the step is
// then 1/2 (F_k(t) + F_k(t + dt)) . du for each of its parts k, with du = dt v_rel the
// displacement of j relative to i at the contact point (v_rel: the relative velocity the force
// evaluation reads, the half-step velocities). So each part books the trapezoid of its own
// force over du: the force of this step and the one of the last step, kept per contact in a
// ContactLoadHistory. The dissipative parts book it as their loss; Hertz's spring as its work,
// contactElasticWork, beside the strain it stores. What the two differ by is energy the normal
// contact law itself made or lost, not the integrator's: a contact that appears with a finite
// overlap (a sphere deep in a blade whose face it reaches past an edge), and Hertz's trapezoid
// error (second order in dt). The ledger shows it as its own term (docs/energy.md, "Energy made
// by the contact laws"). The Mindlin spring books its work likewise: with its strain and the
// friction it gives the energy the tangential law made (its change of stiffness with the
// overlap, 1/2 |s|^2 dS_t), counted there too.
//
// The last step's force is taken with this step's lever arms (the torques of the last step
// came from the last step's arms): a difference of second order a step, of either sign as the
// overlap grows and shrinks.
#pragma once

#include <cstdint>

#include "dem/contact_force.h"
#include "dem/math.h"

namespace dem {

/// The loads of one contact at the last step (zero before it touched), on j (or the sphere of a
/// wall contact), world frame.
struct ContactLoadHistory {
  Vec3 normalElastic = Vec3::Zero();     ///< Hertz's force (unit: N)
  Vec3 normalDamping = Vec3::Zero();     ///< the normal dashpot's force (unit: N)
  Vec3 tangentialSpring = Vec3::Zero();  ///< the tangential spring's force, capped while sliding (unit: N)
  Vec3 tangentialDamping = Vec3::Zero(); ///< the tangential dashpot's force (unit: N)
  Vec3 rollingOnI = Vec3::Zero();        ///< rolling-friction torque on i (unit: N m)
  Vec3 rollingOnJ = Vec3::Zero();        ///< on j (unit: N m; the sphere's for a wall contact)
  uint64_t set = 0;                      ///< 1: the contact touched at the last step (no padding: checkpoints copy it)
};

/// The dissipation of one pass over the contacts (unit: J).
struct ContactDissipation {
  double normalDamping = 0.0, tangentialDamping = 0.0, friction = 0.0, rolling = 0.0;
  double elasticWork = 0.0;  ///< work of Hertz's forces and the Mindlin springs on the particles
};

/// Books the dashpots and the friction of one contact step into `d` and keeps this step's
/// forces in `h`. `displacement` = dt v_rel (j relative to i at the contact point; its normal
/// part dt v_n n). Friction: while sliding, the trapezoid of the spring's force over the slip
/// (the part of the trial spring the cap took back), 1/2 (S_t s(t) + S_t s(t+dt)) . slip; a
/// steady slide books mu F_n |v_t| dt, the Coulomb work, and the sum is >= 0 when the spring
/// points along the slip. The last step's spring is turned into this step's tangent plane first.
/// Elastic work: the trapezoid of Hertz's force and of the Mindlin spring's over du. What the
/// spring's strain, its work and the friction differ by is energy the tangential law made (its
/// stiffness changes with the overlap: 1/2 |s|^2 dS_t, energy without work), which the ledger
/// counts with the normal law's (docs/energy.md, "Energy made by the contact laws").
AGRIDEM_ALWAYS_INLINE void bookContactStep(const HertzMindlinResult& r, const Vec3& normal, Vec3 displacement,
                                           ContactLoadHistory& h, ContactDissipation& d) {
  // Through memory: no product of the books then merges with one of the forces'
  // (opaqueToCompiler, dem/contact_force.h).
  asm("" : "+m"(displacement));
  const Vec3 normalElastic = opaqueToCompiler(r.elasticNormalForce) * normal;
  const Vec3 normalDamping = r.normalDampingForce * normal;
  const Vec3 spring = r.tangentialForce - r.tangentialDampingForce;
  d.normalDamping -= 0.5 * (h.normalDamping + normalDamping).dot(displacement);
  d.tangentialDamping -= 0.5 * (h.tangentialDamping + r.tangentialDampingForce).dot(displacement);
  double friction = 0.0;
  if (r.sliding) {
    Vec3 lastSpring = h.tangentialSpring;
    rotateShearIntoPlane(lastSpring, normal);
    friction = -0.5 * (lastSpring + spring).dot(r.slip);
  }
  d.friction += friction;
  d.elasticWork += 0.5 * (h.normalElastic + normalElastic).dot(displacement);
  // The Mindlin spring's work the same way, as the integrator applies it (the last step's
  // spring as it was, not turned).
  d.elasticWork += 0.5 * (h.tangentialSpring + spring).dot(displacement);
  h.normalElastic = normalElastic;
  h.normalDamping = normalDamping;
  h.tangentialSpring = spring;
  h.tangentialDamping = r.tangentialDampingForce;
  h.set = 1;
}

/// The step after a contact's last: its last forces' half of the trapezoid over this step's
/// displacement (the other half, the force of now, is 0). `displacement` as in bookContactStep,
/// taken with the spheres just touching; turnI, turnJ: dt w of each body (relative to the wall
/// where the rolling torque reaches it).
AGRIDEM_ALWAYS_INLINE void bookContactEnd(const ContactLoadHistory& h, const Vec3& displacement, const Vec3& turnI,
                                          const Vec3& turnJ, ContactDissipation& d) {
  d.normalDamping -= 0.5 * h.normalDamping.dot(displacement);
  d.tangentialDamping -= 0.5 * h.tangentialDamping.dot(displacement);
  d.elasticWork += 0.5 * h.normalElastic.dot(displacement);
  d.elasticWork += 0.5 * h.tangentialSpring.dot(displacement);
  d.rolling -= 0.5 * (h.rollingOnI.dot(turnI) + h.rollingOnJ.dot(turnJ));
}

/// The rolling friction of one body of a contact: the trapezoid of its torque over the body's
/// turn dt w (w relative to the wall where the torque reaches the wall).
AGRIDEM_ALWAYS_INLINE void bookRollingStep(const Vec3& torque, const Vec3& angularVelocity, double dt,
                                           Vec3& lastTorque, ContactDissipation& d) {
  d.rolling -= 0.5 * (lastTorque + torque).dot(angularVelocity) * dt;
  lastTorque = torque;
}

}  // namespace dem
