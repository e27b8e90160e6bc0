// `agridem sweep` and `agridem calibrate` (docs/studies.md): from the study file to the
// results table, through a CaseExecutor (local jobs or MPI ranks).
#pragma once

#include <atomic>
#include <iosfwd>
#include <string>

#include "apps/study.h"
#include "apps/study_exec.h"

namespace app {

/// Options of a study run beyond the study file.
struct StudyRunOptions {
  std::string outputDir;                     ///< DIR: cases/<n>/, results.csv, results.h5, ...
  bool quiet = false;                        ///< no line per case
  std::ostream* log = nullptr;               ///< progress; nullptr: std::cerr
  const std::atomic<bool>* stop = nullptr;   ///< Ctrl-C
};

/// Prepares the case folders and runs every case that has not finished before (a folder
/// whose case file is unchanged and that holds a finished result is kept), writing the table
/// after each case. Returns an exit code: 0 when every case ended with a result (the table
/// says which failed numerically), 130 when interrupted, 4 when a case could not run.
/// Throws ScenarioError (every problem of the study and of every case) before anything runs.
int runSweep(const StudyDef& study, CaseExecutor& executor, const StudyRunOptions& options);

/// Fits the varied keys to the targets (NLopt; docs/studies.md), writing every evaluation to
/// the table, best.yaml and convergence.csv as it goes. Returns 0, or 130 when interrupted
/// (what was found so far is kept). Throws ScenarioError on invalid input.
int runCalibrate(const StudyDef& study, CaseExecutor& executor, const StudyRunOptions& options);

/// Whether this program was built with NLopt (agridem calibrate).
bool calibrateBuilt();

/// The weighted mean of the squared relative errors of a case against the study's targets
/// (summary figures from `r.outputs`, curves from the case's curve CSV in `caseDir`); a target
/// the case did not reach counts as a relative error of 100 % ... 1000 %: kMissingError.
double studyObjective(const StudyDef& study, const CaseResult& r, const std::string& caseDir);
/// The same for the replicates of one point (StudyDef::replicateKeys): a summary target is
/// compared with the mean of the replicates' figures (missing when one of them misses it), a
/// curve target gives the mean of the replicates' curve errors. `caseDirs` by replicate.
double studyObjective(const StudyDef& study, const std::vector<CaseResult>& replicates,
                      const std::vector<std::string>& caseDirs);
inline constexpr double kMissingError = 10.0;

/// cases/<n> with n zero-padded to the width of the largest case number.
std::string caseFolderName(int number, int count);

/// A case folder made ready: the case file written (or found unchanged with a finished result,
/// then `done` and `result` hold it).
struct PreparedCase {
  CaseJob job;
  bool done = false;
  CaseResult result;
};
/// Makes DIR/cases/<n>/ ready for `values`; `count` is the largest case number (padding).
PreparedCase prepareCase(const StudyDef& study, const CaseValues& values, int number, int count,
                         const std::string& dir);
/// After a case ended: writes its done marker when it finished, reads its summary.
CaseResult finishCase(const StudyDef& study, const CaseJob& job, const CaseValues& values, const CaseOutcome& o);

}  // namespace app
