// This agridem was built without MPI (OpenMPI was not found: tools/setup.sh installs it):
// `mpirun ... agridem sweep` is refused with that message; local jobs work as ever.
#include <stdexcept>

#include "apps/study_exec.h"

namespace app {

namespace {
[[noreturn]] void noMpi() {
  throw std::runtime_error("this agridem was built without MPI (install libopenmpi-dev and openmpi-bin, "
                           "tools/setup.sh, and build again); use --jobs N on one machine");
}
}  // namespace

bool mpiBuilt() { return false; }
std::pair<int, int> mpiStart(int*, char***) { noMpi(); }
std::unique_ptr<CaseExecutor> makeMpiExecutor(const ExecOptions&) { noMpi(); }
void mpiWorkerLoop(const ExecOptions&) { noMpi(); }
void mpiFinish(int) {}

}  // namespace app
