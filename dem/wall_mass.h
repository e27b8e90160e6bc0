// The damping mass of a particle-wall contact (docs/dem.md, "Contact law"): the particle's
// mass against a wall of infinite mass, the reduced mass against a wall with a WallMassModel.
// Internal to dem/ (dem/walls.cpp).
#pragma once

#include "dem/types.h"

namespace dem {

/// 1/m_w of a wall with `model` at the contact point `point` (unit: m, world) along the unit
/// normal `normal` (world): w + (r x n) . Iinv (r x n), r = point - c (unit: 1/kg).
inline double wallInverseMassAt(const WallMassModel& model, const Vec3& point, const Vec3& normal) {
  const Vec3 rn = (point - model.referencePoint).cross(normal);
  return model.inverseMass + rn.dot(model.inverseInertia * rn);
}

/// 1/m* of a contact between a particle of inverse mass `particleInverseMass` (unit: 1/kg) and
/// a wall of inverse effective mass `wallInverseMass`; and m* itself. A particle and a wall that
/// both cannot move (both 0) would have no finite m*: the particle's mass is kept then, as
/// against a wall without a model.
struct DampingMass {
  double mass = 0.0;          ///< m* (unit: kg)
  double inverseMass = 0.0;   ///< 1/m* (unit: 1/kg)
};
inline DampingMass reducedDampingMass(double particleMass, double particleInverseMass, double wallInverseMass) {
  const double inverse = particleInverseMass + wallInverseMass;
  if (!(inverse > 0.0)) return DampingMass{particleMass, particleInverseMass};
  return DampingMass{1.0 / inverse, inverse};
}

}  // namespace dem
