// The stages of a run (apps/runner.cpp runs them in this order; docs/architecture.md, "The run"):
//   prepare, build   apps/run_prepare.cpp  ScenarioDef -> SimulationDef -> Simulation
//   openOutput       apps/run_output.cpp   the output folder, the result file's layout, the writer
//   startMeasuring   apps/run_measure.cpp  the test's measurements (curve, peaks, cutting work)
//   runStepLoop      apps/run_loop.cpp     the steps, the watch of every number, stop requests, progress
//   finishRun        apps/run_finish.cpp   the summary, the curve, the XDMF file
// and the status rules (completed, interrupted, failed; the exit code that goes with each) in
// apps/run_finish.cpp only. Internal to the runner: not a header of the library's users.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "apps/cut_phases.h"
#include "apps/domain.h"
#include "apps/output_files.h"
#include "apps/output_folder.h"
#include "apps/output_h5.h"
#include "apps/run_checkpoint.h"
#include "apps/run_profile.h"
#include "apps/runner.h"
#include "apps/scenario.h"
#include "coupling/simulation.h"

namespace app {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- prepare (apps/run_prepare.cpp) ----

/// Everything built from a scenario, before the Simulation exists.
struct Prepared {
  coupling::SimulationDef sim;
  std::vector<std::string> notes;        ///< printed by check and run
  double speedup = 1.0;
  double specimenExtentAlongTest = 0.0;  ///< (unit: m) diameter for compression
};

/// The scenario as the modules' definitions (materials, particles, bonds, parts, the time
/// step). `options` may be null (check). Throws ScenarioError with every problem found.
Prepared prepare(const ScenarioDef& def, const RunOptions* options);

/// Builds the Simulation; the modules' own definition errors become ScenarioError.
std::unique_ptr<coupling::Simulation> build(const ScenarioDef& def, const Prepared& p);

/// The set-up check (apps/setup_check.h) of a built scenario; `options` (may be null) gives
/// the run's duration override.
SetupFindings checkBuiltSetup(const ScenarioDef& def, const Prepared& p, const coupling::Simulation& sim,
                              const RunOptions* options);

// ---- the run's state, shared by the stages ----

/// The test's measurements, taken every step (apps/run_measure.cpp).
struct Measurements {
  int testBody = -1;                                 ///< body index of test.part, -1: none
  int stopBody = -1;                                 ///< body index of solver.stop's part, -1: none
  const coupling::WallBinding* testBinding = nullptr;
  std::vector<std::vector<double>> curve;            ///< the main curve, one row per series row
  std::vector<std::string> curveHeader;
  double peakForce = 0.0;                            ///< (unit: N)
  double displacementAtPeak = 0.0;                   ///< (unit: m)
  double maxKineticToStrain = 0.0;
  /// Time integrals of particle kinetic and strain energy while the tool loads (unit: J s):
  /// their ratio is the mean kinetic-to-strain ratio, which a few fracture bursts do not dominate.
  double kineticTimeIntegral = 0.0, strainTimeIntegral = 0.0;
  double impulse = 0.0;                              ///< of the cutting force (unit: N s)
  double lastCutForce = 0.0;                         ///< (unit: N)
  double impactSpeed = kNaN;                         ///< (unit: m/s), NaN until the first touch
  double bodyEnergy0 = 0.0;                          ///< test part's kinetic + potential at the start (unit: J)
  int64_t largeOverlapSteps = 0;                     ///< steps that went on past a large overlap
  CutPhaseBook cutPhases;                            ///< the cut's work by phase (apps/cut_phases.h)
};

/// One run from its set-up to its last file.
struct RunState {
  RunState(const ScenarioDef& d, const RunOptions& o, std::ostream& l) : def(d), options(o), log(l) {}
  const ScenarioDef& def;
  const RunOptions& options;
  std::ostream& log;

  Prepared prep;
  std::unique_ptr<coupling::Simulation> sim;
  double duration = 0.0;   ///< simulated time to run (unit: s)
  double dt = 0.0;         ///< machine step (unit: s)

