// Scenario loader: walks the YamlNode tree with a reader that records every key it knows, so
// that what is left over is reported as unknown (with the nearest known key).
#include "apps/scenario_yaml.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <sstream>

#include "apps/cut_phases_yaml.h"
#include "apps/input_file.h"
#include "apps/domain_yaml.h"
#include "apps/units.h"
#include "apps/map_reader.h"
#include "apps/mesh_report.h"
#include "apps/part_mesh.h"
#include "apps/part_mesh_yaml.h"
#include "apps/yaml_tree.h"

namespace app {

ScenarioError::ScenarioError(std::vector<std::string> problems)
    : std::runtime_error([&problems] {
        std::string all;
        for (const std::string& p : problems) all += (all.empty() ? "" : "\n") + p;
        return all;
      }()),
      m_problems(std::move(problems)) {}

int ScenarioDef::materialIndex(const std::string& n) const {
  for (size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == n) return static_cast<int>(i);
  return -1;
}
int ScenarioDef::templateIndex(const std::string& n) const {
  for (size_t i = 0; i < templates.size(); ++i)
    if (templates[i].name == n) return static_cast<int>(i);
  return -1;
}
int ScenarioDef::partIndex(const std::string& n) const {
  for (size_t i = 0; i < parts.size(); ++i)
    if (parts[i].name == n) return static_cast<int>(i);
  return -1;
}

int editDistance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

namespace {

namespace fs = std::filesystem;
using namespace yaml_detail;

// A hinged part's speed at its striker radius (m/s) and its angular speed (rad/s; 1000 m/s at
// a 10 mm radius): docs/scenarios.md, "Parts".
const Range kStrikerSpeed{0.0, 1000.0, true, false};
const Range kHingeAngularSpeed{-1e5, 1e5, false, false};

// (file, line) of a message "file:line: ..." (or "--set N: ...", sorted after the files), for sorting.
std::pair<std::string, int> lineKey(const std::string& message) {
  const size_t colon = message.find(':');
  if (colon == std::string::npos) return {message, 0};
  if (message.compare(0, 2, "--") == 0) {
    const size_t space = message.find(' ');
    int position = 0;
    try {
      position = std::stoi(message.substr(space + 1, colon - space - 1));
    } catch (const std::exception&) {
      position = 0;
    }
    // "\x7f" sorts after every file name: the command line is read after the files.
    // (Built by append: GCC 12 -O3 warns a false -Wrestrict on "literal" + substr here.)
    std::string key = "\x7f";
    key.append(message, 0, space);
    return {key, position};
  }
  const size_t next = message.find(':', colon + 1);
  int line = 0;
  try {
    line = std::stoi(message.substr(colon + 1, next - colon - 1));
  } catch (const std::exception&) {
    line = 0;
  }
  return {message.substr(0, colon), line};
}

// The whole schema (docs/scenarios.md).
class ScenarioParser {
 public:
  ScenarioParser(const YamlDocument& doc, std::string baseDir, const LoadOptions& options)
      : m_doc(doc), m_baseDir(std::move(baseDir)), m_options(options) {}

  ScenarioDef parse(std::vector<std::string>& problems) {
    m_problems.list = problems;
    MapReader root(m_doc.root, "", m_problems);
    m_def.sources = m_doc.sources;
    m_def.name = root.string("name", false).value_or("");
    m_def.description = root.string("description", false).value_or("");
    root.get("include");  // handled by the tree loader
    parseMaterials(root.require("materials"));
    parseContact(root.map("contact", false));
    parseTemplates(root.get("templates"));
    parseSpecimen(root.map("specimen", true));
    parseBondTypes(root.get("bond_types"));
    parseBonds(root.map("bonds", false));
    checkParallelOnlyKeys();
    parseParts(root.get("parts"));
    parseSolver(root.map("solver", true));
    parseOutput(root.map("output", false));
    parseTest(root.map("test", false));
    root.finish();
    crossCheck();
    if (m_options.checkMeshes) checkMeshes();
    // In file order: by file, then line (stable, so one line's problems keep their order).
    std::stable_sort(m_problems.list.begin(), m_problems.list.end(), [](const std::string& a, const std::string& b) {
      return lineKey(a) < lineKey(b);
    });
    problems = m_problems.list;
    m_def.keyRefs = m_problems.keys;
    m_def.bareNumbers = m_problems.bareNumbers;
    return m_def;
  }

