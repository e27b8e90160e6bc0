// Verification cases G1, G2 (a: analytic plane, b: two-triangle mesh), G3, G7 and G14 of
// docs/verification.md: normal impacts against Hertz's closed forms (Johnson 1985, as used
// by Chung & Ooi 2011) and the exact restitution of the damped Hertz contact (Antypov &
// Elliott 2011). No gravity in any of them.
//
// How each quantity is measured, step by step through the public World API:
//  - contact duration: the number N of steps whose force evaluation found a contact
//    (World::pairContactCount / wallContactCount > 0). The true duration t_c then satisfies
//    (N - 1) dt < t_c < (N + 1) dt, so N dt is compared with the tolerance widened by one
//    step (verification.md: "allow +-1 step of detection granularity"). The same duration is
//    also taken from the zero crossings of the overlap (from positions), interpolated
//    linearly between the two steps around each crossing; that value must meet the
//    tolerance without the extra step, and must lie within one step of N dt.
//  - maximum overlap: from the positions after each step (overlap = R - height above the
//    plane, or 2R - centre distance).
//  - maximum force: |World::forces()| of the second sphere (gravity is off), or
//    |World::wallWrench().force| for a wall.
//  - restitution: normal relative velocity after the first step without contact (from then
//    on nothing acts) over the one before the impact.
// Measured values are printed ("[G1] ..."), so the figures of docs/verification.md can be
// reproduced by running this test binary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include "dem/dem.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

using test::addRigidWallMaterial;
using test::addSphereTemplate;
using test::planeWall;
using test::singleMaterialDef;
using test::tiledSquare;

/// Time steps per closed-form elastic contact duration (verification.md asks for >= 100).
constexpr double kStepsPerContact = 200.0;

/// J0 = integral_0^1 dx / sqrt(1 - x^(5/2)): t_c = 2 J0 delta_max / v (docs/verification.md, "The closed forms").
constexpr double kHertzJ0 = 1.47164;

/// One sphere's material and restitution/friction against its partner (SI units).
struct SphereCase {
  double radius = 0.0;       ///< (unit: m)
  double density = 0.0;      ///< (unit: kg/m^3)
  double youngs = 0.0;       ///< E (unit: Pa)
  double poisson = 0.0;      ///< nu
  double restitution = 1.0;  ///< e of the sphere's interactions
  double friction = 0.0;     ///< mu of the sphere's interactions
};

double sphereMass(const SphereCase& c) { return 4.0 / 3.0 * M_PI * std::pow(c.radius, 3) * c.density; }

/// Hertz's elastic impact (docs/verification.md, "The closed forms") for effective E*, R*, m* and approach speed v.
struct HertzImpact {
  double maxOverlap = 0.0;   ///< delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) (unit: m)
  double maxForce = 0.0;     ///< F_max = 4/3 E* sqrt(R*) delta_max^(3/2) (unit: N)
  double contactTime = 0.0;  ///< t_c = 2 J0 delta_max / v (unit: s)
};

HertzImpact hertzImpact(double effYoungs, double effRadius, double effMass, double speed) {
  HertzImpact h;
  h.maxOverlap = std::pow(15.0 * effMass * speed * speed / (16.0 * effYoungs * std::sqrt(effRadius)), 0.4);
  h.maxForce = 4.0 / 3.0 * effYoungs * std::sqrt(effRadius) * std::pow(h.maxOverlap, 1.5);
  h.contactTime = 2.0 * kHertzJ0 * h.maxOverlap / speed;
  return h;
}

/// Sphere against a rigid wall (1/E_wall = 0, R_wall = m_wall = infinity).
HertzImpact hertzOnRigidWall(const SphereCase& c, double speed) {
  return hertzImpact(c.youngs / (1.0 - c.poisson * c.poisson), c.radius, sphereMass(c), speed);
}

