// The internode builder's tissue rule (docs/specimen.md, "Any resolution"): the bark rings
// that fill a bark of given thickness at any sphere radius, and the bonds' section figures
// by which the bond radius multipliers are set.
#include "dem/specimen_tissue.h"

#include <algorithm>
#include <cmath>

namespace dem::specimen_detail {

std::vector<double> barkRingRadii(double outerRadius, double thickness, double r) {
  // + 0.01: rings may lie up to 1 % of a sphere diameter closer than touching (bonded, the
  // overlap at most 0.02 r), so that radii written to three digits (1.29 mm, 0.86 mm: 1.997
  // and 2.996 rings of the study's 5.15 mm) get the rings of 1/2 and 1/3 of the study's r.
  const int n = std::max(1, static_cast<int>(std::floor(thickness / (2.0 * r) + 0.01)));
  std::vector<double> radii;
  for (int k = 0; k < n; ++k) radii.push_back(outerRadius - thickness * (k + 0.5) / n);
  return radii;
}

void addSectionBending(const std::vector<SectionCrossing>& cross, double& secondMoment, double& bendingStiffness) {
  double sumA = 0.0, sumAy = 0.0;
  for (const SectionCrossing& c : cross) {
    sumA += c.weight * c.area;
    sumAy += c.weight * c.area * c.y;
  }
  const double y0 = sumA > 0.0 ? sumAy / sumA : 0.0;
  for (const SectionCrossing& c : cross) {
    const double Ic = c.weight * (c.area * (c.y - y0) * (c.y - y0) + c.inertia);
    secondMoment += Ic;
    bendingStiffness += c.E * Ic;
  }
}

SectionMeans meanSections(const std::vector<BondBar>& bars, double length) {
  SectionMeans out;
  std::vector<SectionCrossing> cross;
  for (int j = 0; j < kSectionPlanes; ++j) {
    const double x = length * (0.25 + 0.5 * (j + 0.5) / kSectionPlanes);
    cross.clear();
    for (const BondBar& bar : bars) {
      if ((bar.a.x() - x) * (bar.b.x() - x) >= 0.0) continue;
      const double f = (x - bar.a.x()) / (bar.b.x() - bar.a.x());
      const Vec3 p = bar.a + f * (bar.b - bar.a);
      const Vec3 dir = (bar.b - bar.a).normalized();
      const double A = M_PI * bar.radius * bar.radius;
      const double w = dir.x() * dir.x();
      cross.push_back(SectionCrossing{p.y(), A, 0.25 * A * bar.radius * bar.radius, w, bar.youngsModulus});
      out.area[static_cast<size_t>(bar.type)] += w * A;
    }
    // Bending about the z axis (y the lever), as at x = L/2 in dem/specimen.cpp.
    addSectionBending(cross, out.secondMoment, out.bendingStiffness);
  }
  for (double& a : out.area) a /= kSectionPlanes;
  out.secondMoment /= kSectionPlanes;
  out.bendingStiffness /= kSectionPlanes;
  return out;
}

std::array<double, 5> bondVolumes(const std::vector<BondBar>& bars) {
  std::array<double, 5> v{};
  for (const BondBar& bar : bars) v[static_cast<size_t>(bar.type)] += M_PI * bar.radius * bar.radius * (bar.b - bar.a).norm();
  return v;
}

}  // namespace dem::specimen_detail
