// Small builders of WorldDefs shared by the dem tests.
#pragma once

#include "dem/dem.h"

namespace dem::test {

/// One material, self-interaction with the given restitution and friction.
inline WorldDef singleMaterialDef(double density, double youngs, double poisson, double restitution,
                                  double friction, double rollingFriction = 0.0) {
  WorldDef def;
  def.materials.push_back(MaterialDef{"grain", density, youngs, poisson});
  def.interactions.push_back(InteractionDef{0, 0, restitution, friction, rollingFriction});
  return def;
}

/// Adds a rigid wall material (E = 1e30 Pa: its compliance vanishes to round-off) and its
/// interaction with material 0. Returns the wall material index.
inline int addRigidWallMaterial(WorldDef& def, double restitution, double friction, double rollingFriction = 0.0) {
  def.materials.push_back(MaterialDef{"rigid", 7850.0, 1e30, 0.3});
  const int m = static_cast<int>(def.materials.size()) - 1;
  def.interactions.push_back(InteractionDef{0, m, restitution, friction, rollingFriction});
  return m;
}

inline int addSphereTemplate(WorldDef& def, double radius, int material = 0) {
  def.templates.push_back(TemplateDef{"sphere", {SphereDef{Vec3::Zero(), radius}}, material});
  return static_cast<int>(def.templates.size()) - 1;
}

inline WallDef planeWall(const std::string& name, int material, const Vec3& point, const Vec3& normal) {
  WallDef w;
  w.name = name;
  w.material = material;
  w.isPlane = true;
  w.planePoint = point;
  w.planeNormal = normal;
  return w;
}

/// Square of side `size` in the plane z = 0 centred at the origin, split into n x n cells
/// of two triangles each (normals +z).
inline WallDef tiledSquare(const std::string& name, int material, double size, int n) {
  WallDef w;
  w.name = name;
  w.material = material;
  const double h = size / n;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) w.localVertices.emplace_back(-0.5 * size + i * h, -0.5 * size + j * h, 0.0);
  auto id = [n](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      w.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      w.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return w;
}

/// Spheres of radius 1 mm on an nx x ny x nz lattice (pitch 2.1 r across, 2.05 r up; with
/// `jitter`, up to 0.25 r off it, so that some start overlapping), each thrown at up to 2 m/s in a
/// pattern of its indices, in gravity, inside a domain box 0.2 r beyond the outermost centres:
/// over a few hundred 2 us steps many leave the box (taken out) while the rest collide.
inline WorldDef spheresThrownOutOfATightDomain(int nx, int ny, int nz, bool jitter) {
  WorldDef def = singleMaterialDef(2650.0, 1e7, 0.25, 0.5, 0.5, 0.02);
  const double r = 1e-3;
  addSphereTemplate(def, r);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double offset = jitter ? 0.05 * r * static_cast<double>((i * 7 + j * 13 + k * 17) % 11 - 5) : 0.0;
        const Vec3 p(2.1 * r * i + offset, 2.1 * r * j, r + 2.05 * r * k + offset);
        const Vec3 v(static_cast<double>((i * 3 + j * 5 + k * 7) % 5 - 2), static_cast<double>((i * 5 + k * 3) % 5 - 2),
                     static_cast<double>((j * 7 + k) % 5 - 2));
        def.particles.push_back(ParticleDef{0, p, Quat::Identity(), v, Vec3::Zero()});
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
  def.gravity = Vec3(0.0, 0.0, -9.81);
  def.timeStep = 2e-6;
  def.domain.enabled = true;
  def.domain.min = lo - Vec3::Constant(0.2 * r);
  def.domain.max = hi + Vec3::Constant(0.2 * r);
  return def;
}

}  // namespace dem::test
