// Prescribed motions: exact positions and velocities at any time, so a kinematic body never
// accumulates drift from step to step.
#include "machine/kinematic_motion.h"

#include <algorithm>
#include <cmath>

#include "machine/mesh_internal.h"

namespace machine::detail {

namespace {

// Linear interpolation of values at `time` on segment [i, i + 1].
Eigen::Vector3d lerp(const KinematicMotionDef& m, std::size_t i, double time) {
  const double s = (time - m.times[i]) / (m.times[i + 1] - m.times[i]);
  return m.values[i] + s * (m.values[i + 1] - m.values[i]);
}

// Index of the segment [times[i], times[i+1]) that holds `time`; times.size() - 1 at or after
// the end, and `time` is known to be >= times.front().
std::size_t segmentOf(const KinematicMotionDef& m, double time) {
  std::size_t i = 0;
  while (i + 1 < m.times.size() && time >= m.times[i + 1]) ++i;
  return i;
}

// Exact integral from 0 to `time` of the piecewise-linear velocity (held constant outside the
// breakpoints): trapezoids over whole segments plus the part of the current one.
Eigen::Vector3d integrateVelocity(const KinematicMotionDef& m, double time) {
  const double t0 = m.times.front();
  // Before the first breakpoint the velocity is values.front(), also for negative t0.
  if (time <= t0) return m.values.front() * time;
  Eigen::Vector3d displacement = m.values.front() * t0;
  for (std::size_t i = 0; i + 1 < m.times.size(); ++i) {
    const double a = m.times[i];
    const double b = std::min(m.times[i + 1], time);
    if (b <= a) break;
    displacement += 0.5 * (b - a) * (m.values[i] + lerp(m, i, b));
    if (time <= m.times[i + 1]) return displacement;
  }
  return displacement + m.values.back() * (time - m.times.back());
}

}  // namespace

void validateKinematicMotion(const KinematicMotionDef& motion, const std::string& bodyName) {
  const std::string where = "body \"" + bodyName + "\": kinematic.";
  switch (motion.type) {
    case KinematicMotionType::ConstantVelocity:
      if (!motion.velocity.allFinite()) {
        throw MachineError(where + "velocity is not finite: must be a finite vector in m/s");
      }
      return;
    case KinematicMotionType::ConstantRotation:
      if (!motion.axis.allFinite() || motion.axis.norm() == 0.0) {
        throw MachineError(where + "axis has length " + numberText(motion.axis.norm()) +
                           ": must be a finite, non-zero vector");
      }
      if (!motion.point.allFinite() || !std::isfinite(motion.angularSpeed)) {
        throw MachineError(where + "point or angularSpeed is not finite: must be finite");
      }
      return;
    case KinematicMotionType::PiecewiseLinearVelocity:
    case KinematicMotionType::PiecewiseLinearPosition:
      break;
  }
  if (motion.times.empty() || motion.times.size() != motion.values.size()) {
    throw MachineError(where + "times has " + std::to_string(motion.times.size()) +
                       " entries and values " + std::to_string(motion.values.size()) +
                       ": need at least one breakpoint and equal lengths");
  }
  for (std::size_t i = 0; i < motion.times.size(); ++i) {
    if (!std::isfinite(motion.times[i]) || !motion.values[i].allFinite()) {
      throw MachineError(where + "breakpoint " + std::to_string(i) + " is not finite: times and values must be finite");
    }
    if (i > 0 && !(motion.times[i] > motion.times[i - 1])) {
      throw MachineError(where + "times[" + std::to_string(i) + "] = " + numberText(motion.times[i]) +
                         " s: must be greater than times[" + std::to_string(i - 1) + "] = " +
                         numberText(motion.times[i - 1]) + " s");
    }
  }
}

KinematicState evaluateKinematicMotion(const KinematicMotionDef& m, const Pose& initialPose,
                                       double time) {
  KinematicState state;
  state.pose = initialPose;
  switch (m.type) {
    case KinematicMotionType::ConstantVelocity:
      state.pose.position = initialPose.position + m.velocity * time;
      state.originVelocity = m.velocity;
      break;
    case KinematicMotionType::PiecewiseLinearVelocity: {
      state.pose.position = initialPose.position + integrateVelocity(m, time);
      if (time <= m.times.front()) {
        state.originVelocity = m.values.front();
      } else {
        const std::size_t i = segmentOf(m, time);
        state.originVelocity = i + 1 < m.times.size() ? lerp(m, i, time) : m.values.back();
      }
      break;
    }
    case KinematicMotionType::PiecewiseLinearPosition: {
      if (time <= m.times.front()) {
        state.pose.position = initialPose.position + m.values.front();
        // Velocity of the first segment exactly at its start; zero before it.
        if (time == m.times.front() && m.times.size() > 1) {
          state.originVelocity = (m.values[1] - m.values[0]) / (m.times[1] - m.times[0]);
        }
        break;
      }
      const std::size_t i = segmentOf(m, time);
      if (i + 1 < m.times.size()) {
        state.pose.position = initialPose.position + lerp(m, i, time);
        state.originVelocity = (m.values[i + 1] - m.values[i]) / (m.times[i + 1] - m.times[i]);
      } else {
        state.pose.position = initialPose.position + m.values.back();
      }
      break;
    }
    case KinematicMotionType::ConstantRotation: {
      const Eigen::Vector3d axis = m.axis.normalized();
      state.angle = m.angularSpeed * time;
      const Eigen::Quaterniond turn(Eigen::AngleAxisd(state.angle, axis));
      state.pose.position = m.point + turn * (initialPose.position - m.point);
      state.pose.orientation = (turn * initialPose.orientation).normalized();
      state.angularVelocity = m.angularSpeed * axis;
      state.originVelocity = state.angularVelocity.cross(state.pose.position - m.point);
      break;
    }
  }
  return state;
}

}  // namespace machine::detail
