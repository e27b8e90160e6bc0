// The runner: ScenarioDef -> coupling::Simulation, the step loop with progress, stop
// conditions and Ctrl-C, the test measurements, and the output folder.
#include "apps/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <thread>

#include "apps/domain.h"
#include "apps/output_files.h"
#include "apps/output_folder.h"
#include "apps/output_h5.h"
#include "apps/run_profile.h"
#include "apps/run_values.h"
#include "apps/state_watch.h"
#include "coupling/simulation.h"
#include "dem/dem.h"
#include "dem/specimen.h"
#include "machine/mesh_import.h"

namespace app {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Strain energy below which the kinetic-to-strain ratio is not taken (unit: J): 1 uJ, about
/// the strain of the internode under 1 N.
constexpr double kStrainFloor = 1e-6;

std::string at(const SourceRef& r) { return r.file + ":" + std::to_string(r.line) + ": "; }

// Everything built from a scenario, before the Simulation exists.
struct Prepared {
  coupling::SimulationDef sim;
  std::vector<std::string> notes;     // printed by check and run
  double speedup = 1.0;
  double specimenExtentAlongTest = 0.0;  // (unit: m) diameter for compression
};

// The specimen's particles.
/// Writes a scenario's bond-type block into the DEM's bond type `t` (`model`: the scenario's
/// bond law); fields the scenario does not give keep their value in `t`.
void applyBondTypeSpec(const BondTypeSpec& b, const std::string& model, dem::BondTypeDef& t) {
  t.name = b.name;
  t.law = model == "parallel" ? dem::BondLaw::ParallelBond : dem::BondLaw::TimoshenkoBeam;
  t.youngsModulus = b.youngsModulus;
  t.poissonRatio = b.poissonRatio;
  t.maxCompressiveStress = b.compressionStrength;
  t.maxTensileStress = b.tensionStrength;
  t.maxShearStress = b.shearStrength;
  t.dampingCoefficient = b.damping;
  t.strengthCoV = b.strengthCov;
  t.radiusMultiplier = b.radiusMultiplier;
}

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
  const char* names[5] = {"bark_axial", "bark_tangential", "pith_axial", "pith_tangential", "pith_to_bark"};
  for (int i = 0; i < 5; ++i) {
    for (const BondTypeSpec& b : def.bondTypes) {
      if (b.name != names[i]) continue;
      applyBondTypeSpec(b, def.bonds.model, d.bondTypes[static_cast<size_t>(i)]);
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
    applyBondTypeSpec(b, def.bonds.model, t);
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
  // Speed-up of the loading.
  out.speedup = options && options->loadingSpeedup ? *options->loadingSpeedup : def.solver.loadingSpeedup;
  // Parts.
  for (const PartSpec& p : def.parts) {
    coupling::PartDef part;
    machine::BodyDef& b = part.body;
    b.name = p.name;
    try {
      machine::MeshImportOptions opt;
      opt.unitToMetre = p.unitToMetre;
      b.mesh = machine::importMesh(p.meshFile, opt);
    } catch (const std::exception& e) {
      problems.push_back(at(p.meshRef) + p.meshRef.path + " = " + p.meshAsWritten + ": cannot be used: " + e.what());
      continue;
    }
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
      throw ScenarioError({def.file + ": solver.time_step = auto: " + e.what()});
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
    throw ScenarioError({def.file + ": the particle system is invalid:\n" + std::string(e.what())});
  } catch (const machine::MachineError& e) {
    throw ScenarioError({def.file + ": a machine part is invalid: " + std::string(e.what())});
  } catch (const coupling::CouplingError& e) {
    throw ScenarioError({def.file + ": the coupling is invalid: " + std::string(e.what())});
  }
}

}  // namespace

std::vector<std::string> summaryKeys(TestKind kind) {
  std::vector<std::string> keys = {"scenario", "status", "steps", "simulated_time_s", "wall_time_s",
                                   "time_step_s", "particle_count", "bond_count", "bonds_broken",
                                   "energy_residual_relative", "loading_speedup", "threads",
                                   "large_overlap_steps", "particles_removed", "profile"};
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
                               "peak_cutting_force_N", "impact_speed_m_s"});
      break;
    case TestKind::None: break;
  }
  return keys;
}

