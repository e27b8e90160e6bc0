// The scenario reader's part for the cut's phase keys of `test:` (docs/scenarios.md, `test`):
// `test.edge` (the blade edge in the part's frame), `test.blade_depth`, `test.end` and
// `test.full_pass_margin`. Internal to apps/scenario_yaml.cpp; no yaml-cpp type.
#pragma once

#include "apps/map_reader.h"
#include "apps/scenario.h"

namespace app::yaml_detail {

/// Reads the phase keys from the `test` map `r` (its node `n`) into `t`, whose kind, part and
/// direction are read already; `specimen` is the scenario's (read before the test). A bad
/// value or a key that does not fit the others is a problem of `problems` naming the file,
/// line, key, value and rule.
void readCutPhaseKeys(MapReader& r, const YamlNode& n, const SpecimenSpec& specimen, TestSpec& t, Problems& problems);

}  // namespace app::yaml_detail
