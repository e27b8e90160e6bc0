// This agridem was built without NLopt (libnlopt-cxx-dev was not found: tools/setup.sh
// installs it): `agridem calibrate` says so; sweeps work as ever.
#include <stdexcept>

#include "apps/study_run.h"

namespace app {

bool calibrateBuilt() { return false; }

int runCalibrate(const StudyDef&, CaseExecutor&, const StudyRunOptions&) {
  throw std::runtime_error("this agridem was built without NLopt (install libnlopt-cxx-dev, tools/setup.sh, "
                           "and build again): agridem calibrate is not available");
}

double studyObjective(const StudyDef&, const CaseResult&, const std::string&) {
  throw std::runtime_error("this agridem was built without NLopt: no calibration objective");
}

double studyObjective(const StudyDef&, const std::vector<CaseResult>&, const std::vector<std::string>&) {
  throw std::runtime_error("this agridem was built without NLopt: no calibration objective");
}

}  // namespace app