/// What one normal impact gave.
struct ImpactRecord {
  double dt = 0.0;              ///< (unit: s)
  int contactSteps = 0;         ///< steps whose force evaluation found a contact
  int maxContactCount = 0;      ///< most contacts reported in one step (1 expected)
  double startTime = 0.0;       ///< overlap zero crossing on approach, interpolated (unit: s)
  double endTime = 0.0;         ///< overlap zero crossing on separation, interpolated (unit: s)
  double maxOverlap = 0.0;      ///< from positions (unit: m)
  double maxForce = 0.0;        ///< (unit: N)
  double speedBefore = 0.0;     ///< normal approach speed (unit: m/s)
  double speedAfter = 0.0;      ///< normal separation speed (unit: m/s)
  std::vector<Vec3> velocitiesAfter;  ///< per particle, after separation (unit: m/s)
  bool separated = false;
  double countDuration() const { return contactSteps * dt; }
  double interpolatedDuration() const { return endTime - startTime; }
  double restitution() const { return speedAfter / speedBefore; }
};

/// Readings of one impact set-up: overlap (m, from positions), contact force magnitude (N),
/// number of contacts, and normal closing speed (m/s, > 0 approaching).
struct ImpactProbe {
  std::function<double(const World&)> overlap;
  std::function<double(const World&)> force;
  std::function<int(const World&)> contacts;
  std::function<double(const World&)> closingSpeed;
};

/// Steps `def` until the contact has begun and ended (or maxSteps), recording the impact.
ImpactRecord runImpact(const WorldDef& def, const ImpactProbe& probe, int maxSteps = 200000) {
  World world(def);
  ImpactRecord rec;
  rec.dt = world.timeStep();
  rec.speedBefore = probe.closingSpeed(world);
  double prevOverlap = probe.overlap(world), prevTime = world.time();
  bool began = false;
  for (int k = 0; k < maxSteps; ++k) {
    const uint32_t status = world.step();
    if (status != kStepOk) {
      ADD_FAILURE() << "step status " << status << ": " << world.statusMessage();
      return rec;
    }
    const double overlap = probe.overlap(world);
    const int count = probe.contacts(world);
    if (count > 0) {
      // First contact: the approach is at constant speed, so the linear interpolation of
      // the overlap's zero crossing is exact.
      if (!began) rec.startTime = prevTime + rec.dt * (-prevOverlap) / (overlap - prevOverlap);
      began = true;
      ++rec.contactSteps;
      rec.maxContactCount = std::max(rec.maxContactCount, count);
      rec.maxOverlap = std::max(rec.maxOverlap, overlap);
      rec.maxForce = std::max(rec.maxForce, probe.force(world));
    } else if (began) {
      rec.endTime = prevTime + rec.dt * prevOverlap / (prevOverlap - overlap);
      rec.speedAfter = -probe.closingSpeed(world);
      rec.velocitiesAfter.assign(world.velocities().begin(), world.velocities().end());
      rec.separated = true;
      return rec;
    }
    prevOverlap = overlap;
    prevTime = world.time();
  }
  ADD_FAILURE() << "the impact did not end within " << maxSteps << " steps";
  return rec;
}

/// Centroid of triangle 0 of tiledSquare(.., 1.0, 1): vertices (-1/2,-1/2), (1/2,-1/2), (1/2,1/2).
const Vec3 kTriangleCentroid(1.0 / 6.0, -1.0 / 6.0, 0.0);

/// Sphere of case `c` falling at `speed` onto a rigid wall in z = 0: the analytic plane, or
/// (mesh) a 1 m x 1 m square of two triangles, hit at the centroid of one triangle. The
/// sphere starts 3.37 steps of travel above the wall (a fraction, so no step lands on the
/// first touch exactly). Impact point is the same in both, so the runs can be compared.
WorldDef sphereOnWallDef(const SphereCase& c, double speed, double dt, bool mesh) {
  WorldDef def = singleMaterialDef(c.density, c.youngs, c.poisson, c.restitution, c.friction);
  const int wall = addRigidWallMaterial(def, c.restitution, c.friction);
  addSphereTemplate(def, c.radius);
  def.gravity.setZero();
  def.timeStep = dt;
  def.expectedImpactSpeed = speed;
  def.walls.push_back(mesh ? tiledSquare("floor", wall, 1.0, 1) : planeWall("floor", wall, Vec3::Zero(), Vec3::UnitZ()));
  const Vec3 start = kTriangleCentroid + Vec3(0.0, 0.0, c.radius + 3.37 * speed * dt);
  def.particles.push_back(ParticleDef{0, start, Quat::Identity(), Vec3(0.0, 0.0, -speed), Vec3::Zero()});
  return def;
}

