// Internal to the internode builder (dem/specimen.cpp, dem/specimen_tissue.cpp): the bark's
// rings under the tissue rule and the figures of the bonds' sections, by which the tissue rule
// sets the bond radius multipliers (docs/specimen.md, "Any resolution").
#pragma once

#include <array>
#include <vector>

#include "dem/specimen.h"

namespace dem::specimen_detail {

/// Centre radii of the bark rings, outer first (unit: m): as many rings n as fit radially
/// without overlap, n = floor(thickness / 2r + 0.01) (at least 1), each at the middle of one of n
/// equal sub-annuli of the bark: rho_k = outerRadius - thickness (k + 1/2) / n.
std::vector<double> barkRingRadii(double outerRadius, double thickness, double r);

/// One bond as a straight bar between the centres of its two spheres (world frame, unit: m).
struct BondBar {
  Vec3 a, b;
  int type = 0;        ///< index of the bond type (studyInternodeBondTypes)
  double radius = 0.0; ///< r_b (unit: m)
  double youngsModulus = 0.0;  ///< (unit: Pa)
};

/// The planes of the figures: `kSectionPlanes` planes x = const spread evenly over the middle
/// half of the length (L/4 .. 3L/4), clear of the ends.
constexpr int kSectionPlanes = 101;

/// One bond crossing a plane x = const: where (y, the lever of bending about z), its area and
/// second moment, its cos^2 weight to the axis and its modulus (units: m, m^2, m^4, 1, Pa).
struct SectionCrossing {
  double y, area, inertia, weight, E;
};

/// Adds the plane's second moment (unit: m^4) and bending stiffness (unit: N m^2) about the
/// centroid of the crossings' weighted areas, w (A (y - y0)^2 + I) and the same times E, bond by
/// bond to the two sums (bond by bond, so that sums over several planes keep their order).
void addSectionBending(const std::vector<SectionCrossing>& cross, double& secondMoment, double& bendingStiffness);

struct SectionMeans {
  std::array<double, 5> area{};  ///< cos^2-weighted crossing area per bond type (unit: m^2)
  double secondMoment = 0.0;     ///< as InternodeModel::sectionSecondMoment (unit: m^4)
  double bendingStiffness = 0.0; ///< as InternodeModel::sectionBendingStiffness (unit: N m^2)
};

/// Means over the planes of the crossing bonds' figures; each plane's second moment is taken
/// about the centroid of that plane's weighted areas (as at x = L/2 in dem/specimen.cpp).
SectionMeans meanSections(const std::vector<BondBar>& bars, double length);

/// Sum of pi r_b^2 times the centre distance, per bond type (unit: m^3).
std::array<double, 5> bondVolumes(const std::vector<BondBar>& bars);

}  // namespace dem::specimen_detail
