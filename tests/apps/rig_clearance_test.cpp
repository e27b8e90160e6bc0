// The Charpy rigs of scenarios/ never let the swinging arm pass through a fixed part.
//
// Rigid machine parts do not collide with each other (only particles see them), so a rig whose
// blade sweeps through the fixing unit or the gripper runs without complaint and squeezes the
// particles caught there between two bodies that do not see each other: work that is not cutting
// (docs/validation.md, "The rig"). This test sweeps the arm of each Charpy scenario through every
// hinge angle it can reach during the scenario's duration, in steps of kAngleStep, and checks that
// the surfaces of the arm and of every static part keep a clearance of at least
// kMinClearance: the surface of each body, sampled every kSampleSpacing, lies outside the other
// body and at least that far from it.
//
// The angle range: from the initial angle, at the impact speed (at the striker radius) for the
// whole duration, plus 2 % for the speed the arm gains by falling to the bottom of its swing.
// The cut only slows the arm, so the range is an upper bound.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "apps/part_mesh.h"
#include "apps/scenario_yaml.h"
#include "machine/mesh_import.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using Vec3 = Eigen::Vector3d;
const fs::path kScenarios = fs::path(AGRIDEM_SOURCE_DIR) / "scenarios";

constexpr double kMinClearance = 0.5e-3;   // m
// Samples every 2 mm on the surfaces and a hinge angle step of 0.1 deg (1.4 mm of edge travel):
// the rigs' faces are flat and large, and the clearance changes smoothly with the angle.
constexpr double kSampleSpacing = 2.0e-3;  // m
constexpr double kAngleStep = 0.1 * M_PI / 180.0;

struct Body {
  std::vector<Vec3> vertices;  // world frame (unit: m)
  std::vector<std::array<int, 3>> triangles;
  Vec3 lo, hi;                 // bounding box
};

Body bodyAtPose(const machine::TriangleMesh& mesh, const Eigen::Isometry3d& pose) {
  Body b;
  b.triangles = mesh.triangles;
  b.lo = Vec3::Constant(1e300);
  b.hi = Vec3::Constant(-1e300);
  for (const Vec3& v : mesh.vertices) {
    b.vertices.push_back(pose * v);
    b.lo = b.lo.cwiseMin(b.vertices.back());
    b.hi = b.hi.cwiseMax(b.vertices.back());
  }
  return b;
}

Eigen::Isometry3d partPose(const PartSpec& p) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(p.position);
  pose.rotate(p.orientation);
  return pose;
}

// The part's whole mesh: every file of `meshes:`, placed in the part frame.
machine::TriangleMesh loadMesh(const PartSpec& p) {
  std::vector<std::string> problems, warnings;
  const std::optional<machine::TriangleMesh> mesh = loadPartMesh(p, false, problems, warnings);
  EXPECT_TRUE(problems.empty()) << problems.front();
  return mesh.value_or(machine::TriangleMesh{});
}

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double distanceTo(const Body& body, const Vec3& p) {
  double best = 1e300;
  for (const auto& t : body.triangles) {
    const Vec3 q = closestOnTriangle(p, body.vertices[t[0]], body.vertices[t[1]], body.vertices[t[2]]);
    best = std::min(best, (q - p).squaredNorm());
  }
  return std::sqrt(best);
}

