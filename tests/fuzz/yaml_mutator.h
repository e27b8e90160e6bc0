// Seeded mutations of a scenario file's text (docs/fuzzing.md): lines deleted, duplicated,
// swapped or re-indented, values replaced by another type, an extreme number, a wrong unit or a
// bare number, keys misspelt, the file truncated, random bytes put in, mesh paths pointed
// elsewhere. Everything is drawn from the generator passed in, so that a seed gives the same
// mutant every time.
#pragma once

#include <random>
#include <string>
#include <vector>

namespace agridem_fuzz {

/// Where a mutated `mesh:` value may point, as written in the file (relative to it).
struct MeshPathTargets {
  std::vector<std::string> paths;  ///< missing files, folders, empty files, mutated meshes
};

/// One mutation of `text` (a YAML scenario file) drawn from `rng`; `description` is set to
/// what was done, with the line, e.g. "line 12: value `2.5 mm` -> `1e308 mm` (extreme number)".
std::string mutateYaml(const std::string& text, std::mt19937_64& rng, const MeshPathTargets& meshTargets,
                       std::string& description);

/// The text's lines without their '\n' (a last line without one counts).
std::vector<std::string> splitLines(const std::string& text);

}  // namespace agridem_fuzz
