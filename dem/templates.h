// Particle templates: mass, centre of mass and inertia of the union of a template's spheres.
#pragma once

#include "dem/world_state.h"

namespace dem {

/// Mass properties of the union of `def`'s spheres at `density` (unit: kg/m^3). A single
/// sphere is exact; a clump is integrated numerically: exactly along x through each column
/// of a columnsPerAxis^2 grid in (y, z) (relative error about 1e-5 at the default), once per
/// process for the same spheres, density and grid (kept: a run creates its World more than once).
TemplateProperties computeTemplateProperties(const TemplateDef& def, double density,
                                             int columnsPerAxis = 1200);

}  // namespace dem