// Ray casting along a direction no face of the rigs is parallel to (Moller-Trumbore).
bool inside(const Body& body, const Vec3& p) {
  const Vec3 dir = Vec3(1.0, 0.3141592, 0.2718281).normalized();
  int crossings = 0;
  for (const auto& t : body.triangles) {
    const Vec3 &a = body.vertices[t[0]], &b = body.vertices[t[1]], &c = body.vertices[t[2]];
    const Vec3 e1 = b - a, e2 = c - a, h = dir.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-18) continue;
    const Vec3 s = p - a;
    const double u = s.dot(h) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 q = s.cross(e1);
    const double v = dir.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    if (e2.dot(q) / det > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

// Surface samples of `body` every kSampleSpacing, on the triangles whose box comes within
// `margin` of the box of `other`.
std::vector<Vec3> samplesNear(const Body& body, const Body& other, double margin) {
  std::vector<Vec3> out;
  const Vec3 lo = other.lo - Vec3::Constant(margin), hi = other.hi + Vec3::Constant(margin);
  for (const auto& t : body.triangles) {
    const Vec3 &a = body.vertices[t[0]], &b = body.vertices[t[1]], &c = body.vertices[t[2]];
    const Vec3 tlo = a.cwiseMin(b).cwiseMin(c), thi = a.cwiseMax(b).cwiseMax(c);
    if ((tlo.array() > hi.array()).any() || (thi.array() < lo.array()).any()) continue;
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const int n = std::max(1, static_cast<int>(std::ceil(longest / kSampleSpacing)));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Vec3 p = a + (b - a) * (static_cast<double>(i) / n) + (c - a) * (static_cast<double>(j) / n);
        if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) out.push_back(p);
      }
  }
  return out;
}

// Distances are computed exactly up to kNear and the inside test is made only for samples
// nearer than that: if a part of one surface lies inside the other body, the distance to the
// other surface falls continuously to 0 where it crosses it, so some inside sample lies within
// about sqrt(2) kSampleSpacing (2.8 mm) of it, which kNear covers. This keeps the test cheap
// (the ray cast needs every triangle; the distance only the ones near the samples).
constexpr double kNear = 5.0e-3;  // m

// The triangles of `body` whose boxes meet the box [lo, hi].
Body trianglesIn(const Body& body, const Vec3& lo, const Vec3& hi) {
  Body out;
  out.vertices = body.vertices;
  out.lo = body.lo;
  out.hi = body.hi;
  for (const auto& t : body.triangles) {
    const Vec3 &a = body.vertices[t[0]], &b = body.vertices[t[1]], &c = body.vertices[t[2]];
    const Vec3 tlo = a.cwiseMin(b).cwiseMin(c), thi = a.cwiseMax(b).cwiseMax(c);
    if ((tlo.array() > hi.array()).any() || (thi.array() < lo.array()).any()) continue;
    out.triangles.push_back(t);
  }
  return out;
}

// Smallest clearance between two bodies from the samples of each against the other (exact
// below kNear, else kNear); negative when a sample of one lies inside the other.
double clearance(const Body& x, const Body& y) {
  double best = kNear;
  for (const auto* pair : {&x, &y}) {
    const Body& from = *pair;
    const Body& to = pair == &x ? y : x;
    const std::vector<Vec3> samples = samplesNear(from, to, kNear);
    if (samples.empty()) continue;
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (const Vec3& p : samples) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Body toNear = trianglesIn(to, lo - Vec3::Constant(kNear), hi + Vec3::Constant(kNear));
    for (const Vec3& p : samples) {
      const double d = toNear.triangles.empty() ? kNear : std::min(distanceTo(toNear, p), kNear);
      if (d < kNear) best = std::min(best, inside(to, p) ? -d : d);
    }
  }
  return best;
}

