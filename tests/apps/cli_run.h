// Runs the agridem program as a child process for the apps tests, as tests/apps/cli_test.cpp
// does: the command line through the shell, stdout and stderr together, the exit code.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace agridem_test {

struct CliResult {
  int exitCode = -1;   ///< -1: did not exit normally
  std::string output;  ///< stdout and stderr
};

/// `program args 2>&1`; `args` is shell text (quote values with spaces).
inline CliResult runProgram(const std::string& program, const std::string& args) {
  CliResult r;
  const std::string command = program + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace agridem_test
