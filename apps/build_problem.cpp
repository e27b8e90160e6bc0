// Locating the modules' build messages in the scenario (apps/build_problem.h).
#include "apps/build_problem.h"

#include "apps/yaml_tree.h"

namespace app {
namespace {

std::string located(const SourceRef& ref, const std::string& path) {
  return sourceLocation(ref.file, ref.line) + ": " + path + ": ";
}

}  // namespace

std::string buildProblemLocation(const ScenarioDef& def, BuildStage stage, const std::string& message) {
  const SourceRef whole{def.file, 1, ""};
  if (stage == BuildStage::ParticleSystem) {
    // dem/validate.cpp words the time-step check "timeStep = ...".
    if (message.find("timeStep") != std::string::npos && def.solver.timeStepRef.line > 0)
      return located(def.solver.timeStepRef, "solver.time_step");
    if (def.specimen.ref.line > 0) return located(def.specimen.ref, "specimen");
    return located(whole, "specimen");
  }
  // The machine names a body `body "arm"`, the coupling a part `parts[2] 'arm'` or `body "arm"`.
  for (const PartSpec& part : def.parts) {
    const bool named = message.find("\"" + part.name + "\"") != std::string::npos ||
                       message.find("'" + part.name + "'") != std::string::npos;
    if (named && part.meshRef.line > 0) return located(part.meshRef, "parts." + part.name);
  }
  return located(whole, "parts");
}

}  // namespace app
