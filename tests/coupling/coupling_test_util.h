// Helpers shared by the coupling tests: box meshes, the materials and a one-particle world.
#pragma once

#include <cmath>
#include <numbers>

#include "coupling/simulation.h"

namespace coupling::test {

/// Box [lo, hi] (unit: m), 8 vertices, 12 triangles counter-clockwise seen from outside.
inline machine::TriangleMesh makeBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  machine::TriangleMesh mesh;
  for (int k = 0; k < 8; ++k) {  // corner k: x from bit 0, y from bit 1, z from bit 2
    mesh.vertices.emplace_back((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), (k & 4) ? hi.z() : lo.z());
  }
  mesh.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                    {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return mesh;
}

inline constexpr double kG = 9.80665;  ///< standard gravity (unit: m/s^2)

/// A world with two materials, 0 = particle (given density and E, nu = 0.25) and 1 = steel
/// (E = 2.1e11 Pa, nu = 0.3; model.md §4), their interactions (Table 3: e = 0.5, mu = 0.3,
/// mu_r = 0.01 unless given) and one template: a sphere of `radius`.
inline dem::WorldDef makeWorldDef(double radius, double density, double youngs, double dt,
                                  const Eigen::Vector3d& gravity, double rollingFriction = 0.01) {
  dem::WorldDef w;
  w.materials.push_back(dem::MaterialDef{"particle", density, youngs, 0.25});
  w.materials.push_back(dem::MaterialDef{"steel", 7850.0, 2.1e11, 0.3});
  w.interactions.push_back(dem::InteractionDef{0, 0, 0.5, 0.3, rollingFriction});
  w.interactions.push_back(dem::InteractionDef{0, 1, 0.5, 0.3, rollingFriction});
  dem::TemplateDef sphere;
  sphere.name = "sphere";
  sphere.spheres.push_back(dem::SphereDef{dem::Vec3::Zero(), radius});
  sphere.material = 0;
  w.templates.push_back(sphere);
  w.gravity = gravity;
  w.timeStep = dt;
  w.skin = 0.2 * radius;
  w.expectedImpactSpeed = 3.0;
  return w;
}

/// Mass of a sphere (unit: kg).
inline double sphereMass(double radius, double density) {
  return 4.0 / 3.0 * std::numbers::pi * radius * radius * radius * density;
}

/// Restitution of the DEM's Hertz-Mindlin dashpot (calibrated with the particle mass, as
/// against a wall of infinite mass) when the wall really has the effective mass mEff at the
/// contact: the reduced mass is mu = m mEff/(m + mEff) < m, so the dashpot is stronger against
/// it by sqrt(m/mu): beta_eff = beta sqrt(1 + m/mEff), e_eff = exp(pi beta_eff /
/// sqrt(1 - beta_eff^2)) (inverse of beta = ln e / sqrt(ln^2 e + pi^2), exact for this model,
/// verification.md G3). docs/coupling.md, "Impact of a rigid pendulum".
inline double effectiveRestitution(double e, double massRatio /* m / mEff */) {
  const double lnE = std::log(e);
  const double beta = lnE / std::sqrt(lnE * lnE + std::numbers::pi * std::numbers::pi);
  const double betaEff = beta * std::sqrt(1.0 + massRatio);
  return std::exp(std::numbers::pi * betaEff / std::sqrt(1.0 - betaEff * betaEff));
}

}  // namespace coupling::test
