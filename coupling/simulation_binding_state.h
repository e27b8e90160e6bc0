// Simulation::BindingState (internal to coupling/): what advance() keeps per bound body
// between calls; shared by coupling/simulation.cpp and the checkpoint
// (coupling/simulation_checkpoint.cpp).
#pragma once

#include "coupling/simulation.h"

namespace coupling {

// Per binding: the step-averaged DEM wrenches of the last two machine steps (the prediction
// needs both), the one applied to the machine for the last step.
struct Simulation::BindingState {
  BodyWrench last;      // average over the DEM steps of the last advance(), torque about lastCentre
  BodyWrench previous;  // the same, one advance() earlier, torque about previousCentre
  dem::Vec3 lastCentre = dem::Vec3::Zero();      // centre of mass at the end of the last advance() (m)
  dem::Vec3 previousCentre = dem::Vec3::Zero();  // the same, one advance() earlier (m)
  BodyWrench applied;   // handed to the machine in the last advance()
  // Scratch of advance(), kept here so that a step allocates nothing.
  RigidState start;     // body state at T
  RigidState end;       // body state at T + H
  BodyWrench sum;       // sum over this advance()'s DEM steps
};

}  // namespace coupling
