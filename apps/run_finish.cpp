// The end of a run (apps/run_stages.h): the status rules, in one place, and the final files:
// summary.json, the curve CSV and the XDMF file (docs/output.md, "The status").
#include <filesystem>
#include <sstream>

#include "apps/run_stages.h"
#include "apps/set_option.h"
#include "apps/run_values.h"
#include "dem/dem.h"
#include "machine/machine.h"

namespace app {
namespace {

namespace fs = std::filesystem;

void appendMessage(RunReport& report, const std::string& what) {
  report.message = report.message.empty() ? what : report.message + "; " + what;
}

// "at t = 0.0012 s (step 480)": when something happened (the step count is the world's).
std::string when(const RunState& run, double t) {
  std::ostringstream s;
  s << "at t = " << t << " s (step " << run.world().stepCount() << ")";
  return s.str();
}

}  // namespace

// ---- the status rules (docs/output.md, "The status") ----

void endCompleted(RunState& run, const std::string& why) {
  run.status = why.empty() ? "completed" : "completed (" + why + ")";
}

void endInterrupted(RunState& run) {
  run.status = "interrupted";
  run.report.exitCode = kExitInterrupted;
  run.report.message = "interrupted at t = " + std::to_string(run.sim->time()) + " s; output so far kept";
}

void endNumerical(RunState& run, double t, const std::string& what) {
  run.status = "failed: " + what;
  run.report.exitCode = kExitNumerical;
  run.report.message = "numerical trouble at t = " + std::to_string(t) + " s: " + what + "; output up to here kept";
}

void endNonFinite(RunState& run, double t) {
  const std::string at = when(run, t);
  run.status = "failed: non-finite state " + at + ": " + run.nonFinite;
  run.report.exitCode = kExitNumerical;
  run.report.message = "numerical trouble " + at + ": non-finite state of " + run.nonFinite + "; output up to here kept";
}

void endTooManyRemoved(RunState& run, const std::string& why) {
  run.status = "failed: " + why;
  run.report.exitCode = kExitNumerical;
  run.report.message = why + "; output up to here kept";
}

// An output error while the run writes its rows and frames: the result file is incomplete,
// which is what the caller must know first (it replaces an earlier status).
void endOutputError(RunState& run, const std::string& what) {
  run.status = "failed: " + what;
  run.report.exitCode = kExitOutput;
  run.report.message = what;
  setStatusIfPossible(run);
}

void endInternalError(RunState& run, const std::string& what) {
  run.status = "failed: internal error: " + what;
  run.report.exitCode = kExitInternal;
  run.report.message = "internal error: " + what;
  setStatusIfPossible(run);
}

bool failed(const RunState& run) { return run.status.rfind("failed", 0) == 0; }

void setStatusIfPossible(RunState& run) {
  if (!run.writer) return;
  try {
    run.writer->setStatus(run.status);
  } catch (const OutputError&) {
  }
}

// ---- the final files ----

void finishRun(RunState& run) {
  const ScenarioDef& def = run.def;
  const dem::World& world = run.world();
  const machine::Machine& mach = run.machine();
  RunReport& report = run.report;
  report.steps = world.stepCount();
  report.simulatedTime = run.sim->time();

  const coupling::EnergyLedger ledger = run.sim->energyLedger();
  std::vector<SummaryValue> s;
  auto num = [&s](const std::string& k, double v) {
    s.push_back({k, std::isfinite(v) ? std::optional<double>(v) : std::nullopt, std::nullopt});
  };
  s.push_back({"scenario", std::nullopt, def.name});
  s.push_back({"status", std::nullopt, run.status});
  num("steps", static_cast<double>(report.steps));
  num("simulated_time_s", report.simulatedTime);
  num("wall_time_s", run.loopSeconds);
  num("time_step_s", run.dt);
  num("particle_count", world.particleCount());
  num("bond_count", world.bondCount());
  num("bonds_broken", world.brokenBondCount());
  num("energy_residual_relative", ledger.relativeResidual);
  num("loading_speedup", run.prep.speedup);
  num("threads", world.threadCount());
  num("large_overlap_steps", static_cast<double>(run.measured.largeOverlapSteps));
  num("particles_removed", run.domainWatch ? run.domainWatch->removedCount() : 0);
  s.push_back({"wall_damping_mass", std::nullopt, def.solver.wallDampingBodyMass ? "body" : "infinite"});
  addTestFigures(run, s);
  const RunProfile profile =
      collectProfile(world.profile(), run.sim->profile(), run.writer->profile(), run.timers, run.loopSeconds,
                     report.steps - run.loopStartStep);  // this loop's steps: a resume's own
  s.push_back(profileSummary(profile));
  if (!def.overrides.empty()) s.push_back(overridesSummary(def.overrides));  // agridem --set
  if (run.options.printProfile) run.log << formatProfile(profile);
  if (const std::string phases = cutPhasesSummaryLine(run); !phases.empty()) run.log << phases << "\n";

  // The CSV and the XDMF file first, the summary last: a summary never says completed beside
  // a file that could not be written.
  try {
    writeCurveCsv((fs::path(report.outputDir) / (def.name + "_curve.csv")).string(), run.measured.curveHeader,
                  run.measured.curve);
    XdmfLayout x;
    x.h5FileName = run.h5Name;
    x.frameTimes = run.frameTimes;
    x.sphereCount = world.sphereCount();
    x.hasParticles = def.output.particles;
    for (int b = 0; b < mach.bodyCount(); ++b)
      x.bodies.push_back({mach.bodyName(b), {static_cast<int>(mach.mesh(b).vertices.size()),
                                             static_cast<int>(mach.mesh(b).triangles.size())}});
    writeXdmf((fs::path(report.outputDir) / (def.name + ".xdmf")).string(), x);
  } catch (const OutputError& e) {
    // The first failure stays the status; a completed or interrupted run becomes failed.
    if (!failed(run)) {
      run.status = std::string("failed: ") + e.what();
      report.exitCode = kExitOutput;
    }
    s[1].text = run.status;  // "status", the second entry
    appendMessage(report, e.what());
    setStatusIfPossible(run);
  }
  try {
    writeSummaryJson((fs::path(report.outputDir) / "summary.json").string(), s);
  } catch (const OutputError& e) {
    // Without a summary the output is incomplete whatever came before: exit code 5.
    report.exitCode = kExitOutput;
    appendMessage(report, e.what());
    if (!failed(run)) {
      run.status = std::string("failed: ") + e.what();
      setStatusIfPossible(run);
    }
  }
  report.status = run.status;
  if (report.message.empty()) report.message = run.status;
}

}  // namespace app
