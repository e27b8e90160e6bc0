// The message of a step that a check flagged (World::step, World::statusMessage), written from
// the figures the step keeps only when someone asks for it.
#include <cmath>
#include <sstream>

#include "dem/validate.h"
#include "dem/world_state.h"

namespace dem {

std::string statusDetailText(const WorldState::StatusFigures& f) {
  std::ostringstream detail;
  detail << "step " << f.stepCount << " (t = " << f.time << " s): ";
  if (f.status & kStepTooLarge) {
    detail << "time step " << f.dt << " s too large for the stiffest contact: dt*sqrt(k/m*) = " << f.stepPerPeriod
           << " > " << kMaxStepTimesContactFrequency << " (use dt <= "
           << kMaxStepTimesContactFrequency / std::sqrt(f.maxStiffnessPerMass) << " s); ";
  }
  if (f.status & kStepLargeOverlap) {
    detail << "overlap of " << 100.0 * f.maxOverlapRatio << " % of a sphere radius (limit " << 100.0 * kMaxOverlapRatio
           << " %): particles pass through each other or a wall; ";
  }
  if (f.status & kStepNonFinite) {
    detail << "a particle position or velocity is NaN or infinite; ";
  }
  return detail.str();
}

void settleStatusDetail(WorldState& s) {
  if (!s.lastStatusDetailPending) return;
  s.lastStatusDetail = statusDetailText(s.lastStatusFigures);
  s.lastStatusDetailPending = false;
}

}  // namespace dem