  // Output.
  OutputFolder folder;
  std::string h5Name;
  std::unique_ptr<ResultWriter> writer;
  std::vector<double> frameTimes;   ///< (unit: s) of the frames written
  /// When the next time-series row and frame fall due (unit: s; apps/output_schedule.h).
  double nextSeries = 0.0, nextFrame = 0.0;
  /// Checkpoints (apps/run_checkpoint.h); `resumed`: the run goes on from one (agridem resume).
  CheckpointPlan checkpoints;
  bool resumed = false;

  Measurements measured;
  LoopTimers timers;
  double loopSeconds = 0.0;         ///< wall-clock time of the step loop (unit: s)
  int64_t loopStartStep = 0;        ///< the DEM's step count where the loop began (a resume's: its checkpoint's)

  // The outcome: the status (summary.json, the result file) and the report. Set only through
  // the status rules below.
  std::string status = "completed";
  RunReport report;
  /// The first non-finite body, wall, bond or ledger state seen (apps/state_watch.h).
  std::string nonFinite;
  /// The particles that leave the domain (apps/domain.h); set once the Simulation is built.
  std::optional<DomainWatch> domainWatch;

  const dem::World& world() const { return sim->world(); }
  const machine::Machine& machine() const { return sim->machine(); }
};

// ---- output (apps/run_output.cpp) ----

/// Opens the output folder and the result file with its fixed layout. On an output error the
/// report says why (kExitOutput) and it returns false: nothing of the run is kept.
bool openOutput(RunState& run);

/// agridem resume: opens the result file of run.folder for appending, cut to `seriesRows` rows
/// and `frames` frames (the checkpoint's). Throws OutputError.
void reopenOutput(RunState& run, int64_t seriesRows, int64_t frames);

/// Appends a time-series row of the state now (and a frame when `frame`). Throws OutputError.
void writeOutput(RunState& run, bool frame);

// ---- measurements (apps/run_measure.cpp) ----

/// The test part, the stop part, the curve's columns and the energy at the start.
void startMeasuring(RunState& run);
/// The force of the test: -(the particles' force on test.part) . test.direction (unit: N).
double testForce(const RunState& run);
/// The test part's travel along test.direction (unit: m).
double testDisplacement(const RunState& run);
/// The per-step measurements after a step (peak force, impulse, impact speed, energy ratios).
void measureStep(RunState& run);
/// One row of the main curve from the state now.
void recordCurve(RunState& run);
/// summary.json's figures of the test kind (summaryKeys), appended to `s`.
void addTestFigures(const RunState& run, std::vector<SummaryValue>& s);
/// The line of the cut's work by phase the run prints at its end; empty without phases.
std::string cutPhasesSummaryLine(const RunState& run);

// ---- the step loop (apps/run_loop.cpp) ----

/// Steps until the duration, solver.stop, --steps, a stop request or numerical trouble; writes
/// rows and frames as they fall due and the final state. Sets the status through the rules below.
void runStepLoop(RunState& run);

// ---- the end (apps/run_finish.cpp) ----

/// The status rules: every way a run ends sets status, exit code and message here only
/// (docs/output.md, "The status").
void endCompleted(RunState& run, const std::string& why);  ///< "completed" or "completed (<why>)"
void endInterrupted(RunState& run);                        ///< Ctrl-C or SIGTERM: 130
/// Numerical trouble at simulated time `t` (the step count is the world's): 4.
void endNumerical(RunState& run, double t, const std::string& what);
/// A non-finite state (run.nonFinite) seen at simulated time `t`: 4.
void endNonFinite(RunState& run, double t);
/// More than solver.max_removed_fraction of the particles left the domain (`why` says how
/// many, where, what to check): 4.
void endTooManyRemoved(RunState& run, const std::string& why);
void endOutputError(RunState& run, const std::string& what);  ///< a file not written: 5
void endInternalError(RunState& run, const std::string& what);  ///< a bug: 1
/// Whether the status already says failed (the first failure stays the status).
bool failed(const RunState& run);
/// After a write error: the status into the result file if it still takes it.
void setStatusIfPossible(RunState& run);

/// The summary, the curve CSV and the XDMF file, with the summary last; fills the report.
void finishRun(RunState& run);

}  // namespace app
