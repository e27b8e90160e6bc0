// `agridem mesh FILE`: what a CAD mesh looks like to agridem.
#pragma once

#include <string>

#include "machine/mesh_import.h"

namespace app {

/// Surface area of a triangle mesh (unit: m^2 for a mesh in m): the sum of its triangles'
/// areas, |(b - a) x (c - a)| / 2. Meaningful for open meshes too.
double surfaceArea(const machine::TriangleMesh& mesh);

/// Imports `path` with the given unit (unit: m per file unit) and describes it: triangles,
/// vertices, size, surface area, closed or not, volume, mass properties at `density` (unit: kg/m^3), and the
/// problems found. Throws machine::MeshImportError when the file cannot be read at all.
std::string describeMesh(const std::string& path, double unitToMetre, double density);

}  // namespace app