ImpactProbe wallProbe(double radius) {
  ImpactProbe p;
  p.overlap = [radius](const World& w) { return radius - w.positions()[0].z(); };
  p.force = [](const World& w) { return w.wallWrench(WallId{0}).force.norm(); };
  p.contacts = [](const World& w) { return w.wallContactCount(); };
  p.closingSpeed = [](const World& w) { return -w.velocities()[0].z(); };
  return p;
}

ImpactRecord runWallImpact(const SphereCase& c, double speed, double dt, bool mesh) {
  return runImpact(sphereOnWallDef(c, speed, dt, mesh), wallProbe(c.radius));
}

/// Prints one measured figure against its expected value (for docs/verification.md).
void report(const std::string& caseName, const std::string& quantity, double measured, double expected,
            double unitScale, const std::string& unit) {
  std::cout << "[" << caseName << "] " << quantity << ": measured " << std::setprecision(7) << measured * unitScale
            << " " << unit << ", expected " << expected * unitScale << " " << unit << " (" << std::showpos
            << std::setprecision(3) << 100.0 * (measured - expected) / expected << std::noshowpos << " %)\n";
}

/// Checks and prints the elastic Hertz figures of one impact: delta_max and F_max to
/// `relTol`, t_c to `timeTol` (count-based: plus one step), restitution |e - 1| <= eTol.
void expectHertz(const std::string& caseName, const ImpactRecord& rec, const HertzImpact& expected, double relTol,
                 double timeTol, double eTol) {
  ASSERT_TRUE(rec.separated);
  report(caseName, "max overlap", rec.maxOverlap, expected.maxOverlap, 1e6, "um");
  report(caseName, "max force", rec.maxForce, expected.maxForce, 1e-3, "kN");
  report(caseName, "contact time (steps x dt)", rec.countDuration(), expected.contactTime, 1e6, "us");
  report(caseName, "contact time (interpolated)", rec.interpolatedDuration(), expected.contactTime, 1e6, "us");
  report(caseName, "restitution", rec.restitution(), 1.0, 1.0, "");
  EXPECT_NEAR(rec.maxOverlap, expected.maxOverlap, relTol * expected.maxOverlap);
  EXPECT_NEAR(rec.maxForce, expected.maxForce, relTol * expected.maxForce);
  EXPECT_NEAR(rec.countDuration(), expected.contactTime, timeTol * expected.contactTime + rec.dt);
  EXPECT_NEAR(rec.interpolatedDuration(), expected.contactTime, timeTol * expected.contactTime);
  EXPECT_NEAR(rec.countDuration(), rec.interpolatedDuration(), rec.dt);
  EXPECT_NEAR(rec.restitution(), 1.0, eTol);
  EXPECT_EQ(rec.maxContactCount, 1);
}

// ---- G1: Chung & Ooi Test 1, two glass spheres at +-10 m/s ----