std::string checkScenario(const ScenarioDef& def) {
  const Prepared p = prepare(def, nullptr);
  const std::unique_ptr<coupling::Simulation> sim = build(def, p);
  const dem::World& w = sim->world();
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
  return out.str();
}

RunReport runScenario(const ScenarioDef& def, const RunOptions& options) {
  std::ostream& log = options.log ? *options.log : std::cerr;
  // 1. Build everything; invalid input throws before any output exists.
  const Prepared prep = prepare(def, &options);
  std::unique_ptr<coupling::Simulation> sim = build(def, prep);
  const dem::World& world = sim->world();
  const machine::Machine& mach = sim->machine();
  const double duration = options.duration.value_or(def.solver.duration);
  const double dt = sim->machineTimeStep();
  for (const std::string& n : prep.notes) log << n << "\n";
  for (const std::string& warning : world.warnings()) log << "warning: " << warning << "\n";
  // Threads of the DEM step: results are bit-identical for any count (docs/dem.md, "Threads").
  const int threads = options.threads > 0 ? options.threads
                                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  sim->worldUnchecked().setThreadCount(threads);
  log << "threads: " << world.threadCount() << "\n";
  DomainWatch domainWatch(def, world, prep.sim.world.domain);  // particles that leave the domain

  RunReport report;
  OutputFolder folder;
  try {
    folder = openOutputFolder(options.outputDir, def.name, options.overwrite);
  } catch (const OutputError& e) {
    report.exitCode = kExitOutput;
    report.message = e.what();
    return report;
  }
  report.outputDir = folder.dir;
  log << "output: " << folder.dir << "\n";
  if (!folder.lock->note().empty()) log << "note: " << folder.lock->note() << "\n";
  const std::string h5Name = def.name + ".h5";
  report.resultFile = (fs::path(report.outputDir) / h5Name).string();

  // 2. The fixed layout of the result file.
  ResultLayout layout;
  layout.scenarioName = def.name;
  layout.sources = def.sources;
  for (int b = 0; b < mach.bodyCount(); ++b) {
    BodyLayout bl;
    bl.name = mach.bodyName(b);
    bl.motion = motionName(mach.motionType(b));
    bl.vertices = mach.mesh(b).vertices;
    bl.triangles = mach.mesh(b).triangles;
    layout.bodies.push_back(bl);
  }
  layout.energyTerms = kEnergyTerms;
  for (const dem::TemplateDef& t : prep.sim.world.templates) layout.templateNames.push_back(t.name);
  const int np = world.particleCount();
  for (int i = 0; i < np; ++i) {
    layout.particleId.push_back(i);
    layout.particleType.push_back(world.particleTemplate(i));
  }
  layout.particleRadius.assign(static_cast<size_t>(np), 0.0);
  {
    const auto owners = world.sphereOwners();
    const auto radii = world.sphereRadii();
    const auto spos = world.spherePositions();
    const auto ppos = world.positions();
    for (int s = 0; s < world.sphereCount(); ++s) {
      const int o = owners[static_cast<size_t>(s)];
      layout.sphereParticle.push_back(o);
      layout.sphereRadius.push_back(radii[static_cast<size_t>(s)]);
      double& r = layout.particleRadius[static_cast<size_t>(o)];
      r = std::max(r, (spos[static_cast<size_t>(s)] - ppos[static_cast<size_t>(o)]).norm() + radii[static_cast<size_t>(s)]);
    }
  }
  for (int b = 0; b < world.bondCount(); ++b) {
    const dem::BondInfo info = world.bondInfo(b);
    layout.bondEnds.push_back({info.particleA, info.particleB});
    layout.bondType.push_back(info.bondType);
  }
  for (const dem::BondTypeDef& b : prep.sim.world.bondTypes) layout.bondTypeNames.push_back(b.name);

  std::unique_ptr<ResultWriter> writer;
  try {
    // An earlier result (--overwrite) goes once the new file is whole, just before it
    // takes its name: the folder never holds the two mixed.
    writer = std::make_unique<ResultWriter>(report.resultFile, layout, def.output.particles, def.output.bonds,
                                            options.flushInterval, [&] { folder.removeOldResult(h5Name + ".tmp"); });
  } catch (const OutputError& e) {
    report.exitCode = kExitOutput;
    report.message = e.what();
    report.resultFile.clear();
    return report;
  }

  // 3. Measurements.
  const int testBody = def.test.kind == TestKind::None ? -1 : mach.findBody(def.test.part);
  const int stopBody = def.solver.stopPart.empty() ? -1 : mach.findBody(def.solver.stopPart);
  std::vector<std::vector<double>> curve;
  std::vector<std::string> curveHeader;
  switch (def.test.kind) {
    case TestKind::Bending: curveHeader = {"displacement_m", "force_N"}; break;
    case TestKind::Compression: curveHeader = {"deflection_pct", "force_N", "displacement_m"}; break;
    case TestKind::Cutting: curveHeader = {"time_s", "cutting_force_N"}; break;
    case TestKind::None: curveHeader = {"time_s", "particle_kinetic_J", "wall_contacts"}; break;
  }
  double peakForce = 0.0, displacementAtPeak = 0.0, maxKineticToStrain = 0.0;
  // Time integrals of particle kinetic and strain energy while the tool loads (unit: J s): their
  // ratio is the mean kinetic-to-strain ratio, which a few fracture bursts do not dominate.
  double kineticTimeIntegral = 0.0, strainTimeIntegral = 0.0;
  double impulse = 0.0, lastCutForce = 0.0, impactSpeed = kNaN;
  double bodyEnergy0 = 0.0;
  int64_t largeOverlapSteps = 0;
  if (testBody >= 0) bodyEnergy0 = mach.kineticEnergy(testBody) + mach.potentialEnergy(testBody);
  const coupling::WallBinding* testBinding = testBody >= 0 ? sim->bindingOf(testBody) : nullptr;
  auto testForce = [&]() {
    return testBody >= 0 ? -sim->measuredWrench(testBody).force.dot(def.test.direction) : 0.0;
  };
  auto testDisplacement = [&]() {
    return testBody >= 0 ? mach.drivePosition(testBody).dot(def.test.direction) : 0.0;
  };

  LoopTimers timers;
  // The first non-finite body, wall, bond or ledger state seen (apps/state_watch.h).
  std::string nonFinite;
  auto makeRow = [&](SeriesRow& row) {
    row.time = sim->time();
    row.steps = world.stepCount();
    row.bondsBroken = world.brokenBondCount();
    for (int b = 0; b < mach.bodyCount(); ++b) {
      const machine::Pose pose = mach.partPose(b);
      row.position.push_back(pose.position);
      row.orientation.push_back(pose.orientation);
      row.velocity.push_back(mach.linearVelocity(b));
      row.angularVelocity.push_back(mach.angularVelocity(b));
      const coupling::BodyWrench wr = sim->measuredWrench(b);
      row.force.push_back(wr.force);
      row.torque.push_back(wr.torque);
      row.driveDisplacement.push_back(mach.drivePosition(b));
    }
    double ledgerSeconds = 0.0;
    {
      const ScopedTimer timer(ledgerSeconds);
      const coupling::EnergyLedger ledger = sim->energyLedger();
      row.energy = ledgerValues(ledger);
      row.energyResidual = ledger.residual;
      if (nonFinite.empty()) nonFinite = findNonFiniteLedger(kEnergyTerms, row.energy, row.energyResidual);
    }
    timers.ledger += ledgerSeconds;
    timers.seriesRows -= ledgerSeconds;  // makeRow runs inside the series-row timer
  };
  auto makeFrame = [&](FrameData& f) {
    f.time = sim->time();
    if (def.output.particles) {
      f.particlePosition.assign(world.positions().begin(), world.positions().end());
      f.particleOrientation.assign(world.orientations().begin(), world.orientations().end());
      f.particleVelocity.assign(world.velocities().begin(), world.velocities().end());
      f.particleAngularVelocity.assign(world.angularVelocities().begin(), world.angularVelocities().end());
      f.spherePosition.assign(world.spherePositions().begin(), world.spherePositions().end());
    }
    if (def.output.bonds) {
      const int nb = world.bondCount();
      f.bondIntact.assign(static_cast<size_t>(nb), 1);
      f.bondBreakTime.assign(static_cast<size_t>(nb), kNaN);
      f.bondBreakMode.assign(static_cast<size_t>(nb), 0);
      for (const dem::BondBrokenEvent& e : world.bondBreakHistory()) {
        const size_t i = static_cast<size_t>(e.bondIndex);
        f.bondIntact[i] = 0;
        f.bondBreakTime[i] = e.time;
        f.bondBreakMode[i] = static_cast<int8_t>(1 + static_cast<int>(e.mode));
      }
    }
    markRemovedInFrame(world, f);  // particles and bonds the domain took out (apps/domain.h)
    for (int b = 0; b < mach.bodyCount(); ++b) {
      std::vector<Eigen::Vector3d> v;
      mach.worldVertices(b, v);
      f.bodyVertices.push_back(std::move(v));
    }
  };
  std::vector<double> frameTimes;
  auto writeOutput = [&](bool frame) {
    SeriesRow row;
    {
      const ScopedTimer timer(timers.seriesRows);
      makeRow(row);
    }
    writer->appendSeries(row);
    if (frame) {
      FrameData f;
      {
        const ScopedTimer timer(timers.frames);
        makeFrame(f);
      }
      writer->appendFrame(f);
      frameTimes.push_back(f.time);
    }
  };
  auto recordCurve = [&]() {
    switch (def.test.kind) {
      case TestKind::Bending: curve.push_back({testDisplacement(), testForce()}); break;
      case TestKind::Compression: {
        const double d = testDisplacement();
        curve.push_back({prep.specimenExtentAlongTest > 0 ? 100.0 * d / prep.specimenExtentAlongTest : kNaN, testForce(), d});
        break;
      }
      case TestKind::Cutting: curve.push_back({sim->time(), testForce()}); break;
      case TestKind::None: {
        const dem::EnergyTerms e = world.energy();
        curve.push_back({sim->time(), e.kineticTranslational + e.kineticRotational,
                         static_cast<double>(world.wallContactCount())});
        break;
      }
    }
  };

  // Expected end of the run, for the progress line: the duration, or when the stop part will
  // have moved its displacement at its start speed.
  double expectedEnd = duration;
  if (stopBody >= 0 && mach.linearVelocity(stopBody).norm() > 0.0)
    expectedEnd = std::min(expectedEnd, def.solver.stopDisplacement / mach.linearVelocity(stopBody).norm());

  // 4. The loop.
  const auto wallStart = std::chrono::steady_clock::now();
  auto lastProgress = wallStart;
  const double outputInterval = def.output.interval;
  const double seriesInterval = std::min(def.output.seriesInterval > 0 ? def.output.seriesInterval : outputInterval / 10.0, outputInterval);
  double nextFrame = outputInterval, nextSeries = seriesInterval;
  std::string status = "completed";
  uint32_t stepStatus = dem::kStepOk;
  // Stops the run for a non-finite state found at time t (status failed, exit code 4).
  auto failNonFinite = [&](double t) {
    std::ostringstream when;
    when << "at t = " << t << " s (step " << world.stepCount() << ")";
    status = "failed: non-finite state " + when.str() + ": " + nonFinite;
    report.exitCode = kExitNumerical;
    report.message = "numerical trouble " + when.str() + ": non-finite state of " + nonFinite + "; output up to here kept";
  };
  // After a write error: the status into the file if it still takes it (the summary has it).
  auto setStatusIfPossible = [&] {
    try {
      writer->setStatus(status);
    } catch (const OutputError&) {
    }
  };
  try {
    nonFinite = findNonFiniteBodyOrWall(mach, world);
    writeOutput(true);
    recordCurve();
    int64_t steps = 0;
    if (nonFinite.empty()) nonFinite = findNonFiniteBond(world);
    if (!nonFinite.empty()) failNonFinite(sim->time());
    while (nonFinite.empty() && sim->time() < duration - 0.5 * dt) {
      if (options.stopRequested && options.stopRequested->load()) {
        status = "interrupted";
        report.exitCode = kExitInterrupted;
        report.message = "interrupted at t = " + std::to_string(sim->time()) + " s; output so far kept";
        break;
      }
      if (options.maxSteps && steps >= *options.maxSteps) {
        status = "completed (step limit)";
        break;
      }
      stepStatus = sim->advance();
      ++steps;
      const double t = sim->time();
      if (domainWatch.update(log, options.progressOnTerminal)) {  // too many particles left
        status = "failed: " + domainWatch.stopMessage();
        report.exitCode = kExitNumerical;
        report.message = domainWatch.stopMessage() + "; output up to here kept";
        writeOutput(true);
        break;
      }
      // Per-step measurements.
      const auto measureStart = std::chrono::steady_clock::now();
      const double f = testForce();
      if (testBody >= 0 && f > peakForce) {
        peakForce = f;
        displacementAtPeak = testDisplacement();
      }
      if (def.test.kind == TestKind::Cutting) {
        impulse += 0.5 * (f + lastCutForce) * dt;
        lastCutForce = f;
        if (std::isnan(impactSpeed) && testBinding && world.wallWrench(testBinding->wall).contactCount > 0)
          impactSpeed = mach.linearVelocity(testBody).norm() > 0.0
                            ? std::abs(mach.hingeAngularVelocity(testBody)) *
                                  def.parts[static_cast<size_t>(def.partIndex(def.test.part))].strikerRadius
                            : 0.0;
      }
      if (def.test.kind == TestKind::Bending || def.test.kind == TestKind::Compression) {
        const dem::EnergyTerms e = world.energy();
        const double strain = e.contactNormalElastic + e.contactTangentialElastic + e.bondElastic;
        // Only while the tool loads the specimen and some strain is stored (kStrainFloor): before
        // that the ratio of the settling particles' motion to a vanishing strain says nothing.
        const bool loading = testBinding && world.wallWrench(testBinding->wall).contactCount > 0;
        if (loading && strain > kStrainFloor) {
          maxKineticToStrain = std::max(maxKineticToStrain, (e.kineticTranslational + e.kineticRotational) / strain);
          kineticTimeIntegral += (e.kineticTranslational + e.kineticRotational) * dt;
          strainTimeIntegral += strain * dt;
        }
      }
      // Large overlaps alone may be allowed (solver.large_overlap: warn): counted, warned once.
      if (stepStatus == dem::kStepLargeOverlap && def.solver.continueOnLargeOverlap) {
        if (largeOverlapSteps == 0)
          log << (options.progressOnTerminal ? "\n" : "") << "warning: " << sim->statusMessage()
              << " (solver.large_overlap: warn: the run goes on; the summary counts such steps)\n";
        ++largeOverlapSteps;
        stepStatus = dem::kStepOk;
      }
      timers.measurements += std::chrono::duration<double>(std::chrono::steady_clock::now() - measureStart).count();
      if (stepStatus == dem::kStepOk) nonFinite = findNonFiniteBodyOrWall(mach, world);
      if (!nonFinite.empty()) {
        failNonFinite(t);
        writeOutput(true);
        break;
      }
      if (stepStatus != dem::kStepOk) {
        status = "failed: " + sim->statusMessage();
        report.exitCode = kExitNumerical;
        report.message = "numerical trouble at t = " + std::to_string(t) + " s: " + sim->statusMessage() +
                         "; output up to here kept";
        writeOutput(true);
        break;
      }
      const bool frameDue = t >= nextFrame - 0.5 * dt;
      if (t >= nextSeries - 0.5 * dt || frameDue) {
        nonFinite = findNonFiniteBond(world);
        writeOutput(frameDue || !nonFinite.empty());
        recordCurve();
        if (!nonFinite.empty()) {
          failNonFinite(t);
          break;
        }
        while (nextSeries <= t + 0.5 * dt) nextSeries += seriesInterval;
        while (frameDue && nextFrame <= t + 0.5 * dt) nextFrame += outputInterval;
      }
      if (stopBody >= 0 && mach.drivePosition(stopBody).norm() >= def.solver.stopDisplacement) {
        status = "completed (stop displacement reached)";
        break;
      }
      // Progress.
      const auto now = std::chrono::steady_clock::now();
      const double sinceProgress = std::chrono::duration<double>(now - lastProgress).count();
      if (!options.quiet && sinceProgress > (options.progressOnTerminal ? 0.5 : 10.0)) {
        lastProgress = now;
        const double wall = std::chrono::duration<double>(now - wallStart).count();
        const double rate = static_cast<double>(steps) / wall;
        const double left = (expectedEnd - t) / dt / rate;
        std::ostringstream line;
        line << "t = " << std::fixed << std::setprecision(4) << t << " / " << expectedEnd << " s | "
             << std::setprecision(0) << rate << " steps/s | left " << formatDuration(left) << " | bonds broken "
             << world.brokenBondCount();
        if (options.progressOnTerminal) log << "\r" << line.str() << "   " << std::flush;
        else log << line.str() << "\n";
      }
    }
    if (options.progressOnTerminal && !options.quiet) log << "\n";
    if (!domainWatch.closingLine().empty()) log << domainWatch.closingLine() << "\n";
    // Final state, if not just written.
    if (frameTimes.empty() || frameTimes.back() < sim->time()) {
      writeOutput(true);
      recordCurve();
      if (!nonFinite.empty() && report.exitCode == kExitOk) failNonFinite(sim->time());
    }
    writer->setStatus(status);
  } catch (const OutputError& e) {
    // The file could not be written: say so in it if it still takes that, and in the summary.
    status = std::string("failed: ") + e.what();
    report.exitCode = kExitOutput;
    report.message = e.what();
    setStatusIfPossible();
  } catch (const std::exception& e) {
    status = std::string("failed: internal error: ") + e.what();
    report.exitCode = kExitInternal;
    report.message = std::string("internal error: ") + e.what();
    setStatusIfPossible();
  }
  report.steps = world.stepCount();
  report.simulatedTime = sim->time();
  const double wallTime = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();

  // 5. Summary, curve, XDMF.
  const coupling::EnergyLedger ledger = sim->energyLedger();
  std::vector<SummaryValue> s;
  auto num = [&s](const std::string& k, double v) { s.push_back({k, std::isfinite(v) ? std::optional<double>(v) : std::nullopt, std::nullopt}); };
  s.push_back({"scenario", std::nullopt, def.name});
  s.push_back({"status", std::nullopt, status});
  num("steps", static_cast<double>(report.steps));
  num("simulated_time_s", report.simulatedTime);
  num("wall_time_s", wallTime);
  num("time_step_s", dt);
  num("particle_count", world.particleCount());
  num("bond_count", world.bondCount());
  num("bonds_broken", world.brokenBondCount());
  num("energy_residual_relative", ledger.relativeResidual);
  num("loading_speedup", prep.speedup);
  num("threads", world.threadCount());
  num("large_overlap_steps", static_cast<double>(largeOverlapSteps));
  num("particles_removed", domainWatch.removedCount());
  switch (def.test.kind) {
    case TestKind::Bending:
      num("peak_force_N", peakForce);
      num("displacement_at_peak_m", displacementAtPeak);
      num("real_loading_speed_m_s", def.test.realSpeed);
      num("max_kinetic_to_strain_ratio", maxKineticToStrain);
      num("mean_kinetic_to_strain_ratio", strainTimeIntegral > 0.0 ? kineticTimeIntegral / strainTimeIntegral : kNaN);
      break;
    case TestKind::Compression:
      num("force_at_30pct_N", valueAt(curve, 30.0));
      num("force_at_75pct_N", valueAt(curve, 75.0));
      num("real_loading_speed_m_s", def.test.realSpeed);
      num("max_kinetic_to_strain_ratio", maxKineticToStrain);
      num("mean_kinetic_to_strain_ratio", strainTimeIntegral > 0.0 ? kineticTimeIntegral / strainTimeIntegral : kNaN);
      break;
    case TestKind::Cutting: {
      const PartSpec& blade = def.parts[static_cast<size_t>(def.partIndex(def.test.part))];
      const double speed = blade.impactSpeed ? *blade.impactSpeed : impactSpeed;
      num("cutting_work_trapezoid_J", impulse * speed);
      num("flywheel_energy_loss_J", bodyEnergy0 - (mach.kineticEnergy(testBody) + mach.potentialEnergy(testBody)));
      num("blade_work_J", testBinding ? world.wallWork(testBinding->wall) : kNaN);
      num("peak_cutting_force_N", peakForce);
      num("impact_speed_m_s", std::isnan(impactSpeed) ? speed : impactSpeed);
      break;
    }
    case TestKind::None: break;
  }
  const RunProfile profile = collectProfile(world.profile(), sim->profile(), writer->profile(), timers, wallTime, report.steps);
  s.push_back(profileSummary(profile));
  if (options.printProfile) log << formatProfile(profile);
  // The CSV and the XDMF file first, the summary last: a summary never says completed beside
  // a file that could not be written.
  try {
    writeCurveCsv((fs::path(report.outputDir) / (def.name + "_curve.csv")).string(), curveHeader, curve);
    XdmfLayout x;
    x.h5FileName = h5Name;
    x.frameTimes = frameTimes;
    x.sphereCount = world.sphereCount();
    x.hasParticles = def.output.particles;
    for (int b = 0; b < mach.bodyCount(); ++b)
      x.bodies.push_back({mach.bodyName(b), {static_cast<int>(mach.mesh(b).vertices.size()), static_cast<int>(mach.mesh(b).triangles.size())}});
    writeXdmf((fs::path(report.outputDir) / (def.name + ".xdmf")).string(), x);
  } catch (const OutputError& e) {
    // The first failure stays the status; a completed or interrupted run becomes failed.
    if (status.rfind("failed", 0) != 0) {
      status = std::string("failed: ") + e.what();
      report.exitCode = kExitOutput;
    }
    s[1].text = status;  // "status", the second entry
    report.message = report.message.empty() ? e.what() : report.message + "; " + e.what();
    setStatusIfPossible();
  }
  try {
    writeSummaryJson((fs::path(report.outputDir) / "summary.json").string(), s);
  } catch (const OutputError& e) {
    report.exitCode = kExitOutput;
    report.message = report.message.empty() ? e.what() : report.message + "; " + e.what();
    if (status.rfind("failed", 0) != 0) {
      status = std::string("failed: ") + e.what();
      setStatusIfPossible();
    }
  }
  report.status = status;
  if (report.message.empty()) report.message = status;
  return report;
}

}  // namespace app
