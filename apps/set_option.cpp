// --set key.path=value (apps/set_option.h).
#include "apps/set_option.h"

namespace app {
namespace {

std::string trimmed(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  const size_t end = s.find_last_not_of(" \t");
  return s.substr(begin, end - begin + 1);
}

}  // namespace

std::optional<KeyOverride> parseSetOption(const std::string& text, int position, std::string& error) {
  const size_t equals = text.find('=');
  if (equals == std::string::npos || trimmed(text.substr(0, equals)).empty()) {
    error = "must be key.path=value, e.g. --set \"solver.duration=8 ms\"";
    return std::nullopt;
  }
  KeyOverride o;
  o.path = trimmed(text.substr(0, equals));
  o.value = trimmed(text.substr(equals + 1));
  o.file = kSetOptionName;
  o.line = position;
  return o;
}

std::vector<std::string> overrideLines(const std::vector<std::pair<std::string, std::string>>& overrides) {
  std::vector<std::string> lines;
  for (const auto& [path, value] : overrides) lines.push_back("set: " + path + " = " + value);
  return lines;
}

SummaryValue overridesSummary(const std::vector<std::pair<std::string, std::string>>& overrides) {
  std::vector<SummaryValue> members;
  for (const auto& [path, value] : overrides) members.emplace_back(path, std::nullopt, value);
  return SummaryValue::object("overrides", std::move(members));
}

}  // namespace app
