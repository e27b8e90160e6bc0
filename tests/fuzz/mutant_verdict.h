// What a mutant may do (docs/fuzzing.md, "The rules"): be refused with located messages, or be
// accepted and run to a finite state or to a located failure. Anything else (an exception the
// program would report as `internal error`, an unlocated message, a run that ends in any other
// way) is a bug. Crashes and hangs are caught around it (fuzz_guard.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace agridem_fuzz {

enum class Outcome {
  Refused,    ///< the scenario was refused; every message located
  Ran,        ///< accepted, ran its steps; every state finite
  RunFailed,  ///< accepted, the run stopped on numerical trouble with its time and reason
  Bad,        ///< a rule broken: `why` says which
};

struct Verdict {
  Outcome outcome = Outcome::Bad;
  std::string stage;                  ///< where it ended: "load", "check" or "run"
  std::vector<std::string> messages;  ///< the problems, or the run's message
  std::string why;                    ///< Bad: the rule broken
  std::string checkOutput;            ///< accepted: what `agridem check` prints
};

/// Empty when `problem` (one message of a refusal) is located, else the reason. Located: it
/// starts with `FILE:LINE: ` and a text, where FILE is a scenario file of the scratch copy
/// `scratchRoot` (the main file or an include: a `.yaml` file there) and LINE is a line of it
/// (1 to its number of lines, or one more: the end of the file); or it is
/// `MAIN: cannot read the file: REASON` for the main file itself (a file named on the command
/// line has no line).
std::string unlocatedReason(const std::string& problem, const std::filesystem::path& scratchRoot,
                            const std::filesystem::path& mainFile);

/// Empty when `message` (a run's report) says a run stopped by numerical trouble when and why
/// (`numerical trouble at t = ... s: ...`, or more particles than allowed left the domain by a
/// time), else the reason.
std::string unlocatedRunFailure(const std::string& message);

const char* outcomeName(Outcome outcome);

}  // namespace agridem_fuzz
