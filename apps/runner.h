// Runs a ScenarioDef: builds the dem::World and the machine::Machine, couples them step by
// step, measures the test's quantities, and writes the output folder (docs/output.md).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "apps/output_h5.h"
#include "apps/scenario.h"
#include "apps/setup_check.h"

namespace coupling {
class Simulation;
}

namespace app {

/// Exit codes of `agridem` (docs/cli.md).
enum ExitCode : int {
  kExitOk = 0,                ///< the run (or check) finished
  kExitInternal = 1,          ///< an unexpected error (a bug): the message says where
  kExitUsage = 2,             ///< bad command line
  kExitInvalidInput = 3,      ///< the scenario or a mesh is invalid; nothing was written
  kExitNumerical = 4,         ///< numerical trouble (dem StepStatus) stopped the run; output kept
  kExitOutput = 5,            ///< the output could not be written
  kExitInterrupted = 130,     ///< stopped by Ctrl-C (SIGINT) or SIGTERM; output kept
};

/// Options of a run beyond the scenario.
struct RunOptions {
  std::string outputDir;                      ///< empty: a new folder results/<name>[-N]
  bool overwrite = false;                     ///< outputDir may hold a result: replace it
  std::optional<double> loadingSpeedup;       ///< overrides solver.loading_speedup (1: real rate)
  std::optional<int64_t> maxSteps;            ///< stop after this many steps (smoke tests)
  std::optional<double> duration;             ///< overrides solver.duration (unit: s)
  int threads = 0;                            ///< threads of the DEM step; 0: every core
  bool progressOnTerminal = false;            ///< one updating line (true) or plain lines
  bool quiet = false;                         ///< no progress at all
  /// Wall-clock time between flushes of the result file (unit: s; 0: after every append).
  double flushInterval = kDefaultFlushInterval;
  bool printProfile = false;                  ///< the profile table (run_profile.h) at the end
  /// Wall-clock time between checkpoints (unit: s; apps/run_checkpoint.h): empty, the default
  /// (kDefaultCheckpointInterval when the set-up check's estimate is longer, else only where
  /// the run is interrupted or reaches maxSteps); 0: no checkpoint at all.
  std::optional<double> checkpointInterval;
  /// agridem resume: the output folder whose checkpoint the run goes on from (outputDir is
  /// ignored then); empty: a new run.
  std::string resumeFrom;
  std::ostream* log = nullptr;                ///< progress and messages; nullptr: std::cerr
  /// Checked between the stages of the set-up and before every step: a run asked to stop ends
  /// with status `interrupted` (or, in its set-up, with nothing written).
  const std::atomic<bool>* stopRequested = nullptr;
  /// For tests only (no command-line option sets it): called after every step, before the
  /// state is watched and measured, with the simulation to alter (e.g. a NaN put into a wall's
  /// wrench to see the watch stop the run).
  std::function<void(coupling::Simulation&)> afterStep;
};

/// What a run did.
struct RunReport {
  int exitCode = kExitOk;
  std::string status;           ///< as summary.json and the result file (empty: none written)
  std::string message;          ///< why it stopped, for the user
  std::string outputDir;
  std::string resultFile;       ///< the .h5 file
  int64_t steps = 0;
  double simulatedTime = 0.0;   ///< (unit: s)
};

/// What `agridem check` prints after a successful validation: counts, time step, parts.
/// Builds the World and the Machine (so the DEM's and the machine's own checks run too).
/// Throws ScenarioError (all problems) on invalid input.
std::string checkScenario(const ScenarioDef& def);

/// Builds the World and the Machine and runs the set-up check (apps/setup_check.h) on them;
/// returns its findings, errors included (for `agridem preview`). Throws ScenarioError on
/// input that cannot be built.
SetupFindings checkScenarioSetup(const ScenarioDef& def);

/// Runs the scenario. Invalid input (found while building) throws ScenarioError before any
/// output exists; everything after that is reported in RunReport::exitCode, which agrees with
/// the status written (docs/output.md, "The status"). The output folder: a new one of its
/// own without outputDir; outputDir holding a result is refused (kExitOutput) unless
/// `overwrite`; a folder another run is writing into is refused at once (its lock).
RunReport runScenario(const ScenarioDef& def, const RunOptions& options);

/// The keys summary.json has for every run, and per test kind (docs/output.md).
std::vector<std::string> summaryKeys(TestKind kind);

}  // namespace app
