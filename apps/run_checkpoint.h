// The checkpoint of a run (docs/output.md, "The checkpoint"): `checkpoint.h5` in the run's
// output folder holds everything `agridem resume DIR` needs to continue the run so that it ends
// bit-identical to the run that was never stopped: the Simulation's state (an opaque byte blob,
// coupling::Simulation::saveState), the application's state (the result writer's rows and
// frames, the next output times, the measurements, the domain watch's tally), the scenario's
// files and meshes as hashes, the run's options, the agridem version, the simulated time and
// the step. HDF5 types stay in run_checkpoint.cpp. Internal to the runner.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace app {

struct RunState;
struct ScenarioDef;

/// File name of the checkpoint inside an output folder.
inline constexpr const char* kCheckpointFileName = "checkpoint.h5";
/// Format version of checkpoint.h5 (root attribute `format_version`); bump on any change.
inline constexpr int kCheckpointFormatVersion = 2;  // 2: the cut's phases (apps/cut_phases.h)
/// The default interval between two checkpoints of a long run (unit: s of wall-clock time),
/// taken only when the set-up check's estimate says the run takes longer than this.
inline constexpr double kDefaultCheckpointInterval = 300.0;

/// When a run writes checkpoints (RunState::checkpoints).
struct CheckpointPlan {
  bool enabled = true;           ///< false: --checkpoint-interval 0 / off: none at all
  /// Wall-clock seconds between two checkpoints in the step loop; 0: none on the way, only the
  /// one when the run is interrupted or reaches --steps.
  double interval = 0.0;
  double lastWall = 0.0;         ///< wall-clock time the last one ended (unit: s since the loop started)
  int64_t written = 0;           ///< checkpoints written by this process
  /// scenarioFileHashes of the run's scenario, taken with the first checkpoint (or restored).
  std::vector<std::pair<std::string, std::string>> fileHashes;
};

/// What a run of `agridem run` gave on its command line that its resume must repeat, and what
/// the checkpoint says about itself (readCheckpointHeader).
struct CheckpointHeader {
  int formatVersion = 0;
  std::string agridemVersion;
  std::string scenarioPath;                                     ///< absolute
  std::vector<std::pair<std::string, std::string>> overrides;   ///< --set (key path, value), in order
  std::optional<double> loadingSpeedup;                         ///< --speedup / --real-rate
  std::optional<double> duration;                               ///< --duration (unit: s)
  int threads = 0;                                              ///< DEM threads used
  double flushInterval = 0.0;                                   ///< --flush-interval (unit: s)
  double checkpointInterval = 0.0;                              ///< (unit: s), as planned
  double time = 0.0;                                            ///< simulated (unit: s)
  int64_t step = 0;                                             ///< the world's step count
  std::vector<std::pair<std::string, std::string>> fileHashes;  ///< scenarioFileHashes at the run
};

/// The agridem version written into checkpoints (the project's version).
std::string agridemVersion();

/// Hashes (FNV-1a, 64 bit, as hex) of the scenario's files as read (ScenarioDef::sources, in
/// order) and of every mesh file of its parts (the bytes on disk, in part and item order),
/// each with the file's name for messages.
std::vector<std::pair<std::string, std::string>> scenarioFileHashes(const ScenarioDef& def);

/// Sets run.checkpoints from RunOptions::checkpointInterval, or by the default rule from the
/// set-up check's wall-time estimate (unit: s; empty: none made).
void planCheckpoints(RunState& run, std::optional<double> wallTimeEstimate);

/// Writes DIR/checkpoint.h5 of the run's state now (between two steps, after that step's rows
/// and frames): under a temporary name, flushed, closed, synced, then renamed over the last
/// one, so that an old checkpoint stays valid until the new one is whole. Flushes the result
/// writer first (the rows the checkpoint counts are on disk). Throws OutputError.
void writeCheckpoint(RunState& run);

/// Reads the header of `path` (a checkpoint.h5). Throws OutputError naming the file and what
/// is wrong (missing, not a checkpoint, another format version, checksum mismatch).
CheckpointHeader readCheckpointHeader(const std::string& path);

/// Puts the checkpoint at `path` into a run set up from the same scenario (the Simulation
/// built, the domain watch made): the Simulation's state, the measurements, the next output
/// times, the frames written and the domain watch's tally; returns the result file's rows and
/// frames at the checkpoint. Throws OutputError on a checkpoint that does not fit.
std::pair<int64_t, int64_t> restoreCheckpoint(RunState& run, const std::string& path);

/// After the run's last file: removes the checkpoint of a run that has nothing left to do
/// (status `completed`, `completed (stop displacement reached)` or `completed (full pass of the
/// blade)`); keeps it for one stopped
/// at --steps, interrupted, or failed. Errors are swallowed (the result is whole either way).
void settleCheckpoint(const RunState& run);

}  // namespace app