TEST(Verification, G1_ChungOoiTest1_ElasticSphereSphere) {
  const SphereCase glass{0.010, 2800.0, 4.8e10, 0.20, 1.0, 0.35};
  const double speed = 10.0;  // each sphere; relative approach speed 20 m/s
  const double m = sphereMass(glass);
  // Inputs reproduce the derived figures of verification.md (m, E*, R*, m*).
  EXPECT_NEAR(m, 1.17286e-2, 1e-5 * m);
  const HertzImpact expected = hertzImpact(glass.youngs / (2.0 * (1.0 - glass.poisson * glass.poisson)),
                                           0.5 * glass.radius, 0.5 * m, 2.0 * speed);
  // verification.md: delta_max = 274.11 um, F_max = 10.697 kN, t_c = 40.34 us (Hertz).
  EXPECT_NEAR(expected.maxOverlap, 274.11e-6, 0.01e-6);
  EXPECT_NEAR(expected.maxForce, 10.697e3, 1.0);
  EXPECT_NEAR(expected.contactTime, 40.34e-6, 0.01e-6);

  WorldDef def = singleMaterialDef(glass.density, glass.youngs, glass.poisson, glass.restitution, glass.friction);
  addSphereTemplate(def, glass.radius);
  def.gravity.setZero();
  def.timeStep = expected.contactTime / kStepsPerContact;
  def.expectedImpactSpeed = 2.0 * speed;
  const double gap = 3.37 * 2.0 * speed * def.timeStep;
  def.particles.push_back(ParticleDef{0, Vec3(-glass.radius - 0.5 * gap, 0, 0), Quat::Identity(), Vec3(speed, 0, 0), Vec3::Zero()});
  def.particles.push_back(ParticleDef{0, Vec3(glass.radius + 0.5 * gap, 0, 0), Quat::Identity(), Vec3(-speed, 0, 0), Vec3::Zero()});
  ImpactProbe probe;
  const double r = glass.radius;
  probe.overlap = [r](const World& w) { return 2.0 * r - (w.positions()[1] - w.positions()[0]).norm(); };
  probe.force = [](const World& w) { return w.forces()[1].norm(); };
  probe.contacts = [](const World& w) { return w.pairContactCount(); };
  probe.closingSpeed = [](const World& w) { return w.velocities()[0].x() - w.velocities()[1].x(); };
  const ImpactRecord rec = runImpact(def, probe);

  // Tolerances of verification.md G1: delta_max, F_max +-0.5 %; t_c +-1 %; |e - 1| <= 2e-3.
  expectHertz("G1", rec, expected, 0.005, 0.01, 2e-3);
  ASSERT_EQ(rec.velocitiesAfter.size(), 2u);
  report("G1", "rebound speed sphere 1", -rec.velocitiesAfter[0].x(), speed, 1.0, "m/s");
  report("G1", "rebound speed sphere 2", rec.velocitiesAfter[1].x(), speed, 1.0, "m/s");
  EXPECT_NEAR(-rec.velocitiesAfter[0].x(), speed, 2e-3 * speed);
  EXPECT_NEAR(rec.velocitiesAfter[1].x(), speed, 2e-3 * speed);
}

// ---- G2: Chung & Ooi Test 2, Al-alloy sphere on a rigid plane at 0.2 m/s ----

const SphereCase kAlAlloyG2{0.10, 2699.0, 7.0e10, 0.30, 1.0, 0.0};
constexpr double kSpeedG2 = 0.2;

void checkG2(bool mesh, const std::string& caseName) {
  const HertzImpact expected = hertzOnRigidWall(kAlAlloyG2, kSpeedG2);
  // verification.md: m = 11.3055 kg; delta_max = 49.717 um, F_max = 11.370 kN, t_c = 731.66 us.
  EXPECT_NEAR(sphereMass(kAlAlloyG2), 11.3055, 1e-4);
  EXPECT_NEAR(expected.maxOverlap, 49.717e-6, 0.001e-6);
  EXPECT_NEAR(expected.maxForce, 11.370e3, 1.0);
  EXPECT_NEAR(expected.contactTime, 731.66e-6, 0.01e-6);
  const ImpactRecord rec = runWallImpact(kAlAlloyG2, kSpeedG2, expected.contactTime / kStepsPerContact, mesh);
  // Tolerances as G1.
  expectHertz(caseName, rec, expected, 0.005, 0.01, 2e-3);
}

TEST(Verification, G2a_ChungOoiTest2_ElasticSphereAnalyticPlane) { checkG2(false, "G2a"); }

