// Seeded mutations of mesh files (docs/fuzzing.md): binary STL (the header's triangle count,
// coordinates, triangles flipped, made degenerate, duplicated or removed), ASCII STL and OBJ
// (their lines and numbers), and for every format truncation and random bytes.
#pragma once

#include <random>
#include <string>

namespace agridem_fuzz {

/// The formats the mutator tells apart (by the file's name and its first bytes).
enum class MeshFormat { BinaryStl, AsciiStl, Obj };

/// The format of `bytes`, a file named `name`.
MeshFormat meshFormatOf(const std::string& name, const std::string& bytes);

/// One mutation of the mesh file `bytes` (as read, every byte) drawn from `rng`; `description`
/// is set to what was done, e.g. "triangle 3 vertex 1 z = nan".
std::string mutateMesh(const std::string& bytes, MeshFormat format, std::mt19937_64& rng, std::string& description);

}  // namespace agridem_fuzz
