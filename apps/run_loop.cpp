// The run's step loop (apps/run_stages.h): one machine step after another until the duration,
// solver.stop, --steps, a stop request or numerical trouble; the measurements after each step;
// the watch of every number (apps/state_watch.h); rows and frames as they fall due
// (apps/output_schedule.h); the progress line (apps/progress.h).
#include <algorithm>
#include <chrono>
#include <optional>

#include "apps/output_schedule.h"
#include "apps/progress.h"
#include "apps/run_stages.h"
#include "apps/state_watch.h"
#include "dem/dem.h"
#include "machine/machine.h"

namespace app {
namespace {

bool stopRequested(const RunState& run) { return run.options.stopRequested && run.options.stopRequested->load(); }

// Broken by load (bonds that went with a particle out of the domain are not counted here).
int64_t bondsBroken(const dem::World& world) { return world.brokenBondCount(); }

// Where the run is expected to end, for the progress line (unit: s): the duration, when the
// stop part will have moved its displacement at its start speed, or the step limit.
double expectedEnd(const RunState& run) {
  double end = run.duration;
  const int stopBody = run.measured.stopBody;
  const machine::Machine& mach = run.machine();
  if (stopBody >= 0 && mach.linearVelocity(stopBody).norm() > 0.0)
    end = std::min(end, run.def.solver.stopDisplacement / mach.linearVelocity(stopBody).norm());
  if (run.options.maxSteps)
    end = std::min(end, run.sim->time() + static_cast<double>(*run.options.maxSteps) * run.dt);
  return end;
}

// Whether a checkpoint is due now: where the run stops with steps left, or when its interval
// of wall-clock time has passed since the end of the last one (or the loop's start).
bool checkpointDue(const RunState& run, bool stopping, std::chrono::steady_clock::time_point wallStart) {
  const CheckpointPlan& plan = run.checkpoints;
  if (!plan.enabled) return false;
  if (stopping) return true;
  if (plan.interval <= 0.0) return false;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  return wall - plan.lastWall >= plan.interval;
}

// The steps themselves; returns when the status says why they ended. Throws OutputError.
void stepUntilTheEnd(RunState& run, ProgressReporter* progress, std::chrono::steady_clock::time_point wallStart) {
  coupling::Simulation& sim = *run.sim;
  const dem::World& world = run.world();
  const machine::Machine& mach = run.machine();
  const ScenarioDef& def = run.def;
  const double dt = run.dt;
  const double outputInterval = def.output.interval;
  const double seriesInterval =
      std::min(def.output.seriesInterval > 0 ? def.output.seriesInterval : outputInterval / 10.0, outputInterval);
  // A resumed run has its output times, and its state at t = 0 written, from its checkpoint.
  double& nextFrame = run.nextFrame;
  double& nextSeries = run.nextSeries;
  if (!run.resumed) {
    nextFrame = outputInterval;
    nextSeries = seriesInterval;
    // The state at t = 0, watched as every later one.
    run.nonFinite = findNonFiniteBodyOrWall(mach, world);
    writeOutput(run, true);
    recordCurve(run);
    if (run.nonFinite.empty()) run.nonFinite = findNonFiniteBond(world);
    if (!run.nonFinite.empty()) {
      endNonFinite(run, sim.time());
      return;
    }
  }
  int64_t steps = 0;
  while (sim.time() < run.duration - 0.5 * dt) {
    // Checkpoints between two steps, after the last one's rows and frames (apps/run_checkpoint.h):
    // on the way, and where the run stops with something left to do (resume goes on from it).
    // The stop request read once: a signal between two reads must not end the run unsaved.
    const bool stopAsked = stopRequested(run);
    const bool atStepLimit = run.options.maxSteps && steps >= *run.options.maxSteps;
    if (checkpointDue(run, stopAsked || atStepLimit, wallStart)) {
      writeCheckpoint(run);
      // The interval runs from the end of the last one: a checkpoint slower than its interval
      // (a busy disk's fsync) still leaves the steps their time.
      run.checkpoints.lastWall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    }
    if (stopAsked) {
      endInterrupted(run);
      return;
    }
    if (atStepLimit) {
      endCompleted(run, "step limit");
      return;
    }
    uint32_t stepStatus = sim.advance();
    ++steps;
    if (run.options.afterStep) run.options.afterStep(sim);
    const double t = sim.time();
    if (run.domainWatch && run.domainWatch->update(run.log, progress && progress->lineOpen())) {
      endTooManyRemoved(run, run.domainWatch->stopMessage());  // too many particles left the domain
      writeOutput(run, true);
      return;
    }
    {
      const ScopedTimer timer(run.timers.measurements);
      measureStep(run);
      // Large overlaps alone may be allowed (solver.large_overlap: warn): counted, warned once.
      if (stepStatus == dem::kStepLargeOverlap && def.solver.continueOnLargeOverlap) {
        if (run.measured.largeOverlapSteps == 0)
          run.log << (progress && progress->lineOpen() ? "\n" : "") << "warning: " << sim.statusMessage()
                  << " (solver.large_overlap: warn: the run goes on; the summary counts such steps)\n";
        ++run.measured.largeOverlapSteps;
        stepStatus = dem::kStepOk;
      }
    }
    if (stepStatus == dem::kStepOk) run.nonFinite = findNonFiniteBodyOrWall(mach, world);
    if (!run.nonFinite.empty()) {
      endNonFinite(run, t);
      writeOutput(run, true);
      return;
    }
    if (stepStatus != dem::kStepOk) {
      endNumerical(run, t, sim.statusMessage());
      writeOutput(run, true);
      return;
    }
    const bool frameDue = t >= nextFrame - 0.5 * dt;
    if (t >= nextSeries - 0.5 * dt || frameDue) {
      run.nonFinite = findNonFiniteBond(world);
      writeOutput(run, frameDue || !run.nonFinite.empty());
      recordCurve(run);
      if (!run.nonFinite.empty()) {
        endNonFinite(run, t);
        return;
      }
      nextSeries = nextOutputTime(nextSeries, seriesInterval, t, dt);
      if (frameDue) nextFrame = nextOutputTime(nextFrame, outputInterval, t, dt);
    }
    if (run.measured.stopBody >= 0 && mach.drivePosition(run.measured.stopBody).norm() >= def.solver.stopDisplacement) {
      endCompleted(run, "stop displacement reached");
      return;
    }
    if (run.measured.cutPhases.fullPassReached()) {  // test.end: full_pass (apps/cut_phases.h)
      endCompleted(run, "full pass of the blade");
      return;
    }
    if (progress) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
      progress->step(wall, t, steps, bondsBroken(world));
    }
  }
  endCompleted(run, "");
}

}  // namespace

