// Every number of the run watched (docs/output.md, "The status"): the runner stops with status
// `failed` when a body, a wall, a bond or the energy ledger holds a NaN or an infinity. The
// DEM's own check (StepStatus kStepNonFinite) covers the particles; these cover the rest.
#pragma once

#include <string>
#include <vector>

namespace dem {
class World;
}
namespace machine {
class Machine;
}

namespace app {

/// The first non-finite state of a machine body (pose, velocities) or of a DEM wall (pose,
/// the particles' force and torque on it), as "body 'arm': position = (nan, nan, nan) m";
/// empty when all are finite. Cheap: a few numbers per body and wall (checked every step).
std::string findNonFiniteBodyOrWall(const machine::Machine& machine, const dem::World& world);

/// The first intact bond with a non-finite load or strain energy, as "bond 12 (particles 3
/// and 4): ..."; empty when all are finite. Checked per series row: the pass over the bonds
/// runs only where the particles' forces or torques or the bonds' elastic energy, which every
/// intact bond's loads and energy enter, are not finite.
std::string findNonFiniteBond(const dem::World& world);

/// The first non-finite ledger term (`names[i]` for `values[i]`), or the residual; empty
/// when all are finite.
std::string findNonFiniteLedger(const std::vector<std::string>& names, const std::vector<double>& values,
                                double residual);

}  // namespace app
