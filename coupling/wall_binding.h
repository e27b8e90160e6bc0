// The binding of a machine body to a DEM wall: the wall is the body's mesh in the BODY frame
// (origin at the centre of mass, principal axes), so the wall pose is the body pose exactly,
// and the torque the DEM reports about the wall-frame origin is the torque about the centre of
// mass that the machine takes. Also the rigid motion of a wall between two machine steps
// (sub-cycling, docs/coupling.md).
//
// Frames: "world" unless stated; "body" = the machine body frame (machine::Machine::bodyPose);
// "part" = the mesh's own frame (machine::Machine::partPose).
#pragma once

#include "coupling/error.h"
#include "dem/dem.h"
#include "dem/math.h"
#include "dem/types.h"
#include "machine/machine.h"
#include "machine/types.h"

namespace coupling {

/// How the machine integrates a body; it fixes at which time the velocity the machine
/// reports holds, and so how the coupling feeds the body (docs/coupling.md, "Timing").
enum class BodyIntegration {
  /// Static and kinematic bodies: pose and velocity prescribed in closed form at the machine
  /// time; the applied wrench moves nothing (it is the load-cell reading and the drive work).
  Prescribed,
  /// Hinged bodies with machine::HingeIntegrator::Exact: velocity Verlet on the hinge angle,
  /// the applied wrench held over the step; the reported velocity holds at the end of the step.
  VelocityVerlet,
  /// Free bodies and Bullet-constraint hinges: Bullet's semi-implicit Euler (v += a dt, then
  /// x += v dt). The reported velocity is the mean velocity over the step just taken, i.e.
  /// the velocity half a step before the reported pose.
  SemiImplicitEuler,
};

/// The integration a body of this definition gets from machine::Machine.
BodyIntegration bodyIntegration(const machine::BodyDef& def);

/// Rigid motion of a frame at one instant.
struct RigidState {
  dem::Transform pose;                                   ///< frame -> world
  dem::Vec3 linearVelocity = dem::Vec3::Zero();          ///< of the frame origin (unit: m/s, world)
  dem::Vec3 angularVelocity = dem::Vec3::Zero();         ///< (unit: rad/s, world)
};

/// What the normal (and tangential) dashpot of a contact between a particle and a bound body's
/// wall takes for the body's mass (docs/coupling.md, "Restitution against a body of finite mass").
enum class WallDampingMass {
  /// The body's effective mass at the contact point along the normal (its mass and its inertia
  /// about the hinge or the centre of mass): the restitution against a pendulum or a free body of
  /// any mass is the one asked for. The default.
  Body,
  /// Infinite mass, the particle's mass alone (EDEM's reading, kept for comparison): against a
  /// body of effective mass m_w the restitution comes out lower than asked for.
  Infinite,
};

/// A bound body's inertia as its wall's contacts see it, fixed at creation (bodyInertia); the
/// dem::WallMassModel of each instant follows from it and the body's pose (wallMassModelAt).
struct BodyInertia {
  enum class Kind {
    Infinite,  ///< static and kinematic bodies, or WallDampingMass::Infinite: no model
    Hinge,     ///< dynamic on a hinge: turns about the fixed axis only
    Free,      ///< dynamic, free: translates and turns
  };
  Kind kind = Kind::Infinite;
  double inverseMass = 0.0;                           ///< Free: 1/M (unit: 1/kg)
  dem::Mat3 inverseInertiaBody = dem::Mat3::Zero();   ///< Free: I^-1 about the COM, body axes (unit: 1/(kg m^2))
  dem::Vec3 hingePivot = dem::Vec3::Zero();           ///< Hinge: a point on the axis (unit: m, world)
  dem::Vec3 hingeAxis = dem::Vec3::Zero();            ///< Hinge: unit axis (world)
  double hingeInverseMoment = 0.0;                    ///< Hinge: 1/I_a about the axis (unit: 1/(kg m^2))
};

/// The inertia of `body` for its wall's contacts: Infinite for static and kinematic bodies and
/// for WallDampingMass::Infinite; otherwise the hinge's axis, pivot and moment, or the free
/// body's mass and inverse inertia in its principal (body) axes.
BodyInertia bodyInertia(const machine::Machine& machine, machine::BodyIndex body, WallDampingMass damping);

/// The wall's mass model with the body frame at `state.pose` (dem/types.h, WallMassModel):
/// Hinge: inverseMass 0, reference point the pivot, inverse inertia a a^T / I_a. Free:
/// inverseMass 1/M, reference point the centre of mass (the body frame's origin), inverse
/// inertia R I^-1 R^T (R: the body frame's rotation). Kind::Infinite has no model (false).
bool wallMassModelAt(const BodyInertia& inertia, const RigidState& state, dem::WallMassModel& out);

/// A machine body bound to a DEM wall. Plain data, owned by coupling::Simulation.
struct WallBinding {
  machine::BodyIndex body = -1;                          ///< index in the Machine
  dem::WallId wall;                                      ///< the wall in the dem::World
  BodyIntegration integration = BodyIntegration::Prescribed;  ///< from the body's BodyDef
  BodyInertia inertia;                                   ///< for the contacts' damping mass
};

/// The pose of a machine::Pose as a dem::Transform (same frame, same meaning).
dem::Transform toTransform(const machine::Pose& pose);

/// The body frame's pose (centre of mass, principal axes) and twist of `body` as the machine
/// reports them now. For a SemiImplicitEuler body the velocities are the mean over the last
/// machine step (see BodyIntegration).
RigidState bodyState(const machine::Machine& machine, machine::BodyIndex body);

/// The DEM wall of a machine body: the body's mesh with its vertices transformed from the part
/// frame into the body (COM) frame (unit: m), the same triangles, `material` (index into the
/// dem::WorldDef materials), the body's name, and initialPose = bodyPose at the time of the
/// call. Throws CouplingError if the body has no triangles (naming the body).
dem::WallDef makeWallDef(const machine::Machine& machine, machine::BodyIndex body, int material);

/// Rigid motion between two states `duration` (unit: s, > 0) apart, at `fraction` in [0, 1]
/// of the interval. The origin follows the cubic Hermite curve through both positions with
/// both end velocities; the orientation is q(s) = exp(phi(s)) q_start with phi(s) the cubic
/// Hermite curve of the rotation vector from phi(0) = 0 to phi(1) = log(q_end q_start^-1),
/// with end slopes duration * omega_start and duration * J(phi_1)^-1 omega_end (J: the left
/// Jacobian of SO(3)). The returned velocities are the exact time derivatives of that path
/// (angular velocity J(phi(s)) dphi/dt), so the work the DEM computes with them belongs to the
/// motion it sees. fraction 0 and 1 return the end states exactly.
RigidState interpolateRigidMotion(const RigidState& start, const RigidState& end, double duration,
                                  double fraction);

/// Places `wall` at `state` for the next dem::World::step (pose and velocities, world frame).
void setWallState(dem::World& world, dem::WallId wall, const RigidState& state);

/// Left Jacobian of SO(3) at the rotation vector phi (unit: rad): the angular velocity of
/// exp(phi(t)) q0 is J(phi) dphi/dt (world frame).
dem::Mat3 so3LeftJacobian(const dem::Vec3& phi);
/// Inverse of so3LeftJacobian, for |phi| < 2 pi.
dem::Mat3 so3LeftJacobianInverse(const dem::Vec3& phi);
/// Rotation vector (unit: rad, |phi| <= pi) of the unit quaternion q: q = exp(phi).
dem::Vec3 rotationVectorOf(const dem::Quat& q);

}  // namespace coupling
