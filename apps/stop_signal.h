// SIGINT and SIGTERM for the agridem program (docs/cli.md, "Stopping a run"): the first asks
// the run to stop (it ends within a second, status `interrupted`), a second ends the program at
// once, removing its temporary files first. While a run has nothing on disk yet (its set-up:
// reading, building, checking), the first ends the program at once too: there is nothing to keep.
#pragma once

#include <atomic>

namespace app {

/// The stop request of this process: set by SIGINT and SIGTERM once installStopSignals() ran.
std::atomic<bool>& stopRequestFlag();

/// Installs the handlers of SIGINT and SIGTERM.
void installStopSignals();

/// While on (the set-up of a run), a stop signal ends the program at once with exit code 130
/// and the line "interrupted during set-up; nothing was written". The runner turns it off
/// before it creates anything in its output folder.
void setStopEndsProgram(bool on);

}  // namespace app
