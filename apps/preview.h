// `agridem preview`: a picture of the set-up before the run (docs/cli.md, "preview"). The
// geometry the set-up check sees (the parts' triangles in the world frame at t = 0 and, for a
// hinged test part, where it meets the specimen; the specimen's spheres) goes to a temporary
// JSON file that tools/preview.py draws with matplotlib into a PNG.
#pragma once

#include <iosfwd>
#include <string>

#include "apps/setup_check.h"

namespace app {

/// Writes `geometry` as the JSON that tools/preview.py reads (unit: m, world frame).
void writePreviewGeometry(const std::string& path, const std::string& scenarioName, const SetupFindings& geometry);

/// The Python interpreter that has matplotlib: $AGRIDEM_PYTHON if set (only that one), else
/// /usr/bin/python3 (Debian's), else the first python3 on PATH. Empty when none has it.
std::string findPythonWithMatplotlib();

/// Draws the set-up of `def` into `pngPath` (written under a temporary name, then renamed):
/// the check's findings (errors too: the picture is most useful then) go to `log`. Returns an
/// exit code of docs/cli.md: 0, or kExitOutput when no matplotlib is found or the picture
/// could not be written (the message says which). Throws ScenarioError for a scenario that
/// cannot be built.
int previewScenario(const ScenarioDef& def, const std::string& pngPath, std::ostream& log);

}  // namespace app
