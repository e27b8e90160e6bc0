// The run's output stage (apps/run_stages.h): the output folder, the fixed layout of the
// result file, the writer, and the rows and frames gathered from the state (docs/output.md).
#include <algorithm>
#include <filesystem>

#include "apps/run_stages.h"
#include "apps/run_values.h"
#include "apps/state_watch.h"
#include "dem/dem.h"
#include "machine/machine.h"

namespace app {
namespace {

namespace fs = std::filesystem;

// What is fixed for the whole run: the scenario's files, the bodies' meshes, the particles,
// their spheres and the bonds.
ResultLayout resultLayout(const RunState& run) {
  const dem::World& world = run.world();
  const machine::Machine& mach = run.machine();
  ResultLayout layout;
  layout.scenarioName = run.def.name;
  layout.sources = run.def.sources;
  for (int b = 0; b < mach.bodyCount(); ++b) {
    BodyLayout bl;
    bl.name = mach.bodyName(b);
    bl.motion = motionName(mach.motionType(b));
    bl.vertices = mach.mesh(b).vertices;
    bl.triangles = mach.mesh(b).triangles;
    layout.bodies.push_back(bl);
  }
  layout.energyTerms = kEnergyTerms;
  for (const dem::TemplateDef& t : run.prep.sim.world.templates) layout.templateNames.push_back(t.name);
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
  for (const dem::BondTypeDef& b : run.prep.sim.world.bondTypes) layout.bondTypeNames.push_back(b.name);
  return layout;
}

// One time-series row of the state now; the ledger is watched here (its terms are computed
// only for the rows).
void makeRow(RunState& run, SeriesRow& row) {
  const dem::World& world = run.world();
  const machine::Machine& mach = run.machine();
  const coupling::Simulation& sim = *run.sim;
  row.time = sim.time();
  row.steps = world.stepCount();
  row.bondsBroken = world.brokenBondCount();
  for (int b = 0; b < mach.bodyCount(); ++b) {
    const machine::Pose pose = mach.partPose(b);
    row.position.push_back(pose.position);
    row.orientation.push_back(pose.orientation);
    row.velocity.push_back(mach.linearVelocity(b));
    row.angularVelocity.push_back(mach.angularVelocity(b));
    const coupling::BodyWrench wr = sim.measuredWrench(b);
    row.force.push_back(wr.force);
    row.torque.push_back(wr.torque);
    row.driveDisplacement.push_back(mach.drivePosition(b));
  }
  double ledgerSeconds = 0.0;
  {
    const ScopedTimer timer(ledgerSeconds);
    const coupling::EnergyLedger ledger = sim.energyLedger();
    row.energy = ledgerValues(ledger);
    row.energyResidual = ledger.residual;
    if (run.nonFinite.empty()) run.nonFinite = findNonFiniteLedger(kEnergyTerms, row.energy, row.energyResidual);
  }
  run.timers.ledger += ledgerSeconds;
  run.timers.seriesRows -= ledgerSeconds;  // makeRow runs inside the series-row timer
}

// One frame: particles, spheres, bonds (as the scenario's output asks) and the bodies' meshes.
void makeFrame(const RunState& run, FrameData& f) {
  const dem::World& world = run.world();
  const machine::Machine& mach = run.machine();
  f.time = run.sim->time();
  if (run.def.output.particles) {
    f.particlePosition.assign(world.positions().begin(), world.positions().end());
    f.particleOrientation.assign(world.orientations().begin(), world.orientations().end());
    f.particleVelocity.assign(world.velocities().begin(), world.velocities().end());
    f.particleAngularVelocity.assign(world.angularVelocities().begin(), world.angularVelocities().end());
    f.spherePosition.assign(world.spherePositions().begin(), world.spherePositions().end());
  }
  if (run.def.output.bonds) {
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
}

// With two threads or more (--threads), the result file is written on a thread of its own,
// beside the step loop's: the DEM stages of a small specimen stay on one thread (docs/dem.md,
// "Threads"), and the second core takes the HDF5 writes. With --threads 1 the run keeps to one.
void writeOnItsThreadWhenThereAreTwo(RunState& run) {
  if (run.world().threadCount() >= 2) run.writer->writeInBackground();
}

}  // namespace

bool openOutput(RunState& run) {
  RunReport& report = run.report;
  try {
    run.folder = openOutputFolder(run.options.outputDir, run.def.name, run.options.overwrite);
  } catch (const OutputError& e) {
    report.exitCode = kExitOutput;
    report.message = e.what();
    return false;
  }
  report.outputDir = run.folder.dir;
  run.log << "output: " << run.folder.dir << "\n";
  if (!run.folder.lock->note().empty()) run.log << "note: " << run.folder.lock->note() << "\n";
  run.h5Name = run.def.name + ".h5";
  report.resultFile = (fs::path(report.outputDir) / run.h5Name).string();

  const ResultLayout layout = resultLayout(run);
  try {
    // An earlier result (--overwrite) goes once the new file is whole, just before it
    // takes its name: the folder never holds the two mixed.
    run.writer = std::make_unique<ResultWriter>(report.resultFile, layout, run.def.output.particles,
                                                run.def.output.bonds, run.options.flushInterval,
                                                [&run] { run.folder.removeOldResult(run.h5Name + ".tmp"); });
  } catch (const OutputError& e) {
    report.exitCode = kExitOutput;
    report.message = e.what();
    report.resultFile.clear();
    return false;
  }
  writeOnItsThreadWhenThereAreTwo(run);
  return true;
}

void reopenOutput(RunState& run, int64_t seriesRows, int64_t frames) {
  run.h5Name = run.def.name + ".h5";
  run.report.outputDir = run.folder.dir;
  run.report.resultFile = (fs::path(run.folder.dir) / run.h5Name).string();
  run.writer = std::make_unique<ResultWriter>(run.report.resultFile, resultLayout(run), ResultAppendPoint{seriesRows, frames},
                                              run.def.output.particles, run.def.output.bonds, run.options.flushInterval);
  writeOnItsThreadWhenThereAreTwo(run);
}

void writeOutput(RunState& run, bool frame) {
  SeriesRow row;
  {
    const ScopedTimer timer(run.timers.seriesRows);
    makeRow(run, row);
  }
  run.writer->appendSeries(row);
  if (frame) {
    FrameData f;
    {
      const ScopedTimer timer(run.timers.frames);
      makeFrame(run, f);
    }
    run.frameTimes.push_back(f.time);
    run.writer->appendFrame(std::move(f));
  }
}

}  // namespace app
