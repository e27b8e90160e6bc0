// The mesh keys of a scenario part (`mesh`, `meshes`, `unit`; docs/scenarios.md, "Parts of
// several meshes"). Internal to apps/scenario_yaml.cpp; no yaml-cpp type (it reads YamlNode).
#pragma once

#include <string>

#include "apps/map_reader.h"
#include "apps/scenario.h"

namespace app::yaml_detail {

/// Reads `mesh` (one file) or `meshes` (a list of {mesh, unit, scale, rotation, position}) and
/// `unit` of the part map read by `r` (key path `path`) into part.meshes, and the first item
/// into part.meshFile, meshAsWritten, unitToMetre and meshRef. Relative files are relative to
/// the file that names them (`baseDir` for the main file `rootFile`, when not empty). Problems
/// go to `problems` as `file:line: key.path = value: rule`.
void readPartMeshes(MapReader& r, const std::string& path, const std::string& rootFile, const std::string& baseDir,
                    Problems& problems, PartSpec& part);

}  // namespace app::yaml_detail
