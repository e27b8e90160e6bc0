// The runner: a ScenarioDef run as a sequence of named stages (apps/run_stages.h; each stage in
// the file named after it), from the set-up to the last file of the output folder.
#include "apps/runner.h"

#include <algorithm>
#include <iostream>
#include <thread>

#include "apps/resume.h"
#include "apps/run_stages.h"
#include "apps/stop_signal.h"
#include "dem/dem.h"

namespace app {
namespace {

bool stopRequested(const RunOptions& options) { return options.stopRequested && options.stopRequested->load(); }

// A stop asked for during the set-up: nothing was written, nothing is kept.
RunReport interruptedInSetUp() {
  RunReport report;
  report.exitCode = kExitInterrupted;
  report.message = "interrupted during set-up; nothing was written";
  return report;
}

}  // namespace

RunReport runScenario(const ScenarioDef& def, const RunOptions& options) {
  RunState run(def, options, options.log ? *options.log : std::cerr);
  // 1. Prepare and build; invalid input throws before any output exists.
  run.prep = prepare(def, &options);
  if (stopRequested(options)) return interruptedInSetUp();
  run.sim = build(def, run.prep);
  // The set-up check refuses a rig that cannot work before anything is written (a stop
  // request during it still ends the program at once).
  const SetupFindings setup = checkBuiltSetup(def, run.prep, *run.sim, &options);
  if (!setup.errors.empty()) throw ScenarioError(setup.errors);
  for (const std::string& n : setup.notes) run.log << n << "\n";
  for (const std::string& warning : setup.warnings) run.log << "warning: " << warning << "\n";
  if (stopRequested(options)) return interruptedInSetUp();
  run.duration = options.duration.value_or(def.solver.duration);
  run.dt = run.sim->machineTimeStep();
  for (const std::string& n : run.prep.notes) run.log << n << "\n";
  for (const std::string& warning : run.world().warnings()) run.log << "warning: " << warning << "\n";
  // Threads of the DEM step: results are bit-identical for any count (docs/dem.md, "Threads").
  const int threads = options.threads > 0 ? options.threads
                                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  run.sim->worldUnchecked().setThreadCount(threads);
  run.log << "threads: " << run.world().threadCount() << "\n";
  run.domainWatch.emplace(def, run.world(), run.prep.sim.world.domain);  // particles that leave the domain

  // 2. The output folder and the result file. From here on a stop request is the run's to
  // honour (status interrupted), no longer the signal handler's (apps/stop_signal.h).
  setStopEndsProgram(false);
  if (stopRequested(options)) return interruptedInSetUp();
  planCheckpoints(run, setup.wallTimeEstimate);  // apps/run_checkpoint.h
  if (!options.resumeFrom.empty()) {
    // agridem resume: the folder, the checkpoint's state, the result file cut to it (apps/resume.h).
    if (!resumeOutput(run)) return run.report;
  } else {
    if (!openOutput(run)) return run.report;
    // 3. The measurements.
    startMeasuring(run);
  }

  // 4. The step loop, 5. the summary, the curve and the XDMF file; the checkpoint of a run
  // with nothing left to do goes.
  runStepLoop(run);
  finishRun(run);
  settleCheckpoint(run);
  return run.report;
}

}  // namespace app
