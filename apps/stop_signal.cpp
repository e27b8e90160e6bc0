// SIGINT and SIGTERM (apps/stop_signal.h). The handler uses only async-signal-safe calls
// (atomics, write, unlink through removeTemporaryFilesNow, _exit).
#include "apps/stop_signal.h"

#include <unistd.h>

#include <csignal>

#include "apps/output_folder.h"
#include "apps/runner.h"

namespace app {
namespace {

std::atomic<bool> g_stopRequested{false};
std::atomic<bool> g_stopEndsProgram{false};

extern "C" void onStopSignal(int) {
  const bool again = g_stopRequested.exchange(true);
  if (!again && !g_stopEndsProgram.load()) return;  // the run stops itself after this step
  if (!again) {
    static const char kLine[] = "interrupted during set-up; nothing was written\n";
    ssize_t ignored = write(STDERR_FILENO, kLine, sizeof kLine - 1);
    (void)ignored;
  }
  // A second Ctrl-C (or SIGTERM): at once, but the temporary files go first, so that the
  // folder keeps only whole files.
  removeTemporaryFilesNow();
  _exit(kExitInterrupted);
}

}  // namespace

std::atomic<bool>& stopRequestFlag() { return g_stopRequested; }

void installStopSignals() {
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
}

void setStopEndsProgram(bool on) { g_stopEndsProgram.store(on); }

}  // namespace app
