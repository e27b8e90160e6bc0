// Machine: the Bullet world (double precision) and the bookkeeping around it. Bullet types and
// the btVector3 <-> Eigen conversions live only in this file.
#include "machine/machine.h"

#include <array>
#include <cmath>
#include <numbers>
#include <utility>

#include <Eigen/Eigenvalues>

#include <btBulletDynamicsCommon.h>

#include "machine/kinematic_motion.h"
#include "machine/machine_state.h"
#include "machine/mesh_internal.h"

namespace machine {

namespace {

btVector3 toBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d toEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

btTransform toBt(const Pose& pose) {
  const Eigen::Quaterniond& q = pose.orientation;
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), toBt(pose.position));
}
Pose toPose(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  return Pose{toEigen(t.getOrigin()), Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized()};
}

// Rotation angle (unit: rad, in (-pi, pi]) of the unit quaternion q about the unit axis a,
// for q a rotation about a.
double angleAbout(const Eigen::Quaterniond& q, const Eigen::Vector3d& a) {
  double angle = 2.0 * std::atan2(q.vec().dot(a), q.w());
  if (angle > std::numbers::pi) angle -= 2.0 * std::numbers::pi;
  if (angle <= -std::numbers::pi) angle += 2.0 * std::numbers::pi;
  return angle;
}

std::string bodyLabel(const BodyDef& def) {
  std::string label = "body \"";
  label += def.name;
  label += "\": ";
  return label;
}

}  // namespace

// One body: its definition, derived mass data, the Bullet object and the step bookkeeping.
struct BodyRecord {
  BodyDef def;
  // Mass (unit: kg) and principal moments of inertia (unit: kg m^2, body axes); 0 for static
  // and kinematic bodies.
  double mass = 0.0;
  Eigen::Vector3d principalMoments = Eigen::Vector3d::Zero();
  // Fixed transforms between the part (mesh) frame and the body (COM, principal) frame.
  Pose partInBody;
  Pose bodyInPart;
  // The Bullet body; owned here, registered with the world.
  std::unique_ptr<btRigidBody> rigid;
  // True where this record, not Bullet's integrator, holds the truth of the pose and twist
  // (static, kinematic and Exact-hinge bodies): the getters then return it unrounded.
  bool ownsState = true;
  Pose bodyPose;
  Eigen::Vector3d linearVelocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d angularVelocity = Eigen::Vector3d::Zero();
  // Wrench accumulated by applyForceTorque for the coming step, and the one of the last step
  // (unit: N and N m, world frame, about the COM).
  Eigen::Vector3d pendingForce = Eigen::Vector3d::Zero();
  Eigen::Vector3d pendingTorque = Eigen::Vector3d::Zero();
  Eigen::Vector3d lastForce = Eigen::Vector3d::Zero();
  Eigen::Vector3d lastTorque = Eigen::Vector3d::Zero();
  // Kinematic: pose of the part frame at t = 0, drive angle (unit: rad), drive work (unit: J)
  // and power (unit: W).
  Pose initialPartPose;
  double driveAngle = 0.0;
  double driveWork = 0.0;
  double drivePower = 0.0;
  // Hinge: unit axis and pivot (world), body pose at angle 0, angle (unit: rad) and angular
  // velocity (unit: rad/s) about the axis, I_O (unit: kg m^2) and d (unit: m).
  bool hinged = false;
  Eigen::Vector3d hingeAxis = Eigen::Vector3d::UnitY();
  Eigen::Vector3d hingePivot = Eigen::Vector3d::Zero();
  Pose bodyPoseAtZero;
  double hingeAngle = 0.0;
  double hingeOmega = 0.0;
  double hingeInertia = 0.0;
  double hingeDistance = 0.0;
  std::unique_ptr<btHingeConstraint> constraint;
};

struct Machine::Impl {
  MachineDef settings;
  // Bullet's world. Collision detection is not used (the DEM computes contacts) but the
  // dynamics world needs its collision parts to exist.
  btDefaultCollisionConfiguration collisionConfiguration;
  btCollisionDispatcher dispatcher{&collisionConfiguration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &collisionConfiguration};
  // One empty shape shared by every body: Bullet needs a shape per body, and an empty one
  // keeps the broadphase cheap; the zero collision mask below keeps it from pairing bodies.
  btEmptyShape emptyShape;
  std::vector<std::unique_ptr<BodyRecord>> bodies;
  double time = 0.0;
  long long stepCount = 0;
  long long badStepCount = 0;

