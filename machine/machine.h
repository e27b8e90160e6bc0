// Machine facade: the rigid machine parts of a test rig in a Bullet world (double precision).
//
// Bodies are added from BodyDef and addressed by BodyIndex. The DEM computes all contacts:
// Bullet holds no collision shapes for the parts and detects no collisions (each body has an
// empty shape and a zero collision mask). Per coupled step the caller (coupling/) reads the
// part poses to place the walls, applies the wall reactions with applyForceTorque and calls
// step(dt). No damping and no sleeping on any body (model.md section 6).
//
// Frames. Each body has two frames: the part frame (the mesh's own frame, as drawn in CAD)
// and the body frame (origin at the centre of mass, axes along the principal axes of inertia:
// the frame Bullet integrates). partPose = bodyPose * (fixed part-in-body transform), so mesh
// vertices are placed exactly from the body with no drift. Static and kinematic bodies have no
// mass: their body frame is the part frame.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "machine/mesh_import.h"
#include "machine/types.h"

namespace machine {

namespace detail {
struct MachineState;  // machine/machine_state.h (internal)
}

/// The multibody world. Owns every body; not copyable, movable.
class Machine {
 public:
  /// An empty world with the given gravity and solver settings. Throws MachineError.
  explicit Machine(const MachineDef& def = {});
  ~Machine();
  Machine(Machine&&) noexcept;
  Machine& operator=(Machine&&) noexcept;
  Machine(const Machine&) = delete;
  Machine& operator=(const Machine&) = delete;

  /// Add a body; its definition is validated and copied. Throws MachineError (or
  /// MeshImportError for a density-based body whose mesh is open). Call before the first step.
  BodyIndex addBody(const BodyDef& def);

  /// Number of bodies added.
  int bodyCount() const;
  /// The body's name as given in BodyDef.
  const std::string& bodyName(BodyIndex body) const;
  /// The body's motion type.
  MotionType motionType(BodyIndex body) const;
  /// The body's mesh (unit: m, part frame); lives as long as the Machine.
  const TriangleMesh& mesh(BodyIndex body) const;
  /// First body with this name, or -1.
  BodyIndex findBody(const std::string& name) const;

  /// Advance the machine time by exactly one Bullet step of dt (unit: s, > 0): the wrenches
  /// applied since the last step act during it, kinematic bodies are set to their prescribed
  /// pose and velocity at the new time, hinged bodies are integrated. Never throws; a bad dt
  /// (not finite or <= 0) is ignored and counted in badStepCount().
  void step(double dt);
  /// Machine time (unit: s); 0 at construction, += dt per step.
  double time() const;
  /// Number of steps taken.
  long long stepCount() const;
  /// Calls of step() with a dt that was not finite and > 0 (ignored).
  long long badStepCount() const;

  /// Accumulate an external wrench for the next step: force (unit: N, world frame) acting at the
  /// centre of mass and torque about the centre of mass (unit: N m, world frame). Bullet clears
  /// forces after each step, so apply it again before every step. On static and kinematic
  /// bodies it does not change the motion but is recorded as the load-cell reading.
  void applyForceTorque(BodyIndex body, const Eigen::Vector3d& forceWorld,
                        const Eigen::Vector3d& torqueAboutComWorld);
  /// Total force applied with applyForceTorque during the last step (unit: N, world frame): for
  /// a kinematic crosshead, what its load cell reads (the force of the specimen on the tool).
  Eigen::Vector3d lastAppliedForce(BodyIndex body) const;
  /// Total torque about the centre of mass applied during the last step (unit: N m, world).
  Eigen::Vector3d lastAppliedTorque(BodyIndex body) const;

  /// Pose of the body frame (centre of mass, principal axes) in the world.
  Pose bodyPose(BodyIndex body) const;
  /// Pose of the part (mesh) frame in the world: bodyPose * partInBody.
  Pose partPose(BodyIndex body) const;
  /// The fixed pose of the part frame in the body frame.
  Pose partInBody(BodyIndex body) const;
  /// Mesh vertices placed in the world at the current pose (unit: m); `out` is resized.
  void worldVertices(BodyIndex body, std::vector<Eigen::Vector3d>& out) const;

  /// Centre of mass (unit: m, world frame); for static and kinematic bodies the part origin.
  Eigen::Vector3d centerOfMass(BodyIndex body) const;
  /// Velocity of the centre of mass (unit: m/s, world frame).
  Eigen::Vector3d linearVelocity(BodyIndex body) const;
  /// Angular velocity (unit: rad/s, world frame).
  Eigen::Vector3d angularVelocity(BodyIndex body) const;
  /// Velocity of a world point moving with the body (unit: m/s, world frame).
  Eigen::Vector3d pointVelocity(BodyIndex body, const Eigen::Vector3d& worldPoint) const;

