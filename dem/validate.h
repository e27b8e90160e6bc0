// Validation of a WorldDef, pair-parameter mixing and wall preparation (creation time only).
#pragma once

#include <string>
#include <vector>

#include "dem/world_state.h"

namespace dem {

/// Step-status limits (see World::step).
inline constexpr double kMaxStepTimesContactFrequency = 0.3;  ///< dt sqrt(S_n/m*) above: kStepTooLarge
/// Neighbouring triangles whose normals differ by less than this are one flat surface (unit:
/// rad). 1e-4 rad covers the round-off of single-precision STL coordinates.
inline constexpr double kFlatAngle = 1e-4;
inline constexpr double kMaxOverlapRatio = 0.2;              ///< overlap / smaller radius above: kStepLargeOverlap

/// Checks every field of `def`; throws DefinitionError listing all problems found (one per
/// line, each naming the item, the field, the value and the rule). Returns warnings.
std::vector<std::string> validateWorldDef(const WorldDef& def);

/// Hertz-Mindlin parameters of every material pair, indexed [a * materialCount + b].
std::vector<MaterialPairParams> buildPairParams(const WorldDef& def);

/// Wall state from a def: coincident vertices welded, edge ids, initial pose applied later.
WallState makeWallState(const WallDef& def);

}  // namespace dem
