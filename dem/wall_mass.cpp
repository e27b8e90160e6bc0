// World's wall mass models (dem/types.h, WallMassModel): set, cleared and read; the contact
// law uses them in dem/walls.cpp (dem/wall_mass.h).
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dem/dem.h"
#include "dem/world_state.h"

namespace dem {

namespace {

// The first problem of `model`, or "" when it is fine.
std::string massModelProblem(const WallMassModel& model) {
  std::ostringstream out;
  if (!std::isfinite(model.inverseMass) || model.inverseMass < 0.0) {
    out << "inverseMass = " << model.inverseMass << " 1/kg: must be finite and >= 0";
  } else if (!model.referencePoint.allFinite()) {
    out << "referencePoint = (" << model.referencePoint.transpose() << ") m: must be finite";
  } else if (!model.inverseInertia.allFinite()) {
    out << "inverseInertia has a non-finite entry: must be finite";
  } else if ((model.inverseInertia - model.inverseInertia.transpose()).cwiseAbs().maxCoeff() >
             1e-9 * model.inverseInertia.cwiseAbs().maxCoeff()) {
    out << "inverseInertia is not symmetric: must be (an inverse inertia tensor is)";
  } else if ((model.inverseInertia.diagonal().array() < 0.0).any()) {
    out << "inverseInertia has a negative diagonal entry (" << model.inverseInertia.diagonal().transpose()
        << ") 1/(kg m^2): must be >= 0";
  }
  return out.str();
}

}  // namespace

void World::setWallMassModel(WallId wall, const WallMassModel& model) {
  WallState& w = m_state->walls.at(wall.index);
  const std::string problem = massModelProblem(model);
  if (!problem.empty()) throw std::invalid_argument("wall \"" + w.name + "\": mass model " + problem);
  w.massModel = model;
  w.hasMassModel = true;
}

void World::clearWallMassModel(WallId wall) {
  WallState& w = m_state->walls.at(wall.index);
  w.hasMassModel = false;
  w.massModel = WallMassModel{};
}

const WallMassModel* World::wallMassModel(WallId wall) const {
  const WallState& w = m_state->walls.at(wall.index);
  return w.hasMassModel ? &w.massModel : nullptr;
}

}  // namespace dem
