// Where a run's step loop spends its wall-clock time: the DEM's stages, the machine (Bullet),
// the coupling, the runner's measurements, the energy ledger and the output. What
// `agridem run --profile` prints and summary.json holds under "profile" (docs/output.md).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "apps/output_files.h"
#include "apps/output_h5.h"
#include "coupling/simulation.h"
#include "dem/types.h"

namespace app {

/// The runner's own timers inside the step loop, accumulated (unit: s).
struct LoopTimers {
  double measurements = 0.0;  ///< per-step test measurements (forces, energy ratios, impulse)
  double ledger = 0.0;        ///< the energy ledger of each series row
  double seriesRows = 0.0;    ///< gathering the series rows (the writer's time is apart)
  double frames = 0.0;        ///< gathering the frames (the writer's time is apart)
};

/// Adds the wall-clock time of its scope to `seconds`.
class ScopedTimer {
 public:
  explicit ScopedTimer(double& seconds) : m_seconds(seconds), m_start(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() { m_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count(); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double& m_seconds;
  std::chrono::steady_clock::time_point m_start;
};

/// One stage: its summary.json key (ending in _s), its label in the table, its seconds.
struct ProfileStage {
  std::string key;
  std::string label;
  double seconds = 0.0;
};

/// The loop's time split into disjoint stages whose seconds add up to loopSeconds (the last
/// stage, "other", is what no timer covers: progress, stop tests, the loop itself).
struct RunProfile {
  double loopSeconds = 0.0;   ///< wall-clock time of the step loop (summary "wall_time_s")
  int64_t demSteps = 0;       ///< DEM steps the loop made
  int neighbourRebuilds = 0;  ///< DEM neighbour-list rebuilds
  int64_t flushes = 0;        ///< flushes of the result file
  std::vector<ProfileStage> stages;
  /// The result file's own thread at work (--threads 2 or more; apps/output_h5.h), beside the
  /// loop's thread: not a stage of the loop, whose output stages are then the hand-over and
  /// the waits for that thread (unit: s; 0 without one).
  double outputThreadSeconds = 0.0;
};

/// Gathers the stages from the DEM's, the coupling's, the writer's and the runner's timers.
RunProfile collectProfile(const dem::StepProfile& dem, const coupling::CouplingProfile& coupling,
                          const WriterProfile& writer, const LoopTimers& loop, double loopSeconds, int64_t demSteps);

/// The table `--profile` prints: per stage seconds, % of the loop, microseconds per DEM step.
std::string formatProfile(const RunProfile& profile);

/// summary.json's "profile" object: loop_s, dem_steps, neighbour_rebuilds and each stage's key.
SummaryValue profileSummary(const RunProfile& profile);

}  // namespace app
