// `agridem mesh FILE`: what a CAD mesh looks like to agridem.
#pragma once

#include <string>

#include "machine/mesh_import.h"

namespace app {

/// The densities agridem takes for a machine part, in `agridem mesh --density` and a
/// scenario part's `density` (unit: kg/m^3). Below 1 kg/m^3 (air is 1.2) is no solid part;
/// above 1e5 is over four times osmium (22 590 kg/m^3), the densest element: either is a slip
/// of the unit or of a digit, and would give masses that make the run meaningless.
inline constexpr double kMinPartDensity = 1.0;
inline constexpr double kMaxPartDensity = 1e5;

/// Empty when `density` (unit: kg/m^3) is finite and within [kMinPartDensity,
/// kMaxPartDensity]; otherwise the rule, "must be in [1, 1e5] kg/m^3 (...)".
std::string partDensityProblem(double density);

/// Surface area of a triangle mesh (unit: m^2 for a mesh in m): the sum of its triangles'
/// areas, |(b - a) x (c - a)| / 2. Meaningful for open meshes too.
double surfaceArea(const machine::TriangleMesh& mesh);

/// Imports `path` with the given unit (unit: m per file unit) and describes it: triangles,
/// vertices, size, surface area, closed or not, volume, mass properties at `density` (unit: kg/m^3), and the
/// problems found. Throws machine::MeshImportError when the file cannot be read at all (the
/// message names the file and the system's reason: "No such file or directory", ...).
std::string describeMesh(const std::string& path, double unitToMetre, double density);

}  // namespace app
