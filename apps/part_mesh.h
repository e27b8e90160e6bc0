// The mesh of a scenario part: the union of its mesh files, each read, checked and placed in the
// part frame (machine/mesh_assembly.h), with messages that name where each file was written.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "apps/scenario.h"
#include "machine/mesh_import.h"

namespace app {

/// The part's mesh in its part frame (unit: m): every item of part.meshes read with its unit,
/// scaled, turned and placed, joined into one triangle mesh (the wall the particles see, the
/// shape whose mass the machine integrates). With `requireClosed` (a part whose mass comes from
/// its density), each item must be closed and outward, and pieces that overlap (their shared
/// volume counts twice in the mass) are appended to `warnings`, one line a pair. A problem is
/// appended to `problems` as `file:line: parts.<name>.meshes[i].mesh = <file>: cannot be used:
/// <why>`; then nullopt.
std::optional<machine::TriangleMesh> loadPartMesh(const PartSpec& part, bool requireClosed,
                                                  std::vector<std::string>& problems,
                                                  std::vector<std::string>& warnings);

/// The checks `agridem check` makes of the part's mesh files before anything is built: each
/// file exists and reads as a mesh, and each is, placed, within 1/100 to 100 times the size of
/// the specimen (`specimenSize`, unit: m; 0: not checked), the sign of a unit forgotten.
/// Problems are appended as `file:line: key.path = value: rule`.
void checkPartMeshFiles(const PartSpec& part, double specimenSize, std::vector<std::string>& problems);

}  // namespace app
