// agridem resume DIR (apps/resume.h): what the checkpoint says the run was, the scenario read
// again and compared with it, and the runner's output stage of a run that goes on.
#include "apps/resume.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "apps/output_folder.h"
#include "apps/run_checkpoint.h"
#include "apps/run_stages.h"
#include "apps/scenario_yaml.h"
#include "apps/set_option.h"
#include "apps/units.h"

namespace app {
namespace {

namespace fs = std::filesystem;

// The result file of a folder without a checkpoint (its status says why there is none), or
// empty: the first `*.h5` agridem wrote there.
std::string resultFileOf(const std::string& dir) {
  for (const std::string& name : resultFilesIn(dir))
    if (fs::path(name).extension() == ".h5" && name != kCheckpointFileName) return (fs::path(dir) / name).string();
  return {};
}

// Why DIR has no checkpoint: a completed run removed it, or there never was one.
[[noreturn]] void refuseWithoutCheckpoint(const std::string& dir, const std::string& checkpoint) {
  if (!fs::is_directory(dir)) throw ResumeRefused(dir + ": no such folder: nothing to resume", kExitInvalidInput);
  const std::string result = resultFileOf(dir);
  std::string status;
  if (!result.empty()) {
    try {
      status = readResultAttribute(result, "status");
    } catch (const OutputError&) {
    }
  }
  if (status == "completed" || status == "completed (stop displacement reached)" ||
      status == "completed (full pass of the blade)")
    throw ResumeRefused(dir + ": the run completed (status \"" + status + "\" in " + result +
                            "): nothing to resume",
                        kExitInvalidInput);
  throw ResumeRefused(checkpoint + ": no checkpoint" +
                          (status.empty() ? std::string() : " (the result file's status is \"" + status + "\")") +
                          ": nothing to resume (a run writes one when it is interrupted, when it stops at --steps, "
                          "and every --checkpoint-interval; docs/cli.md, \"resume\")",
                      kExitInvalidInput);
}

}  // namespace

std::optional<double> parseCheckpointInterval(const std::string& text, std::string& error) {
  if (text == "off") return 0.0;
  const std::optional<double> v = parseQuantityAs(text, dim::kTime, error);
  if (!v) return std::nullopt;
  if (!(*v >= 0.0) || !std::isfinite(*v)) {
    error = "must be a wall-clock time >= 0 (\"30 s\", \"5 min\"), or 0 or off for none";
    return std::nullopt;
  }
  return *v;
}

ResumeSetUp setUpResume(const std::string& dir, const RunOptions& fromCommandLine, std::optional<double> flushInterval) {
  const std::string checkpoint = (fs::path(dir) / kCheckpointFileName).string();
  if (!fs::exists(checkpoint)) refuseWithoutCheckpoint(dir, checkpoint);
  CheckpointHeader header;
  try {
    header = readCheckpointHeader(checkpoint);
  } catch (const OutputError& e) {
    throw ResumeRefused(e.what(), kExitInvalidInput);
  }
  // The scenario as the run read it: its file and its --set values, in their order.
  LoadOptions load;
  for (size_t i = 0; i < header.overrides.size(); ++i) {
    std::string error;
    const std::optional<KeyOverride> o =
        parseSetOption(header.overrides[i].first + "=" + header.overrides[i].second, static_cast<int>(i) + 1, error);
    if (!o) throw ResumeRefused(checkpoint + ": --set " + std::to_string(i + 1) + ": " + error, kExitInvalidInput);
    load.overrides.push_back(*o);
  }
  ResumeSetUp out{loadScenario(header.scenarioPath, load), fromCommandLine};
  // The same files, byte for byte: a run resumed from changed files would be neither run.
  const auto now = scenarioFileHashes(out.def);
  const auto& then = header.fileHashes;
  for (size_t i = 0; i < std::max(now.size(), then.size()); ++i) {
    if (i < now.size() && i < then.size() && now[i].second == then[i].second) continue;
    const std::string file = i < now.size() ? now[i].first : then[i].first;
    throw ResumeRefused(checkpoint + ": " + file + ": changed since the checkpoint (" +
                            (i < then.size() ? "hash " + then[i].second : std::string("not read")) + " then, " +
                            (i < now.size() ? "hash " + now[i].second : std::string("not read")) +
                            " now): resume needs the scenario's files and meshes as the run read them",
                        kExitInvalidInput);
  }
  RunOptions& opt = out.options;
  opt.outputDir = dir;
  opt.resumeFrom = dir;
  opt.overwrite = false;
  opt.loadingSpeedup = header.loadingSpeedup;
  opt.duration = header.duration;
  if (opt.threads <= 0) opt.threads = header.threads;
  opt.flushInterval = flushInterval.value_or(header.flushInterval);
  return out;
}

bool resumeOutput(RunState& run) {
  RunReport& report = run.report;
  const std::string dir = run.options.resumeFrom;
  const std::string checkpoint = (fs::path(dir) / kCheckpointFileName).string();
  // The folder's lock first: a second resume (or a run) of the same folder fails at once.
  try {
    run.folder.dir = dir;
    run.folder.lock = std::make_unique<FolderLock>(dir);
  } catch (const OutputError& e) {
    report.exitCode = kExitOutput;
    report.message = e.what();
    return false;
  }
  report.outputDir = dir;
  run.log << "output: " << dir << "\n";
  if (!run.folder.lock->note().empty()) run.log << "note: " << run.folder.lock->note() << "\n";
  startMeasuring(run);  // the test's bodies; its figures come from the checkpoint below
  const std::optional<double> asked = run.options.checkpointInterval;
  std::pair<int64_t, int64_t> at;
  try {
    at = restoreCheckpoint(run, checkpoint);
  } catch (const OutputError& e) {
    report.exitCode = kExitInvalidInput;
    report.message = e.what();
    return false;
  }
  if (asked) planCheckpoints(run, std::nullopt);  // the resume's --checkpoint-interval
  const std::string result = (fs::path(dir) / (run.def.name + ".h5")).string();
  if (!fs::exists(result)) {
    report.exitCode = kExitInvalidInput;
    report.message = result + ": missing: the checkpoint's run wrote its result there";
    return false;
  }
  // The stopped run's summary says it stopped; while this one runs there is none (as for any
  // running run), and its end writes the whole one.
  std::error_code ec;
  fs::remove(fs::path(dir) / "summary.json", ec);
  try {
    reopenOutput(run, at.first, at.second);
  } catch (const OutputError& e) {
    report.exitCode = kExitOutput;
    report.message = e.what();
    report.resultFile.clear();
    return false;
  }
  run.resumed = true;
  run.log << "resumed from " << checkpoint << " at t = " << run.sim->time() << " s (step " << run.world().stepCount()
          << "; " << at.first << " rows and " << at.second << " frames kept)\n";
  return true;
}

}  // namespace app
