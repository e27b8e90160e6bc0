// Cases across MPI ranks (study_exec.h): rank 0 sends a case (its folder and scenario file) to
// each free rank and the next one as soon as a rank reports back, so that long and short cases
// even out; ranks run their case as a child process like the local pool. The case folders must
// be on a file system every rank sees (docs/studies.md).
#include <mpi.h>

#include <chrono>
#include <thread>

#include "apps/study_exec.h"

namespace app {
namespace {

enum Tag : int { kTagJob = 1, kTagStop = 2, kTagDone = 3 };

class MpiExecutor final : public CaseExecutor {
 public:
  explicit MpiExecutor(ExecOptions options) : m_options(std::move(options)) {
    MPI_Comm_size(MPI_COMM_WORLD, &m_size);
  }

  void run(const std::vector<CaseJob>& jobs, const std::function<void(const CaseOutcome&)>& onDone) override {
    std::vector<int> freeRanks;
    for (int r = m_size - 1; r >= 1; --r) freeRanks.push_back(r);
    int busy = 0;
    size_t next = 0;
    while (next < jobs.size() || busy > 0) {
      const bool stopping = m_options.stop && m_options.stop->load();
      while (!stopping && next < jobs.size() && !freeRanks.empty()) {
        const CaseJob& job = jobs[next++];
        // "number\ncaseDir\ncaseFile"
        const std::string message = std::to_string(job.number) + "\n" + job.caseDir + "\n" + job.caseFile;
        const int rank = freeRanks.back();
        freeRanks.pop_back();
        MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, rank, kTagJob, MPI_COMM_WORLD);
        ++busy;
      }
      if (busy == 0) break;
      // Poll, so that Ctrl-C is seen while the cases run.
      int ready = 0;
      MPI_Status status;
      MPI_Iprobe(MPI_ANY_SOURCE, kTagDone, MPI_COMM_WORLD, &ready, &status);
      if (!ready) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      double reply[3] = {0.0, 0.0, 0.0};  // case number, exit code, wall time (s)
      MPI_Recv(reply, 3, MPI_DOUBLE, status.MPI_SOURCE, kTagDone, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      --busy;
      freeRanks.push_back(status.MPI_SOURCE);
      onDone({static_cast<int>(reply[0]), static_cast<int>(reply[1]), reply[2]});
    }
  }

  int slots() const override { return m_size - 1; }
  std::string describe() const override {
    return std::to_string(m_size - 1) + " MPI worker rank" + (m_size == 2 ? "" : "s") + " (rank 0 hands out the cases)";
  }

 private:
  ExecOptions m_options;
  int m_size = 1;
};

}  // namespace

bool mpiBuilt() { return true; }

std::pair<int, int> mpiStart(int* argc, char*** argv) {
  MPI_Init(argc, argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  return {rank, size};
}

std::unique_ptr<CaseExecutor> makeMpiExecutor(const ExecOptions& options) {
  return std::make_unique<MpiExecutor>(options);
}

void mpiWorkerLoop(const ExecOptions& options) {
  while (true) {
    MPI_Status status;
    MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
    int length = 0;
    MPI_Get_count(&status, MPI_CHAR, &length);
    std::string message(static_cast<size_t>(length), '\0');
    MPI_Recv(message.data(), length, MPI_CHAR, 0, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (status.MPI_TAG == kTagStop) return;
    CaseJob job;
    const size_t a = message.find('\n'), b = message.find('\n', a + 1);
    job.number = std::stoi(message.substr(0, a));
    job.caseDir = message.substr(a + 1, b - a - 1);
    job.caseFile = message.substr(b + 1);
    const CaseOutcome o = runCaseProcess(options, job);
    const double reply[3] = {static_cast<double>(o.number), static_cast<double>(o.exitCode), o.wallTime};
    MPI_Send(reply, 3, MPI_DOUBLE, 0, kTagDone, MPI_COMM_WORLD);
  }
}

void mpiFinish(int rank) {
  if (rank == 0) {
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    for (int r = 1; r < size; ++r) MPI_Send(nullptr, 0, MPI_CHAR, r, kTagStop, MPI_COMM_WORLD);
  }
  MPI_Finalize();
}

}  // namespace app
