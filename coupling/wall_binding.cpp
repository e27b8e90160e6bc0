// Machine body <-> DEM wall: the mesh in the body frame, the body state as a wall state, and
// the rigid motion of a wall between two machine steps.
#include "coupling/wall_binding.h"

#include <cmath>
#include <string>

namespace coupling {

namespace {

/// [v]x: the matrix of the cross product v x (.).
dem::Mat3 crossMatrix(const dem::Vec3& v) {
  dem::Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

}  // namespace

BodyIntegration bodyIntegration(const machine::BodyDef& def) {
  if (def.motion != machine::MotionType::Dynamic) return BodyIntegration::Prescribed;
  if (def.joint == machine::JointType::Hinge && def.hinge.integrator == machine::HingeIntegrator::Exact) {
    return BodyIntegration::VelocityVerlet;
  }
  return BodyIntegration::SemiImplicitEuler;
}

BodyInertia bodyInertia(const machine::Machine& machine, machine::BodyIndex body, WallDampingMass damping) {
  BodyInertia inertia;
  if (damping == WallDampingMass::Infinite || machine.motionType(body) != machine::MotionType::Dynamic) {
    return inertia;
  }
  const double hingeMoment = machine.hingeMomentOfInertia(body);
  if (hingeMoment > 0.0) {
    // Bullet-constraint hinges too: the constraint lets the body turn about the axis only.
    inertia.kind = BodyInertia::Kind::Hinge;
    inertia.hingePivot = machine.hingePivot(body);
    inertia.hingeAxis = machine.hingeAxis(body);
    inertia.hingeInverseMoment = 1.0 / hingeMoment;
    return inertia;
  }
  // Free: the inertia about the COM in the body (principal) axes, R^T I_world R, is fixed.
  inertia.kind = BodyInertia::Kind::Free;
  inertia.inverseMass = 1.0 / machine.mass(body);
  const dem::Mat3 r = toTransform(machine.bodyPose(body)).rotation.toRotationMatrix();
  const dem::Mat3 inertiaBody = r.transpose() * machine.inertiaAboutComWorld(body) * r;
  inertia.inverseInertiaBody = inertiaBody.inverse();
  inertia.inverseInertiaBody = 0.5 * (inertia.inverseInertiaBody + inertia.inverseInertiaBody.transpose()).eval();
  return inertia;
}

bool wallMassModelAt(const BodyInertia& inertia, const RigidState& state, dem::WallMassModel& out) {
  switch (inertia.kind) {
    case BodyInertia::Kind::Infinite: return false;
    case BodyInertia::Kind::Hinge:
      out.inverseMass = 0.0;
      out.referencePoint = inertia.hingePivot;
      out.inverseInertia = inertia.hingeInverseMoment * (inertia.hingeAxis * inertia.hingeAxis.transpose());
      return true;
    case BodyInertia::Kind::Free: {
      const dem::Mat3 r = state.pose.rotation.normalized().toRotationMatrix();
      out.inverseMass = inertia.inverseMass;
      out.referencePoint = state.pose.position;
      out.inverseInertia = r * inertia.inverseInertiaBody * r.transpose();
      out.inverseInertia = 0.5 * (out.inverseInertia + out.inverseInertia.transpose()).eval();
      return true;
    }
  }
  return false;
}

dem::Transform toTransform(const machine::Pose& pose) {
  dem::Transform t;
  t.position = pose.position;
  t.rotation = pose.orientation.normalized();
  return t;
}

RigidState bodyState(const machine::Machine& machine, machine::BodyIndex body) {
  RigidState s;
  s.pose = toTransform(machine.bodyPose(body));
  s.linearVelocity = machine.linearVelocity(body);
  s.angularVelocity = machine.angularVelocity(body);
  return s;
}

dem::WallDef makeWallDef(const machine::Machine& machine, machine::BodyIndex body, int material) {
  const machine::TriangleMesh& mesh = machine.mesh(body);
  if (mesh.triangles.empty()) {
    throw CouplingError("body \"" + machine.bodyName(body) + "\": mesh has 0 triangles: a body bound to a DEM "
                        "wall needs a triangle mesh");
  }
  // Part frame -> body frame: the fixed transform the machine keeps (partPose = bodyPose *
  // partInBody), so the wall placed at bodyPose puts every vertex where partPose puts it.
  const machine::Pose partInBody = machine.partInBody(body);
  dem::WallDef wall;
  wall.name = machine.bodyName(body);
  wall.material = material;
  wall.localVertices.reserve(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) wall.localVertices.push_back(partInBody.transformPoint(v));
  wall.triangles = mesh.triangles;
  wall.initialPose = toTransform(machine.bodyPose(body));
  return wall;
}

dem::Mat3 so3LeftJacobian(const dem::Vec3& phi) {
  const double angle = phi.norm();
  const dem::Mat3 k = crossMatrix(phi);
  if (angle < 1e-6) {
    // Series: J = I + K/2 + K^2/6 + O(angle^3).
    return dem::Mat3::Identity() + 0.5 * k + (1.0 / 6.0) * k * k;
  }
  const double a2 = angle * angle;
  return dem::Mat3::Identity() + ((1.0 - std::cos(angle)) / a2) * k + ((angle - std::sin(angle)) / (a2 * angle)) * k * k;
}

dem::Mat3 so3LeftJacobianInverse(const dem::Vec3& phi) {
  const double angle = phi.norm();
  const dem::Mat3 k = crossMatrix(phi);
  if (angle < 1e-6) {
    // Series: J^-1 = I - K/2 + K^2/12 + O(angle^4).
    return dem::Mat3::Identity() - 0.5 * k + (1.0 / 12.0) * k * k;
  }
  const double a2 = angle * angle;
  const double c = 1.0 / a2 - (1.0 + std::cos(angle)) / (2.0 * angle * std::sin(angle));
  return dem::Mat3::Identity() - 0.5 * k + c * k * k;
}

dem::Vec3 rotationVectorOf(const dem::Quat& qIn) {
  dem::Quat q = qIn.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // the shorter way round: angle in [0, pi]
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();        // angle ~ 2 s
  const double angle = 2.0 * std::atan2(s, q.w());
  return (angle / s) * q.vec();
}

RigidState interpolateRigidMotion(const RigidState& start, const RigidState& end, double duration,
                                  double fraction) {
  if (fraction <= 0.0) return start;
  if (fraction >= 1.0) return end;
  const double s = fraction, s2 = s * s, s3 = s2 * s;
  // Cubic Hermite basis on [0, 1] and its derivative.
  const double h00 = 2.0 * s3 - 3.0 * s2 + 1.0, h10 = s3 - 2.0 * s2 + s;
  const double h01 = -2.0 * s3 + 3.0 * s2, h11 = s3 - s2;
  const double d00 = 6.0 * s2 - 6.0 * s, d10 = 3.0 * s2 - 4.0 * s + 1.0;
  const double d01 = -6.0 * s2 + 6.0 * s, d11 = 3.0 * s2 - 2.0 * s;
  const double h = duration;

  RigidState out;
  // Origin: Hermite through both positions with both end velocities.
  out.pose.position = h00 * start.pose.position + h10 * h * start.linearVelocity + h01 * end.pose.position +
                      h11 * h * end.linearVelocity;
  out.linearVelocity = (d00 * start.pose.position + d01 * end.pose.position) / h + d10 * start.linearVelocity +
                       d11 * end.linearVelocity;

  // Orientation: Hermite on the rotation vector relative to the start orientation. For a
  // rotation about a fixed axis (a hinge) phi stays on the axis, J is the identity on it, and
  // this is the Hermite curve of the angle.
  const dem::Quat q0 = start.pose.rotation.normalized();
  const dem::Vec3 phi1 = rotationVectorOf(end.pose.rotation.normalized() * q0.conjugate());
  const dem::Vec3 slope0 = h * start.angularVelocity;
  const dem::Vec3 slope1 = h * (so3LeftJacobianInverse(phi1) * end.angularVelocity);
  const dem::Vec3 phi = h10 * slope0 + h01 * phi1 + h11 * slope1;
  const dem::Vec3 phiRate = (d10 * slope0 + d01 * phi1 + d11 * slope1) / h;
  out.pose.rotation = (dem::quatFromRotationVector(phi) * q0).normalized();
  out.angularVelocity = so3LeftJacobian(phi) * phiRate;
  return out;
}

void setWallState(dem::World& world, dem::WallId wall, const RigidState& state) {
  world.setWallState(wall, state.pose, state.linearVelocity, state.angularVelocity);
}

}  // namespace coupling
