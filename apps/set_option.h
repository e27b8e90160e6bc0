// `agridem run|check FILE --set key.path=value`: values set over the scenario's files from the
// command line. Each is a KeyOverride (apps/yaml_tree.h) whose file is "--set" and whose line is
// the option's position (1 for the first --set), so the loader validates it like a value of
// the file and its messages read "--set 2: solver.duration = 8 kg: wrong dimension ...".
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "apps/output_files.h"
#include "apps/yaml_tree.h"

namespace app {

/// The file name of the overrides given on the command line.
inline constexpr char kSetOptionName[] = "--set";

/// Parses the text of the `position`-th --set (1-based), "key.path=value", split at the first
/// '=' with the spaces around key and value trimmed. Returns nullopt with `error` set to the
/// rule when there is no '=' or no key; whether the key path and the value are good is the
/// scenario loader's question (it names the option then).
std::optional<KeyOverride> parseSetOption(const std::string& text, int position, std::string& error);

/// The lines that say which values were set, "set: solver.duration = 8 ms", one per override.
std::vector<std::string> overrideLines(const std::vector<std::pair<std::string, std::string>>& overrides);

/// summary.json's `overrides`: {key path: value as given}, in the order given.
SummaryValue overridesSummary(const std::vector<std::pair<std::string, std::string>>& overrides);

}  // namespace app
