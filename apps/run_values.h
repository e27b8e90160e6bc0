// Small conversions of the runner (apps/runner.cpp): the ledger as the result file's rows,
// motion names, durations for the progress line, a value read off the main curve.
#pragma once

#include <string>
#include <vector>

#include "coupling/energy_ledger.h"
#include "machine/types.h"

namespace app {

/// Names of the energy ledger terms in the result file (docs/output.md), in the order of
/// ledgerValues.
extern const std::vector<std::string> kEnergyTerms;

/// The ledger's terms (unit: J) in the order of kEnergyTerms.
std::vector<double> ledgerValues(const coupling::EnergyLedger& l);

/// "static", "kinematic" or "dynamic".
std::string motionName(machine::MotionType m);

/// hh:mm:ss of `seconds`; "--:--:--" when not finite or negative, "> 999999 h" from 999999 h on.
std::string formatDuration(double seconds);

/// Linear interpolation of column 1 at column 0 = target on the curve; NaN if never reached.
double valueAt(const std::vector<std::vector<double>>& curve, double target);

}  // namespace app
