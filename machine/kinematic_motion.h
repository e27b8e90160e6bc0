// Prescribed motions of kinematic bodies as closed-form functions of time; internal to the
// module (tests may include it).
#pragma once

#include <string>

#include "machine/types.h"

namespace machine::detail {

/// State of a kinematic part at one time, all in the world frame.
struct KinematicState {
  /// Pose of the part frame (unit: m).
  Pose pose;
  /// Velocity of the part frame's origin (unit: m/s).
  Eigen::Vector3d originVelocity = Eigen::Vector3d::Zero();
  /// Angular velocity (unit: rad/s).
  Eigen::Vector3d angularVelocity = Eigen::Vector3d::Zero();
  /// ConstantRotation: angle turned since t = 0 (unit: rad); 0 otherwise.
  double angle = 0.0;
};

/// Check a motion definition; `bodyName` labels the message. Throws MachineError.
void validateKinematicMotion(const KinematicMotionDef& motion, const std::string& bodyName);

/// The state at time t (unit: s) of a part that starts at `initialPose` (t = 0).
KinematicState evaluateKinematicMotion(const KinematicMotionDef& motion, const Pose& initialPose,
                                       double time);

}  // namespace machine::detail
