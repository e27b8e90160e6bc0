// Internode builder: layout of model.md §3 (choices stated in dem/specimen.h and
// docs/specimen.md), bonds by particle-type pair, and the figures the study reports.
#include "dem/specimen.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <vector>

#include "dem/templates.h"

namespace dem {

std::array<BondTypeDef, 5> studyInternodeBondTypes(BondLaw law) {
  // model.md §5 table: E, nu, sigma_c, sigma_t, tau, damping, radius multiplier.
  auto make = [law](const char* name, double E, double sc, double st, double tau, double mult) {
    BondTypeDef t;
    t.name = name;
    t.law = law;
    t.youngsModulus = E;
    t.poissonRatio = 0.15;
    t.maxCompressiveStress = sc;
    t.maxTensileStress = st;
    t.maxShearStress = tau;
    t.dampingCoefficient = 0.5;
    t.dampingConvention = BondDampingConvention::FractionOfCritical;
    t.strengthCoV = 0.0;
    t.radiusMultiplier = mult;
    return t;
  };
  return {make("bark axial", 1.0e8, 7.5e6, 10.0e6, 5.0e6, 1.0),
          make("bark tangential", 1.0e8, 3.75e6, 5.0e6, 2.5e6, 1.0),
          make("pith axial", 1.0e7, 2.0e7, 3.0e7, 1.5e7, 1.0),
          make("pith tangential", 1.0e6, 1.0e4, 1.0e6, 5.0e5, 0.5),
          make("pith to bark", 1.0e8, 1.3e7, 2.0e7, 1.0e7, 0.5)};
}

namespace {

void fail(const std::string& field, double value, const std::string& rule) {
  std::ostringstream line;
  line << "invalid internode definition (1 problem):\n  internode: " << field << " = " << value << ": " << rule;
  throw DefinitionError(line.str());
}

/// Smallest axial distance between a sphere of a P1 column and one of a P2 column (the two
/// patterns have period `pitch`; sphere offsets within a clump +-spacing/2).
double minAxialOffset(double spacing, double pitch) {
  const double p1[2] = {-0.5 * spacing, 0.5 * spacing};
  double best = 1e300;
  for (double a : p1) {
    for (double b : p1) {
      double d = std::fmod(std::abs((b + 0.5 * pitch) - a), pitch);
      d = std::min(d, pitch - d);
      best = std::min(best, d);
    }
  }
  return best;
}

}  // namespace

InternodeModel buildInternode(const InternodeDef& in) {
  const double r = in.sphereRadius, D = in.diameter, L = in.length;
  if (!(r > 0.0) || !std::isfinite(r)) fail("sphereRadius", r, "must be finite and > 0 m");
  if (!(L >= 3.0 * r) || !std::isfinite(L)) fail("length", L, "must be finite and hold at least one bark clump (>= 3 r)");
  const double s = in.clumpSpacing > 0.0 ? in.clumpSpacing : r;
  if (!(s < 2.0 * r)) fail("clumpSpacing", s, "must be < 2 r (the two spheres of a clump overlap)");
  const double barkRadius = 0.5 * D - r;             // centres of the bark spheres
  const double pithOuter = barkRadius - 2.0 * r;     // centres of the outer pith ring
  if (!(pithOuter >= 0.0) || !std::isfinite(D)) fail("diameter", D, "must be >= 6 r (a bark ring and a pith sphere)");
  const double pitch = s + 2.0 * r;                  // clumps end to end along a column
  const double halfClump = 0.5 * s + r;
  const double layerPitch = in.pithLayerPitch > 0.0 ? in.pithLayerPitch : 2.0 * r;
  if (!(layerPitch >= 2.0 * r)) fail("pithLayerPitch", layerPitch, "must be >= 2 r (layers must not overlap)");

  // Bark columns: as many as fit without overlap, counting the zip offset of the P2 columns.
  int columns = in.barkColumns;
  if (columns == 0) {
    const double axial = minAxialOffset(s, pitch);
    const double chord = std::sqrt(std::max(4.0 * r * r - axial * axial, 0.0));
    const double ratio = chord / (2.0 * barkRadius);
    columns = ratio >= 1.0 ? 2 : static_cast<int>(std::floor(M_PI / std::asin(ratio) + 1e-9));
    columns -= columns % 2;
    columns = std::max(columns, 2);
  }
  if (columns < 2 || columns % 2 != 0) fail("barkColumns", columns, "must be even and >= 2 (P1 and P2 columns alternate)");

  InternodeModel model;
  WorldDef& w = model.fragment;
  w.materials.push_back(MaterialDef{"bark", in.density, youngsModulusFromShear(in.barkShearModulus, in.poissonRatio), in.poissonRatio});
  w.materials.push_back(MaterialDef{"pith", in.density, youngsModulusFromShear(in.pithShearModulus, in.poissonRatio), in.poissonRatio});
  w.interactions.push_back(InteractionDef{0, 0, in.restitution, in.friction, in.rollingFriction});
  w.interactions.push_back(InteractionDef{0, 1, in.restitution, in.friction, in.rollingFriction});
  w.interactions.push_back(InteractionDef{1, 1, in.restitution, in.friction, in.rollingFriction});
  const TemplateDef clump{"", {SphereDef{Vec3(-0.5 * s, 0, 0), r}, SphereDef{Vec3(0.5 * s, 0, 0), r}}, 0};
  TemplateDef p1 = clump, p2 = clump;
  p1.name = "P1";
  p2.name = "P2";
  w.templates = {p1, p2, TemplateDef{"P3", {SphereDef{Vec3::Zero(), r}}, 1}, TemplateDef{"P4", {SphereDef{Vec3::Zero(), r}}, 1}};
  for (const BondTypeDef& t : in.bondTypes) w.bondTypes.push_back(t);
  w.bondTypeRules = {{0, 0, 0}, {1, 1, 0}, {0, 1, 1}, {2, 3, 2}, {2, 2, 3}, {3, 3, 3},
                     {0, 2, 4}, {0, 3, 4}, {1, 2, 4}, {1, 3, 4}};
  w.bondSeed = in.seed;

  // Sphere list of the builder (world centres), parallel to the particles' spheres.
  std::vector<Vec3> centres;
  std::vector<int> ownerOf;
  auto addParticle = [&](int templateIndex, const Vec3& position) {
    w.particles.push_back(ParticleDef{templateIndex, position, Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
    const int p = static_cast<int>(w.particles.size()) - 1;
    for (const SphereDef& sd : w.templates[templateIndex].spheres) {
      centres.push_back(position + sd.localCenter);
      ownerOf.push_back(p);
    }
    ++model.particleCounts[templateIndex];
  };

  // Bark: column j at angle 2 pi j / n from +y; P1 on even j, P2 (shifted by pitch/2) on odd j.
  for (int j = 0; j < columns; ++j) {
    const double angle = 2.0 * M_PI * j / columns;
    const double y = barkRadius * std::cos(angle), z = barkRadius * std::sin(angle);
    const bool isP1 = j % 2 == 0;
    for (double x = halfClump + (isP1 ? 0.0 : 0.5 * pitch); x + halfClump <= L * (1.0 + 1e-12); x += pitch)
      addParticle(isP1 ? 0 : 1, Vec3(x, y, z));
  }
  // Pith layers: concentric rings from the outer one (touching the bark) inwards.
  std::vector<std::pair<double, int>> rings;  // (radius, count)
  for (double rho = pithOuter; rho >= -1e-12; rho -= 2.0 * r) {
    if (rho < r) {  // room for one centre sphere
      if (rings.empty() || rings.back().first >= 2.0 * r - 1e-12) rings.emplace_back(0.0, 1);
      break;
    }
    int count = static_cast<int>(std::floor(M_PI / std::asin(std::min(r / rho, 1.0)) + 1e-9));
    if (rings.empty() && in.pithOuterRingCount > 0) count = std::min(count, in.pithOuterRingCount);
    rings.emplace_back(rho, count);
  }
  int perLayer = 0;
  for (const auto& ring : rings) perLayer += ring.second;
  int layers = 0;
  for (double x = r; x + r <= L * (1.0 + 1e-12); x += layerPitch, ++layers) {
    const int t = layers % 2 == 0 ? 2 : 3;
    for (const auto& [rho, count] : rings) {
      for (int k = 0; k < count; ++k) {
        const double angle = in.pithRingPhase + 2.0 * M_PI * k / count;
        addParticle(t, Vec3(x, rho * std::cos(angle), rho * std::sin(angle)));
      }
    }
  }
  model.barkColumns = columns;
  model.pithLayers = layers;
  model.pithPerLayer = perLayer;

  // Bonds: per particle pair, the closest sphere pair if its surface gap <= tolerance * r.
  const int sphereCount = static_cast<int>(centres.size());
  const int particleCount = static_cast<int>(w.particles.size());
  std::vector<int> firstSphere(particleCount + 1, 0);
  for (int i = 0; i < sphereCount; ++i) firstSphere[ownerOf[i] + 1] = i + 1;
  for (int p = 0; p < particleCount; ++p) firstSphere[p + 1] = std::max(firstSphere[p + 1], firstSphere[p]);
  const double tolerance = in.bondGapTolerance * r;
  model.minUnbondedGap = 1e300;
  for (int a = 0; a < particleCount; ++a) {
    for (int b = a + 1; b < particleCount; ++b) {
      double best = 1e300;
      int bestA = -1, bestB = -1;
      for (int i = firstSphere[a]; i < firstSphere[a + 1]; ++i)
        for (int j = firstSphere[b]; j < firstSphere[b + 1]; ++j) {
          const double gap = (centres[j] - centres[i]).norm() - 2.0 * r;
          if (gap < best) {
            best = gap;
            bestA = i - firstSphere[a];
            bestB = j - firstSphere[b];
          }
        }
      if (best <= tolerance) {
        w.bonds.push_back(BondDef{a, b, bestA, bestB, -1});
      } else {
        model.minUnbondedGap = std::min(model.minUnbondedGap, best);
      }
    }
  }
  auto ruleType = [&](int ta, int tb) {
    for (const BondTypeRuleDef& rule : w.bondTypeRules)
      if ((rule.templateA == ta && rule.templateB == tb) || (rule.templateA == tb && rule.templateB == ta)) return rule.bondType;
    return -1;
  };
  for (const BondDef& b : w.bonds) ++model.bondCounts[ruleType(w.particles[b.particleA].templateIndex, w.particles[b.particleB].templateIndex)];

  // Mass of the model (union of the clump spheres), optional density scaling.
  double mass = 0.0;
  {
    const double barkMass = computeTemplateProperties(w.templates[0], w.materials[0].density).mass;
    const double pithMass = computeTemplateProperties(w.templates[2], w.materials[1].density).mass;
    mass = barkMass * (model.particleCounts[0] + model.particleCounts[1]) +
           pithMass * (model.particleCounts[2] + model.particleCounts[3]);
  }
  model.densityUsed = in.density;
  if (in.targetMass > 0.0) {
    const double scale = in.targetMass / mass;
    model.densityUsed = in.density * scale;
    for (MaterialDef& m : w.materials) m.density *= scale;
    mass *= scale;
  }
  model.modelMass = mass;
  model.realMass = in.realMass;

  // Section as the bonds carry it: bonds crossing the plane x = L/2.
  {
    const double xc = 0.5 * L;
    struct Crossing { double y, z, area, inertia, weight, E; };
    std::vector<Crossing> cross;
    for (const BondDef& b : w.bonds) {
      const Vec3 pa = centres[firstSphere[b.particleA] + b.sphereA], pb = centres[firstSphere[b.particleB] + b.sphereB];
      if ((pa.x() - xc) * (pb.x() - xc) >= 0.0) continue;
      const double f = (xc - pa.x()) / (pb.x() - pa.x());
      const Vec3 p = pa + f * (pb - pa);
      const Vec3 dir = (pb - pa).normalized();
      const BondTypeDef& t = w.bondTypes[ruleType(w.particles[b.particleA].templateIndex, w.particles[b.particleB].templateIndex)];
      const double rb = t.radiusMultiplier * r;
      cross.push_back(Crossing{p.y(), p.z(), M_PI * rb * rb, 0.25 * M_PI * rb * rb * rb * rb, dir.x() * dir.x(), t.youngsModulus});
    }
    double sumA = 0.0, sumAy = 0.0;
    for (const Crossing& c : cross) {
      sumA += c.weight * c.area;
      sumAy += c.weight * c.area * c.y;
    }
    const double y0 = sumA > 0.0 ? sumAy / sumA : 0.0;
    for (const Crossing& c : cross) {
      const double Ic = c.weight * (c.area * (c.y - y0) * (c.y - y0) + c.inertia);
      model.sectionSecondMoment += Ic;
      model.sectionBendingStiffness += c.E * Ic;
    }
    model.sectionBondCount = static_cast<int>(cross.size());
  }
  model.solidSecondMoment = M_PI * D * D * D * D / 64.0;

  // Report.
  std::ostringstream t;
  t << std::setprecision(5);
  t << "internode D = " << D * 1e3 << " mm, L = " << L * 1e3 << " mm, r = " << r * 1e3 << " mm\n";
  t << "bark: " << columns << " columns (P1/P2 alternating, P2 shifted by " << 0.5 * pitch * 1e3
    << " mm), clump spacing " << s * 1e3 << " mm, pitch " << pitch * 1e3 << " mm\n";
  t << "pith: " << layers << " layers (P3/P4 alternating) of " << perLayer << " spheres, pitch " << layerPitch * 1e3 << " mm\n";
  t << "particles: P1 " << model.particleCounts[0] << ", P2 " << model.particleCounts[1] << ", P3 "
    << model.particleCounts[2] << ", P4 " << model.particleCounts[3] << ", total " << particleCount
    << " (" << sphereCount << " spheres)\n";
  t << "bonds:";
  for (size_t k = 0; k < 5; ++k) t << (k ? ", " : " ") << w.bondTypes[k].name << " " << model.bondCounts[k];
  t << ", total " << w.bonds.size() << " (gap tolerance " << in.bondGapTolerance << " r)\n";
  t << "mass: model " << model.modelMass * 1e3 << " g (density " << model.densityUsed << " kg/m^3) vs real "
    << model.realMass * 1e3 << " g (ratio " << model.modelMass / model.realMass << ")\n";
  t << "section at x = L/2: " << model.sectionBondCount << " bonds, I = " << model.sectionSecondMoment
    << " m^4 (solid pi D^4/64 = " << model.solidSecondMoment << " m^4, ratio "
    << model.sectionSecondMoment / model.solidSecondMoment << "), EI = " << model.sectionBendingStiffness << " N m^2\n";
  t << "smallest gap of unbonded spheres: " << model.minUnbondedGap * 1e3 << " mm\n";
  model.report = t.str();
  return model;
}

}  // namespace dem
