// Internode builder: layout of model.md §3 (choices stated in dem/specimen.h and
// docs/specimen.md), bonds by particle-type pair, and the figures the study reports.
#include "dem/specimen.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>
#include <vector>

#include "dem/specimen_tissue.h"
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
  // Bark rings (centre radii, outer first): the study's one ring at the outer surface, or the
  // tissue rule's rings filling the bark thickness (dem/specimen_tissue.h).
  const bool tissueRule = in.resolutionRule == ResolutionRule::Tissue;
  const double barkThickness = in.barkThickness > 0.0 ? in.barkThickness : 2.0 * in.referenceRadius;
  std::vector<double> ringRadii{0.5 * D - r};
  if (tissueRule) {
    if (!(in.referenceRadius > 0.0) || !std::isfinite(in.referenceRadius))
      fail("referenceRadius", in.referenceRadius, "must be finite and > 0 m");
    if (!(barkThickness >= 2.0 * r * (1.0 - 0.01)) || !std::isfinite(barkThickness))
      fail("barkThickness", barkThickness, "must be finite and >= 2 r (one ring of spheres)");
    if (in.barkColumns != 0) fail("barkColumns", in.barkColumns, "must be 0 under the tissue rule (each ring gets as many as fit)");
    if (in.pithOuterRingCount != 0)
      fail("pithOuterRingCount", in.pithOuterRingCount, "must be 0 under the tissue rule (as many as fit)");
    ringRadii = specimen_detail::barkRingRadii(0.5 * D, barkThickness, r);
  }
  const double pithOuter = ringRadii.back() - 2.0 * r;  // centres of the outer pith ring
  if (!(pithOuter >= 0.0) || !std::isfinite(D)) fail("diameter", D, "must be >= 6 r (a bark ring and a pith sphere)");
  const double pitch = s + 2.0 * r;                  // clumps end to end along a column
  const double halfClump = 0.5 * s + r;
  const double layerPitch = in.pithLayerPitch > 0.0 ? in.pithLayerPitch : 2.0 * r;
  if (!(layerPitch >= 2.0 * r)) fail("pithLayerPitch", layerPitch, "must be >= 2 r (layers must not overlap)");

  // Bark columns: as many as fit without overlap, counting the zip offset of the P2 columns.
  auto columnsThatFit = [&](double ringRadius) {
    const double axial = minAxialOffset(s, pitch);
    const double chord = std::sqrt(std::max(4.0 * r * r - axial * axial, 0.0));
    const double ratio = chord / (2.0 * ringRadius);
    int n = ratio >= 1.0 ? 2 : static_cast<int>(std::floor(M_PI / std::asin(ratio) + 1e-9));
    n -= n % 2;
    return std::max(n, 2);
  };
  auto columnsAt = [&](double ringRadius) {
    const int n = in.barkColumns == 0 ? columnsThatFit(ringRadius) : in.barkColumns;
    if (n < 2 || n % 2 != 0) fail("barkColumns", n, "must be even and >= 2 (P1 and P2 columns alternate)");
    // More columns than fit would overlap their neighbours (and a large count takes minutes to
    // bond): refused with the count that fits.
    if (n > columnsThatFit(ringRadius))
      fail("barkColumns", n,
           "must be at most " + std::to_string(columnsThatFit(ringRadius)) +
               " (the columns that fit around the bark ring without overlap; 0: as many as fit)");
    return n;
  };
  std::vector<int> ringColumns;
  for (double rho : ringRadii) ringColumns.push_back(columnsAt(rho));
  const int columns = ringColumns.front();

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

  // Layout seed: the rings' angles (bark rings outer first, then the pith rings), uniform in
  // one spacing, from std::mt19937_64, whose sequence the standard fixes (the same on every
  // platform); the double from its top 53 bits.
  std::mt19937_64 layoutDraw(in.layoutSeed);
  auto drawAngle = [&](int count) {
    return in.layoutSeed == 0 ? 0.0 : static_cast<double>(layoutDraw() >> 11) * 0x1.0p-53 * 2.0 * M_PI / count;
  };
  std::vector<double> barkPhase;
  for (int n : ringColumns) barkPhase.push_back(drawAngle(n));
  // Bark, ring by ring (outer first): column j at angle 2 pi j / n from +y; P1 on even j, P2
  // (shifted by pitch/2) on odd j.
  for (size_t ring = 0; ring < ringRadii.size(); ++ring) {
    const double rho = ringRadii[ring];
    const int n = ringColumns[ring];
    for (int j = 0; j < n; ++j) {
      const double angle = 2.0 * M_PI * j / n + barkPhase[ring];
      const double y = rho * std::cos(angle), z = rho * std::sin(angle);
      const bool isP1 = j % 2 == 0;
      for (double x = halfClump + (isP1 ? 0.0 : 0.5 * pitch); x + halfClump <= L * (1.0 + 1e-12); x += pitch)
        addParticle(isP1 ? 0 : 1, Vec3(x, y, z));
    }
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
  std::vector<double> pithPhase;
  for (const auto& ring : rings) pithPhase.push_back(in.pithRingPhase + drawAngle(ring.second));
  int layers = 0;
  for (double x = r; x + r <= L * (1.0 + 1e-12); x += layerPitch, ++layers) {
    const int t = layers % 2 == 0 ? 2 : 3;
    for (size_t ring = 0; ring < rings.size(); ++ring) {
      const auto& [rho, count] = rings[ring];
      for (int k = 0; k < count; ++k) {
        const double angle = pithPhase[ring] + 2.0 * M_PI * k / count;
        addParticle(t, Vec3(x, rho * std::cos(angle), rho * std::sin(angle)));
      }
    }
  }
  model.barkColumns = columns;
  model.barkRings = static_cast<int>(ringRadii.size());
  model.barkColumnsPerRing = ringColumns;
  model.barkRingRadii = ringRadii;
  model.pithLayers = layers;
  model.pithPerLayer = perLayer;

  // Bonds: per particle pair, the closest sphere pair if its surface gap <= tolerance * r.
  const int sphereCount = static_cast<int>(centres.size());
  const int particleCount = static_cast<int>(w.particles.size());
  std::vector<int> firstSphere(particleCount + 1, 0);
  for (int i = 0; i < sphereCount; ++i) firstSphere[ownerOf[i] + 1] = i + 1;
  for (int p = 0; p < particleCount; ++p) firstSphere[p + 1] = std::max(firstSphere[p + 1], firstSphere[p]);
  const double tolerance = in.bondGapTolerance * r;
  // Two particles farther apart along x than this have no spheres within the tolerance
  // (sphere centres at most s/2 from the particle's centre); skipping them keeps the order.
  const double reach = (s + 2.0 * r + tolerance) * (1.0 + 1e-9);
  model.minUnbondedGap = 1e300;
  for (int a = 0; a < particleCount; ++a) {
    for (int b = a + 1; b < particleCount; ++b) {
      if (std::abs(w.particles[b].position.x() - w.particles[a].position.x()) > reach) continue;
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

  // Every particle has a bond?
  {
    std::vector<char> bonded(static_cast<size_t>(particleCount), 0);
    for (const BondDef& b : w.bonds) bonded[static_cast<size_t>(b.particleA)] = bonded[static_cast<size_t>(b.particleB)] = 1;
    model.unbondedParticles = static_cast<int>(std::count(bonded.begin(), bonded.end(), 0));
  }
  // The bonds as bars (sphere centre to sphere centre) with the multipliers of `types`.
  auto bondBars = [&](const std::vector<BondTypeDef>& types) {
    std::vector<specimen_detail::BondBar> bars;
    for (const BondDef& b : w.bonds) {
      const int type = ruleType(w.particles[b.particleA].templateIndex, w.particles[b.particleB].templateIndex);
      const BondTypeDef& t = types[static_cast<size_t>(type)];
      bars.push_back({centres[firstSphere[b.particleA] + b.sphereA], centres[firstSphere[b.particleB] + b.sphereB], type,
                      t.radiusMultiplier * r, t.youngsModulus});
    }
    return bars;
  };
  // Mass per material of the model (union of the clump spheres) at the density given.
  auto materialMasses = [&]() {
    const double barkMass = computeTemplateProperties(w.templates[0], w.materials[0].density).mass;
    const double pithMass = computeTemplateProperties(w.templates[2], w.materials[1].density).mass;
    return std::array<double, 2>{barkMass * (model.particleCounts[0] + model.particleCounts[1]),
                                 pithMass * (model.particleCounts[2] + model.particleCounts[3])};
  };
  if (tissueRule) {
    // The tissue as the study's layout has it at referenceRadius (same D, L, tolerance,
    // clump spacing and layer pitch in units of r); each bond type's multiplier scaled so
    // that its measure equals the reference's (section area for the axial types 0 and 2,
    // volume for the others), each material's density so that its mass does. At
    // r = referenceRadius every ratio is exactly 1.
    InternodeDef ref = in;
    ref.resolutionRule = ResolutionRule::Study;
    ref.sphereRadius = in.referenceRadius;
    ref.clumpSpacing = in.clumpSpacing * (in.referenceRadius / r);
    ref.pithLayerPitch = in.pithLayerPitch * (in.referenceRadius / r);
    ref.targetMass = 0.0;
    ref.layoutSeed = 0;
    const InternodeModel reference = buildInternode(ref);
    const std::vector<specimen_detail::BondBar> bars = bondBars(w.bondTypes);
    const specimen_detail::SectionMeans own = specimen_detail::meanSections(bars, L);
    const std::array<double, 5> volume = specimen_detail::bondVolumes(bars);
    for (size_t k = 0; k < 5; ++k) {
      const bool axial = k == 0 || k == 2;
      const double target = axial ? reference.tissue.meanSectionArea[k] : reference.tissue.bondVolume[k];
      const double built = axial ? own.area[k] : volume[k];
      if (built > 0.0 && target > 0.0) w.bondTypes[k].radiusMultiplier *= std::sqrt(target / built);
    }
    const std::array<double, 2> own_mass = materialMasses();
    for (size_t k = 0; k < 2; ++k) w.materials[k].density *= reference.tissue.materialMass[k] / own_mass[k];
  }
  for (size_t k = 0; k < 5; ++k) model.radiusMultipliers[k] = w.bondTypes[k].radiusMultiplier;
  double mass = 0.0;
  {
    const std::array<double, 2> m = materialMasses();
    mass = m[0] + m[1];
  }
  model.densityUsed = w.materials[0].density;
  if (in.targetMass > 0.0) {
    const double scale = in.targetMass / mass;
    model.densityUsed = in.density * scale;
    for (MaterialDef& m : w.materials) m.density *= scale;
    mass *= scale;
  }
  model.densities = {w.materials[0].density, w.materials[1].density};
  model.tissue.materialMass = materialMasses();
  model.modelMass = mass;
  model.realMass = in.realMass;

  // Section as the bonds carry it: bonds crossing the plane x = L/2.
  {
    const double xc = 0.5 * L;
    std::vector<specimen_detail::SectionCrossing> cross;
    for (const BondDef& b : w.bonds) {
      const Vec3 pa = centres[firstSphere[b.particleA] + b.sphereA], pb = centres[firstSphere[b.particleB] + b.sphereB];
      if ((pa.x() - xc) * (pb.x() - xc) >= 0.0) continue;
      const double f = (xc - pa.x()) / (pb.x() - pa.x());
      const Vec3 p = pa + f * (pb - pa);
      const Vec3 dir = (pb - pa).normalized();
      const BondTypeDef& t = w.bondTypes[ruleType(w.particles[b.particleA].templateIndex, w.particles[b.particleB].templateIndex)];
      const double rb = t.radiusMultiplier * r;
      cross.push_back({p.y(), M_PI * rb * rb, 0.25 * M_PI * rb * rb * rb * rb, dir.x() * dir.x(), t.youngsModulus});
    }
    specimen_detail::addSectionBending(cross, model.sectionSecondMoment, model.sectionBendingStiffness);
    model.sectionBondCount = static_cast<int>(cross.size());
  }
  model.solidSecondMoment = M_PI * D * D * D * D / 64.0;

  // The tissue's figures (closed forms) and the built model's beside them.
  {
    TissueFigures& f = model.tissue;
    const double Ro = 0.5 * D, Ri = Ro - barkThickness;
    f.barkThickness = barkThickness;
    f.barkArea = M_PI * (Ro * Ro - Ri * Ri);
    f.pithArea = M_PI * Ri * Ri;
    f.barkSecondMoment = 0.25 * M_PI * (Ro * Ro * Ro * Ro - Ri * Ri * Ri * Ri);
    f.pithSecondMoment = 0.25 * M_PI * Ri * Ri * Ri * Ri;
    double barkMin = 1e300, barkMax = 0.0, pithMax = 0.0;
    for (int i = 0; i < sphereCount; ++i) {
      const double rho = std::hypot(centres[i].y(), centres[i].z());
      if (w.particles[ownerOf[i]].templateIndex < 2) {
        barkMin = std::min(barkMin, rho - r);
        barkMax = std::max(barkMax, rho + r);
      } else {
        pithMax = std::max(pithMax, rho + r);
      }
    }
    f.builtBarkArea = M_PI * (barkMax * barkMax - barkMin * barkMin);
    f.builtPithArea = M_PI * pithMax * pithMax;
    const std::vector<specimen_detail::BondBar> bars = bondBars(w.bondTypes);
    const specimen_detail::SectionMeans means = specimen_detail::meanSections(bars, L);
    f.meanSectionArea = means.area;
    f.bondVolume = specimen_detail::bondVolumes(bars);
    f.barkAreaFactor = f.meanSectionArea[0] / f.barkArea;
    f.pithAreaFactor = f.meanSectionArea[2] / f.pithArea;
    f.bendingStiffness = w.bondTypes[0].youngsModulus * f.barkAreaFactor * f.barkSecondMoment +
                         w.bondTypes[2].youngsModulus * f.pithAreaFactor * f.pithSecondMoment;
    f.meanSectionBendingStiffness = means.bendingStiffness;
  }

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
  if (tissueRule) {
    const TissueFigures& f = model.tissue;
    t << "tissue rule (reference r = " << in.referenceRadius * 1e3 << " mm): bark " << f.barkThickness * 1e3 << " mm thick in "
      << model.barkRings << " ring(s) of";
    for (int n : ringColumns) t << " " << n;
    t << " columns; " << model.unbondedParticles << " particles without a bond\n";
    t << "tissue areas: bark " << f.barkArea * 1e6 << " mm^2 (built " << f.builtBarkArea * 1e6 << "), pith "
      << f.pithArea * 1e6 << " mm^2 (built " << f.builtPithArea * 1e6 << "); bonds' section area: bark axial "
      << f.meanSectionArea[0] * 1e6 << " mm^2 (factor " << f.barkAreaFactor << "), pith axial " << f.meanSectionArea[2] * 1e6
      << " mm^2 (factor " << f.pithAreaFactor << ")\n";
    t << "radius multipliers:";
    for (size_t k = 0; k < 5; ++k) t << (k ? ", " : " ") << w.bondTypes[k].name << " " << model.radiusMultipliers[k];
    t << "; densities: bark " << model.densities[0] << ", pith " << model.densities[1] << " kg/m^3\n";
    t << "EI: tissue " << f.bendingStiffness << " N m^2, bonds' mean over sections " << f.meanSectionBendingStiffness
      << " N m^2 (ratio " << f.meanSectionBendingStiffness / f.bendingStiffness << ")\n";
  }
  model.report = t.str();
  return model;
}

}  // namespace dem
