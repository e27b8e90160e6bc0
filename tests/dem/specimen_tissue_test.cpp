// The internode builder's tissue rule (dem/specimen_tissue.cpp, docs/specimen.md "Any
// resolution"): at the study's radius it is the study's build bit for bit; at 2/3, 1/2 and 1/3
// of it the built model's areas, section EI, bonds' section areas and mass match the tissue's
// closed forms, no spheres overlap and every particle is bonded.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem/dem.h"
#include "dem/specimen.h"

namespace dem {
namespace {

constexpr double kStudyRadius = 2.57623e-3;  // m

InternodeModel buildTissue(double r) {
  InternodeDef in;
  in.resolutionRule = ResolutionRule::Tissue;
  in.sphereRadius = r;
  return buildInternode(in);
}

TEST(SpecimenTissue, AtTheStudysRadiusItIsTheStudysBuildBitForBit) {
  const InternodeModel study = buildInternode(InternodeDef{});
  const InternodeModel tissue = buildTissue(kStudyRadius);
  const WorldDef& a = study.fragment;
  const WorldDef& b = tissue.fragment;
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (size_t i = 0; i < a.particles.size(); ++i) {
    EXPECT_EQ(a.particles[i].templateIndex, b.particles[i].templateIndex);
    EXPECT_EQ(a.particles[i].position, b.particles[i].position) << "particle " << i;
  }
  ASSERT_EQ(a.bonds.size(), b.bonds.size());
  for (size_t i = 0; i < a.bonds.size(); ++i) {
    EXPECT_EQ(a.bonds[i].particleA, b.bonds[i].particleA);
    EXPECT_EQ(a.bonds[i].particleB, b.bonds[i].particleB);
    EXPECT_EQ(a.bonds[i].sphereA, b.bonds[i].sphereA);
    EXPECT_EQ(a.bonds[i].sphereB, b.bonds[i].sphereB);
  }
  for (size_t k = 0; k < 5; ++k) EXPECT_EQ(a.bondTypes[k].radiusMultiplier, b.bondTypes[k].radiusMultiplier) << "type " << k;
  for (size_t k = 0; k < 2; ++k) EXPECT_EQ(a.materials[k].density, b.materials[k].density);
  EXPECT_EQ(study.sectionBendingStiffness, tissue.sectionBendingStiffness);
  // The study's report is unchanged by the new figures (the scenarios' notes).
  EXPECT_EQ(tissue.report.rfind(study.report, 0), 0u);
  EXPECT_EQ(study.report.find("tissue"), std::string::npos);
}

/// Tolerances that shrink with r (h = r / r_study): the bark's built annulus is off the
/// tissue's by less than one sphere radius at each surface, the pith disc's edge by less than
/// 2 r; the section EI by the thin-ring error of the rings' midpoints plus the bonds' spread.
class SpecimenTissueAtRadius : public ::testing::TestWithParam<double> {};

TEST_P(SpecimenTissueAtRadius, MatchesTheTissuesClosedForms) {
  const double h = GetParam();
  const double r = kStudyRadius * h;
  const InternodeModel m = buildTissue(r);
  const TissueFigures& f = m.tissue;
  std::printf("r = %.5f mm (h = %.4f): particles %zu, bonds %zu\n%s", r * 1e3, h, m.fragment.particles.size(),
              m.fragment.bonds.size(), m.report.c_str());
  const double Ro = 12.4e-3, tb = 2.0 * kStudyRadius, Ri = Ro - tb;
  // Closed forms of the tissue: the annulus and the disc.
  EXPECT_NEAR(f.barkArea, M_PI * (Ro * Ro - Ri * Ri), 1e-15);
  EXPECT_NEAR(f.pithArea, M_PI * Ri * Ri, 1e-15);
  EXPECT_EQ(m.barkRings, static_cast<int>(std::floor(1.0 / h + 0.01)));
  // Radii as written to three digits give the same rings.
  EXPECT_EQ(buildTissue(std::round(r * 1e5) * 1e-5).barkRings, m.barkRings);
  // No overlaps, every particle bonded.
  EXPECT_GE(m.minUnbondedGap, 0.0);
  EXPECT_EQ(m.unbondedParticles, 0);
  for (int k = 0; k < 5; ++k) EXPECT_GT(m.bondCounts[k], 0) << "bond type " << k;
  // The built areas: each surface of the bark within r of the tissue's (2 pi R_o r of area
  // each), the pith's edge within 2 r of R_i.
  EXPECT_NEAR(f.builtBarkArea, f.barkArea, 2.0 * (2.0 * M_PI * Ro * r) + 1e-12);
  EXPECT_NEAR(f.builtPithArea, f.pithArea, 2.0 * M_PI * Ri * (2.0 * r) + 4.0 * M_PI * r * r);
  // The reference's factors at every r (the rule), and the bonds' section areas with them.
  const InternodeModel study = buildInternode(InternodeDef{});
  EXPECT_NEAR(f.barkAreaFactor, study.tissue.barkAreaFactor, 1e-9 * study.tissue.barkAreaFactor);
  EXPECT_NEAR(f.pithAreaFactor, study.tissue.pithAreaFactor, 1e-9 * study.tissue.pithAreaFactor);
  EXPECT_NEAR(f.meanSectionArea[0], study.tissue.barkAreaFactor * f.barkArea, 1e-9 * f.meanSectionArea[0]);
  EXPECT_NEAR(f.meanSectionArea[2], study.tissue.pithAreaFactor * f.pithArea, 1e-9 * f.meanSectionArea[2]);
  // Mass per material: the tissue's (the study's layout's) in the World too.
  WorldDef def = m.fragment;
  def.gravity.setZero();
  def.timeStep = 1e-8;
  World world(def);
  double total = 0.0;
  for (int i = 0; i < world.particleCount(); ++i) total += world.particleMass(i);
  const double studyMass = study.tissue.materialMass[0] + study.tissue.materialMass[1];
  EXPECT_NEAR(total, studyMass, 1e-6 * studyMass);
  EXPECT_NEAR(f.materialMass[0], study.tissue.materialMass[0], 1e-9 * studyMass);
  // Section EI: the bonds' mean over sections against the tissue's E I.
  const double relEI = std::abs(f.meanSectionBendingStiffness / f.bendingStiffness - 1.0);
  std::printf("EI: bonds %.5g, tissue %.5g N m^2 (off by %.2f %%), bond critical step %.4g s\n",
              f.meanSectionBendingStiffness, f.bendingStiffness, 100.0 * relEI, world.bondCriticalTimeStep());
  EXPECT_LT(relEI, 0.03);  // measured 0.5 % to 2.3 % (docs/specimen.md)
}

INSTANTIATE_TEST_SUITE_P(Radii, SpecimenTissueAtRadius, ::testing::Values(1.0, 2.0 / 3.0, 0.5, 1.0 / 3.0));

TEST(SpecimenTissue, LayoutSeedsTurnTheRingsOfTheSameTissue) {
  const InternodeModel plain = buildTissue(0.5 * kStudyRadius);
  std::vector<double> ei;
  for (uint64_t seed : {1u, 2u, 3u}) {
    InternodeDef in;
    in.resolutionRule = ResolutionRule::Tissue;
    in.sphereRadius = 0.5 * kStudyRadius;
    in.layoutSeed = seed;
    const InternodeModel m = buildInternode(in);
    const InternodeModel again = buildInternode(in);
    // The same seed, the same layout; another seed, other positions, the same counts.
    ASSERT_EQ(m.fragment.particles.size(), again.fragment.particles.size());
    for (size_t i = 0; i < m.fragment.particles.size(); ++i)
      ASSERT_EQ(m.fragment.particles[i].position, again.fragment.particles[i].position);
    EXPECT_EQ(m.fragment.particles.size(), plain.fragment.particles.size());
    // Every particle off the axis moves (the pith's centre spheres, on it, do not).
    size_t moved = 0, offAxis = 0;
    for (size_t i = 0; i < m.fragment.particles.size(); ++i) {
      const Vec3& p = plain.fragment.particles[i].position;
      if (std::hypot(p.y(), p.z()) < 1e-9) continue;
      ++offAxis;
      if ((m.fragment.particles[i].position - p).norm() > 1e-9) ++moved;
    }
    EXPECT_EQ(moved, offAxis);
    EXPECT_GE(m.minUnbondedGap, 0.0);
    EXPECT_EQ(m.unbondedParticles, 0);
    EXPECT_NEAR(m.tissue.meanSectionArea[0], plain.tissue.meanSectionArea[0], 1e-9 * plain.tissue.meanSectionArea[0]);
    ei.push_back(m.tissue.meanSectionBendingStiffness);
    std::printf("layout seed %d: %zu bonds, EI %.5g N m^2\n", static_cast<int>(seed), m.fragment.bonds.size(),
                m.tissue.meanSectionBendingStiffness);
    EXPECT_NEAR(m.tissue.meanSectionBendingStiffness / m.tissue.bendingStiffness, 1.0, 0.03);
  }
  EXPECT_NE(ei[0], ei[1]);
}

TEST(SpecimenTissue, BadParametersAreRefusedWithTheirRule) {
  InternodeDef in;
  in.resolutionRule = ResolutionRule::Tissue;
  in.barkThickness = 1e-3;  // below 2 r
  EXPECT_THROW(buildInternode(in), DefinitionError);
  in.barkThickness = 0.0;
  in.barkColumns = 12;
  try {
    buildInternode(in);
    ADD_FAILURE() << "barkColumns accepted under the tissue rule";
  } catch (const DefinitionError& e) {
    EXPECT_NE(std::string(e.what()).find("barkColumns = 12: must be 0 under the tissue rule"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dem
