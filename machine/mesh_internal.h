// Helpers shared by the mesh and machine sources; internal to the module (tests may use it).
#pragma once

#include <string>

#include "machine/mesh_import.h"

namespace machine::detail {

/// A number as short text for messages (6 significant digits).
std::string numberText(double value);

/// Signed volume of a triangle mesh (unit: m^3) by the divergence theorem; positive for a
/// closed, outward-oriented mesh. Indices must be in range.
double signedVolume(const TriangleMesh& mesh);

}  // namespace machine::detail