 private:
  void parseMaterials(const YamlNode* n) {
    forEachNamed(n, "materials", m_problems, [this](const std::string& name, const YamlNode& v, const std::string& p) {
      MapReader r(v, p, m_problems);
      MaterialSpec m;
      m.name = name;
      m.density = r.quantity("density", dim::kDensity, kPositive, m.density);
      m.poissonRatio = r.quantity("poisson", dim::kDimensionless, Range{-1.0, 0.5, true, true}, m.poissonRatio);
      const std::optional<double> e = r.quantity("youngs_modulus", dim::kPressure, kPositive, false);
      const std::optional<double> g = r.quantity("shear_modulus", dim::kPressure, kPositive, false);
      if (e && g)
        m_problems.add(v, p, "give youngs_modulus or shear_modulus, not both");
      else if (g)
        m.youngsModulus = 2.0 * *g * (1.0 + m.poissonRatio);
      else if (e)
        m.youngsModulus = *e;
      else if (v.find("youngs_modulus") == nullptr && v.find("shear_modulus") == nullptr)
        m_problems.addMissing(v, {"shear_modulus", "youngs_modulus"}, p + ".shear_modulus", "missing required key (or youngs_modulus)");
      r.finish();
      m_def.materials.push_back(m);
    });
  }

  void parseContactSpec(const YamlNode* n, const std::string& path, ContactSpec& c) {
    if (n == nullptr) return;
    MapReader r(*n, path, m_problems);
    c.restitution = r.quantity("restitution", dim::kDimensionless, Range{0.0, 1.0, true, false}, c.restitution);
    c.friction = r.quantity("friction", dim::kDimensionless, kNonNegative, c.friction);
    c.rollingFriction = r.quantity("rolling_friction", dim::kDimensionless, kNonNegative, c.rollingFriction);
    r.finish();
  }

  void parseContact(const YamlNode* n) {
    if (n == nullptr) return;
    MapReader r(*n, "contact", m_problems);
    parseContactSpec(r.map("particle_particle", false), "contact.particle_particle", m_def.particleContact);
    parseContactSpec(r.map("particle_geometry", false), "contact.particle_geometry", m_def.geometryContact);
    m_def.solver.attractiveNormalForce = r.boolean("attractive_normal_force", true);
    r.finish();
  }

  void parseTemplates(const YamlNode* n) {
    forEachNamed(n, "templates", m_problems, [this](const std::string& name, const YamlNode& v, const std::string& p) {
      MapReader r(v, p, m_problems);
      TemplateSpec t;
      t.name = name;
      t.material = r.string("material", true).value_or("");
      const std::optional<std::string> type = r.choice("type", {"sphere", "two_sphere", "clump"}, true);
      if (type == "sphere" || type == "two_sphere") {
        const std::optional<double> radius = r.quantity("radius", dim::kLength, kPositive, true);
        if (type == "sphere" && radius) t.spheres.emplace_back(dem::Vec3::Zero(), *radius);
        if (type == "two_sphere") {
          const double spacing = r.quantity("spacing", dim::kLength, kPositive, radius.value_or(0.0));
          const dem::Vec3 axis = r.vec3("axis", dim::kDimensionless, false).value_or(dem::Vec3::UnitX());
          if (radius && axis.norm() > 0) {
            t.spheres.emplace_back(-0.5 * spacing * axis.normalized(), *radius);
            t.spheres.emplace_back(0.5 * spacing * axis.normalized(), *radius);
          }
        }
      } else if (type == "clump") {
        const YamlNode* spheres = r.require("spheres");
        if (spheres && (spheres->kind != Kind::Sequence || spheres->items.empty())) {
          m_problems.addValue(*spheres, p + ".spheres", "must be a list of {center, radius}");
        } else if (spheres) {
          for (size_t i = 0; i < spheres->items.size(); ++i) {
            const YamlNode& s = spheres->items[i];
            const std::string sp = p + ".spheres[" + std::to_string(i) + "]";
            if (s.kind != Kind::Map) {
              m_problems.addValue(s, sp, "must be a map {center, radius}");
              continue;
            }
            MapReader sr(s, sp, m_problems);
            const std::optional<dem::Vec3> c = sr.vec3("center", dim::kLength, true);
            const std::optional<double> rad = sr.quantity("radius", dim::kLength, kPositive, true);
            sr.finish();
            if (c && rad) t.spheres.emplace_back(*c, *rad);
          }
        }
      }
      r.finish();
      m_templateNodes.push_back(&v);
      m_def.templates.push_back(t);
    });
  }

  void parseParticle(const YamlNode& n, const std::string& p) {
    if (n.kind != Kind::Map) {
      m_problems.addValue(n, p, "must be a map {template, position, velocity, angular_velocity}");
      return;
    }
    MapReader r(n, p, m_problems);
    ParticleSpec s;
    s.templateName = r.string("template", true).value_or("");
    m_nameRefs.push_back({&n, p + ".template", s.templateName, NameKind::Template});
    s.position = r.vec3("position", dim::kLength, true).value_or(dem::Vec3::Zero());
    s.velocity = r.vec3("velocity", dim::kSpeed, false).value_or(dem::Vec3::Zero());
    s.angularVelocity = r.vec3("angular_velocity", dim::kAngularSpeed, false).value_or(dem::Vec3::Zero());
    if (const YamlNode* o = r.get("orientation"))
      s.orientation = readOrientation(*o, p + ".orientation", m_problems).value_or(dem::Quat::Identity());
    r.finish();
    m_def.specimen.particles.push_back(s);
  }