  ~Impl() {
    for (auto& body : bodies) {
      if (body->constraint) world.removeConstraint(body->constraint.get());
      world.removeRigidBody(body->rigid.get());
    }
  }

  // Body by index; an index out of range is a programming error, reported by MachineError.
  const BodyRecord& at(BodyIndex index) const {
    if (index < 0 || index >= static_cast<int>(bodies.size())) {
      throw MachineError("body index " + std::to_string(index) + " is out of range [0, " +
                         std::to_string(bodies.size()) + ")");
    }
    return *bodies[static_cast<std::size_t>(index)];
  }
  BodyRecord& at(BodyIndex index) {
    return const_cast<BodyRecord&>(std::as_const(*this).at(index));
  }

  BodyIndex addBody(const BodyDef& def);
  void stepOnce(double dt);
};

namespace {

// Mass, principal moments and the body-in-part pose of a dynamic body, from its definition.
// Throws MachineError / MeshImportError naming the body, the field and the rule.
void deriveMassProperties(const BodyDef& def, BodyRecord& record) {
  const std::string where = bodyLabel(def);
  double mass = def.mass;
  Eigen::Vector3d com = def.localCenterOfMass;
  Eigen::Matrix3d inertia = def.inertiaAboutCom;
  if (def.massSource == MassSource::FromDensity) {
    if (def.mesh.triangles.empty()) {
      throw MachineError(where + "massSource = FromDensity but the mesh has no triangles: give "
                         "a closed mesh or MassSource::Given");
    }
    try {
      const MassProperties props = computeMassProperties(def.mesh, def.density);
      mass = props.mass;
      com = props.centerOfMass;
      inertia = props.inertiaAboutCom;
    } catch (const MeshImportError& error) {
      throw MeshImportError(where + error.what());
    }
  }
  if (!std::isfinite(mass) || mass <= 0.0) {
    throw MachineError(where + "mass = " + detail::numberText(mass) + " kg: must be finite and > 0");
  }
  if (!com.allFinite()) {
    throw MachineError(where + "localCenterOfMass is not finite: must be a finite point in m");
  }
  const double scale = inertia.cwiseAbs().maxCoeff();
  if (!inertia.allFinite() || !(scale > 0.0) ||
      (inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    throw MachineError(where + "inertiaAboutCom is not a finite symmetric matrix: the inertia "
                       "tensor (kg m^2) must be symmetric");
  }
  // Principal axes: eigenvectors as the body axes, made right-handed.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(0.5 * (inertia + inertia.transpose()));
  const Eigen::Vector3d moments = eigen.eigenvalues();
  Eigen::Matrix3d axes = eigen.eigenvectors();
  if (axes.determinant() < 0.0) axes.col(2) = -axes.col(2);
  // Positive definite and the triangle inequality I1 + I2 >= I3 (any real mass distribution),
  // with a relative slack for round-off of thin shapes.
  if (!(moments.minCoeff() > 0.0) ||
      moments(0) + moments(1) < moments(2) * (1.0 - 1e-9)) {
    throw MachineError(where + "inertiaAboutCom has principal moments (" +
                       detail::numberText(moments(0)) + ", " + detail::numberText(moments(1)) + ", " +
                       detail::numberText(moments(2)) +
                       ") kg m^2: must be > 0 and satisfy I1 + I2 >= I3");
  }
  record.mass = mass;
  record.principalMoments = moments;
  record.bodyInPart = Pose{com, Eigen::Quaterniond(axes).normalized()};
  record.partInBody = record.bodyInPart.inverse();
}

}  // namespace

BodyIndex Machine::Impl::addBody(const BodyDef& def) {
  const std::string where = bodyLabel(def);
  auto record = std::make_unique<BodyRecord>();
  record->def = def;

  // Pose and mesh.
  if (!def.pose.position.allFinite() || !def.pose.orientation.coeffs().allFinite() ||
      def.pose.orientation.norm() < 1e-12) {
    throw MachineError(where + "pose is not finite or its quaternion is zero: need a finite "
                       "position (m) and a non-zero quaternion");
  }
  record->def.pose.orientation.normalize();
  const Pose partPose0 = record->def.pose;
  if (!def.mesh.triangles.empty() || !def.mesh.vertices.empty()) {
    validateMesh(def.mesh, where + "mesh", /*requireClosed=*/false);
  }

  // Mass data: dynamic bodies only; the others keep body frame = part frame.
  if (def.motion == MotionType::Dynamic) deriveMassProperties(def, *record);
  if (def.motion == MotionType::Kinematic) detail::validateKinematicMotion(def.kinematic, def.name);
  record->initialPartPose = partPose0;
  record->bodyPose = partPose0 * record->bodyInPart;

  // Hinge: geometry about the axis and the start angle.
  const bool hinged = def.motion == MotionType::Dynamic && def.joint == JointType::Hinge;
  if (hinged) {
    const HingeDef& h = def.hinge;
    if (!h.axis.allFinite() || h.axis.norm() == 0.0 || !h.pivot.allFinite()) {
      throw MachineError(where + "hinge.axis has length " + detail::numberText(h.axis.norm()) +
                         " or hinge.pivot is not finite: need a finite pivot (m) and a non-zero axis");
    }
    if (!std::isfinite(h.initialAngle) || !std::isfinite(h.initialAngularVelocity)) {
      throw MachineError(where + "hinge.initialAngle or initialAngularVelocity is not finite");
    }
    record->hinged = true;
    record->hingeAxis = h.axis.normalized();
    record->hingePivot = h.pivot;
    record->bodyPoseAtZero = record->bodyPose;
    // I_O = a.I_G.a + m r_perp^2 (parallel-axis theorem about the hinge axis).
    const Eigen::Vector3d a = record->hingeAxis;
    const Eigen::Vector3d r = record->bodyPose.position - h.pivot;
    const Eigen::Vector3d rPerp = r - r.dot(a) * a;
    const Eigen::Vector3d localA = record->bodyPose.orientation.conjugate() * a;
    record->hingeInertia = localA.dot(record->principalMoments.cwiseProduct(localA)) +
                           record->mass * rPerp.squaredNorm();
    record->hingeDistance = rPerp.norm();
    record->hingeAngle = h.initialAngle;
    record->hingeOmega = h.initialAngularVelocity;
    const Eigen::Quaterniond turn(Eigen::AngleAxisd(h.initialAngle, a));
    record->bodyPose = Pose{h.pivot + turn * r, (turn * record->bodyPose.orientation).normalized()};
    record->angularVelocity = h.initialAngularVelocity * a;
    record->linearVelocity = record->angularVelocity.cross(record->bodyPose.position - h.pivot);
  } else if (def.motion == MotionType::Dynamic) {
    if (!def.initialLinearVelocity.allFinite() || !def.initialAngularVelocity.allFinite()) {
      throw MachineError(where + "initialLinearVelocity or initialAngularVelocity is not finite");
    }
    record->linearVelocity = def.initialLinearVelocity;
    record->angularVelocity = def.initialAngularVelocity;
  } else if (def.motion == MotionType::Kinematic) {
    const detail::KinematicState s = detail::evaluateKinematicMotion(def.kinematic, partPose0, 0.0);
    record->bodyPose = s.pose;
    record->linearVelocity = s.originVelocity;
    record->angularVelocity = s.angularVelocity;
  }

  // The Bullet body. Bullet integrates only free dynamic bodies and Bullet-constraint hinges;
  // the others are kinematic objects in Bullet whose transform this class sets every step.
  const bool bulletIntegrated =
      def.motion == MotionType::Dynamic &&
      (!hinged || def.hinge.integrator == HingeIntegrator::BulletConstraint);
  record->ownsState = !bulletIntegrated;
  const double bulletMass = bulletIntegrated ? record->mass : 0.0;
  const btVector3 localInertia = bulletIntegrated ? toBt(record->principalMoments) : btVector3(0, 0, 0);
  btRigidBody::btRigidBodyConstructionInfo info(bulletMass, nullptr, &emptyShape, localInertia);
  info.m_startWorldTransform = toBt(record->bodyPose);
  info.m_linearDamping = 0.0;
  info.m_angularDamping = 0.0;
  info.m_linearSleepingThreshold = 0.0;
  info.m_angularSleepingThreshold = 0.0;
  info.m_friction = 0.0;
  info.m_rollingFriction = 0.0;
  info.m_spinningFriction = 0.0;
  record->rigid = std::make_unique<btRigidBody>(info);
  btRigidBody& rigid = *record->rigid;
  rigid.setDamping(0.0, 0.0);
  rigid.setSleepingThresholds(0.0, 0.0);
  rigid.setActivationState(DISABLE_DEACTIVATION);
  rigid.setCollisionFlags(rigid.getCollisionFlags() | btCollisionObject::CF_NO_CONTACT_RESPONSE);
  if (def.motion == MotionType::Kinematic || (!bulletIntegrated && def.motion == MotionType::Dynamic)) {
    rigid.setCollisionFlags(rigid.getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  }
  rigid.setUserIndex(static_cast<int>(bodies.size()));
  // Group 1, mask 0: the broadphase never pairs two parts (contacts are the DEM's job).
  world.addRigidBody(&rigid, 1, 0);
  rigid.setLinearVelocity(toBt(record->linearVelocity));
  rigid.setAngularVelocity(toBt(record->angularVelocity));
  rigid.setInterpolationLinearVelocity(toBt(record->linearVelocity));
  rigid.setInterpolationAngularVelocity(toBt(record->angularVelocity));

  // Bullet's hinge, when asked for: pivot and axis in the body (COM) frame, no motor, no limit.
  if (hinged && def.hinge.integrator == HingeIntegrator::BulletConstraint) {
    const Pose worldInBody = record->bodyPose.inverse();
    record->constraint = std::make_unique<btHingeConstraint>(
        rigid, toBt(worldInBody.transformPoint(def.hinge.pivot)),
        toBt(worldInBody.orientation * record->hingeAxis));
    record->constraint->enableAngularMotor(false, 0.0, 0.0);
    world.addConstraint(record->constraint.get(), true);
  }

  bodies.push_back(std::move(record));
  return static_cast<BodyIndex>(bodies.size() - 1);
}

void Machine::Impl::stepOnce(double dt) {
  const double timeNext = time + dt;
  const Eigen::Vector3d g = settings.gravity;

  // Hand this step's wrenches to Bullet (free bodies, Bullet hinges); Bullet clears them after
  // the step.
  for (auto& body : bodies) {
    if (!body->ownsState) {
      body->rigid->applyCentralForce(toBt(body->pendingForce));
      body->rigid->applyTorque(toBt(body->pendingTorque));
    }
  }

  // Exact hinges: velocity Verlet on the angle. Gravity's torque about the axis is evaluated at
  // both ends of the step (it depends on the angle); the applied wrench is held constant over
  // the step, as the DEM holds its contact forces.
  for (auto& body : bodies) {
    if (!body->hinged || !body->ownsState) continue;
    BodyRecord& b = *body;
    const Eigen::Vector3d a = b.hingeAxis;
    const Eigen::Vector3d r0 = b.bodyPoseAtZero.position - b.hingePivot;
    // Explicit return type: `auto` would return an Eigen expression over a dead temporary.
    const auto comAt = [&](double angle) -> Eigen::Vector3d {
      return b.hingePivot + Eigen::AngleAxisd(angle, a) * r0;
    };
    const auto gravityTorque = [&](double angle) -> double {
      return a.dot((comAt(angle) - b.hingePivot).cross(b.mass * g));
    };
    const double appliedTorque =
        a.dot((comAt(b.hingeAngle) - b.hingePivot).cross(b.pendingForce) + b.pendingTorque);
    b.hingeOmega += 0.5 * dt * (gravityTorque(b.hingeAngle) + appliedTorque) / b.hingeInertia;
    b.hingeAngle += dt * b.hingeOmega;
    b.hingeOmega += 0.5 * dt * (gravityTorque(b.hingeAngle) + appliedTorque) / b.hingeInertia;
    const Eigen::Quaterniond turn(Eigen::AngleAxisd(b.hingeAngle, a));
    b.bodyPose = Pose{b.hingePivot + turn * r0, (turn * b.bodyPoseAtZero.orientation).normalized()};
    b.angularVelocity = b.hingeOmega * a;
    b.linearVelocity = b.angularVelocity.cross(b.bodyPose.position - b.hingePivot);
  }

  // Bullet's step: exactly one internal step of dt (maxSubSteps = 0 means "variable step").
  world.stepSimulation(dt, 0);

  // Kinematic bodies: exact pose and twist at the new time; drive work by the trapezoid rule.
  for (auto& body : bodies) {
    BodyRecord& b = *body;
    if (b.def.motion != MotionType::Kinematic) continue;
    const Eigen::Vector3d v0 = b.linearVelocity;
    const Eigen::Vector3d w0 = b.angularVelocity;
    const detail::KinematicState s = detail::evaluateKinematicMotion(b.def.kinematic, b.initialPartPose, timeNext);
    b.bodyPose = s.pose;
    b.linearVelocity = s.originVelocity;
    b.angularVelocity = s.angularVelocity;
    b.driveAngle = s.angle;
    b.driveWork -= dt * (b.pendingForce.dot(0.5 * (v0 + b.linearVelocity)) +
                         b.pendingTorque.dot(0.5 * (w0 + b.angularVelocity)));
    b.drivePower = -(b.pendingForce.dot(b.linearVelocity) + b.pendingTorque.dot(b.angularVelocity));
  }

  // Mirror owned states into Bullet (pose bookkeeping) and read Bullet-integrated ones back.
  for (auto& body : bodies) {
    BodyRecord& b = *body;
    btRigidBody& rigid = *b.rigid;
    if (b.ownsState) {
      if (b.def.motion != MotionType::Static) {
        const btTransform t = toBt(b.bodyPose);
        rigid.setWorldTransform(t);
        rigid.setInterpolationWorldTransform(t);
        rigid.setLinearVelocity(toBt(b.linearVelocity));
        rigid.setAngularVelocity(toBt(b.angularVelocity));
        rigid.setInterpolationLinearVelocity(toBt(b.linearVelocity));
        rigid.setInterpolationAngularVelocity(toBt(b.angularVelocity));
      }
    } else {
      b.bodyPose = toPose(rigid.getWorldTransform());
      b.linearVelocity = toEigen(rigid.getLinearVelocity());
      b.angularVelocity = toEigen(rigid.getAngularVelocity());
      if (b.hinged) {
        // Unwrapped angle from the orientation relative to the angle-0 pose.
        const Eigen::Quaterniond relative = b.bodyPose.orientation * b.bodyPoseAtZero.orientation.conjugate();
        const double wrapped = angleAbout(relative, b.hingeAxis);
        double delta = wrapped - std::remainder(b.hingeAngle, 2.0 * std::numbers::pi);
        delta = std::remainder(delta, 2.0 * std::numbers::pi);
        b.hingeAngle += delta;
        b.hingeOmega = b.angularVelocity.dot(b.hingeAxis);
      }
    }
    b.lastForce = b.pendingForce;
    b.lastTorque = b.pendingTorque;
    b.pendingForce.setZero();
    b.pendingTorque.setZero();
  }
  time = timeNext;
  ++stepCount;
}

// ---- Machine: thin forwarding to Impl -------------------------------------------------------

Machine::Machine(const MachineDef& def) : m_impl(std::make_unique<Impl>()) {
  if (!def.gravity.allFinite()) throw MachineError("MachineDef.gravity is not finite: must be finite (m/s^2)");
  if (def.solverIterations < 1) {
    throw MachineError("MachineDef.solverIterations = " + std::to_string(def.solverIterations) + ": must be >= 1");
  }
  if (!std::isfinite(def.jointErp) || def.jointErp < 0.0 || def.jointErp > 1.0) {
    throw MachineError("MachineDef.jointErp = " + detail::numberText(def.jointErp) + ": must be in [0, 1]");
  }
  m_impl->settings = def;
  m_impl->world.setGravity(toBt(def.gravity));
  btContactSolverInfo& solverInfo = m_impl->world.getSolverInfo();
  solverInfo.m_numIterations = def.solverIterations;
  solverInfo.m_erp = def.jointErp;
  solverInfo.m_splitImpulse = def.splitImpulse ? 1 : 0;
}

Machine::~Machine() = default;
Machine::Machine(Machine&&) noexcept = default;
Machine& Machine::operator=(Machine&&) noexcept = default;

BodyIndex Machine::addBody(const BodyDef& def) { return m_impl->addBody(def); }
int Machine::bodyCount() const { return static_cast<int>(m_impl->bodies.size()); }
const std::string& Machine::bodyName(BodyIndex body) const { return m_impl->at(body).def.name; }
MotionType Machine::motionType(BodyIndex body) const { return m_impl->at(body).def.motion; }
const TriangleMesh& Machine::mesh(BodyIndex body) const { return m_impl->at(body).def.mesh; }
BodyIndex Machine::findBody(const std::string& name) const {
  for (std::size_t i = 0; i < m_impl->bodies.size(); ++i) {
    if (m_impl->bodies[i]->def.name == name) return static_cast<BodyIndex>(i);
  }
  return -1;
}

void Machine::step(double dt) {
  // Never throw from the step loop: a bad dt is counted and ignored.
  if (!std::isfinite(dt) || dt <= 0.0) {
    ++m_impl->badStepCount;
    return;
  }
  m_impl->stepOnce(dt);
}
double Machine::time() const { return m_impl->time; }
long long Machine::stepCount() const { return m_impl->stepCount; }
long long Machine::badStepCount() const { return m_impl->badStepCount; }

void Machine::applyForceTorque(BodyIndex body, const Eigen::Vector3d& forceWorld,
                               const Eigen::Vector3d& torqueAboutComWorld) {
  BodyRecord& b = m_impl->at(body);
  b.pendingForce += forceWorld;
  b.pendingTorque += torqueAboutComWorld;
}
Eigen::Vector3d Machine::lastAppliedForce(BodyIndex body) const { return m_impl->at(body).lastForce; }
Eigen::Vector3d Machine::lastAppliedTorque(BodyIndex body) const { return m_impl->at(body).lastTorque; }

Pose Machine::bodyPose(BodyIndex body) const { return m_impl->at(body).bodyPose; }
Pose Machine::partPose(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  return b.bodyPose * b.partInBody;
}
Pose Machine::partInBody(BodyIndex body) const { return m_impl->at(body).partInBody; }
void Machine::worldVertices(BodyIndex body, std::vector<Eigen::Vector3d>& out) const {
  const BodyRecord& b = m_impl->at(body);
  const Pose pose = b.bodyPose * b.partInBody;
  const Eigen::Matrix3d rotation = pose.orientation.toRotationMatrix();
  out.resize(b.def.mesh.vertices.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = pose.position + rotation * b.def.mesh.vertices[i];
}

Eigen::Vector3d Machine::centerOfMass(BodyIndex body) const { return m_impl->at(body).bodyPose.position; }
Eigen::Vector3d Machine::linearVelocity(BodyIndex body) const { return m_impl->at(body).linearVelocity; }
Eigen::Vector3d Machine::angularVelocity(BodyIndex body) const { return m_impl->at(body).angularVelocity; }
Eigen::Vector3d Machine::pointVelocity(BodyIndex body, const Eigen::Vector3d& worldPoint) const {
  const BodyRecord& b = m_impl->at(body);
  return b.linearVelocity + b.angularVelocity.cross(worldPoint - b.bodyPose.position);
}

double Machine::mass(BodyIndex body) const { return m_impl->at(body).mass; }
Eigen::Matrix3d Machine::inertiaAboutComWorld(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  const Eigen::Matrix3d rotation = b.bodyPose.orientation.toRotationMatrix();
  return rotation * b.principalMoments.asDiagonal() * rotation.transpose();
}
double Machine::kineticEnergy(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  if (b.def.motion != MotionType::Dynamic) return 0.0;
  // Rotational part in body axes: 1/2 sum I_k w_k^2 with w in principal axes.
  const Eigen::Vector3d localOmega = b.bodyPose.orientation.conjugate() * b.angularVelocity;
  return 0.5 * b.mass * b.linearVelocity.squaredNorm() +
         0.5 * localOmega.dot(b.principalMoments.cwiseProduct(localOmega));
}
double Machine::potentialEnergy(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  if (b.def.motion != MotionType::Dynamic) return 0.0;
  return -b.mass * m_impl->settings.gravity.dot(b.bodyPose.position);
}

double Machine::hingeAngle(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  return b.hinged ? b.hingeAngle : 0.0;
}
double Machine::hingeAngularVelocity(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  return b.hinged ? b.hingeOmega : 0.0;
}
double Machine::hingeMomentOfInertia(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  return b.hinged ? b.hingeInertia : 0.0;
}
double Machine::hingePivotToCom(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  return b.hinged ? b.hingeDistance : 0.0;
}
Eigen::Vector3d Machine::hingeAxis(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  return b.hinged ? b.hingeAxis : Eigen::Vector3d::Zero();
}
Eigen::Vector3d Machine::hingePivot(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  return b.hinged ? b.hingePivot : Eigen::Vector3d::Zero();
}

Eigen::Vector3d Machine::drivePosition(BodyIndex body) const {
  const BodyRecord& b = m_impl->at(body);
  if (b.def.motion != MotionType::Kinematic) return Eigen::Vector3d::Zero();
  return b.bodyPose.position - b.initialPartPose.position;
}
double Machine::driveAngle(BodyIndex body) const { return m_impl->at(body).driveAngle; }
double Machine::driveWork(BodyIndex body) const { return m_impl->at(body).driveWork; }
double Machine::drivePower(BodyIndex body) const { return m_impl->at(body).drivePower; }
Eigen::Vector3d Machine::gravity() const { return m_impl->settings.gravity; }

double pendulumAngularSpeedForTipSpeed(double tipSpeed, double strikerRadius) {
  if (!std::isfinite(tipSpeed) || !std::isfinite(strikerRadius) || strikerRadius <= 0.0) {
    throw MachineError("strikerRadius = " + detail::numberText(strikerRadius) +
                       " m: must be finite and > 0 (and the tip speed finite)");
  }
  return tipSpeed / strikerRadius;
}

double pendulumReleaseAngle(double inertiaAboutPivot, double mass, double pivotToCom, double gravity,
                            double tipSpeed, double strikerRadius) {
  const double omega = pendulumAngularSpeedForTipSpeed(tipSpeed, strikerRadius);
  const double weightMoment = mass * gravity * pivotToCom;  // M = m g d (unit: N m)
  if (!(weightMoment > 0.0) || !(inertiaAboutPivot > 0.0)) {
    throw MachineError("pendulum m g d = " + detail::numberText(weightMoment) + " N m and I_O = " +
                       detail::numberText(inertiaAboutPivot) + " kg m^2: both must be > 0");
  }
  const double cosAlpha = 1.0 - inertiaAboutPivot * omega * omega / (2.0 * weightMoment);
  if (cosAlpha < -1.0) {
    throw MachineError("tip speed " + detail::numberText(tipSpeed) + " m/s needs 1 - cos(alpha) = " +
                       detail::numberText(1.0 - cosAlpha) + ": cannot exceed 2 (release above the top)");
  }
  return std::acos(cosAlpha);
}


// ---- checkpoint: the evolving state out and in (encoded by machine/machine_checkpoint.cpp) ----
//
// Bullet's state between two steps is the bodies' transforms and velocities (and their
// interpolation copies) and the forces accumulated for the next step: its solver starts every
// joint row from a zero impulse (no warm start for joints), and the parts never collide (no
// contact manifolds).

namespace {

std::array<double, 12> transformNumbers(const btTransform& t) {
  std::array<double, 12> n{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) n[static_cast<std::size_t>(3 * r + c)] = t.getBasis()[r][c];
  for (int k = 0; k < 3; ++k) n[static_cast<std::size_t>(9 + k)] = t.getOrigin()[k];
  return n;
}

btTransform transformFromNumbers(const std::array<double, 12>& n) {
  btTransform t;
  t.getBasis().setValue(n[0], n[1], n[2], n[3], n[4], n[5], n[6], n[7], n[8]);
  t.setOrigin(btVector3(n[9], n[10], n[11]));
  return t;
}

}  // namespace

detail::MachineState Machine::captureState() const {
  const Impl& m = *m_impl;
  detail::MachineState state;
  state.time = m.time;
  state.stepCount = m.stepCount;
  state.badStepCount = m.badStepCount;
  for (const auto& body : m.bodies) {
    const BodyRecord& b = *body;
    detail::BodyState s;
    s.name = b.def.name;
    s.motion = static_cast<uint8_t>(b.def.motion);
    s.bodyPose = b.bodyPose;
    s.vectors = {b.linearVelocity, b.angularVelocity, b.pendingForce, b.pendingTorque, b.lastForce, b.lastTorque};
    s.numbers = {b.driveAngle, b.driveWork, b.drivePower, b.hingeAngle, b.hingeOmega};
    const btRigidBody& r = *b.rigid;
    s.worldTransform = transformNumbers(r.getWorldTransform());
    s.interpolationTransform = transformNumbers(r.getInterpolationWorldTransform());
    const btVector3* bullet[] = {&r.getLinearVelocity(), &r.getAngularVelocity(), &r.getInterpolationLinearVelocity(),
                                 &r.getInterpolationAngularVelocity(), &r.getTotalForce(), &r.getTotalTorque()};
    for (std::size_t k = 0; k < s.bulletVectors.size(); ++k) s.bulletVectors[k] = toEigen(*bullet[k]);
    state.bodies.push_back(std::move(s));
  }
  return state;
}

void Machine::applyState(const detail::MachineState& state) {
  Impl& m = *m_impl;
  // Checked whole before anything changes.
  if (state.bodies.size() != m.bodies.size())
    throw MachineError("machine checkpoint of another machine: bodies: " + std::to_string(state.bodies.size()) +
                       " in the checkpoint, " + std::to_string(m.bodies.size()) + " in this machine");
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    const BodyRecord& b = *m.bodies[i];
    const detail::BodyState& s = state.bodies[i];
    if (s.name != b.def.name || s.motion != static_cast<uint8_t>(b.def.motion))
      throw MachineError("machine checkpoint of another machine: body " + std::to_string(i) + " is \"" + s.name +
                         "\" (motion type " + std::to_string(s.motion) + ") in the checkpoint, \"" + b.def.name +
                         "\" (motion type " + std::to_string(static_cast<int>(b.def.motion)) + ") in this machine");
  }
  m.time = state.time;
  m.stepCount = state.stepCount;
  m.badStepCount = state.badStepCount;
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    BodyRecord& b = *m.bodies[i];
    const detail::BodyState& s = state.bodies[i];
    b.bodyPose = s.bodyPose;
    b.linearVelocity = s.vectors[0];
    b.angularVelocity = s.vectors[1];
    b.pendingForce = s.vectors[2];
    b.pendingTorque = s.vectors[3];
    b.lastForce = s.vectors[4];
    b.lastTorque = s.vectors[5];
    b.driveAngle = s.numbers[0];
    b.driveWork = s.numbers[1];
    b.drivePower = s.numbers[2];
    b.hingeAngle = s.numbers[3];
    b.hingeOmega = s.numbers[4];
    btRigidBody& r = *b.rigid;
    r.setWorldTransform(transformFromNumbers(s.worldTransform));
    r.setInterpolationWorldTransform(transformFromNumbers(s.interpolationTransform));
    r.setLinearVelocity(toBt(s.bulletVectors[0]));
    r.setAngularVelocity(toBt(s.bulletVectors[1]));
    r.setInterpolationLinearVelocity(toBt(s.bulletVectors[2]));
    r.setInterpolationAngularVelocity(toBt(s.bulletVectors[3]));
    // The world inertia follows the orientation, as after Bullet's own transform update.
    r.updateInertiaTensor();
    r.clearForces();
    r.applyCentralForce(toBt(s.bulletVectors[4]));
    r.applyTorque(toBt(s.bulletVectors[5]));
  }
}

}  // namespace machine
