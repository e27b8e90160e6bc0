// The agridem program as a child process of an apps test that signals it (Ctrl-C, SIGKILL):
// started with fork and exec, stdout to /dev/null, stderr into a log file (a file, not a pipe,
// so that a full pipe never blocks the child).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace agridem_test {

/// `program ARGS...` as a child: stdout to /dev/null, stderr into `log`. Returns its pid.
inline pid_t startChild(const std::string& program, const std::vector<std::string>& args,
                        const std::filesystem::path& log) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  const int devnull = ::open("/dev/null", O_WRONLY);
  const int logFd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (devnull >= 0) dup2(devnull, 1);
  if (logFd >= 0) dup2(logFd, 2);
  std::vector<char*> argv{const_cast<char*>(program.c_str())};
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(program.c_str(), argv.data());
  _exit(127);
}

/// Waits for the child: its exit code, or -1 when a signal ended it.
inline int waitForChild(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Waits until `path` exists, at most `seconds`; whether it does.
inline bool waitForFile(const std::filesystem::path& path, double seconds = 60.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!std::filesystem::exists(path) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return std::filesystem::exists(path);
}

}  // namespace agridem_test