  void parseSpecimen(const YamlNode* n) {
    if (n == nullptr) return;
    SpecimenSpec& s = m_def.specimen;
    MapReader r(*n, "specimen", m_problems);
    s.ref = SourceRef{n->file, n->line, "specimen"};
    const std::optional<std::string> type = r.choice("type", {"particles", "lattice", "internode"}, true);
    if (type == "particles") {
      s.kind = SpecimenKind::Particles;
      const YamlNode* list = r.require("particles");
      if (list && (list->kind != Kind::Sequence || list->items.empty()))
        m_problems.addValue(*list, "specimen.particles", "must be a non-empty list of particles");
      else if (list)
        for (size_t i = 0; i < list->items.size(); ++i)
          parseParticle(list->items[i], "specimen.particles[" + std::to_string(i) + "]");
    } else if (type == "lattice") {
      s.kind = SpecimenKind::Lattice;
      s.templateName = r.string("template", true).value_or("");
      m_nameRefs.push_back({n, "specimen.template", s.templateName, NameKind::Template});
      s.origin = r.vec3("origin", dim::kLength, true).value_or(dem::Vec3::Zero());
      s.spacing = r.quantity("spacing", dim::kLength, kPositive, true).value_or(0.0);
      s.jitter = r.quantity("jitter", dim::kDimensionless, Range{0.0, 0.5, false, true}, 0.0);
      s.seed = static_cast<unsigned>(r.integer("seed", 0, 4294967295LL, false).value_or(1));
      s.velocity = r.vec3("velocity", dim::kSpeed, false).value_or(dem::Vec3::Zero());
      if (const YamlNode* c = r.require("count")) {
        if (c->kind != Kind::Sequence || c->items.size() != 3) {
          m_problems.addValue(*c, "specimen.count", "must be a list of 3 whole numbers [nx, ny, nz]");
        } else {
          for (int i = 0; i < 3; ++i)
            s.count[static_cast<size_t>(i)] = static_cast<int>(
                r.readInteger(c->items[static_cast<size_t>(i)], "specimen.count[" + std::to_string(i) + "]", 1, 1000).value_or(1));
          if (static_cast<long long>(s.count[0]) * s.count[1] * s.count[2] > 2000000)
            m_problems.addValue(*c, "specimen.count", "must give at most 2000000 particles");
        }
      }
    } else if (type == "internode") {
      s.kind = SpecimenKind::Internode;
      s.diameter = r.quantity("diameter", dim::kLength, kPositive, true).value_or(s.diameter);
      s.length = r.quantity("length", dim::kLength, kPositive, true).value_or(s.length);
      s.barkColumns = static_cast<int>(r.integer("bark_columns", 0, 1000, false).value_or(0));
      s.layerPitch = r.quantity("layer_pitch", dim::kLength, kNonNegative, 0.0);
      s.center = r.vec3("center", dim::kLength, false).value_or(dem::Vec3::Zero());
      const dem::Vec3 axis = r.vec3("axis", dim::kDimensionless, false).value_or(dem::Vec3::UnitX());
      if (axis.norm() < 1e-12) m_problems.addValue(*n->find("axis"), "specimen.axis", "must have a non-zero length");
      else s.axis = axis.normalized();
      s.targetMass = r.quantity("target_mass", dim::kMass, kNonNegative, 0.0);
      s.realMass = r.quantity("real_mass", dim::kMass, kNonNegative, s.realMass);
      s.sphereRadius = r.quantity("sphere_radius", dim::kLength, kPositive, s.sphereRadius);
      s.clumpSpacing = r.quantity("clump_spacing", dim::kLength, kNonNegative, 0.0);
      s.pithOuterRingCount = static_cast<int>(r.integer("pith_outer_ring_count", 0, 1000, false).value_or(0));
      // At most a radius: a larger gap bonds spheres far apart (every one to every other for 1e9).
      s.gapTolerance = r.quantity("gap_tolerance", dim::kDimensionless, Range{0.0, 1.0, false, false}, s.gapTolerance);
      s.seed = static_cast<unsigned>(r.integer("seed", 0, 4294967295LL, false).value_or(0));
      parseResolutionRule(*n, r, s);
      m_internode = n;
    }
    r.finish();
  }

