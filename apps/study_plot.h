// The plots a study writes at its end (DIR/plots/*.svg, docs/studies.md §2): each output
// against each numeric varied key, and a calibration's convergence. Plain SVG, so that they
// need nothing beyond agridem itself; tools/plot_study.py draws the same as PNG.
#pragma once

#include <string>
#include <vector>

#include "apps/study.h"

namespace app {

/// Writes DIR/plots/<output>__vs__<key>.svg for every output and every numeric varied key (one
/// line per value of the other key when there are two keys), and DIR/plots/convergence.svg when
/// `withObjective` (objective and best so far per case, log scale). Returns the files written.
/// Throws OutputError.
std::vector<std::string> writeStudyPlots(const StudyDef& study, const std::string& dir,
                                         const std::vector<CaseResult>& rows, bool withObjective);

}  // namespace app
