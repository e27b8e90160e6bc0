#include "dem/validate.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "dem/dem.h"
#include "dem/templates.h"

namespace dem {

namespace {

bool finite(const Vec3& v) { return v.allFinite(); }

/// Collects problems as "item: field = value: rule" lines.
class Problems {
 public:
  template <typename T>
  void add(const std::string& item, const std::string& field, const T& value, const std::string& rule) {
    std::ostringstream line;
    line << item << ": " << field << " = " << value << ": " << rule;
    m_lines.push_back(line.str());
  }
  void addLine(const std::string& line) { m_lines.push_back(line); }
  bool empty() const { return m_lines.empty(); }
  std::string joined() const {
    std::ostringstream all;
    all << "invalid DEM definition (" << m_lines.size() << (m_lines.size() == 1 ? " problem" : " problems") << "):";
    for (const std::string& l : m_lines) all << "\n  " << l;
    return all.str();
  }

 private:
  std::vector<std::string> m_lines;
};

std::string vecText(const Vec3& v) {
  std::ostringstream t;
  t << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return t.str();
}

std::string itemName(const char* kind, size_t index, const std::string& name) {
  std::ostringstream t;
  t << kind << "[" << index << "]";
  if (!name.empty()) t << " '" << name << "'";
  return t.str();
}

/// Hertz contact time of a pair at impact speed v: 2.87 (m*^2 / (R* E*^2 v))^(1/5).
double hertzContactTime(double effectiveMass, double effectiveRadius, double effectiveYoungs, double speed) {
  return 2.868 * std::pow(effectiveMass * effectiveMass /
                              (effectiveRadius * effectiveYoungs * effectiveYoungs * speed), 0.2);
}

/// Rayleigh time of a sphere: pi r sqrt(rho/G) / (0.1631 nu + 0.8766).
double rayleighTime(double radius, const MaterialDef& m) {
  const double shear = m.youngsModulus / (2.0 * (1.0 + m.poissonRatio));
  return M_PI * radius * std::sqrt(m.density / shear) / (0.1631 * m.poissonRatio + 0.8766);
}

void checkFields(const WorldDef& def, Problems& problems) {
  const int materialCount = static_cast<int>(def.materials.size());
  if (!(def.timeStep > 0.0) || !std::isfinite(def.timeStep))
    problems.add("world", "timeStep", def.timeStep, "must be finite and > 0 s");
  if (!(def.skin >= 0.0) || !std::isfinite(def.skin))
    problems.add("world", "skin", def.skin, "must be finite and >= 0 m");
  if (!(def.maxSkinFactor >= 1.0) || !std::isfinite(def.maxSkinFactor))
    problems.add("world", "maxSkinFactor", def.maxSkinFactor, "must be finite and >= 1");
  if (!finite(def.gravity)) problems.add("world", "gravity", vecText(def.gravity), "must be finite");
  if (def.domain.enabled) {
    if (!finite(def.domain.min) || !finite(def.domain.max))
      problems.add("world", "domain", vecText(def.domain.min) + " .. " + vecText(def.domain.max), "must be finite");
    else if (!(def.domain.min.array() < def.domain.max.array()).all())
      problems.add("world", "domain", vecText(def.domain.min) + " .. " + vecText(def.domain.max),
                   "min must be < max on every axis");
  }
  if (!(def.expectedImpactSpeed > 0.0) || !std::isfinite(def.expectedImpactSpeed))
    problems.add("world", "expectedImpactSpeed", def.expectedImpactSpeed, "must be finite and > 0 m/s");

  for (size_t m = 0; m < def.materials.size(); ++m) {
    const MaterialDef& md = def.materials[m];
    const std::string item = itemName("materials", m, md.name);
    if (!(md.density > 0.0) || !std::isfinite(md.density))
      problems.add(item, "density", md.density, "must be finite and > 0 kg/m^3");
    if (!(md.youngsModulus > 0.0) || !std::isfinite(md.youngsModulus))
      problems.add(item, "youngsModulus", md.youngsModulus, "must be finite and > 0 Pa");
    if (!(md.poissonRatio > -1.0 && md.poissonRatio < 0.5))
      problems.add(item, "poissonRatio", md.poissonRatio, "must be in (-1, 0.5)");
  }
  auto checkMaterialIndex = [&](const std::string& item, const char* field, int index) {
    if (index < 0 || index >= materialCount) {
      std::ostringstream rule;
      rule << "must name one of the " << materialCount << " materials (0.." << materialCount - 1 << ")";
      problems.add(item, field, index, rule.str());
      return false;
    }
    return true;
  };
  for (size_t k = 0; k < def.interactions.size(); ++k) {
    const InteractionDef& in = def.interactions[k];
    const std::string item = itemName("interactions", k, "");
    checkMaterialIndex(item, "materialA", in.materialA);
    checkMaterialIndex(item, "materialB", in.materialB);
    if (!(in.restitution > 0.0 && in.restitution <= 1.0))
      problems.add(item, "restitution", in.restitution, "must be in (0, 1]");
    if (!(in.friction >= 0.0) || !std::isfinite(in.friction))
      problems.add(item, "friction", in.friction, "must be finite and >= 0");
    if (!(in.rollingFriction >= 0.0) || !std::isfinite(in.rollingFriction))
      problems.add(item, "rollingFriction", in.rollingFriction, "must be finite and >= 0");
  }
  for (size_t t = 0; t < def.templates.size(); ++t) {
    const TemplateDef& td = def.templates[t];
    const std::string item = itemName("templates", t, td.name);
    checkMaterialIndex(item, "material", td.material);
    if (td.spheres.empty()) problems.add(item, "spheres", "[]", "a template needs at least one sphere");
    for (size_t k = 0; k < td.spheres.size(); ++k) {
      const SphereDef& sd = td.spheres[k];
      std::ostringstream field;
      field << "spheres[" << k << "]";
      if (!(sd.radius > 0.0) || !std::isfinite(sd.radius))
        problems.add(item, field.str() + ".radius", sd.radius, "must be finite and > 0 m (a sphere of zero radius has no volume)");
      if (!finite(sd.localCenter))
        problems.add(item, field.str() + ".localCenter", vecText(sd.localCenter), "must be finite");
    }
  }
  const int templateCount = static_cast<int>(def.templates.size());
  for (size_t p = 0; p < def.particles.size(); ++p) {
    const ParticleDef& pd = def.particles[p];
    const std::string item = itemName("particles", p, "");
    if (pd.templateIndex < 0 || pd.templateIndex >= templateCount) {
      std::ostringstream rule;
      rule << "must name one of the " << templateCount << " templates";
      problems.add(item, "templateIndex", pd.templateIndex, rule.str());
    }
    if (!finite(pd.position)) problems.add(item, "position", vecText(pd.position), "must be finite");
    if (!finite(pd.velocity)) problems.add(item, "velocity", vecText(pd.velocity), "must be finite");
    if (!finite(pd.angularVelocity))
      problems.add(item, "angularVelocity", vecText(pd.angularVelocity), "must be finite");
    if (!pd.orientation.coeffs().allFinite() || pd.orientation.norm() < 1e-12)
      problems.add(item, "orientation", vecText(pd.orientation.vec()), "must be a finite, non-zero quaternion");
  }
  for (size_t w = 0; w < def.walls.size(); ++w) {
    const WallDef& wd = def.walls[w];
    const std::string item = itemName("walls", w, wd.name);
    checkMaterialIndex(item, "material", wd.material);
    if (wd.isPlane) {
      if (!finite(wd.planePoint)) problems.add(item, "planePoint", vecText(wd.planePoint), "must be finite");
      if (!finite(wd.planeNormal) || wd.planeNormal.norm() < 1e-12)
        problems.add(item, "planeNormal", vecText(wd.planeNormal), "must be finite and non-zero");
      continue;
    }
    if (wd.triangles.empty()) problems.add(item, "triangles", "[]", "a mesh wall needs at least one triangle");
    for (size_t v = 0; v < wd.localVertices.size(); ++v) {
      if (!finite(wd.localVertices[v])) {
        std::ostringstream field;
        field << "localVertices[" << v << "]";
        problems.add(item, field.str(), vecText(wd.localVertices[v]), "must be finite");
      }
    }
    const int vertexCount = static_cast<int>(wd.localVertices.size());
    for (size_t t = 0; t < wd.triangles.size(); ++t) {
      for (int c = 0; c < 3; ++c) {
        const int v = wd.triangles[t][c];
        if (v < 0 || v >= vertexCount) {
          std::ostringstream field, rule;
          field << "triangles[" << t << "][" << c << "]";
          rule << "must index one of the " << vertexCount << " vertices";
          problems.add(item, field.str(), v, rule.str());
        }
      }
    }
    if (!wd.initialPose.position.allFinite() || !wd.initialPose.rotation.coeffs().allFinite())
      problems.add(item, "initialPose", vecText(wd.initialPose.position), "must be finite");
  }
}

}  // namespace

std::vector<MaterialPairParams> buildPairParams(const WorldDef& def) {
  const int n = static_cast<int>(def.materials.size());
  std::vector<MaterialPairParams> table(static_cast<size_t>(n) * n);
  for (const InteractionDef& in : def.interactions) {
    const MaterialDef& a = def.materials[in.materialA];
    const MaterialDef& b = def.materials[in.materialB];
    MaterialPairParams p;
    p.effectiveYoungs = 1.0 / (youngsCompliance(a.youngsModulus, a.poissonRatio) +
                               youngsCompliance(b.youngsModulus, b.poissonRatio));
    p.effectiveShear = 1.0 / (shearCompliance(a.youngsModulus, a.poissonRatio) +
                              shearCompliance(b.youngsModulus, b.poissonRatio));
    p.dampingFactor = 2.0 * std::sqrt(5.0 / 6.0) * std::abs(dampingBeta(in.restitution));
    p.sqrtShearToNormal = std::sqrt(4.0 * p.effectiveShear / p.effectiveYoungs);
    p.friction = in.friction;
    p.rollingFriction = in.rollingFriction;
    p.restitution = in.restitution;
    p.defined = true;
    table[static_cast<size_t>(in.materialA) * n + in.materialB] = p;
    table[static_cast<size_t>(in.materialB) * n + in.materialA] = p;
  }
  return table;
}

/// Walls are rigid and, in the contact law, of infinite radius and mass: against a wall
/// only the wall's E and nu enter E* and G*. A "rigid" wall is a material with a huge E
/// (the wall's compliance term then vanishes to round-off).
std::vector<std::string> validateWorldDef(const WorldDef& def) {
  Problems problems;
  checkFields(def, problems);
  if (problems.empty()) {
    for (const std::string& line : checkBondDefs(def)) problems.addLine(line);  // dem/bond_create.cpp
  }
  if (!problems.empty()) throw DefinitionError(problems.joined());

  // Every pair of materials that can meet needs its interaction parameters.
  std::vector<int> particleMaterials, wallMaterials;
  for (const ParticleDef& pd : def.particles) particleMaterials.push_back(def.templates[pd.templateIndex].material);
  for (const WallDef& wd : def.walls) wallMaterials.push_back(wd.material);
  auto unique = [](std::vector<int>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  };
  unique(particleMaterials);
  unique(wallMaterials);
  const std::vector<MaterialPairParams> table = buildPairParams(def);
  const int n = static_cast<int>(def.materials.size());
  auto requirePair = [&](int a, int b) {
    if (!table[static_cast<size_t>(a) * n + b].defined) {
      problems.addLine("interactions: no entry for materials '" + def.materials[a].name + "' and '" +
                       def.materials[b].name + "': every pair of materials that can touch needs restitution and friction");
    }
  };
  for (size_t i = 0; i < particleMaterials.size(); ++i) {
    for (size_t j = i; j < particleMaterials.size(); ++j) requirePair(particleMaterials[i], particleMaterials[j]);
    for (int w : wallMaterials) requirePair(particleMaterials[i], w);
  }
  if (!problems.empty()) throw DefinitionError(problems.joined());

  // Time step against the Hertz contact time and the Rayleigh time.
  std::vector<std::string> warnings;
  if (!def.particles.empty()) {
    const TimeStepEstimate est = estimateTimeStep(def);
    if (def.timeStep > def.maxStepFractionOfContactTime * est.hertzContactTime) {
      std::ostringstream line;
      line << "world: timeStep = " << def.timeStep << " s: must be <= " << def.maxStepFractionOfContactTime
           << " x the shortest Hertz contact time " << est.hertzContactTime << " s (at impact speed "
           << def.expectedImpactSpeed << " m/s), i.e. <= " << def.maxStepFractionOfContactTime * est.hertzContactTime
           << " s; recommended " << est.recommended << " s";
      problems.addLine(line.str());
      throw DefinitionError(problems.joined());
    }
    if (def.timeStep > def.warnStepFractionOfRayleighTime * est.rayleighTime) {
      std::ostringstream line;
      line << "timeStep = " << def.timeStep << " s is " << 100.0 * def.timeStep / est.rayleighTime
           << " % of the Rayleigh time " << est.rayleighTime << " s (above "
           << 100.0 * def.warnStepFractionOfRayleighTime << " %); recommended " << est.recommended << " s";
      warnings.push_back(line.str());
    }
  }
  return warnings;
}

TimeStepEstimate estimateTimeStep(const WorldDef& def) {
  TimeStepEstimate est;
  est.rayleighTime = 1e300;
  est.hertzContactTime = 1e300;
  const std::vector<MaterialPairParams> table = buildPairParams(def);
  const int n = static_cast<int>(def.materials.size());
  // Smallest sphere and lightest particle of each template.
  std::vector<double> templateMass, templateMinRadius;
  for (const TemplateDef& td : def.templates) {
    double rmin = 1e300, volume = 0.0;
    for (const SphereDef& sd : td.spheres) {
      rmin = std::min(rmin, sd.radius);
      volume += 4.0 / 3.0 * M_PI * sd.radius * sd.radius * sd.radius;  // upper bound of the union
    }
    templateMinRadius.push_back(rmin);
    templateMass.push_back(def.materials[td.material].density * volume);
    est.rayleighTime = std::min(est.rayleighTime, rayleighTime(rmin, def.materials[td.material]));
  }
  std::vector<int> used;
  for (const ParticleDef& pd : def.particles) used.push_back(pd.templateIndex);
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  for (int a : used) {
    const int ma = def.templates[a].material;
    for (int b : used) {
      const int mb = def.templates[b].material;
      const MaterialPairParams& p = table[static_cast<size_t>(ma) * n + mb];
      if (!p.defined) continue;
      const double rs = 1.0 / (1.0 / templateMinRadius[a] + 1.0 / templateMinRadius[b]);
      const double ms = 1.0 / (1.0 / templateMass[a] + 1.0 / templateMass[b]);
      est.hertzContactTime = std::min(est.hertzContactTime, hertzContactTime(ms, rs, p.effectiveYoungs, def.expectedImpactSpeed));
    }
    for (const WallDef& wd : def.walls) {
      const MaterialPairParams& p = table[static_cast<size_t>(ma) * n + wd.material];
      if (!p.defined) continue;
      est.hertzContactTime = std::min(est.hertzContactTime,
                                      hertzContactTime(templateMass[a], templateMinRadius[a], p.effectiveYoungs, def.expectedImpactSpeed));
    }
  }
  est.recommended = std::min(0.2 * est.rayleighTime, est.hertzContactTime / 50.0);
  return est;
}

WallState makeWallState(const WallDef& def) {
  WallState w;
  w.name = def.name;
  w.material = def.material;
  w.isPlane = def.isPlane;
  w.localPlanePoint = def.planePoint;
  w.localPlaneNormal = def.planeNormal.normalized();
  w.pose = def.initialPose;
  w.pose.rotation.normalize();
  w.poseChanged = true;
  if (def.isPlane) return w;

  // Weld vertices at exactly the same position, so that triangles drawn separately (STL
  // gives three vertices per triangle) share edges and vertices.
  std::map<std::array<double, 3>, int> index;
  std::vector<int> remap(def.localVertices.size());
  for (size_t v = 0; v < def.localVertices.size(); ++v) {
    const Vec3& p = def.localVertices[v];
    auto [it, inserted] = index.emplace(std::array<double, 3>{p.x(), p.y(), p.z()}, static_cast<int>(w.localVertices.size()));
    if (inserted) w.localVertices.push_back(p);
    remap[v] = it->second;
  }
  std::map<std::pair<int, int>, int> edgeIds;
  for (const auto& t : def.triangles) {
    const std::array<int, 3> tri = {remap[t[0]], remap[t[1]], remap[t[2]]};
    w.triangles.push_back(tri);
    std::array<int, 3> edges{};
    for (int e = 0; e < 3; ++e) {
      const int a = tri[e], b = tri[(e + 1) % 3];
      const std::pair<int, int> key = {std::min(a, b), std::max(a, b)};
      auto [it, inserted] = edgeIds.emplace(key, static_cast<int>(edgeIds.size()));
      edges[e] = it->second;
    }
    w.triangleEdges.push_back(edges);
  }
  // Flat (inactive) edges: exactly two triangles, normals within kFlatAngle. A vertex is
  // flat when every edge at it is.
  std::vector<std::vector<int>> edgeTriangles(edgeIds.size());
  for (size_t t = 0; t < w.triangles.size(); ++t)
    for (int e : w.triangleEdges[t]) edgeTriangles[e].push_back(static_cast<int>(t));
  auto normalOf = [&](int t) {
    const auto& tri = w.triangles[t];
    const Vec3 n = (w.localVertices[tri[1]] - w.localVertices[tri[0]]).cross(w.localVertices[tri[2]] - w.localVertices[tri[0]]);
    return n.norm() > 0.0 ? Vec3(n.normalized()) : Vec3::Zero();
  };
  const double cosFlat = std::cos(kFlatAngle);
  w.edgeActive.assign(edgeIds.size(), 1);
  for (size_t e = 0; e < edgeTriangles.size(); ++e) {
    const auto& ts = edgeTriangles[e];
    if (ts.size() == 2 && normalOf(ts[0]).dot(normalOf(ts[1])) > cosFlat) w.edgeActive[e] = 0;
  }
  w.vertexActive.assign(w.localVertices.size(), 0);
  for (const auto& [key, e] : edgeIds) {
    if (w.edgeActive[e]) {
      w.vertexActive[key.first] = 1;
      w.vertexActive[key.second] = 1;
    }
  }
  w.vertices = w.localVertices;
  w.verticesAtBuild = w.vertices;
  for (size_t t = 0; t < w.triangles.size(); ++t) w.localFaceNormals.push_back(normalOf(static_cast<int>(t)));
  w.faceNormals = w.localFaceNormals;  // turned by the identity (faceNormalsRotation)
  return w;
}

}  // namespace dem
