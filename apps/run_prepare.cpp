// The run's first stage (apps/run_stages.h): the scenario as the modules' definitions
// (materials, particles and bonds, the internode, parts, the time step), the Simulation built
// from them, and what `agridem check` prints. Invalid input throws ScenarioError here, before
// any output exists.
#include <algorithm>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

#include "apps/build_problem.h"
#include "apps/domain.h"
#include "apps/part_mesh.h"
#include "apps/run_stages.h"
#include "apps/setup_check.h"
#include "apps/yaml_tree.h"
#include "dem/dem.h"
#include "dem/specimen.h"
#include "machine/mesh_import.h"

namespace app {
namespace {

std::string at(const SourceRef& r) { return sourceLocation(r.file, r.line) + ": "; }

/// Writes a scenario's bond-type block into the DEM's bond type `t` (`model`: the scenario's
/// bond law); fields the scenario does not give keep their value in `t`.
void applyBondTypeSpec(const BondTypeSpec& b, const BondSettings& bonds, dem::BondTypeDef& t) {
  const std::string& model = bonds.model;
  t.name = b.name;
  t.law = model == "parallel" ? dem::BondLaw::ParallelBond : dem::BondLaw::TimoshenkoBeam;
  t.youngsModulus = b.youngsModulus;
  t.poissonRatio = b.poissonRatio;
  t.maxCompressiveStress = b.compressionStrength * b.strengthScale;
  t.maxTensileStress = b.tensionStrength * b.strengthScale;
  t.maxShearStress = b.shearStrength * b.strengthScale;
  t.dampingCoefficient = b.damping;
  t.strengthCoV = b.strengthCov;
  t.radiusMultiplier = b.radiusMultiplier;
  t.shearStress = bonds.shearStress == "solid_peak" ? dem::BondShearStress::SolidSectionPeak
                                                     : dem::BondShearStress::MeanOverSection;
  t.normalStiffnessPerArea = b.normalStiffnessPerArea;
  t.shearStiffnessPerArea = b.shearStiffnessPerArea;
}

// The specimen's particles.
void buildParticles(const ScenarioDef& def, dem::WorldDef& w) {
  const SpecimenSpec& s = def.specimen;
  switch (s.kind) {
    case SpecimenKind::Particles:
      for (const ParticleSpec& p : s.particles) {
        dem::ParticleDef d;
        d.templateIndex = def.templateIndex(p.templateName);
        d.position = p.position;
        d.orientation = p.orientation;
        d.velocity = p.velocity;
        d.angularVelocity = p.angularVelocity;
        w.particles.push_back(d);
      }
      break;
    case SpecimenKind::Lattice: {
      std::mt19937_64 rng(s.seed);
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      for (int k = 0; k < s.count[2]; ++k)
        for (int j = 0; j < s.count[1]; ++j)
          for (int i = 0; i < s.count[0]; ++i) {
            dem::ParticleDef d;
            d.templateIndex = def.templateIndex(s.templateName);
            const dem::Vec3 jitter(u(rng), u(rng), u(rng));
            d.position = s.origin + s.spacing * (dem::Vec3(i, j, k) + s.jitter * jitter);
            d.velocity = s.velocity;
            w.particles.push_back(d);
          }
      break;
    }
    case SpecimenKind::Internode:
      break;  // built by buildInternode in prepare()
  }
}

// The internode (dem/specimen.h) from the scenario's tables, placed at specimen.center along
// specimen.axis (the builder makes it along +x from x = 0 to L).
void buildInternode(const ScenarioDef& def, Prepared& out, std::vector<std::string>& problems) {
  const SpecimenSpec& s = def.specimen;
  const MaterialSpec& bark = def.materials[static_cast<size_t>(def.materialIndex("bark"))];
  const MaterialSpec& pith = def.materials[static_cast<size_t>(def.materialIndex("pith"))];
  dem::InternodeDef d;
  d.diameter = s.diameter;
  d.length = s.length;
  d.sphereRadius = s.sphereRadius;
  d.clumpSpacing = s.clumpSpacing;
  d.barkColumns = s.barkColumns;
  d.pithLayerPitch = s.layerPitch;
  d.pithOuterRingCount = s.pithOuterRingCount;
  d.bondGapTolerance = s.gapTolerance;
  d.barkShearModulus = bark.youngsModulus / (2.0 * (1.0 + bark.poissonRatio));
  d.pithShearModulus = pith.youngsModulus / (2.0 * (1.0 + pith.poissonRatio));
  d.poissonRatio = bark.poissonRatio;
  d.density = bark.density;
  if (pith.poissonRatio != bark.poissonRatio || pith.density != bark.density)
    problems.push_back(at(s.ref) + "specimen: the internode builder takes one density and one Poisson ratio: "
                       "materials.bark and materials.pith must have the same density and poisson");
  d.realMass = s.realMass;
  d.targetMass = s.targetMass;
  d.restitution = def.particleContact.restitution;
  d.friction = def.particleContact.friction;
  d.rollingFriction = def.particleContact.rollingFriction;
  d.seed = s.seed;
  d.resolutionRule = s.tissueRule ? dem::ResolutionRule::Tissue : dem::ResolutionRule::Study;
  d.barkThickness = s.barkThickness;
  d.referenceRadius = s.referenceRadius;
  d.layoutSeed = s.layoutSeed;
  const char* names[5] = {"bark_axial", "bark_tangential", "pith_axial", "pith_tangential", "pith_to_bark"};
  for (int i = 0; i < 5; ++i) {
    for (const BondTypeSpec& b : def.bondTypes) {
      if (b.name != names[i]) continue;
      applyBondTypeSpec(b, def.bonds, d.bondTypes[static_cast<size_t>(i)]);
    }
  }
  try {
    const dem::InternodeModel model = dem::buildInternode(d);
    dem::WorldDef& w = out.sim.world;
    w = model.fragment;
    const dem::Quat q = dem::Quat::FromTwoVectors(dem::Vec3::UnitX(), s.axis);
    const dem::Vec3 mid(0.5 * s.length, 0.0, 0.0);
    for (dem::ParticleDef& p : w.particles) {
      p.position = s.center + q * (p.position - mid);
      p.orientation = (q * p.orientation).normalized();
    }
    std::istringstream lines(model.report);
    for (std::string line; std::getline(lines, line);) out.notes.push_back("internode: " + line);
  } catch (const dem::DefinitionError& e) {
    problems.push_back(at(s.ref) + "specimen (internode): " + e.what());
  }
}

}  // namespace

Prepared prepare(const ScenarioDef& def, const RunOptions* options) {
  Prepared out;
  std::vector<std::string> problems;
  dem::WorldDef& w = out.sim.world;
  // Materials, templates, contacts. World material indices by name: for an internode the
  // builder's bark (0) and pith (1) come first, then the scenario's other materials.
  std::vector<std::string> worldMaterialNames;
  std::vector<bool> particleMaterial;
  if (def.specimen.kind == SpecimenKind::Internode) {
    buildInternode(def, out, problems);
    for (const dem::MaterialDef& m : w.materials) {
      worldMaterialNames.push_back(m.name);
      particleMaterial.push_back(true);
    }
  }
  const size_t firstOwn = w.materials.size();
  for (const MaterialSpec& m : def.materials) {
    if (def.specimen.kind == SpecimenKind::Internode && (m.name == "bark" || m.name == "pith")) continue;
    w.materials.push_back(dem::MaterialDef{m.name, m.density, m.youngsModulus, m.poissonRatio});
    worldMaterialNames.push_back(m.name);
    particleMaterial.push_back(false);
  }
  auto worldMaterial = [&](const std::string& name) {
    for (size_t i = 0; i < worldMaterialNames.size(); ++i)
      if (worldMaterialNames[i] == name) return static_cast<int>(i);
    return -1;
  };
  if (def.specimen.kind != SpecimenKind::Internode) {
    for (const TemplateSpec& t : def.templates) {
      dem::TemplateDef d;
      d.name = t.name;
      d.material = worldMaterial(t.material);
      for (const auto& [c, r] : t.spheres) d.spheres.push_back(dem::SphereDef{c, r});
      particleMaterial[static_cast<size_t>(d.material)] = true;
      w.templates.push_back(d);
    }
  }
  const int nm = static_cast<int>(w.materials.size());
  for (int a = 0; a < nm; ++a)
    for (int b = a; b < nm; ++b) {
      const bool pa = particleMaterial[static_cast<size_t>(a)], pb = particleMaterial[static_cast<size_t>(b)];
      if (!pa && !pb) continue;  // walls do not meet walls
      // The builder's own particle pairs (bark, pith) are in its fragment already.
      if (pa && pb && static_cast<size_t>(std::max(a, b)) < firstOwn && def.specimen.kind == SpecimenKind::Internode) continue;
      // A pair with a material that no particle uses is a particle-geometry pair.
      const ContactSpec& c = (pa && pb) ? def.particleContact : def.geometryContact;
      w.interactions.push_back(dem::InteractionDef{a, b, c.restitution, c.friction, c.rollingFriction});
    }
  buildParticles(def, w);
  // Bonds: one rule per template pair listed (the internode builder made its own).
  for (size_t i = 0; def.specimen.kind != SpecimenKind::Internode && i < def.bondTypes.size(); ++i) {
    const BondTypeSpec& b = def.bondTypes[i];
    dem::BondTypeDef t;
    applyBondTypeSpec(b, def.bonds, t);
    w.bondTypes.push_back(t);
    for (const auto& [ta, tb] : b.pairs)
      w.bondTypeRules.push_back(dem::BondTypeRuleDef{def.templateIndex(ta), def.templateIndex(tb), static_cast<int>(i)});
  }
  if (def.specimen.kind != SpecimenKind::Internode) {
    w.bondTouchingSpheres = !w.bondTypeRules.empty();
    w.bondGapTolerance = def.bonds.gapTolerance;
    w.bondSeed = def.bonds.seed;
  }
  w.gravity = def.solver.gravity;
  w.allowAttractiveNormalForce = def.solver.attractiveNormalForce;
  w.expectedImpactSpeed = def.solver.expectedImpactSpeed;
  double minRadius = 1e300;
  for (const dem::TemplateDef& t : w.templates)
    for (const dem::SphereDef& sd : t.spheres) minRadius = std::min(minRadius, sd.radius);
  w.skin = def.solver.skin > 0.0 ? def.solver.skin : 0.2 * minRadius;
  out.sim.machine.gravity = def.solver.gravity;
  out.sim.wallDampingMass =
      def.solver.wallDampingBodyMass ? coupling::WallDampingMass::Body : coupling::WallDampingMass::Infinite;
  // Speed-up of the loading.
  out.speedup = options && options->loadingSpeedup ? *options->loadingSpeedup : def.solver.loadingSpeedup;
  // Parts.
  for (const PartSpec& p : def.parts) {
    coupling::PartDef part;
    machine::BodyDef& b = part.body;
    b.name = p.name;
    // The union of the part's mesh files; each closed where the mass comes from the shape.
    std::vector<std::string> meshWarnings;
    std::optional<machine::TriangleMesh> mesh =
        loadPartMesh(p, p.motion == PartMotion::Dynamic && !p.mass, problems, meshWarnings);
    for (const std::string& warning : meshWarnings) out.notes.push_back("warning: " + warning);
    if (!mesh) continue;
    b.mesh = std::move(*mesh);
    b.pose.position = p.position;
    b.pose.orientation = p.orientation;
    switch (p.motion) {
      case PartMotion::Static: b.motion = machine::MotionType::Static; break;
      case PartMotion::Kinematic:
        b.motion = machine::MotionType::Kinematic;
        b.kinematic.type = machine::KinematicMotionType::ConstantVelocity;
        b.kinematic.velocity = p.velocity * out.speedup;
        break;
      case PartMotion::Dynamic:
        b.motion = machine::MotionType::Dynamic;
        if (p.mass) {
          b.massSource = machine::MassSource::Given;
          b.mass = *p.mass;
          b.localCenterOfMass = p.centerOfMass;
          b.inertiaAboutCom = p.inertia;
        } else {
          b.massSource = machine::MassSource::FromDensity;
          b.density = p.density.value_or(7850.0);
        }
        if (p.hinged) {
          b.joint = machine::JointType::Hinge;
          b.hinge.pivot = p.hingePivot;
          b.hinge.axis = p.hingeAxis;
          b.hinge.initialAngle = p.initialAngle;
          b.hinge.initialAngularVelocity =
              p.impactSpeed ? machine::pendulumAngularSpeedForTipSpeed(*p.impactSpeed, p.strikerRadius)
                            : p.initialAngularVelocity;
        }
        break;
    }
    part.wallMaterial = worldMaterial(p.material);
    out.sim.parts.push_back(std::move(part));
  }
  if (!problems.empty()) throw ScenarioError(problems);
  // Time step: given, or the DEM's recommendation for these materials, particles and walls.
  if (def.solver.timeStep) {
    w.timeStep = *def.solver.timeStep;
  } else {
    dem::WorldDef probe = w;
    probe.timeStep = 1e-12;
    for (const coupling::PartDef& p : out.sim.parts) {
      dem::WallDef wall;
      wall.name = p.body.name;
      wall.localVertices = p.body.mesh.vertices;
      wall.triangles = p.body.mesh.triangles;
      wall.material = p.wallMaterial;
      probe.walls.push_back(wall);
    }
    try {
      const dem::TimeStepEstimate est = dem::estimateTimeStep(probe);
      double dt = est.recommended;
      if (!probe.bondTypes.empty() && !probe.particles.empty()) {
        probe.walls.clear();
        const dem::World bonded(probe);
        dt = std::min(dt, 0.9 * probe.maxStepFractionOfBondCriticalStep * bonded.bondCriticalTimeStep());
      }
      w.timeStep = dt * def.solver.autoFraction;
      std::ostringstream s;
      s << "time step: auto = " << w.timeStep << " s (Rayleigh " << est.rayleighTime << " s, Hertz contact "
        << est.hertzContactTime << " s)";
      out.notes.push_back(s.str());
    } catch (const std::exception& e) {
      throw ScenarioError({sourceLocation(def.solver.timeStepRef.file, def.solver.timeStepRef.line) +
                          ": solver.time_step = auto: " + e.what()});
    }
  }
  // The domain box: solver.domain or the default (apps/domain.h).
  out.notes.push_back(setUpDomain(def, out.sim, options && options->duration ? *options->duration : def.solver.duration));
  // Extent of the specimen along the test direction (compression: the diameter).
  if (def.specimen.kind == SpecimenKind::Internode) {
    out.specimenExtentAlongTest = def.specimen.diameter;
  } else if (!w.particles.empty()) {
    double lo = 1e300, hi = -1e300;
    for (const dem::ParticleDef& p : w.particles) {
      double r = 0.0;
      for (const auto& s : w.templates[static_cast<size_t>(p.templateIndex)].spheres) r = std::max(r, s.localCenter.norm() + s.radius);
      const double x = p.position.dot(def.test.direction);
      lo = std::min(lo, x - r);
      hi = std::max(hi, x + r);
    }
    out.specimenExtentAlongTest = hi - lo;
  }
  return out;
}

// Builds the Simulation; the modules' own definition errors become ScenarioError.
std::unique_ptr<coupling::Simulation> build(const ScenarioDef& def, const Prepared& p) {
  try {
    return std::make_unique<coupling::Simulation>(p.sim);
  } catch (const dem::DefinitionError& e) {
    throw ScenarioError({buildProblemLocation(def, BuildStage::ParticleSystem, e.what()) +
                        "the particle system is invalid:\n" + std::string(e.what())});
  } catch (const machine::MachineError& e) {
    throw ScenarioError({buildProblemLocation(def, BuildStage::Machine, e.what()) + "a machine part is invalid: " +
                        std::string(e.what())});
  } catch (const coupling::CouplingError& e) {
    throw ScenarioError({buildProblemLocation(def, BuildStage::Coupling, e.what()) + "the coupling is invalid: " +
                        std::string(e.what())});
  }
}

// The set-up check (apps/setup_check.h) of the built scenario, with the run's overrides.
SetupFindings checkBuiltSetup(const ScenarioDef& def, const Prepared& p, const coupling::Simulation& sim,
                              const RunOptions* options) {
  SetupRunParams params;
  params.demTimeStep = sim.demTimeStep();
  params.machineTimeStep = sim.machineTimeStep();
  params.duration = options && options->duration ? *options->duration : def.solver.duration;
  params.speedup = p.speedup;
  return checkSetup(def, sim.world(), sim.machine(), params);
}

SetupFindings checkScenarioSetup(const ScenarioDef& def) {
  const Prepared p = prepare(def, nullptr);
  const std::unique_ptr<coupling::Simulation> sim = build(def, p);
  return checkBuiltSetup(def, p, *sim, nullptr);
}

std::vector<std::string> summaryKeys(TestKind kind) {
  std::vector<std::string> keys = {"scenario", "status", "steps", "simulated_time_s", "wall_time_s",
                                   "time_step_s", "particle_count", "bond_count", "bonds_broken",
                                   "energy_residual_relative", "loading_speedup", "threads",
                                   "large_overlap_steps", "particles_removed", "wall_damping_mass", "profile"};
  switch (kind) {
    case TestKind::Bending:
      keys.insert(keys.end(), {"peak_force_N", "displacement_at_peak_m", "real_loading_speed_m_s",
                               "max_kinetic_to_strain_ratio", "mean_kinetic_to_strain_ratio"});
      break;
    case TestKind::Compression:
      keys.insert(keys.end(), {"force_at_30pct_N", "force_at_75pct_N", "real_loading_speed_m_s",
                               "max_kinetic_to_strain_ratio", "mean_kinetic_to_strain_ratio"});
      break;
    case TestKind::Cutting:
      keys.insert(keys.end(), {"cutting_work_trapezoid_J", "flywheel_energy_loss_J", "blade_work_J",
                               "peak_cutting_force_N", "impact_speed_m_s",
                               // by phase (apps/cut_phases.h), null without test.edge
                               "cutting_work_crossing_J", "cutting_work_wedge_passing_J", "cutting_work_after_J",
                               "peak_force_crossing_N", "edge_meets_stalk_s", "edge_past_far_side_s",
                               "full_thickness_past_far_side_s"});
      break;
    case TestKind::None: break;
  }
  return keys;
}

std::string checkScenario(const ScenarioDef& def) {
  const Prepared p = prepare(def, nullptr);
  const std::unique_ptr<coupling::Simulation> sim = build(def, p);
  const dem::World& w = sim->world();
  const SetupFindings setup = checkBuiltSetup(def, p, *sim, nullptr);
  if (!setup.errors.empty()) throw ScenarioError(setup.errors);
  std::ostringstream out;
  out << def.file << ": valid\n";
  out << "  scenario:  " << def.name << "\n";
  out << "  particles: " << w.particleCount() << " (" << w.sphereCount() << " spheres)\n";
  out << "  bonds:     " << w.bondCount() << "\n";
  double mass = 0.0;
  for (int i = 0; i < w.particleCount(); ++i) mass += w.particleMass(i);
  out << "  mass:      " << mass << " kg";
  if (def.specimen.kind == SpecimenKind::Internode) out << " (real specimen " << def.specimen.realMass << " kg)";
  out << "\n  parts:    ";
  for (const PartSpec& part : def.parts) out << " " << part.name;
  out << "\n  time step: " << w.timeStep() << " s\n";
  for (const std::string& n : p.notes) out << "  " << n << "\n";
  for (const std::string& warning : w.warnings()) out << "  warning: " << warning << "\n";
  for (const std::string& n : setup.notes) out << "  " << n << "\n";
  for (const std::string& warning : setup.warnings) out << "  warning: " << warning << "\n";
  return out.str();
}

}  // namespace app
