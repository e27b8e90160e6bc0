// Where in the scenario a problem belongs that the modules find only while the model is built
// from it (the DEM's definition check, the machine's bodies, the coupling), so that their
// messages name a file, a line and a key like the loader's: "cut.yaml:52: solver.time_step:
// the particle system is invalid: ... timeStep = 5e-05 s: must be <= ...".
#pragma once

#include <string>

#include "apps/scenario.h"

namespace app {

/// Which module found the problem.
enum class BuildStage { ParticleSystem, Machine, Coupling };

/// "file:line: key.path: " for a message of `stage`: the time step's line for a DEM message
/// about the time step, else the specimen's; the part a machine or coupling message names
/// (`body "arm"`, `parts[2] 'arm'`) at its mesh line, else the file's first line.
std::string buildProblemLocation(const ScenarioDef& def, BuildStage stage, const std::string& message);

}  // namespace app
