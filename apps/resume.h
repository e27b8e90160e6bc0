// `agridem resume DIR` (docs/cli.md, "resume"): the run whose output folder is DIR goes on from
// DIR/checkpoint.h5 (apps/run_checkpoint.h) to its end, as if it had never stopped.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include "apps/runner.h"
#include "apps/scenario.h"

namespace app {

struct RunState;

/// Parses --checkpoint-interval: a wall-clock time with its unit ("30 s", "5 min", "1 h"; a bare
/// number is seconds), "0" or "off" for no checkpoints. Returns the seconds (0: off), or
/// nullopt with `error` set to the rule broken.
std::optional<double> parseCheckpointInterval(const std::string& text, std::string& error);

/// Why a folder cannot be resumed, with the exit code that goes with it (docs/cli.md).
class ResumeRefused : public std::runtime_error {
 public:
  ResumeRefused(const std::string& what, int exitCode) : std::runtime_error(what), m_exitCode(exitCode) {}
  int exitCode() const { return m_exitCode; }

 private:
  int m_exitCode;
};

/// What a resume runs: the scenario re-read as the checkpoint's run read it (its file, its
/// --set values) and the run's options (its --speedup, --duration, --threads, --flush-interval).
struct ResumeSetUp {
  ScenarioDef def;
  RunOptions options;
};

/// Reads DIR/checkpoint.h5 and the scenario it names. `fromCommandLine`: the resume's own
/// options (log, quiet, stop flag, --steps, --threads when > 0, --checkpoint-interval when
/// set, --flush-interval when set). Throws ResumeRefused (no checkpoint: a completed run or
/// none; a corrupted one; a scenario file or mesh changed since: exit code 3) or ScenarioError
/// (the scenario no longer loads).
ResumeSetUp setUpResume(const std::string& dir, const RunOptions& fromCommandLine, std::optional<double> flushInterval);

/// The runner's output stage of a resume (apps/runner.cpp): locks the folder, puts the
/// checkpoint into the run, removes the stopped run's summary.json (the run is running again)
/// and re-opens its result file cut to the checkpoint's rows. On an error the report says why
/// (a folder another run holds: 5; a checkpoint that does not fit the run: 3) and it returns false.
bool resumeOutput(RunState& run);

}  // namespace app