  // specimen.resolution_rule and its keys, and layout_seed (docs/scenarios.md, docs/specimen.md "Any resolution").
  void parseResolutionRule(const YamlNode& n, MapReader& r, SpecimenSpec& s) {
    s.tissueRule = r.choice("resolution_rule", {"study", "tissue"}, false).value_or("study") == "tissue";
    s.barkThickness = r.quantity("bark_thickness", dim::kLength, kNonNegative, 0.0);
    s.referenceRadius = r.quantity("reference_radius", dim::kLength, kPositive, s.referenceRadius);
    s.layoutSeed = static_cast<unsigned>(r.integer("layout_seed", 0, 4294967295LL, false).value_or(0));
    const char* tissueOnly[] = {"bark_thickness", "reference_radius"};
    for (const char* key : tissueOnly)
      if (!s.tissueRule && n.find(key) != nullptr)
        m_problems.addValue(*n.find(key), std::string("specimen.") + key, "is read only with resolution_rule: tissue");
    if (!s.tissueRule) return;
    const double thickness = s.barkThickness > 0.0 ? s.barkThickness : 2.0 * s.referenceRadius;
    if (thickness < 2.0 * s.sphereRadius * (1.0 - 0.01)) {  // as dem/specimen_tissue.cpp
      const std::string rule = "must be at least 2 x sphere_radius (one ring of bark spheres)";
      if (const YamlNode* v = n.find("bark_thickness")) m_problems.addValue(*v, "specimen.bark_thickness", rule);
      else m_problems.add(n, "specimen.bark_thickness", "(default 2 x reference_radius) " + rule);
    }
    const char* zeroKeys[] = {"bark_columns", "pith_outer_ring_count"};
    for (const char* key : zeroKeys)
      if (const YamlNode* v = n.find(key); v != nullptr && !(v->kind == Kind::Scalar && v->scalar == "0"))
        m_problems.addValue(*v, std::string("specimen.") + key, "must be 0 with resolution_rule: tissue (as many as fit)");
  }

  void parseBondTypes(const YamlNode* n) {
    forEachNamed(n, "bond_types", m_problems, [this](const std::string& name, const YamlNode& v, const std::string& p) {
      MapReader r(v, p, m_problems);
      BondTypeSpec b;
      b.name = name;
      if (const YamlNode* pairs = r.get("pairs")) {
        bool ok = pairs->kind == Kind::Sequence && !pairs->items.empty();
        for (size_t i = 0; ok && i < pairs->items.size(); ++i) {
          const YamlNode& pr = pairs->items[i];
          if (pr.kind != Kind::Sequence || pr.items.size() != 2 || pr.items[0].kind != Kind::Scalar ||
              pr.items[1].kind != Kind::Scalar) {
            ok = false;
            break;
          }
          b.pairs.emplace_back(pr.items[0].scalar, pr.items[1].scalar);
          for (const YamlNode& t : pr.items) m_nameRefs.push_back({&t, p + ".pairs", t.scalar, NameKind::Template});
        }
        if (!ok) m_problems.addValue(*pairs, p + ".pairs", "must be a list of template pairs, e.g. [[P1, P1], [P2, P2]]");
      }
      b.youngsModulus = r.quantity("youngs_modulus", dim::kPressure, kPositive, true).value_or(0.0);
      b.poissonRatio = r.quantity("poisson", dim::kDimensionless, Range{-1.0, 0.5, true, true}, b.poissonRatio);
      b.compressionStrength = r.quantity("compression_strength", dim::kPressure, kPositive, true).value_or(0.0);
      b.tensionStrength = r.quantity("tension_strength", dim::kPressure, kPositive, true).value_or(0.0);
      b.shearStrength = r.quantity("shear_strength", dim::kPressure, kPositive, true).value_or(0.0);
      b.damping = r.quantity("damping", dim::kDimensionless, kNonNegative, b.damping);
      b.radiusMultiplier = r.quantity("radius_multiplier", dim::kDimensionless, Range{0.0, 1.0, true, false}, 1.0);
      b.strengthCov = r.quantity("strength_cov", dim::kDimensionless, Range{0.0, 1.0, false, true}, 0.0);
      // One factor on all three strengths: what a calibration fits, the table's values kept.
      b.strengthScale = r.quantity("strength_scale", dim::kDimensionless, kPositive, 1.0);
      // The parallel bond's stiffnesses per unit area (N/m^3), checked against bonds.model below.
      for (const char* key : {"normal_stiffness_per_area", "shear_stiffness_per_area"})
        if (const YamlNode* k = v.find(key)) m_parallelOnlyKeys.push_back({k, p + "." + key});
      b.normalStiffnessPerArea = r.quantity("normal_stiffness_per_area", dim::kStiffnessPerArea, kPositive, 0.0);
      b.shearStiffnessPerArea = r.quantity("shear_stiffness_per_area", dim::kStiffnessPerArea, kPositive, 0.0);
      r.finish();
      m_def.bondTypes.push_back(b);
    });
  }

