// Scenario files (YAML) -> ScenarioDef, with strict validation: unknown keys (with the nearest
// known key), wrong types, missing keys, values out of range or of the wrong dimension,
// unknown names, missing or unreadable meshes, meshes far too small or large for the specimen.
// Every problem is collected and thrown at once as ScenarioError. Schema: docs/scenarios.md.
#pragma once

#include <string>
#include <vector>

#include "apps/scenario.h"
#include "apps/yaml_tree.h"

namespace app {

/// Options of loadScenario.
struct LoadOptions {
  /// Read the meshes of the parts and check them (existence, import, size against the
  /// specimen). Off only in tests of the schema itself.
  bool checkMeshes = true;
  /// Values set by key path over the loaded files (after includes), in order; each is then
  /// validated like a value of the file, and its messages name the override's file and line.
  std::vector<KeyOverride> overrides;
};

/// Loads and validates the scenario file `path` (and its includes). Throws ScenarioError.
ScenarioDef loadScenario(const std::string& path, const LoadOptions& options = {});

/// Same from text in memory; `name` labels messages, relative paths (includes, meshes) are
/// resolved against `baseDir`.
ScenarioDef loadScenarioText(const std::string& text, const std::string& name,
                             const std::string& baseDir, const LoadOptions& options = {});

/// Edit distance between two keys, for "did you mean" hints.
int editDistance(const std::string& a, const std::string& b);

}  // namespace app
