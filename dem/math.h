// Names over Eigen for the small fixed-size algebra of the DEM. This is the one dem header
// that other modules (machine/, coupling/) may use for their own vectors too.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dem {

using Vec3 = Eigen::Vector3d;       ///< 3-vector (unit and frame stated where used)
using Quat = Eigen::Quaterniond;    ///< unit quaternion: body frame -> world frame
using Mat3 = Eigen::Matrix3d;       ///< 3x3 matrix (inertia tensors: kg m^2)

/// Rigid transform of a frame: world = rotation * local + position.
struct Transform {
  Vec3 position = Vec3::Zero();            ///< origin of the frame in world (unit: m)
  Quat rotation = Quat::Identity();        ///< orientation of the frame in world
  Vec3 apply(const Vec3& local) const { return rotation * local + position; }
};

/// Quaternion of the rotation by the rotation vector `phi` (unit: rad), exact for any angle.
inline Quat quatFromRotationVector(const Vec3& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12) {
    // Second-order series keeps the map smooth through zero.
    Quat q(1.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z());
    return q.normalized();
  }
  return Quat(Eigen::AngleAxisd(angle, phi / angle));
}

}  // namespace dem