  void parseBonds(const YamlNode* n) {
    if (n == nullptr) return;
    MapReader r(*n, "bonds", m_problems);
    m_def.bonds.model = r.choice("model", {"timoshenko", "parallel"}, false).value_or("timoshenko");
    m_def.bonds.shearStress = r.choice("shear_stress", {"mean", "solid_peak"}, false).value_or("mean");
    m_def.bonds.gapTolerance = r.quantity("gap_tolerance", dim::kDimensionless, Range{0.0, 1.0, false, false}, 1e-3);
    m_def.bonds.seed = static_cast<unsigned>(r.integer("seed", 0, 4294967295LL, false).value_or(1));
    if (const YamlNode* scale = r.map("strength_scale", false)) parseStrengthScale(*scale);
    r.finish();
  }

  // bonds.strength_scale: {factor: F, types: [a, b]}: the types' three strengths times F (over
  // their own strength_scale), so that one key scales several types together.
  void parseStrengthScale(const YamlNode& n) {
    MapReader r(n, "bonds.strength_scale", m_problems);
    BondSettings& b = m_def.bonds;
    b.strengthScaleFactor = r.quantity("factor", dim::kDimensionless, kPositive, true).value_or(1.0);
    if (const YamlNode* types = r.get("types")) {
      const bool ok = types->kind == Kind::Sequence && !types->items.empty() &&
                      std::all_of(types->items.begin(), types->items.end(),
                                  [](const YamlNode& t) { return t.kind == Kind::Scalar; });
      if (!ok) m_problems.addValue(*types, "bonds.strength_scale.types", "must be a list of bond type names, e.g. [bark_axial, bark_tangential]");
      for (size_t i = 0; ok && i < types->items.size(); ++i) {
        const YamlNode& t = types->items[i];
        const bool known = std::any_of(m_def.bondTypes.begin(), m_def.bondTypes.end(),
                                       [&t](const BondTypeSpec& bt) { return bt.name == t.scalar; });
        if (!known) m_problems.addValue(t, "bonds.strength_scale.types[" + std::to_string(i) + "]", "not a bond type of bond_types");
        b.strengthScaleTypes.push_back(t.scalar);
      }
    }
    r.finish();
    for (BondTypeSpec& bt : m_def.bondTypes)
      if (b.strengthScaleTypes.empty() ||
          std::find(b.strengthScaleTypes.begin(), b.strengthScaleTypes.end(), bt.name) != b.strengthScaleTypes.end())
        bt.strengthScale *= b.strengthScaleFactor;
  }

  // A stiffness per unit area is a parameter of the parallel law only; the Timoshenko beam
  // would ignore it, so it is refused there rather than dropped silently.
  void checkParallelOnlyKeys() {
    if (m_def.bonds.model == "parallel") return;
    for (const auto& [node, path] : m_parallelOnlyKeys)
      m_problems.addValue(*node, path, "only read by the parallel bond law (bonds.model: parallel)");
  }