void runStepLoop(RunState& run) {
  coupling::Simulation& sim = *run.sim;
  const dem::World& world = run.world();
  std::optional<ProgressReporter> progress;
  if (!run.options.quiet) progress.emplace(run.log, run.options.progressOnTerminal, expectedEnd(run));
  const auto wallStart = std::chrono::steady_clock::now();
  run.loopStartStep = world.stepCount();
  if (progress) progress->start(sim.time(), bondsBroken(world));
  try {
    stepUntilTheEnd(run, progress ? &*progress : nullptr, wallStart);
    if (run.domainWatch && !run.domainWatch->closingLine().empty())
      run.log << (progress && progress->lineOpen() ? "\n" : "") << run.domainWatch->closingLine() << "\n";
    // The final state, if not just written.
    if (run.frameTimes.empty() || run.frameTimes.back() < sim.time()) {
      writeOutput(run, true);
      recordCurve(run);
      if (!run.nonFinite.empty() && run.report.exitCode == kExitOk) endNonFinite(run, sim.time());
    }
    run.writer->setStatus(run.status);
  } catch (const OutputError& e) {
    // The file could not be written: say so in it if it still takes that, and in the summary.
    endOutputError(run, e.what());
  } catch (const std::exception& e) {
    endInternalError(run, e.what());
  }
  run.loopSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  if (progress)
    progress->finish(run.loopSeconds, sim.time(), world.stepCount(), bondsBroken(world),
                     run.report.exitCode == kExitOk && !failed(run), run.status);
}

}  // namespace app
