// The rules of a good message, as code (docs/fuzzing.md, "The rules").
#include "tests/fuzz/mutant_verdict.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <system_error>

namespace agridem_fuzz {
namespace {

namespace fs = std::filesystem;

// Lines of `file` as an editor counts them (a last line without '\n' counts).
long lineCount(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  const std::string text = bytes.str();
  const long newlines = std::count(text.begin(), text.end(), '\n');
  return newlines + (!text.empty() && text.back() != '\n' ? 1 : 0);
}

bool under(const fs::path& file, const fs::path& root) {
  const fs::path normal = file.lexically_normal();
  const fs::path base = root.lexically_normal();
  auto f = normal.begin();
  for (auto r = base.begin(); r != base.end(); ++r, ++f) {
    if (r->empty()) continue;  // a trailing separator
    if (f == normal.end() || *f != *r) return false;
  }
  return true;
}

}  // namespace

std::string unlocatedReason(const std::string& problem, const fs::path& scratchRoot, const fs::path& mainFile) {
  const std::string cannotRead = mainFile.string() + ": cannot read the file: ";
  if (problem.rfind(cannotRead, 0) == 0 && problem.size() > cannotRead.size()) return "";
  const std::size_t colon = problem.find(':');
  if (colon == std::string::npos || colon == 0) return "names no file (no `file:line: ` at the start)";
  const fs::path file = problem.substr(0, colon);
  std::size_t digitsEnd = colon + 1;
  while (digitsEnd < problem.size() && std::isdigit(static_cast<unsigned char>(problem[digitsEnd])) != 0) ++digitsEnd;
  if (digitsEnd == colon + 1 || digitsEnd >= problem.size() || problem[digitsEnd] != ':')
    return "names no line (no `file:line: ` at the start)";
  if (problem.compare(digitsEnd, 2, ": ") != 0 || problem.find_first_not_of(' ', digitsEnd + 1) == std::string::npos)
    return "says nothing after `file:line:`";
  std::error_code ec;
  if (file.extension() != ".yaml" || !under(file, scratchRoot) || !fs::is_regular_file(file, ec))
    return "names `" + file.string() + "`, which is no scenario file of the input";
  const long line = std::stol(problem.substr(colon + 1, std::min<std::size_t>(digitsEnd - colon - 1, 9)));
  const long lines = lineCount(file);
  if (line < 1 || line > lines + 1)
    return "names line " + std::to_string(line) + " of `" + file.string() + "`, which has " + std::to_string(lines) +
           " lines";
  return "";
}

std::string unlocatedRunFailure(const std::string& message) {
  if (message.rfind("numerical trouble at t = ", 0) == 0 && message.find(": ", 25) != std::string::npos) return "";
  if (message.find("left the domain by t = ") != std::string::npos) return "";
  return "a failed run must say when and why (`numerical trouble at t = ... s: ...`)";
}

const char* outcomeName(Outcome outcome) {
  switch (outcome) {
    case Outcome::Refused: return "refused";
    case Outcome::Ran: return "ran";
    case Outcome::RunFailed: return "run failed";
    case Outcome::Bad: return "BAD";
  }
  return "?";
}

}  // namespace agridem_fuzz
