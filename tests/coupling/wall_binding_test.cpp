// The wall binding: the wall mesh in the body (COM) frame placed at the body pose is the part
// mesh where the machine puts it; the rigid motion between two machine steps (endpoints exact,
// velocities the derivatives of the path, fixed-axis rotation kept on its axis); the SO(3)
// Jacobians; and the set-up errors of a Simulation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "coupling/simulation.h"
#include "coupling/wall_binding.h"
#include "tests/coupling/coupling_test_util.h"

namespace coupling {
namespace {

using dem::Quat;
using dem::Vec3;

// A dynamic body from a closed mesh whose centre of mass is off the part origin and whose
// principal axes are turned against the part axes (a 3:2:1 box rotated and shifted in its own
// file frame). The wall's local vertices, placed at the body pose, must be the machine's own
// world vertices (partPose = bodyPose * partInBody), at the start and after the body has moved
// and turned; and in the body frame the mesh's centre of mass is at the origin.
TEST(CouplingWallBinding, WallMeshInBodyFrameFollowsTheBodyExactly) {
  machine::TriangleMesh mesh = test::makeBox(Vec3(0, 0, 0), Vec3(0.03, 0.02, 0.01));
  const Quat tilt(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  for (Vec3& v : mesh.vertices) v = tilt * v + Vec3(0.1, -0.05, 0.02);
  machine::MachineDef md;
  md.gravity = Vec3::Zero();
  machine::Machine mach(md);
  machine::BodyDef body;
  body.name = "part";
  body.mesh = mesh;
  body.pose.position = Vec3(0.3, 0.2, -0.1);
  body.pose.orientation = Quat(Eigen::AngleAxisd(-0.4, Vec3(0, 1, 1).normalized()));
  body.motion = machine::MotionType::Dynamic;
  body.density = 7850.0;
  body.initialLinearVelocity = Vec3(0.5, -0.2, 0.1);
  body.initialAngularVelocity = Vec3(3.0, -7.0, 11.0);
  const machine::BodyIndex b = mach.addBody(body);

  const dem::WallDef wall = makeWallDef(mach, b, 1);
  EXPECT_EQ(wall.name, "part");
  EXPECT_EQ(wall.material, 1);
  ASSERT_EQ(wall.localVertices.size(), mesh.vertices.size());
  EXPECT_EQ(wall.triangles, mesh.triangles);

  // In the body frame the centre of mass is the origin and the inertia is diagonal.
  machine::TriangleMesh local;
  local.vertices = wall.localVertices;
  local.triangles = wall.triangles;
  const machine::MassProperties props = machine::computeMassProperties(local, 7850.0);
  EXPECT_LT(props.centerOfMass.norm(), 1e-14);
  const double scale = props.inertiaAboutCom.norm();
  EXPECT_LT((props.inertiaAboutCom - Eigen::Matrix3d(props.inertiaAboutCom.diagonal().asDiagonal())).norm(), 1e-9 * scale);
  // The body frame is not the part frame here (the test would be empty otherwise).
  EXPECT_GT((mach.partInBody(b).position).norm(), 0.05);

  std::vector<Eigen::Vector3d> expected;
  for (int step = 0; step <= 200; ++step) {
    if (step > 0) mach.step(1e-3);
    if (step % 50 != 0) continue;
    mach.worldVertices(b, expected);
    const dem::Transform pose = toTransform(mach.bodyPose(b));
    for (size_t i = 0; i < expected.size(); ++i) {
      EXPECT_LT((pose.apply(wall.localVertices[i]) - expected[i]).norm(), 1e-15) << "step " << step << ", vertex " << i;
    }
  }
}

TEST(CouplingWallBinding, MakeWallDefRejectsBodyWithoutTriangles) {
  machine::Machine mach;
  machine::BodyDef body;
  body.name = "ghost";
  const machine::BodyIndex b = mach.addBody(body);
  try {
    makeWallDef(mach, b, 0);
    FAIL() << "expected CouplingError";
  } catch (const CouplingError& error) {
    EXPECT_STREQ(error.what(), "body \"ghost\": mesh has 0 triangles: a body bound to a DEM wall needs a triangle mesh");
  }
}

TEST(CouplingWallBinding, LeftJacobianAndInverseAreInverseAndMatchFiniteDifferences) {
  for (const Vec3& phi : {Vec3(1e-8, -2e-8, 3e-9), Vec3(3e-7, 1e-7, -2e-7), Vec3(0.3, -0.2, 0.1), Vec3(1.0, 2.0, -0.5),
                          Vec3(0.0, 0.0, 3.0)}) {
    EXPECT_LT((so3LeftJacobian(phi) * so3LeftJacobianInverse(phi) - dem::Mat3::Identity()).norm(), 1e-12) << phi.transpose();
    // omega of exp(phi + t dphi): J(phi) dphi, checked by a central difference.
    const Vec3 dphi(0.4, -0.9, 0.3);
    const double h = 1e-6;
    const Quat qPlus = dem::quatFromRotationVector(phi + h * dphi), qMinus = dem::quatFromRotationVector(phi - h * dphi);
    const Vec3 omegaFd = rotationVectorOf(qPlus * qMinus.conjugate()) / (2.0 * h);
    EXPECT_LT((omegaFd - so3LeftJacobian(phi) * dphi).norm(), 1e-8) << phi.transpose();
  }
  // rotationVectorOf inverts quatFromRotationVector (angles up to pi).
  for (const Vec3& phi : {Vec3(0.0, 0.0, 0.0), Vec3(1e-9, 0.0, 0.0), Vec3(0.5, -1.0, 2.0), Vec3(0.0, 3.1, 0.0)}) {
    EXPECT_LT((rotationVectorOf(dem::quatFromRotationVector(phi)) - phi).norm(), 1e-12) << phi.transpose();
  }
}

RigidState makeState(const Vec3& x, const Vec3& rotationVector, const Vec3& v, const Vec3& w) {
  RigidState s;
  s.pose.position = x;
  s.pose.rotation = dem::quatFromRotationVector(rotationVector);
  s.linearVelocity = v;
  s.angularVelocity = w;
  return s;
}

// The path between two states: exact at both ends, C1 at both ends (its velocities there are the
// given ones), and the returned velocities are the time derivatives of the returned poses.
TEST(CouplingWallBinding, RigidMotionInterpolationIsConsistentWithItsVelocities) {
  const double duration = 1e-3;
  const RigidState a = makeState(Vec3(0.1, 0.2, 0.3), Vec3(0.2, -0.1, 0.4), Vec3(1.0, -2.0, 0.5), Vec3(30.0, -10.0, 20.0));
  const RigidState b = makeState(Vec3(0.1011, 0.198, 0.3006), Vec3(0.23, -0.11, 0.42), Vec3(1.2, -1.9, 0.6),
                                 Vec3(28.0, -12.0, 22.0));
  const RigidState s0 = interpolateRigidMotion(a, b, duration, 0.0), s1 = interpolateRigidMotion(a, b, duration, 1.0);
  EXPECT_EQ(s0.pose.position, a.pose.position);
  EXPECT_EQ(s1.pose.position, b.pose.position);
  EXPECT_EQ(s1.angularVelocity, b.angularVelocity);
  EXPECT_EQ(s1.pose.rotation.coeffs(), b.pose.rotation.coeffs());

  const double h = 1e-6;  // in units of the fraction
  for (double s : {1e-9, 0.25, 0.5, 0.75, 1.0 - 1e-9}) {
    const RigidState mid = interpolateRigidMotion(a, b, duration, s);
    const double lo = std::max(0.0, s - h), hi = std::min(1.0, s + h);
    const RigidState p = interpolateRigidMotion(a, b, duration, hi), q = interpolateRigidMotion(a, b, duration, lo);
    const double dtFd = (hi - lo) * duration;
    const Vec3 vFd = (p.pose.position - q.pose.position) / dtFd;
    const Vec3 wFd = rotationVectorOf(p.pose.rotation * q.pose.rotation.conjugate()) / dtFd;
    // One-sided differences at the ends are first order: |error| ~ h duration |accel|.
    const double tolV = (s < 2 * h || s > 1 - 2 * h) ? 1e-3 : 1e-7;
    EXPECT_LT((vFd - mid.linearVelocity).norm(), tolV * mid.linearVelocity.norm()) << "s = " << s;
    EXPECT_LT((wFd - mid.angularVelocity).norm(), tolV * mid.angularVelocity.norm()) << "s = " << s;
    if (s < 1e-6) {
      EXPECT_LT((mid.linearVelocity - a.linearVelocity).norm(), 1e-6 * a.linearVelocity.norm());
      EXPECT_LT((mid.angularVelocity - a.angularVelocity).norm(), 1e-6 * a.angularVelocity.norm());
    }
    if (s > 1 - 1e-6) {
      EXPECT_LT((mid.linearVelocity - b.linearVelocity).norm(), 1e-6 * b.linearVelocity.norm());
      EXPECT_LT((mid.angularVelocity - b.angularVelocity).norm(), 1e-6 * b.angularVelocity.norm());
    }
  }
}

// A rotation about a fixed axis (a hinge) stays about that axis; its angle is the cubic Hermite
// curve of the angle with the end rates.
TEST(CouplingWallBinding, FixedAxisRotationInterpolatesTheAngle) {
  const Vec3 axis = Vec3(0.0, -1.0, 0.0);
  const double duration = 2e-3, angle0 = 0.3, angle1 = 0.33, rate0 = 14.0, rate1 = 16.0;
  const RigidState a = makeState(Vec3::Zero(), angle0 * axis, Vec3::Zero(), rate0 * axis);
  const RigidState b = makeState(Vec3::Zero(), angle1 * axis, Vec3::Zero(), rate1 * axis);
  for (double s : {0.1, 0.5, 0.9}) {
    const RigidState mid = interpolateRigidMotion(a, b, duration, s);
    const double s2 = s * s, s3 = s2 * s;
    const double angle = (2 * s3 - 3 * s2 + 1) * angle0 + (s3 - 2 * s2 + s) * duration * rate0 +
                         (-2 * s3 + 3 * s2) * angle1 + (s3 - s2) * duration * rate1;
    const double rate = ((6 * s2 - 6 * s) * angle0 + (-6 * s2 + 6 * s) * angle1) / duration +
                        (3 * s2 - 4 * s + 1) * rate0 + (3 * s2 - 2 * s) * rate1;
    EXPECT_LT((rotationVectorOf(mid.pose.rotation) - angle * axis).norm(), 1e-14);
    EXPECT_LT((mid.angularVelocity - rate * axis).norm(), 1e-12);
  }
}

// Set-up errors: every problem of the SimulationDef, one per line, naming item, field, value
// and rule.
TEST(CouplingSimulationDef, BadDefinitionListsEveryProblem) {
  SimulationDef def;
  def.world = test::makeWorldDef(0.01, 1000.0, 1e7, 1e-5, Vec3(0, 0, -9.81));
  def.machine.gravity = Vec3(0, 0, -9.80665);
  def.demStepsPerMachineStep = 0;
  PartDef part;
  part.body.name = "jaw";
  part.wallMaterial = 2;
  def.parts.push_back(part);
  try {
    Simulation sim(def);
    FAIL() << "expected CouplingError";
  } catch (const CouplingError& error) {
    EXPECT_STREQ(error.what(),
                 "simulation: demStepsPerMachineStep = 0: must be an integer >= 1 (machine step = n DEM steps)\n"
                 "simulation: world.gravity = (0, 0, -9.81) m/s^2 and machine.gravity = (0, 0, -9.80665) m/s^2: must "
                 "be equal (one gravity for particles and bodies)\n"
                 "parts[0] (body \"jaw\"): wallMaterial = 2: must name one of the 2 world materials (0..1)\n"
                 "parts[0] (body \"jaw\"): coupled = true but mesh has 0 triangles: a part the particles touch needs "
                 "a triangle mesh (or set coupled = false)");
  }
}

TEST(CouplingSimulationDef, DuplicateWallNamesAreRejected) {
  SimulationDef def;
  def.world = test::makeWorldDef(0.01, 1000.0, 1e7, 1e-5, Vec3(0, 0, -9.80665));
  def.machine.gravity = def.world.gravity;
  dem::WallDef floor;
  floor.name = "floor";
  floor.isPlane = true;
  floor.material = 1;
  def.world.walls.push_back(floor);
  PartDef part;
  part.body.name = "floor";
  part.body.mesh = test::makeBox(Vec3(0, 0, 0), Vec3(1, 1, 1));
  part.wallMaterial = 1;
  def.parts.push_back(part);
  def.parts.push_back(part);
  try {
    Simulation sim(def);
    FAIL() << "expected CouplingError";
  } catch (const CouplingError& error) {
    EXPECT_STREQ(error.what(),
                 "parts[0] (body \"floor\"): name \"floor\" is also the name of a wall in world.walls: the wall of a "
                 "coupled part takes the body's name, which must be unique among the walls\n"
                 "parts[1] (body \"floor\"): name \"floor\" is also the name of a wall in world.walls: the wall of a "
                 "coupled part takes the body's name, which must be unique among the walls\n"
                 "parts[1] (body \"floor\"): name \"floor\" is also the name of parts[0]: coupled parts need unique "
                 "names (their walls are named after them)");
  }
}

}  // namespace
}  // namespace coupling
