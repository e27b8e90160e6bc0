// Mass properties of particle templates: single spheres exact, unions of overlapping
// spheres against an independent 1-D integration of the solid of revolution.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/templates.h"

namespace dem {
namespace {

TEST(Templates, SingleSphereIsExact) {
  const TemplateDef t{"s", {SphereDef{Vec3(0.1, 0, 0), 0.002}}, 0};
  const TemplateProperties p = computeTemplateProperties(t, 2650.0);
  const double v = 4.0 / 3.0 * M_PI * 8e-9;
  EXPECT_DOUBLE_EQ(p.volume, v);
  EXPECT_DOUBLE_EQ(p.mass, 2650.0 * v);
  EXPECT_DOUBLE_EQ(p.inertia(1, 1), 0.4 * p.mass * 4e-6);
  EXPECT_TRUE(p.isotropic);
}

/// Union of two equal spheres (radius r, centres at x = 0 and x = d): volume, and the
/// inertia about the axis and across it, by Simpson's rule on the radius profile.
void twoSphereReference(double r, double d, double* volume, double* iAxial, double* iTransverse) {
  const int n = 200000;
  const double a = -r, b = d + r, h = (b - a) / n;
  double v = 0, ia = 0, it = 0;
  const double xc = 0.5 * d;
  for (int k = 0; k <= n; ++k) {
    const double x = a + k * h;
    const double dx = std::min(std::abs(x), std::abs(x - d));
    const double rho2 = std::max(r * r - dx * dx, 0.0);
    const double w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
    v += w * M_PI * rho2;
    ia += w * 0.5 * M_PI * rho2 * rho2;                                   // disc: (1/2) m rho^2
    it += w * (0.25 * M_PI * rho2 * rho2 + M_PI * rho2 * (x - xc) * (x - xc));  // disc about a diameter + shift
  }
  *volume = v * h / 3;
  *iAxial = ia * h / 3;
  *iTransverse = it * h / 3;
}

TEST(Templates, TwoSphereUnionMatchesIndependentIntegration) {
  // The study's bark particle: two spheres r = 2.57623 mm, centres r apart.
  const double r = 2.57623e-3, d = r, density = 2650.0;
  const TemplateDef t{"bark", {SphereDef{Vec3(0, 0, 0), r}, SphereDef{Vec3(d, 0, 0), r}}, 0};
  const TemplateProperties p = computeTemplateProperties(t, density);
  double v, ia, it;
  twoSphereReference(r, d, &v, &ia, &it);
  // Closed-form volume: 2 spheres minus the lens pi (4r + d)(2r - d)^2 / 12.
  const double vClosed = 2 * 4.0 / 3.0 * M_PI * r * r * r - M_PI * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0;
  EXPECT_NEAR(v, vClosed, 1e-9 * vClosed);
  EXPECT_NEAR(p.volume, vClosed, 2e-5 * vClosed);
  EXPECT_NEAR(p.centerOfMass.x(), 0.5 * d, 1e-5 * r);
  EXPECT_NEAR(p.centerOfMass.y(), 0.0, 1e-9 * r);
  EXPECT_NEAR(p.inertia(0, 0), density * ia, 5e-5 * density * ia);
  EXPECT_NEAR(p.inertia(1, 1), density * it, 5e-5 * density * it);
  EXPECT_NEAR(p.inertia(2, 2), density * it, 5e-5 * density * it);
  EXPECT_NEAR(p.inertia(0, 1), 0.0, 1e-6 * density * it);
  EXPECT_FALSE(p.isotropic);
  // Not the sum of the spheres: the union is lighter.
  EXPECT_LT(p.mass, 2 * density * 4.0 / 3.0 * M_PI * r * r * r);
}

TEST(Templates, KeptPropertiesAnswerOnlyTheSameSpheresAndDensity) {
  // The union's integration is kept per process (computeTemplateProperties): a second call
  // gives the same bits, and a change of density, of a radius or of a centre by one ulp is a
  // new integration, not the kept result.
  const TemplateDef t{"pair", {SphereDef{Vec3(-0.001, 0, 0), 0.002}, SphereDef{Vec3(0.001, 0, 0), 0.002}}, 0};
  const TemplateProperties a = computeTemplateProperties(t, 2650.0, 300);
  const TemplateProperties b = computeTemplateProperties(t, 2650.0, 300);
  EXPECT_EQ(a.mass, b.mass);
  EXPECT_EQ(a.inertia, b.inertia);
  EXPECT_DOUBLE_EQ(computeTemplateProperties(t, 1325.0, 300).mass, 0.5 * a.mass);
  TemplateDef larger = t;
  larger.spheres[1].radius = 0.003;
  EXPECT_GT(computeTemplateProperties(larger, 2650.0, 300).mass, a.mass);
  TemplateDef moved = t;
  moved.spheres[1].localCenter.x() = std::nextafter(0.001, 1.0);
  EXPECT_NE(computeTemplateProperties(moved, 2650.0, 300).centerOfMass.x(), a.centerOfMass.x());
  EXPECT_NE(computeTemplateProperties(t, 2650.0, 301).mass, a.mass);  // another grid
}

}  // namespace
}  // namespace dem
