// Plain definitions of machine parts: bodies, prescribed motions, hinge joints. SI units,
// world frame unless a field says otherwise. No Bullet or assimp type appears here.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "machine/error.h"
#include "machine/mesh_import.h"

namespace machine {

/// Position of a body in Machine's dense body array, returned by Machine::addBody. Valid for
/// the lifetime of the Machine (bodies are never removed).
using BodyIndex = int;

/// A rigid transform: maps a point x given in the local frame to position + orientation * x
/// in the world frame.
struct Pose {
  /// Origin of the local frame (unit: m, world frame).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  /// Orientation of the local frame's axes in the world frame (unit quaternion).
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();

  /// A point given in the local frame, in the world frame (unit: m).
  Eigen::Vector3d transformPoint(const Eigen::Vector3d& localPoint) const {
    return position + orientation * localPoint;
  }
  /// Composition: the pose of frame c in world, where this is frame b in world and
  /// `childInThis` is c in b.
  Pose operator*(const Pose& childInThis) const {
    return Pose{transformPoint(childInThis.position),
                (orientation * childInThis.orientation).normalized()};
  }
  /// The inverse transform (world in local).
  Pose inverse() const {
    const Eigen::Quaterniond inv = orientation.conjugate();
    return Pose{-(inv * position), inv};
  }
};

/// How a body moves.
enum class MotionType {
  Static,     ///< Never moves (supports, the fixing unit of the cutting rig).
  Kinematic,  ///< Moves as prescribed by KinematicMotionDef, whatever the forces (crosshead).
  Dynamic,    ///< Moved by gravity, applied forces and its joint (the Charpy flywheel arm).
};

/// The prescribed law of a kinematic body.
enum class KinematicMotionType {
  /// Part origin moves at `velocity`; orientation fixed.
  ConstantVelocity,
  /// Velocity of the part origin interpolated linearly between (times[i], values[i]) (unit:
  /// m/s), held at values.front() before times.front() and at values.back() after
  /// times.back(); the displacement is its exact integral from t = 0.
  PiecewiseLinearVelocity,
  /// Displacement of the part origin from its initial position interpolated linearly between
  /// (times[i], values[i]) (unit: m), held constant outside [times.front(), times.back()];
  /// the velocity is the slope of the segment that starts at t.
  PiecewiseLinearPosition,
  /// Rotation at `angularSpeed` about `axis` through `point`: every point of the part turns
  /// about that line.
  ConstantRotation,
};

/// Prescribed motion of a kinematic body, as a function of the machine time t (unit: s, t = 0
/// when the Machine is created). Applied to the part frame's initial pose in BodyDef.
struct KinematicMotionDef {
  /// Which law below applies.
  KinematicMotionType type = KinematicMotionType::ConstantVelocity;
  /// ConstantVelocity: velocity of the part (unit: m/s, world frame).
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  /// Piecewise laws: breakpoint times (unit: s), strictly increasing, at least one.
  std::vector<double> times;
  /// Piecewise laws: velocities (unit: m/s) or displacements (unit: m) at `times`, world frame;
  /// same length as `times`.
  std::vector<Eigen::Vector3d> values;
  /// ConstantRotation: direction of the rotation axis (world frame, any non-zero length).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  /// ConstantRotation: a point on the axis (unit: m, world frame).
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  /// ConstantRotation: angular speed about `axis`, right-hand rule (unit: rad/s).
  double angularSpeed = 0.0;
};

/// How a dynamic body is held.
enum class JointType {
  Free,   ///< Six degrees of freedom, integrated by Bullet.
  Hinge,  ///< One rotation about a fixed axis in the world (a pendulum).
};

/// Which integrator moves a hinged body (see docs/machine.md, "The hinge").
enum class HingeIntegrator {
  /// 1-DOF rigid rotation about the fixed axis, velocity Verlet under gravity and the applied
  /// torque; the Bullet body is placed from the hinge angle every step. Conserves energy to
  /// O(dt^2) without drift (G13). The default.
  Exact,
  /// Bullet's btHingeConstraint and sequential-impulse solver. Drifts in energy (measured in
  /// docs/machine.md); kept for comparison.
  BulletConstraint,
};

/// A revolute joint that fixes a dynamic body to the world.
struct HingeDef {
  /// A point on the hinge axis (unit: m, world frame).
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  /// Direction of the hinge axis (world frame, any non-zero length); angles and angular
  /// velocities about the hinge use the right-hand rule about it.
  Eigen::Vector3d axis = Eigen::Vector3d::UnitY();
  /// Start angle (unit: rad): the body starts at its BodyDef pose turned by this angle about
  /// the axis. With the part drawn hanging, this is the release angle alpha of ISO 148.
  double initialAngle = 0.0;
  /// Start angular velocity about the axis (unit: rad/s). For a given tip speed v at striker
  /// radius l_s use v / l_s (pendulumAngularSpeedForTipSpeed).
  double initialAngularVelocity = 0.0;
  /// Integrator for the joint.
  HingeIntegrator integrator = HingeIntegrator::Exact;
};

/// Where a dynamic body's mass properties come from.
enum class MassSource {
  FromDensity,  ///< computeMassProperties(mesh, density): the mesh must be closed.
  Given,        ///< mass, localCenterOfMass and inertiaAboutCom below.
};

/// Everything needed to add one rigid part to a Machine. Copied by Machine::addBody.
struct BodyDef {
  /// Name used in messages and output.
  std::string name;
  /// Shape (unit: m) in the part's own frame. May be empty for a body the DEM does not touch.
  TriangleMesh mesh;
  /// Pose of the part frame in the world at t = 0 (before a hinge's initialAngle is applied).
  Pose pose;
  /// How the body moves.
  MotionType motion = MotionType::Static;
  /// Kinematic bodies: the prescribed motion.
  KinematicMotionDef kinematic;
  /// Dynamic bodies: where mass properties come from.
  MassSource massSource = MassSource::FromDensity;
  /// MassSource::FromDensity: material density (unit: kg/m^3).
  double density = 7850.0;
  /// MassSource::Given: mass (unit: kg), > 0.
  double mass = 0.0;
  /// MassSource::Given: centre of mass (unit: m, part frame).
  Eigen::Vector3d localCenterOfMass = Eigen::Vector3d::Zero();
  /// MassSource::Given: inertia tensor about the centre of mass (unit: kg m^2, part-frame
  /// axes); symmetric positive definite.
  Eigen::Matrix3d inertiaAboutCom = Eigen::Matrix3d::Identity();
  /// Dynamic bodies: free or hinged.
  JointType joint = JointType::Free;
  /// JointType::Hinge: the joint.
  HingeDef hinge;
  /// Free dynamic bodies: initial velocity of the centre of mass (unit: m/s, world frame).
  Eigen::Vector3d initialLinearVelocity = Eigen::Vector3d::Zero();
  /// Free dynamic bodies: initial angular velocity (unit: rad/s, world frame).
  Eigen::Vector3d initialAngularVelocity = Eigen::Vector3d::Zero();
};

/// Settings of the multibody world.
struct MachineDef {
  /// Gravitational acceleration (unit: m/s^2, world frame).
  Eigen::Vector3d gravity{0.0, 0.0, -9.80665};
  /// Iterations of Bullet's sequential-impulse solver (only Bullet-solved joints use it).
  int solverIterations = 50;
  /// Bullet's error-reduction parameter for joints (unit: 1).
  double jointErp = 0.2;
  /// Bullet split impulse (position correction without adding momentum).
  bool splitImpulse = true;
};

}  // namespace machine
