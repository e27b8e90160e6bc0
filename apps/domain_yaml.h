// The scenario reader's part for the domain keys of `solver:` (docs/scenarios.md):
// `solver.domain: {min: [x, y, z], max: [x, y, z]}` (lengths with units) and
// `solver.max_removed_fraction`. Internal to apps/scenario_yaml.cpp; no yaml-cpp type.
#pragma once

#include "apps/map_reader.h"
#include "apps/scenario.h"

namespace app::yaml_detail {

/// Reads solver.domain and solver.max_removed_fraction from the `solver` map `r` into `s`;
/// a bad value (not three lengths, min not below max on an axis) is a problem of `problems`
/// naming the file, line, key, value and rule. That the specimen lies inside is checked when
/// the specimen is built (apps/domain.h).
void readSolverDomain(MapReader& r, SolverSpec& s, Problems& problems);

}  // namespace app::yaml_detail