  void parseParts(const YamlNode* n) {
    forEachNamed(n, "parts", m_problems, [this](const std::string& name, const YamlNode& v, const std::string& p) {
      MapReader r(v, p, m_problems);
      PartSpec part;
      part.name = name;
      // mesh or meshes, unit (apps/part_mesh_yaml.cpp).
      readPartMeshes(r, p, m_doc.root.file, m_baseDir, m_problems, part);
      part.material = r.string("material", false).value_or("steel");
      m_nameRefs.push_back({&v, p + ".material", part.material, NameKind::Material});
      part.position = r.vec3("position", dim::kLength, false).value_or(dem::Vec3::Zero());
      if (const YamlNode* o = r.get("orientation"))
        part.orientation = readOrientation(*o, p + ".orientation", m_problems).value_or(dem::Quat::Identity());
      const std::string motion = r.choice("motion", {"static", "kinematic", "dynamic"}, false).value_or("static");
      if (motion == "kinematic") {
        part.motion = PartMotion::Kinematic;
        part.velocity = r.vec3("velocity", dim::kSpeed, true).value_or(dem::Vec3::Zero());
      } else if (motion == "dynamic") {
        part.motion = PartMotion::Dynamic;
        part.density = r.quantity("density", dim::kDensity, kPositive, false);
        if (part.density && !partDensityProblem(*part.density).empty()) {
          m_problems.addValue(*v.find("density"), p + ".density", partDensityProblem(*part.density));
          part.density.reset();
        }
        part.mass = r.quantity("mass", dim::kMass, kPositive, false);
        if (part.mass) {
          part.centerOfMass = r.vec3("center_of_mass", dim::kLength, true).value_or(dem::Vec3::Zero());
          if (const YamlNode* in = r.require("inertia")) {
            const std::optional<dem::Vec3> d = r.readVec3(*in, p + ".inertia", dim::kMomentOfInertia);
            if (d) part.inertia = d->asDiagonal();
            if (d && (d->minCoeff() <= 0.0)) m_problems.addValue(*in, p + ".inertia", "principal moments must be > 0");
          }
        }
        if (part.density && part.mass) m_problems.add(v, p, "give density or mass, not both");
        if (!part.density && !part.mass && v.find("density") == nullptr && v.find("mass") == nullptr)
          m_problems.addMissing(v, {"density", "mass"}, p + ".density", "missing required key (or mass) for a dynamic part");
        if (const YamlNode* h = r.map("hinge", false)) {
          part.hinged = true;
          MapReader hr(*h, p + ".hinge", m_problems);
          part.hingePivot = hr.vec3("pivot", dim::kLength, true).value_or(dem::Vec3::Zero());
          // A pivot far from its part (a unit forgotten) swings the part on an arm that long:
          // the set-up check would search a sweep of that size. The same bound as a mesh's.
          const double away = (part.hingePivot - part.position).norm();
          if (const double size = specimenSize(); size > 0.0 && !(away <= 100.0 * size)) {
            std::ostringstream rule;
            rule << "is " << away << " m from the part's position against a specimen of " << size
                 << " m: must be within 100 times the specimen size (check its unit)";
            m_problems.addValue(*h->find("pivot"), p + ".hinge.pivot", rule.str());
          }
          const dem::Vec3 axis = hr.vec3("axis", dim::kDimensionless, true).value_or(dem::Vec3::UnitY());
          if (axis.norm() < 1e-12) m_problems.addValue(*h->find("axis"), p + ".hinge.axis", "must have a non-zero length");
          else part.hingeAxis = axis.normalized();
          part.initialAngle = hr.quantity("initial_angle", dim::kAngle, kAny, 0.0);
          // Bounds far above any machine part (a forage chopper's knives run at 30-60 m/s): a
          // hinge faster than this is a typo, and its angle over the run would not be finite.
          part.initialAngularVelocity =
              hr.quantity("initial_angular_velocity", dim::kAngularSpeed, kHingeAngularSpeed, 0.0);
          part.impactSpeed = hr.quantity("impact_speed", dim::kSpeed, kStrikerSpeed, false);
          if (part.impactSpeed || h->find("impact_speed") != nullptr)  // read even when the speed is refused
            part.strikerRadius = hr.quantity("striker_radius", dim::kLength, kPositive, true).value_or(1.0);
          hr.finish();
        }
      }
      r.finish();
      m_def.parts.push_back(part);
    });
  }

  void parseSolver(const YamlNode* n) {
    if (n == nullptr) return;
    SolverSpec& s = m_def.solver;
    MapReader r(*n, "solver", m_problems);
    if (const YamlNode* dt = r.require("time_step")) {
      s.timeStepRef = SourceRef{dt->file, dt->line, "solver.time_step"};
      if (!(dt->kind == Kind::Scalar && dt->scalar == "auto"))
        s.timeStep = r.readQuantity(*dt, "solver.time_step", dim::kTime, kPositive);
    }
    s.autoFraction = r.quantity("auto_fraction", dim::kDimensionless, Range{0.0, 1.0, true, false}, 1.0);
    const std::optional<double> duration = r.quantity("duration", dim::kTime, kPositive, false);
    if (duration) s.duration = *duration;
    if (const YamlNode* stop = r.map("stop", false)) {
      MapReader sr(*stop, "solver.stop", m_problems);
      s.stopPart = sr.string("part", true).value_or("");
      m_nameRefs.push_back({stop, "solver.stop.part", s.stopPart, NameKind::KinematicPart});
      s.stopDisplacement = sr.quantity("displacement", dim::kLength, kPositive, true).value_or(0.0);
      sr.finish();
    }
    if (!duration && n->find("duration") == nullptr && n->find("stop") == nullptr)
      m_problems.addMissing(*n, {"duration", "stop"}, "solver.duration", "missing required key (or solver.stop)");
    if (!duration) s.duration = std::numeric_limits<double>::infinity();  // until the stop
    s.gravity = r.vec3("gravity", dim::kAcceleration, false).value_or(s.gravity);
    s.skin = r.quantity("skin", dim::kLength, kNonNegative, 0.0);
    s.expectedImpactSpeed = r.quantity("expected_impact_speed", dim::kSpeed, kPositive, s.expectedImpactSpeed);
    s.loadingSpeedup = r.quantity("loading_speedup", dim::kDimensionless, Range{1.0, 1e6, false, false}, 1.0);
    s.continueOnLargeOverlap = r.choice("large_overlap", {"stop", "warn"}, false).value_or("stop") == "warn";
    s.wallDampingBodyMass = r.choice("wall_damping_mass", {"body", "infinite"}, false).value_or("body") == "body";
    s.minClearance = r.quantity("min_clearance", dim::kLength, kNonNegative, s.minClearance);
    readSolverDomain(r, s, m_problems);  // solver.domain, solver.max_removed_fraction (apps/domain_yaml.cpp)
    r.finish();
  }

