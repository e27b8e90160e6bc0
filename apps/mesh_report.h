// `agridem mesh FILE`: what a CAD mesh looks like to agridem.
#pragma once

#include <string>

namespace app {

/// Imports `path` with the given unit (unit: m per file unit) and describes it: triangles,
/// vertices, size, closed or not, volume, mass properties at `density` (unit: kg/m^3), and the
/// problems found. Throws machine::MeshImportError when the file cannot be read at all.
std::string describeMesh(const std::string& path, double unitToMetre, double density);

}  // namespace app