TEST(Verification, G2b_ChungOoiTest2_ElasticSphereTwoTriangleMesh) { checkG2(true, "G2b"); }

// ---- G3 and G7: restitution of the damped Hertz contact, Al-oxide sphere at 3.9 m/s ----

const SphereCase kAlOxide{2.5e-3, 4000.0, 3.8e11, 0.23, 1.0, 0.0};
constexpr double kSpeedG3 = 3.9;

SphereCase alOxideWithRestitution(double e) {
  SphereCase c = kAlOxide;
  c.restitution = e;
  return c;
}

TEST(Verification, G3_ChungOoiTest3_RestitutionSweep) {
  const HertzImpact elastic = hertzOnRigidWall(kAlOxide, kSpeedG3);
  // verification.md: elastic reference delta_max = 8.089 um, F_max = 615.35 N, t_c = 6.104 us.
  EXPECT_NEAR(elastic.maxOverlap, 8.089e-6, 0.001e-6);
  EXPECT_NEAR(elastic.maxForce, 615.35, 0.01);
  EXPECT_NEAR(elastic.contactTime, 6.104e-6, 0.001e-6);
  // Run at the coarsest step the tolerance is stated for: dt = t_c / 100.
  const double dt = elastic.contactTime / 100.0;
  struct Row { double e, eTol, timeRatio; };
  // e tolerance: 0.005 for e >= 0.5, 0.01 at e = 0.2; t_c/t_c0 = 1.296 / 1.093 / 1.025, +-1.5 %.
  const Row rows[] = {{0.2, 0.01, 1.296}, {0.5, 0.005, 1.093}, {0.8, 0.005, 1.025}};
  for (const Row& row : rows) {
    const std::string name = "G3 e=" + std::to_string(row.e).substr(0, 3);
    const ImpactRecord rec = runWallImpact(alOxideWithRestitution(row.e), kSpeedG3, dt, false);
    ASSERT_TRUE(rec.separated) << name;
    report(name, "restitution", rec.restitution(), row.e, 1.0, "");
    report(name, "t_c/t_c0 (steps x dt)", rec.countDuration() / elastic.contactTime, row.timeRatio, 1.0, "");
    report(name, "t_c/t_c0 (interpolated)", rec.interpolatedDuration() / elastic.contactTime, row.timeRatio, 1.0, "");
    EXPECT_NEAR(rec.restitution(), row.e, row.eTol) << name;
    const double expectedTime = row.timeRatio * elastic.contactTime;
    EXPECT_NEAR(rec.countDuration(), expectedTime, 0.015 * expectedTime + dt) << name;
    EXPECT_NEAR(rec.interpolatedDuration(), expectedTime, 0.015 * expectedTime) << name;
  }
}

