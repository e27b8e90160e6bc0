// Four-point bending of the tissue rule's internode in the linear range (the helper of
// tests/dem/specimen_bending_test.cpp and specimen_bending_slow_test.cpp; the closed form and
// the set-up are described there).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "dem/dem.h"
#include "dem/specimen.h"

namespace dem::test {

constexpr double kStudyRadius = 2.57623e-3;  // m

struct BendingResult {
  double measuredEI = 0.0;  ///< M / kappa (unit: N m^2)
  double theoryEI = 0.0;    ///< the closed form above (unit: N m^2)
  int particles = 0;
  int steps = 0;
  int intactBonds = 0, bonds = 0;
};

inline BendingResult fourPointBending(double h) {
  InternodeDef in;
  in.resolutionRule = ResolutionRule::Tissue;
  in.sphereRadius = kStudyRadius * h;
  const InternodeModel m = buildInternode(in);
  WorldDef def = m.fragment;
  def.gravity.setZero();
  const double L = in.length;
  World probe(def);
  def.timeStep = 0.4 * probe.bondCriticalTimeStep();  // the World takes up to 0.5
  World world(def);
  const int n = world.particleCount();
  BendingResult out;
  out.particles = n;

  // Load groups of bark particles by their x: ends (x < 12 mm, x > L - 12 mm) pushed along -y,
  // inner bands (10 mm wide at L/2 +- 25 mm) along +y; each group's total is F/2, shared by
  // mass so that no group accelerates its particles apart. The pith is not loaded: pushed
  // through its soft tangential bonds (compression strength 10 kPa, Table 5) it would break
  // some of them at finer radii even in this linear range.
  const std::vector<Vec3> x0(world.positions().begin(), world.positions().end());
  std::vector<int> group(static_cast<size_t>(n), -1);  // 0 left end, 1 left inner, 2 right inner, 3 right end
  for (int i = 0; i < n; ++i) {
    const double x = x0[static_cast<size_t>(i)].x();
    if (world.particleTemplate(i) >= 2) continue;  // bark only, as a rig presses the bark
    if (x < 12e-3) group[static_cast<size_t>(i)] = 0;
    else if (std::abs(x - (0.5 * L - 25e-3)) < 5e-3) group[static_cast<size_t>(i)] = 1;
    else if (std::abs(x - (0.5 * L + 25e-3)) < 5e-3) group[static_cast<size_t>(i)] = 2;
    else if (x > L - 12e-3) group[static_cast<size_t>(i)] = 3;
  }
  double groupMass[4] = {0, 0, 0, 0}, groupMx[4] = {0, 0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const int g = group[static_cast<size_t>(i)];
    if (g < 0) continue;
    groupMass[g] += world.particleMass(i);
    groupMx[g] += world.particleMass(i) * x0[static_cast<size_t>(i)].x();
  }
  // Moment in the zone: (F/2) times the lever from the end group's load centroid to the inner one's.
  const double lever = 0.5 * ((groupMx[1] / groupMass[1] - groupMx[0] / groupMass[0]) +
                              (groupMx[3] / groupMass[3] - groupMx[2] / groupMass[2]));
  // Curvature aimed at: a bark strain of 1e-4 at the outer surface (linear, far from breaking).
  const double kappaAim = 1e-4 / (0.5 * in.diameter);
  const TissueFigures& f = m.tissue;
  const double s = in.sphereRadius, r = in.sphereRadius;  // clump spacing = r (default)
  const double column = (s + 2.0 * r) / (2.0 * r);
  out.theoryEI = def.bondTypes[0].youngsModulus * f.barkAreaFactor * column * column * f.barkSecondMoment +
                 def.bondTypes[2].youngsModulus * f.pithAreaFactor * f.pithSecondMoment;
  const double M = out.theoryEI * kappaAim;
  const double halfF = M / lever;

  // Ramp the loads over 8 ms (slow against the lowest bending mode, a few ms), hold 8 ms, and
  // average the curvature over the last 4 ms.
  const double ramp = 8e-3, hold = 8e-3, average = 4e-3;
  const int steps = static_cast<int>(std::ceil((ramp + hold) / def.timeStep));
  out.steps = steps;
  double kappaSum = 0.0;
  int kappaCount = 0;
  for (int k = 0; k < steps; ++k) {
    const double t = k * def.timeStep;
    const double scale = std::min(1.0, t / ramp);
    if (t <= ramp + def.timeStep) {
      for (int i = 0; i < n; ++i) {
        const int g = group[static_cast<size_t>(i)];
        if (g < 0) continue;
        const double sign = (g == 0 || g == 3) ? -1.0 : 1.0;
        world.setParticleLoad(i, Vec3(0.0, sign * scale * halfF * world.particleMass(i) / groupMass[g], 0.0), Vec3::Zero());
      }
    }
    EXPECT_EQ(world.step(), kStepOk) << world.statusMessage();
    if (t > ramp + hold - average && k % 20 == 0) {
      // Least-squares parabola u_y(x) = c0 + c1 x + c2 x^2 over the bark particles in the
      // constant-moment zone (|x - L/2| < 15 mm); kappa = 2 c2.
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      Eigen::Vector3d b = Eigen::Vector3d::Zero();
      for (int i = 0; i < n; ++i) {
        const double xi = x0[static_cast<size_t>(i)].x() - 0.5 * L;
        if (world.particleTemplate(i) >= 2 || std::abs(xi) >= 15e-3) continue;
        const Eigen::Vector3d phi(1.0, xi, xi * xi);
        A += phi * phi.transpose();
        b += phi * (world.positions()[static_cast<size_t>(i)].y() - x0[static_cast<size_t>(i)].y());
      }
      const Eigen::Vector3d c = A.ldlt().solve(b);
      // Loads push the middle along +y and the ends along -y: the zone bends convex to -y.
      kappaSum += -2.0 * c[2];
      ++kappaCount;
    }
  }
  out.measuredEI = M / (kappaSum / kappaCount);
  out.intactBonds = world.intactBondCount();
  out.bonds = world.bondCount();
  std::printf("h = %.4f (r = %.4f mm): %d particles, %d steps of %.3g s; M = %.4g N m; EI measured %.4g, beam theory %.4g "
              "N m^2 (ratio %.4f)\n",
              h, r * 1e3, n, steps, def.timeStep, M, out.measuredEI, out.theoryEI, out.measuredEI / out.theoryEI);
  return out;
}

}  // namespace dem::test
