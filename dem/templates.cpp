#include "dem/templates.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace dem {

namespace {

/// The union's integration costs about 0.1 s a clump template, and a run creates its World
/// more than once (check, time-step estimate, the run; a study's cases): the results are kept
/// per process, keyed by the exact bits of the spheres, the density and the grid.
std::string propertiesKey(const TemplateDef& def, double density, int columnsPerAxis) {
  std::string key;
  auto append = [&key](const void* p, size_t n) { key.append(static_cast<const char*>(p), n); };
  append(&density, sizeof density);
  append(&columnsPerAxis, sizeof columnsPerAxis);
  for (const SphereDef& sp : def.spheres) {
    append(sp.localCenter.data(), 3 * sizeof(double));
    append(&sp.radius, sizeof sp.radius);
  }
  return key;
}

TemplateProperties integrateTemplateProperties(const TemplateDef& def, double density, int columnsPerAxis);

}  // namespace

TemplateProperties computeTemplateProperties(const TemplateDef& def, double density, int columnsPerAxis) {
  if (def.spheres.size() <= 1) return integrateTemplateProperties(def, density, columnsPerAxis);
  static std::mutex mutex;
  static std::map<std::string, TemplateProperties> known;
  const std::string key = propertiesKey(def, density, columnsPerAxis);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = known.find(key);
    if (it != known.end()) return it->second;
  }
  const TemplateProperties p = integrateTemplateProperties(def, density, columnsPerAxis);
  const std::lock_guard<std::mutex> lock(mutex);
  known.emplace(key, p);
  return p;
}

namespace {

TemplateProperties integrateTemplateProperties(const TemplateDef& def, double density, int columnsPerAxis) {
  TemplateProperties out;
  const size_t sphereCount = def.spheres.size();

  // Single sphere: closed form, isotropic inertia 2/5 m r^2.
  if (sphereCount == 1) {
    const double r = def.spheres[0].radius;
    out.volume = 4.0 / 3.0 * M_PI * r * r * r;
    out.mass = density * out.volume;
    out.centerOfMass = def.spheres[0].localCenter;
    out.inertia = Mat3::Identity() * (0.4 * out.mass * r * r);
    out.localSphereCenters = {Vec3::Zero()};
    out.sphereRadii = {r};
    out.isotropic = true;
    return out;
  }

  // Union of several spheres: for each column (y, z) of a grid over the bounding box, the
  // union of the spheres' chords along x is a set of intervals [a, b]; the x-moments of each
  // interval are exact (b - a, (b^2 - a^2)/2, (b^3 - a^3)/3), the (y, z) quadrature is the
  // midpoint rule. Moments are taken about the template origin, then shifted to the COM.
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const SphereDef& s : def.spheres) {
    lo = lo.cwiseMin(s.localCenter - Vec3::Constant(s.radius));
    hi = hi.cwiseMax(s.localCenter + Vec3::Constant(s.radius));
  }
  const double hy = (hi.y() - lo.y()) / columnsPerAxis;
  const double hz = (hi.z() - lo.z()) / columnsPerAxis;
  const double cellArea = hy * hz;
  double volume = 0.0, mx = 0.0, my = 0.0, mz = 0.0;
  double sxx = 0.0, syy = 0.0, szz = 0.0, sxy = 0.0, sxz = 0.0, syz = 0.0;  // integrals of x^2, ...
  std::vector<std::pair<double, double>> chords;
  chords.reserve(sphereCount);
  for (int iz = 0; iz < columnsPerAxis; ++iz) {
    const double z = lo.z() + (iz + 0.5) * hz;
    for (int iy = 0; iy < columnsPerAxis; ++iy) {
      const double y = lo.y() + (iy + 0.5) * hy;
      chords.clear();
      for (const SphereDef& s : def.spheres) {
        const double dy = y - s.localCenter.y(), dz = z - s.localCenter.z();
        const double h2 = s.radius * s.radius - dy * dy - dz * dz;
        if (h2 <= 0.0) continue;
        const double h = std::sqrt(h2);
        chords.emplace_back(s.localCenter.x() - h, s.localCenter.x() + h);
      }
      if (chords.empty()) continue;
      std::sort(chords.begin(), chords.end());
      // Merge overlapping chords and integrate each merged interval exactly in x.
      double a = chords[0].first, b = chords[0].second;
      auto addInterval = [&](double x0, double x1) {
        const double len = x1 - x0;
        const double ix = 0.5 * (x1 * x1 - x0 * x0);
        const double ixx = (x1 * x1 * x1 - x0 * x0 * x0) / 3.0;
        volume += len;
        mx += ix;
        my += y * len;
        mz += z * len;
        sxx += ixx;
        syy += y * y * len;
        szz += z * z * len;
        sxy += y * ix;
        sxz += z * ix;
        syz += y * z * len;
      };
      for (size_t k = 1; k < chords.size(); ++k) {
        if (chords[k].first <= b) {
          b = std::max(b, chords[k].second);
        } else {
          addInterval(a, b);
          a = chords[k].first;
          b = chords[k].second;
        }
      }
      addInterval(a, b);
    }
  }
  out.volume = volume * cellArea;
  out.mass = density * out.volume;
  const double v = volume;
  out.centerOfMass = Vec3(mx / v, my / v, mz / v);
  // Second moments about the COM (parallel-axis shift of the raw moments).
  const Vec3& c = out.centerOfMass;
  const double cxx = sxx / v - c.x() * c.x(), cyy = syy / v - c.y() * c.y(),
               czz = szz / v - c.z() * c.z();
  const double cxy = sxy / v - c.x() * c.y(), cxz = sxz / v - c.x() * c.z(),
               cyz = syz / v - c.y() * c.z();
  Mat3 inertia;
  inertia << cyy + czz, -cxy, -cxz,
             -cxy, cxx + czz, -cyz,
             -cxz, -cyz, cxx + cyy;
  out.inertia = out.mass * inertia;
  for (const SphereDef& s : def.spheres) {
    out.localSphereCenters.push_back(s.localCenter - c);
    out.sphereRadii.push_back(s.radius);
  }
  out.isotropic = false;
  return out;
}

}  // namespace

}  // namespace dem
