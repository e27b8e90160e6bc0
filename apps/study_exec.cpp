// The local pool of case processes (study_exec.h).
#include "apps/study_exec.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <thread>

extern char** environ;

namespace app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Starts `agridem run` for one case, its stdout and stderr into caseDir/run.log. Returns the
// child's pid, or -1.
pid_t spawnCase(const ExecOptions& options, const CaseJob& job) {
  const std::string log = (fs::path(job.caseDir) / "run.log").string();
  const std::string threads = std::to_string(options.threads);
  std::vector<std::string> args = {options.program, "run", job.caseFile, "-o", job.caseDir, "-q", "--threads", threads};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, options.program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

int exitCodeOf(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

// How often a waiting executor looks at its children and the stop flag: short against any
// case (a few ms of a run of seconds), long enough to cost no CPU.
constexpr auto kPoll = std::chrono::milliseconds(5);

class LocalExecutor final : public CaseExecutor {
 public:
  explicit LocalExecutor(ExecOptions options) : m_options(std::move(options)) {
    if (m_options.jobs < 1) m_options.jobs = 1;
  }

  void run(const std::vector<CaseJob>& jobs, const std::function<void(const CaseOutcome&)>& onDone) override {
    struct Running {
      CaseJob job;
      Clock::time_point start;
    };
    std::map<pid_t, Running> running;
    size_t next = 0;
    bool forwarded = false;
    while (next < jobs.size() || !running.empty()) {
      const bool stopping = m_options.stop && m_options.stop->load();
      while (!stopping && next < jobs.size() && static_cast<int>(running.size()) < m_options.jobs) {
        const CaseJob& job = jobs[next++];
        const Clock::time_point start = Clock::now();
        const pid_t pid = spawnCase(m_options, job);
        if (pid < 0) {
          onDone({job.number, -1, 0.0});
          continue;
        }
        running[pid] = {job, start};
      }
      if (stopping && !forwarded) {
        // Those still running stop after their current step and keep their output.
        for (const auto& [pid, r] : running) kill(pid, SIGTERM);
        forwarded = true;
      }
      if (running.empty()) {
        if (stopping) break;
        continue;
      }
      bool reaped = false;
      for (auto it = running.begin(); it != running.end();) {
        int status = 0;
        const pid_t done = waitpid(it->first, &status, WNOHANG);
        if (done == it->first) {
          const double wall = std::chrono::duration<double>(Clock::now() - it->second.start).count();
          const CaseOutcome outcome{it->second.job.number, exitCodeOf(status), wall};
          it = running.erase(it);
          onDone(outcome);
          reaped = true;
        } else {
          ++it;
        }
      }
      if (!reaped) std::this_thread::sleep_for(kPoll);
    }
  }

  int slots() const override { return m_options.jobs; }
  std::string describe() const override {
    return std::to_string(m_options.jobs) + (m_options.jobs == 1 ? " local job" : " local jobs");
  }

 private:
  ExecOptions m_options;
};

}  // namespace

std::unique_ptr<CaseExecutor> makeLocalExecutor(const ExecOptions& options) {
  return std::make_unique<LocalExecutor>(options);
}

CaseOutcome runCaseProcess(const ExecOptions& options, const CaseJob& job) {
  CaseOutcome out;
  out.number = job.number;
  LocalExecutor one(ExecOptions{options.program, options.threads, 1, options.stop});
  one.run({job}, [&out](const CaseOutcome& o) { out = o; });
  return out;
}

std::string selfProgram() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.string();
}

bool mpiLaunched() {
  // Open MPI's mpirun, and PMI/PMIx launchers (srun) set these in every rank.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

}  // namespace app