  void parseOutput(const YamlNode* n) {
    if (n == nullptr) return;
    MapReader r(*n, "output", m_problems);
    m_def.output.interval = r.quantity("interval", dim::kTime, kPositive, m_def.output.interval);
    m_def.output.seriesInterval = r.quantity("series_interval", dim::kTime, kPositive, m_def.output.interval / 10.0);
    m_def.output.particles = r.boolean("particles", true);
    m_def.output.bonds = r.boolean("bonds", true);
    r.finish();
  }

  void parseTest(const YamlNode* n) {
    if (n == nullptr) return;
    TestSpec& t = m_def.test;
    MapReader r(*n, "test", m_problems);
    const std::string kind = r.choice("kind", {"none", "bending", "compression", "cutting"}, true).value_or("none");
    t.kind = kind == "bending" ? TestKind::Bending
             : kind == "compression" ? TestKind::Compression
             : kind == "cutting" ? TestKind::Cutting
                                 : TestKind::None;
    // The other keys are read even when the kind is wrong, so that one typo gives one message.
    const bool needed = t.kind != TestKind::None;
    t.part = r.string("part", needed).value_or("");
    if (!t.part.empty()) m_nameRefs.push_back({n, "test.part", t.part, NameKind::Part});
    const dem::Vec3 d = r.vec3("direction", dim::kDimensionless, needed).value_or(-dem::Vec3::UnitZ());
    if (d.norm() < 1e-12) m_problems.addValue(*n->find("direction"), "test.direction", "must have a non-zero length");
    else t.direction = d.normalized();
    t.realSpeed = r.quantity("real_speed", dim::kSpeed, kNonNegative, 0.0);
    readCutPhaseKeys(r, *n, m_def.specimen, t, m_problems);  // test.edge, blade_depth, end (apps/cut_phases_yaml.cpp)
    r.finish();
  }

  // Names that refer to other entries.
  enum class NameKind { Material, Template, Part, KinematicPart };
  struct NameRef {
    const YamlNode* at;
    std::string path;
    std::string name;
    NameKind kind;
  };

  void crossCheck() {
    for (size_t i = 0; i < m_def.templates.size(); ++i)
      m_nameRefs.push_back({m_templateNodes[i], "templates." + m_def.templates[i].name + ".material",
                            m_def.templates[i].material, NameKind::Material});
    for (const NameRef& ref : m_nameRefs) {
      if (ref.name.empty()) continue;
      const YamlNode& at = *ref.at;
      auto fail = [&](const std::string& what, const std::vector<std::string>& known) {
        std::string list;
        for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
        m_problems.list.push_back(location(at) + ": " + ref.path + " = " + ref.name + ": no " + what +
                                  " of that name (known: " + (list.empty() ? "none" : list) + ")");
      };
      std::vector<std::string> known;
      switch (ref.kind) {
        case NameKind::Material:
          if (m_def.materialIndex(ref.name) < 0) {
            for (const auto& m : m_def.materials) known.push_back(m.name);
            fail("material", known);
          }
          break;
        case NameKind::Template:
          if (m_def.templateIndex(ref.name) < 0) {
            for (const auto& t : m_def.templates) known.push_back(t.name);
            fail("template", known);
          }
          break;
        case NameKind::Part:
        case NameKind::KinematicPart: {
          const int idx = m_def.partIndex(ref.name);
          if (idx < 0) {
            for (const auto& p : m_def.parts) known.push_back(p.name);
            fail("part", known);
          } else if (ref.kind == NameKind::KinematicPart &&
                     m_def.parts[static_cast<size_t>(idx)].motion != PartMotion::Kinematic) {
            m_problems.list.push_back(location(at) + ": " + ref.path + " = " + ref.name +
                                      ": must name a kinematic part");
          }
          break;
        }
      }
    }
    if (m_internode != nullptr) {
      for (const char* name : {"bark", "pith"})
        if (m_def.materialIndex(name) < 0)
          m_problems.add(*m_internode, "specimen",
                         std::string("an internode needs a material named \"") + name + "\" in materials");
      for (const char* name : {"bark_axial", "bark_tangential", "pith_axial", "pith_tangential", "pith_to_bark"}) {
        bool found = false;
        for (const BondTypeSpec& b : m_def.bondTypes) found = found || b.name == name;
        if (!found)
          m_problems.add(*m_internode, "specimen",
                         std::string("an internode needs a bond type named \"") + name + "\" in bond_types");
      }
    } else if (m_def.templates.empty()) {
      m_problems.addMissing(m_doc.root, {"templates"}, "templates", "missing required key (particle templates)");
    }
    if (m_def.name.empty()) m_def.name = fs::path(m_doc.root.file).stem().string();
  }

