// Running the cases of a study: each case is a child process `agridem run CASE.yaml -o DIR -q`,
// so a case that crashes or runs out of memory ends alone, and a case's start-up is the same
// as a run's. Locally a pool runs N at a time; under mpirun rank 0 hands the cases to the other
// ranks as they become free (study_mpi.cpp, built when OpenMPI is found).
#pragma once

#include <atomic>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace app {

/// One case to run: its folder (output and run.log) and its scenario file.
struct CaseJob {
  int number = 0;
  std::string caseDir;
  std::string caseFile;
};

/// How a case ended.
struct CaseOutcome {
  int number = 0;
  int exitCode = -1;      ///< of `agridem run`; -1: killed by a signal or not started
  double wallTime = 0.0;  ///< process start to end (unit: s)
  /// The run ended with a result (exit 0, or 4: numerical trouble, a result too); other codes
  /// (interrupted, killed, output error) are run again when the study is started again.
  bool finished() const { return exitCode == 0 || exitCode == 4; }
};

/// What every executor needs.
struct ExecOptions {
  std::string program;                        ///< the agridem binary (this one)
  int threads = 1;                            ///< --threads of each case
  int jobs = 1;                               ///< local: cases at a time
  const std::atomic<bool>* stop = nullptr;    ///< Ctrl-C: start no more cases
};

/// Runs batches of cases.
class CaseExecutor {
 public:
  virtual ~CaseExecutor() = default;
  /// Runs `jobs`, `slots()` at a time, and calls `onDone` (in this thread) as each ends. When
  /// the stop flag is set no more are started; those running are asked to stop (SIGTERM: they
  /// keep what they have) and waited for.
  virtual void run(const std::vector<CaseJob>& jobs, const std::function<void(const CaseOutcome&)>& onDone) = 0;
  /// Cases at a time.
  virtual int slots() const = 0;
  /// Where the cases run, for the log ("2 local jobs", "3 MPI ranks").
  virtual std::string describe() const = 0;
};

/// A pool of child processes on this machine.
std::unique_ptr<CaseExecutor> makeLocalExecutor(const ExecOptions& options);

/// Runs one case as a child process and waits for it (an MPI worker's loop).
CaseOutcome runCaseProcess(const ExecOptions& options, const CaseJob& job);

/// The path of the running program (/proc/self/exe).
std::string selfProgram();

/// Whether this program was built with MPI, and whether it was started by mpirun (the
/// launcher's environment variables); MPI is initialised only then.
bool mpiBuilt();
bool mpiLaunched();
/// MPI_Init; returns (rank, size).
std::pair<int, int> mpiStart(int* argc, char*** argv);
/// Rank 0's executor over ranks 1 .. size-1.
std::unique_ptr<CaseExecutor> makeMpiExecutor(const ExecOptions& options);
/// Ranks > 0: run the cases rank 0 sends until it says stop.
void mpiWorkerLoop(const ExecOptions& options);
/// Rank 0: tell the workers to stop. Every rank: MPI_Finalize.
void mpiFinish(int rank);

}  // namespace app
