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

}  // namespace dem::test