  /// Mass (unit: kg); 0 for static and kinematic bodies.
  double mass(BodyIndex body) const;
  /// Inertia tensor about the centre of mass (unit: kg m^2, world axes, current orientation);
  /// zero for static and kinematic bodies.
  Eigen::Matrix3d inertiaAboutComWorld(BodyIndex body) const;
  /// Kinetic energy 1/2 m v^2 + 1/2 w.I w (unit: J); 0 for static and kinematic bodies.
  double kineticEnergy(BodyIndex body) const;
  /// Potential energy under the configured gravity, -m g.x_com (unit: J, zero at the world
  /// origin); 0 for static and kinematic bodies.
  double potentialEnergy(BodyIndex body) const;

  /// Hinged bodies: angle about the hinge axis from the BodyDef pose (unit: rad, right-hand
  /// rule, continuous over many turns for HingeIntegrator::Exact). 0 for other bodies.
  double hingeAngle(BodyIndex body) const;
  /// Hinged bodies: angular velocity about the hinge axis (unit: rad/s). 0 for other bodies.
  double hingeAngularVelocity(BodyIndex body) const;
  /// Hinged bodies: moment of inertia about the hinge axis, I_O (unit: kg m^2). 0 otherwise.
  double hingeMomentOfInertia(BodyIndex body) const;
  /// Hinged bodies: distance from the hinge axis to the centre of mass, d (unit: m).
  double hingePivotToCom(BodyIndex body) const;
  /// Hinged bodies: the hinge axis, unit length (world frame; fixed). Zero for other bodies.
  Eigen::Vector3d hingeAxis(BodyIndex body) const;
  /// Hinged bodies: the point on the hinge axis given in HingeDef::pivot (unit: m, world
  /// frame; fixed). Zero for other bodies.
  Eigen::Vector3d hingePivot(BodyIndex body) const;

  /// Kinematic bodies: displacement of the part origin from its position at t = 0 (unit: m,
  /// world frame): the crosshead travel. Zero for other bodies.
  Eigen::Vector3d drivePosition(BodyIndex body) const;
  /// Kinematic bodies: rotation angle of a ConstantRotation drive (unit: rad).
  double driveAngle(BodyIndex body) const;
  /// Kinematic bodies: work done by the drive on the body so far (unit: J): the drive holds the
  /// prescribed motion against the applied wrench, so per step it adds
  /// -(F.v + T.w) dt with v, w averaged over the step (trapezoid rule).
  double driveWork(BodyIndex body) const;
  /// Kinematic bodies: drive power in the last step, -(F.v + T.w) at the step's end (unit: W).
  double drivePower(BodyIndex body) const;

  /// Gravity (unit: m/s^2, world frame).
  Eigen::Vector3d gravity() const;

  /// Checkpoint (docs/machine.md, "Checkpoint"): the evolving state of every body (our record
  /// and Bullet's: transforms, velocities, wrenches applied for the coming step, drive and
  /// hinge figures) and the machine's time and step counts, as a byte blob.
  std::vector<uint8_t> saveState() const;
  /// Puts a saveState blob into this Machine, which must have the saved one's bodies (same
  /// count, names and motion types; built from the same definitions): it then steps on
  /// bit-identically. Throws MachineError and leaves the Machine as it was if the blob is not
  /// one, is corrupted, or does not fit.
  void restoreState(std::span<const uint8_t> blob);

 private:
  // The state as numbers, for saveState / restoreState (machine/machine.cpp); applyState
  // checks the bodies and throws MachineError before it changes anything.
  detail::MachineState captureState() const;
  void applyState(const detail::MachineState& state);

  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

/// Angular speed (unit: rad/s) that gives a tip at radius `strikerRadius` (unit: m) the speed
/// `tipSpeed` (unit: m/s): v / l_s.
double pendulumAngularSpeedForTipSpeed(double tipSpeed, double strikerRadius);

/// Release angle from the hanging position (unit: rad) for which a pendulum with moment of
/// inertia `inertiaAboutPivot` (I_O, unit: kg m^2), mass (unit: kg), pivot-to-COM distance
/// (d, unit: m) under `gravity` (unit: m/s^2) strikes at `tipSpeed` (unit: m/s) at radius
/// `strikerRadius` (l_s, unit: m): cos(alpha) = 1 - I_O (v/l_s)^2 / (2 m g d) (verification.md
/// section 0.6). Throws MachineError if the speed cannot be reached (alpha > 180 degrees).
double pendulumReleaseAngle(double inertiaAboutPivot, double mass, double pivotToCom,
                            double gravity, double tipSpeed, double strikerRadius);

}  // namespace machine