void checkRig(const std::string& file, const std::string& armName) {
  SCOPED_TRACE(file);
  const ScenarioDef def = loadScenario((kScenarios / file).string());
  const PartSpec* arm = nullptr;
  std::vector<const PartSpec*> fixed;
  for (const PartSpec& p : def.parts) {
    if (p.name == armName) arm = &p;
    else if (p.motion == PartMotion::Static) fixed.push_back(&p);
  }
  ASSERT_NE(arm, nullptr);
  ASSERT_TRUE(arm->hinged);
  ASSERT_TRUE(arm->impactSpeed.has_value());
  ASSERT_GE(fixed.size(), 2u);  // gripper and fixing unit
  const machine::TriangleMesh armMesh = loadMesh(*arm);
  std::vector<Body> fixedBodies;
  for (const PartSpec* p : fixed) fixedBodies.push_back(bodyAtPose(loadMesh(*p), partPose(*p)));

  const double omega = *arm->impactSpeed / arm->strikerRadius;  // rad/s
  const double first = arm->initialAngle, last = first + 1.02 * omega * def.solver.duration;
  const Vec3 axis = arm->hingeAxis.normalized();
  double worst = 1e300, worstAngle = 0.0;
  std::string worstPart;
  for (double angle = first; angle <= last + 0.5 * kAngleStep; angle += kAngleStep) {
    const Eigen::Isometry3d swing =
        Eigen::Translation3d(arm->hingePivot) * Eigen::AngleAxisd(angle, axis) * Eigen::Translation3d(-arm->hingePivot);
    const Body armBody = bodyAtPose(armMesh, swing * partPose(*arm));
    for (size_t k = 0; k < fixedBodies.size(); ++k) {
      const double c = clearance(armBody, fixedBodies[k]);
      if (c < worst) {
        worst = c;
        worstAngle = angle;
        worstPart = fixed[k]->name;
      }
    }
  }
  EXPECT_GE(worst, kMinClearance) << "the arm comes within " << worst * 1e3 << " mm of '" << worstPart
                                  << "' at a hinge angle of " << worstAngle * 180.0 / M_PI << " deg (swept "
                                  << first * 180.0 / M_PI << " .. " << last * 180.0 / M_PI << " deg)";
  testing::Test::RecordProperty("min_clearance_mm", std::to_string(worst * 1e3));
  std::printf("%s: smallest clearance arm - fixed parts %.3f mm ('%s', at %.3f deg; swept %.3f .. %.3f deg)\n",
              file.c_str(), worst * 1e3, worstPart.c_str(), worstAngle * 180.0 / M_PI, first * 180.0 / M_PI,
              last * 180.0 / M_PI);
}

TEST(RigClearance, CharpyWedgeBladeClearsTheGripperAndTheFixingUnit) { checkRig("charpy_cutting.yaml", "arm"); }

TEST(RigClearance, CharpySerratedPlateClearsTheGripperAndTheFixingUnit) {
  checkRig("charpy_cutting_serrated.yaml", "arm");
}

TEST(RigClearance, CharpyInchObjBladeClearsTheGripperAndTheFixingUnit) {
  checkRig("charpy_cutting_obj_blade.yaml", "arm");
}

// The check itself: a sweep that could not see an overlap would pass any rig. Two rigs that
// overlap: the study's wedge swung on to an edge 43 .. 53 mm past the stalk axis (its back end
// dips into the gripper on the arc), and the fixing unit lowered by 3.5 mm (its lower face at
// z = 2.5 mm, where the wedge's upper flank passes while the edge crosses the stalk).
TEST(RigClearance, DetectsAnArmThatSweepsIntoAFixedPart) {
  const ScenarioDef def = loadScenario((kScenarios / "charpy_cutting.yaml").string());
  const PartSpec* arm = nullptr;
  for (const PartSpec& p : def.parts)
    if (p.name == "arm") arm = &p;
  ASSERT_NE(arm, nullptr);
  const machine::TriangleMesh armMesh = loadMesh(*arm);
  const Vec3 axis = arm->hingeAxis.normalized();
  auto worstOver = [&](double from, double to, double fixingUnitDrop) {
    std::vector<Body> fixedBodies;
    for (const PartSpec& p : def.parts) {
      if (p.motion != PartMotion::Static) continue;
      PartSpec moved = p;
      if (p.name == "fixing_unit") moved.position.z() -= fixingUnitDrop;
      fixedBodies.push_back(bodyAtPose(loadMesh(moved), partPose(moved)));
    }
    double worst = 1e300;
    for (double angle = from; angle <= to; angle += kAngleStep) {
      const Eigen::Isometry3d swing = Eigen::Translation3d(arm->hingePivot) * Eigen::AngleAxisd(angle, axis) *
                                      Eigen::Translation3d(-arm->hingePivot);
      const Body armBody = bodyAtPose(armMesh, swing * partPose(*arm));
      for (const Body& f : fixedBodies) worst = std::min(worst, clearance(armBody, f));
    }
    return worst;
  };
  const double deg = M_PI / 180.0;
  EXPECT_LT(worstOver(3.0 * deg, 3.7 * deg, 0.0), 0.0);
  EXPECT_LT(worstOver(arm->initialAngle, 1.0 * deg, 3.5e-3), 0.0);
}

}  // namespace
}  // namespace app
