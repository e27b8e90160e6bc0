// The evolving state of a Machine as plain numbers (internal to machine/): what
// Machine::captureState reads out of the bodies and Bullet, and Machine::applyState puts back;
// machine/machine_checkpoint.cpp turns it into bytes and back.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "machine/types.h"

namespace machine::detail {

/// One body: our record's state and its Bullet body's.
struct BodyState {
  std::string name;   ///< BodyDef::name, to check that the checkpoint fits
  uint8_t motion = 0; ///< MotionType, likewise
  Pose bodyPose;      ///< body (COM, principal axes) frame in the world
  /// linear velocity (m/s), angular velocity (rad/s), the wrench applied for the coming step
  /// and the last step's (N, N m), all world frame
  std::array<Eigen::Vector3d, 6> vectors;
  /// drive angle (rad), drive work (J), drive power (W), hinge angle (rad), hinge omega (rad/s)
  std::array<double, 5> numbers{};
  /// Bullet's world and interpolation transforms, as the rows of the basis then the origin: the
  /// 12 doubles themselves (a quaternion would not give the basis back to the bit)
  std::array<double, 12> worldTransform{}, interpolationTransform{};
  /// Bullet's linear and angular velocity, their interpolation copies, and the force and torque
  /// accumulated for the next step (world frame)
  std::array<Eigen::Vector3d, 6> bulletVectors;
};

struct MachineState {
  double time = 0.0;  ///< (unit: s)
  long long stepCount = 0;
  long long badStepCount = 0;
  std::vector<BodyState> bodies;
};

}  // namespace machine::detail