  // Size of the specimen (largest extent, unit: m), for the mesh size check.
  double specimenSize() const {
    const SpecimenSpec& s = m_def.specimen;
    if (s.kind == SpecimenKind::Internode) return std::max(s.diameter, s.length);
    if (s.kind == SpecimenKind::Lattice) {
      const dem::Vec3 extent((s.count[0] - 1) * s.spacing, (s.count[1] - 1) * s.spacing, (s.count[2] - 1) * s.spacing);
      double r = 0.0;
      const int t = m_def.templateIndex(s.templateName);
      if (t >= 0)
        for (const auto& sp : m_def.templates[static_cast<size_t>(t)].spheres) r = std::max(r, sp.first.norm() + sp.second);
      return extent.norm() + 2.0 * r;
    }
    if (s.particles.empty()) return 0.0;
    dem::Vec3 lo = s.particles[0].position, hi = lo;
    for (const ParticleSpec& p : s.particles) {
      lo = lo.cwiseMin(p.position);
      hi = hi.cwiseMax(p.position);
    }
    double r = 0.0;
    for (const auto& t : m_def.templates)
      for (const auto& sp : t.spheres) r = std::max(r, sp.first.norm() + sp.second);
    return (hi - lo).norm() + 2.0 * r;
  }

  void checkMeshes() {
    const double size = specimenSize();
    for (const PartSpec& part : m_def.parts) checkPartMeshFiles(part, size, m_problems.list);
  }

  const YamlDocument& m_doc;
  std::string m_baseDir;
  LoadOptions m_options;
  Problems m_problems;
  ScenarioDef m_def;
  std::vector<NameRef> m_nameRefs;
  std::vector<std::pair<const YamlNode*, std::string>> m_parallelOnlyKeys;  ///< bond_types' k_n, k_s given
  std::vector<const YamlNode*> m_templateNodes;
  const YamlNode* m_internode = nullptr;  // the specimen map when it is an internode
};

ScenarioDef finishLoad(const YamlDocument& doc, std::vector<std::string>& problems,
                       const std::string& baseDir, const LoadOptions& options, const std::string& file) {
  // Problems of the files themselves (syntax, includes) come alone: the keys of a tree with a
  // file missing would only add noise ("missing required key" for what that file held).
  if (!problems.empty()) throw ScenarioError(problems);
  if (!options.overrides.empty()) {
    YamlDocument overridden = doc;
    for (const KeyOverride& o : options.overrides) {
      std::string error;
      // A null ("~") removes the key, as "key: ~" in a file over an include does.
      const bool removed = isNullText(o.value);
      if (!(removed ? removeAtKeyPath(overridden.root, o, error) : applyOverride(overridden.root, o, error)))
        problems.push_back(sourceLocation(o.file, o.line) + ": " + o.path + " = " + o.value + ": " + error);
    }
    // The tree is whole without the overrides that could not be set: the file's and the other
    // overrides' problems are reported with theirs.
    // The values set are part of the scenario as read: the result file keeps them beside the
    // files' texts (as "path = value" lines under the overrides' file name, e.g. "--set").
    std::string setText;
    for (const KeyOverride& o : options.overrides) setText += o.path + " = " + o.value + "\n";
    overridden.sources.emplace_back(options.overrides.front().file, setText);
    ScenarioParser parser(overridden, baseDir, options);
    ScenarioDef def = parser.parse(problems);
    if (!problems.empty()) throw ScenarioError(problems);
    def.file = file;
    for (const KeyOverride& o : options.overrides) def.overrides.emplace_back(o.path, o.value);
    return def;
  }
  ScenarioParser parser(doc, baseDir, options);
  ScenarioDef def = parser.parse(problems);
  if (!problems.empty()) throw ScenarioError(problems);
  def.file = file;
  return def;
}

}  // namespace

ScenarioDef loadScenario(const std::string& path, const LoadOptions& options) {
  std::vector<std::string> problems;
  const YamlDocument doc = loadYamlDocument(path, problems);
  return finishLoad(doc, problems, fs::path(path).parent_path().string(), options, path);
}

ScenarioDef loadScenarioText(const std::string& text, const std::string& name, const std::string& baseDir,
                             const LoadOptions& options) {
  std::vector<std::string> problems;
  const YamlDocument doc = loadYamlText(text, name, baseDir, problems);
  return finishLoad(doc, problems, baseDir, options, name);
}

}  // namespace app