TEST(Verification, G7_RestitutionTableVelocityIndependent) {
  const HertzImpact elastic = hertzOnRigidWall(kAlOxide, kSpeedG3);
  const double dt = elastic.contactTime / kStepsPerContact;
  struct Row { double e, overlapRatio, timeRatio; };
  // verification.md G7 (derived by integration): delta_max/delta_max0 and t_c/t_c0.
  const Row rows[] = {{0.2, 0.638, 1.296}, {0.4, 0.741, 1.134}, {0.6, 0.833, 1.064}, {0.8, 0.918, 1.025}};
  for (const Row& row : rows) {
    const std::string name = "G7 e=" + std::to_string(row.e).substr(0, 3);
    const ImpactRecord rec = runWallImpact(alOxideWithRestitution(row.e), kSpeedG3, dt, false);
    ASSERT_TRUE(rec.separated) << name;
    report(name, "restitution", rec.restitution(), row.e, 1.0, "");
    report(name, "delta_max/delta_max0", rec.maxOverlap / elastic.maxOverlap, row.overlapRatio, 1.0, "");
    report(name, "t_c/t_c0 (steps x dt)", rec.countDuration() / elastic.contactTime, row.timeRatio, 1.0, "");
    report(name, "t_c/t_c0 (interpolated)", rec.interpolatedDuration() / elastic.contactTime, row.timeRatio, 1.0, "");
    // Tolerances: e +-0.005; ratios +-1 % (count-based duration: plus one step).
    EXPECT_NEAR(rec.restitution(), row.e, 0.005) << name;
    EXPECT_NEAR(rec.maxOverlap / elastic.maxOverlap, row.overlapRatio, 0.01 * row.overlapRatio) << name;
    const double expectedTime = row.timeRatio * elastic.contactTime;
    EXPECT_NEAR(rec.countDuration(), expectedTime, 0.01 * expectedTime + dt) << name;
    EXPECT_NEAR(rec.interpolatedDuration(), expectedTime, 0.01 * expectedTime) << name;
  }
  // Velocity independence: the same restitution at a tenth and at twice the speed (same
  // tolerance), each at dt = t_c0(v) / 200.
  for (const double speed : {0.39, 7.8}) {
    const double dtSpeed = hertzOnRigidWall(kAlOxide, speed).contactTime / kStepsPerContact;
    for (const Row& row : rows) {
      const std::string name = "G7 e=" + std::to_string(row.e).substr(0, 3) + " v=" + std::to_string(speed).substr(0, 4);
      const ImpactRecord rec = runWallImpact(alOxideWithRestitution(row.e), speed, dtSpeed, false);
      ASSERT_TRUE(rec.separated) << name;
      report(name, "restitution", rec.restitution(), row.e, 1.0, "");
      EXPECT_NEAR(rec.restitution(), row.e, 0.005) << name;
    }
  }
}

// ---- G14: the two-triangle mesh gives the analytic plane's impact (G2 and G3 at e = 0.5) ----

void expectSameImpact(const std::string& caseName, const ImpactRecord& plane, const ImpactRecord& mesh) {
  ASSERT_TRUE(plane.separated && mesh.separated) << caseName;
  // Tolerance: <= 0.1 % difference from the analytic-plane run of the same code.
  const double tol = 1e-3;
  report(caseName, "mesh/plane max overlap", mesh.maxOverlap, plane.maxOverlap, 1e6, "um");
  report(caseName, "mesh/plane max force", mesh.maxForce, plane.maxForce, 1.0, "N");
  report(caseName, "mesh/plane contact time", mesh.interpolatedDuration(), plane.interpolatedDuration(), 1e6, "us");
  report(caseName, "mesh/plane restitution", mesh.restitution(), plane.restitution(), 1.0, "");
  EXPECT_NEAR(mesh.maxOverlap, plane.maxOverlap, tol * plane.maxOverlap) << caseName;
  EXPECT_NEAR(mesh.maxForce, plane.maxForce, tol * plane.maxForce) << caseName;
  EXPECT_NEAR(mesh.interpolatedDuration(), plane.interpolatedDuration(), tol * plane.interpolatedDuration()) << caseName;
  EXPECT_EQ(mesh.contactSteps, plane.contactSteps) << caseName;
  EXPECT_NEAR(mesh.restitution(), plane.restitution(), tol * plane.restitution()) << caseName;
  EXPECT_EQ(mesh.maxContactCount, 1) << caseName << ": double contact on the mesh";
}

TEST(Verification, G14_TriangleMeshEqualsAnalyticPlane) {
  const double dtG2 = hertzOnRigidWall(kAlAlloyG2, kSpeedG2).contactTime / kStepsPerContact;
  expectSameImpact("G14 (G2)", runWallImpact(kAlAlloyG2, kSpeedG2, dtG2, false),
                   runWallImpact(kAlAlloyG2, kSpeedG2, dtG2, true));
  const SphereCase damped = alOxideWithRestitution(0.5);
  const double dtG3 = hertzOnRigidWall(kAlOxide, kSpeedG3).contactTime / kStepsPerContact;
  expectSameImpact("G14 (G3, e=0.5)", runWallImpact(damped, kSpeedG3, dtG3, false),
                   runWallImpact(damped, kSpeedG3, dtG3, true));
}

}  // namespace
}  // namespace dem
