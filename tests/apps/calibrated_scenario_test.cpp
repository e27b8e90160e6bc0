// The calibrated set (docs/validation.md, "A calibrated set"): scenarios/maize_internode_calibrated.yaml
// and the three test scenarios that include it load, carry the stated changes into the DEM's
// bond types (the bark strengths times the fitted factor, the pith axial strengths times 0.01,
// the tissue rule at 0.644058 mm) and keep their rigs; the calibrated cut runs a few steps. The
// keys the set rests on (bond_types.<t>.strength_scale, bonds.strength_scale, the parallel
// law's stiffnesses per area) are read and refused with their line, key, value and rule.
// The calibrated cut's whole 10 ms against the measured 17.57 J: calibrated_cut_slow_test.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "apps/run_stages.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const fs::path kScenarios = fs::path(AGRIDEM_SOURCE_DIR) / "scenarios";

// The internode builder's bond type order (dem/specimen.h, model.md §5).
enum BondIndex { kBarkAxial = 0, kBarkTangential = 1, kPithAxial = 2, kPithTangential = 3, kPithToBark = 4 };

ScenarioDef load(const std::string& file) { return loadScenario((kScenarios / file).string()); }

std::vector<std::string> problemsOf(const std::string& text) {
  try {
    loadScenarioText(text, "test.yaml", kScenarios.string());
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  return {};
}

TEST(CalibratedScenario, TheSetReachesTheBondTypesAndTheTablesStayAsRead) {
  const ScenarioDef asRead = load("charpy_cutting.yaml");
  const ScenarioDef calibrated = load("charpy_cutting_calibrated.yaml");
  EXPECT_EQ(calibrated.name, "charpy_cutting_calibrated");
  EXPECT_TRUE(calibrated.specimen.tissueRule);
  EXPECT_DOUBLE_EQ(calibrated.specimen.sphereRadius, 0.644058e-3);
  const double factor = calibrated.bonds.strengthScaleFactor;
  EXPECT_GT(factor, 1.0);  // fitted: the bark is stronger than Table 4 reads
  EXPECT_EQ(calibrated.bonds.strengthScaleTypes, (std::vector<std::string>{"bark_axial", "bark_tangential"}));

  const Prepared a = prepare(asRead, nullptr);
  const Prepared c = prepare(calibrated, nullptr);
  const auto& ta = a.sim.world.bondTypes;
  const auto& tc = c.sim.world.bondTypes;
  ASSERT_EQ(ta.size(), 5u);
  ASSERT_EQ(tc.size(), 5u);
  for (int i : {kBarkAxial, kBarkTangential}) {
    SCOPED_TRACE(ta[static_cast<size_t>(i)].name);
    const auto& x = ta[static_cast<size_t>(i)];
    const auto& y = tc[static_cast<size_t>(i)];
    EXPECT_DOUBLE_EQ(y.maxCompressiveStress, factor * x.maxCompressiveStress);
    EXPECT_DOUBLE_EQ(y.maxTensileStress, factor * x.maxTensileStress);
    EXPECT_DOUBLE_EQ(y.maxShearStress, factor * x.maxShearStress);
    EXPECT_DOUBLE_EQ(y.youngsModulus, x.youngsModulus);
  }
  // Pith axial: Table 5's 20 / 30 / 15 MPa read as 0.2 / 0.3 / 0.15 MPa.
  EXPECT_DOUBLE_EQ(tc[kPithAxial].maxCompressiveStress, 20e6 * 0.01);
  EXPECT_DOUBLE_EQ(tc[kPithAxial].maxTensileStress, 30e6 * 0.01);
  EXPECT_DOUBLE_EQ(tc[kPithAxial].maxShearStress, 15e6 * 0.01);
  for (int i : {kPithTangential, kPithToBark}) {
    SCOPED_TRACE(ta[static_cast<size_t>(i)].name);
    EXPECT_DOUBLE_EQ(tc[static_cast<size_t>(i)].maxCompressiveStress, ta[static_cast<size_t>(i)].maxCompressiveStress);
    EXPECT_DOUBLE_EQ(tc[static_cast<size_t>(i)].maxTensileStress, ta[static_cast<size_t>(i)].maxTensileStress);
    EXPECT_DOUBLE_EQ(tc[static_cast<size_t>(i)].maxShearStress, ta[static_cast<size_t>(i)].maxShearStress);
  }
  // The tissue rule's counts at 0.644058 mm (docs/validation.md §5: 20 859 particles, 71 470 bonds).
  EXPECT_EQ(c.sim.world.particles.size(), 20859u);
  EXPECT_EQ(c.sim.world.bonds.size(), 71470u);
}

TEST(CalibratedScenario, EachTestKeepsItsRigWithEitherSet) {
  for (const std::string name : {"charpy_cutting", "three_point_bending", "side_compression"}) {
    SCOPED_TRACE(name);
    const ScenarioDef asRead = load(name + ".yaml");
    const ScenarioDef calibrated = load(name + "_calibrated.yaml");
    EXPECT_EQ(calibrated.test.kind, asRead.test.kind);
    EXPECT_EQ(calibrated.solver.duration, asRead.solver.duration);
    ASSERT_EQ(calibrated.parts.size(), asRead.parts.size());
    for (size_t i = 0; i < asRead.parts.size(); ++i) {
      EXPECT_EQ(calibrated.parts[i].name, asRead.parts[i].name);
      EXPECT_TRUE(calibrated.parts[i].position.isApprox(asRead.parts[i].position)) << asRead.parts[i].name;
    }
    EXPECT_TRUE(calibrated.specimen.center.isApprox(asRead.specimen.center));
    EXPECT_TRUE(calibrated.specimen.axis.isApprox(asRead.specimen.axis));
    EXPECT_FALSE(asRead.specimen.tissueRule);
    EXPECT_TRUE(calibrated.specimen.tissueRule);
  }
}

TEST(CalibratedScenario, TheCalibratedCutRunsAFewSteps) {
  const ScenarioDef def = load("charpy_cutting_calibrated.yaml");
  RunOptions opt;
  opt.outputDir = (fs::path(testing::TempDir()) / "agridem_calibrated_few_steps").string();
  fs::remove_all(opt.outputDir);
  opt.maxSteps = 20;
  opt.quiet = true;
  std::ostringstream log;
  opt.log = &log;
  const RunReport r = runScenario(def, opt);
  EXPECT_EQ(r.exitCode, kExitOk) << r.message << "\n" << log.str();
  EXPECT_EQ(r.steps, 20);
  EXPECT_TRUE(fs::exists(fs::path(opt.outputDir) / "summary.json"));
}

TEST(CalibratedScenario, StrengthScaleKeys) {
  const std::string base = "include: charpy_cutting.yaml\n";
  // Per type, and one factor over several types: they multiply.
  const ScenarioDef def = loadScenarioText(base +
                                               "bond_types:\n  pith_axial: {strength_scale: 0.5}\n"
                                               "bonds:\n  strength_scale: {factor: 3, types: [pith_axial, bark_axial]}\n",
                                           "test.yaml", kScenarios.string());
  const Prepared p = prepare(def, nullptr);
  EXPECT_DOUBLE_EQ(p.sim.world.bondTypes[kPithAxial].maxTensileStress, 30e6 * 1.5);
  EXPECT_DOUBLE_EQ(p.sim.world.bondTypes[kBarkAxial].maxShearStress, 5e6 * 3.0);
  EXPECT_DOUBLE_EQ(p.sim.world.bondTypes[kBarkTangential].maxShearStress, 2.5e6);
  // Without types: every type.
  const ScenarioDef all = loadScenarioText(base + "bonds:\n  strength_scale: {factor: 2}\n", "test.yaml", kScenarios.string());
  const Prepared q = prepare(all, nullptr);
  for (const auto& t : q.sim.world.bondTypes) EXPECT_GT(t.maxCompressiveStress, 0.0);
  EXPECT_DOUBLE_EQ(q.sim.world.bondTypes[kPithTangential].maxCompressiveStress, 2 * 10e3);

  EXPECT_EQ(problemsOf(base + "bond_types:\n  pith_axial: {strength_scale: 0}\n"),
            std::vector<std::string>{"test.yaml:3: bond_types.pith_axial.strength_scale = 0: must be > 0"});
  EXPECT_EQ(problemsOf(base + "bonds:\n  strength_scale: {factor: 2, types: [bark_axil]}\n"),
            std::vector<std::string>{"test.yaml:3: bonds.strength_scale.types[0] = bark_axil: not a bond type of bond_types"});
  EXPECT_EQ(problemsOf(base + "bonds:\n  strength_scale: {types: [bark_axial]}\n"),
            std::vector<std::string>{"test.yaml:3: bonds.strength_scale.factor: missing required key"});
}

TEST(CalibratedScenario, ParallelStiffnessPerAreaKeys) {
  const std::string base = "include: charpy_cutting.yaml\n";
  const ScenarioDef def = loadScenarioText(
      base + "bonds: {model: parallel}\nbond_types:\n  pith_axial: {normal_stiffness_per_area: 1.0e7 N/m^3, "
             "shear_stiffness_per_area: 4 MPa/mm}\n",
      "test.yaml", kScenarios.string());
  const Prepared p = prepare(def, nullptr);
  EXPECT_DOUBLE_EQ(p.sim.world.bondTypes[kPithAxial].normalStiffnessPerArea, 1.0e7);
  EXPECT_DOUBLE_EQ(p.sim.world.bondTypes[kPithAxial].shearStiffnessPerArea, 4e9);
  EXPECT_EQ(p.sim.world.bondTypes[kPithAxial].law, dem::BondLaw::ParallelBond);
  EXPECT_DOUBLE_EQ(p.sim.world.bondTypes[kBarkAxial].normalStiffnessPerArea, 0.0);  // E/L
  // Refused under the Timoshenko law (it would be ignored) and with the wrong dimension.
  EXPECT_EQ(problemsOf(base + "bond_types:\n  pith_axial: {normal_stiffness_per_area: 1.0e7 N/m^3}\n"),
            std::vector<std::string>{"test.yaml:3: bond_types.pith_axial.normal_stiffness_per_area = 1.0e7 N/m^3: only read "
                                     "by the parallel bond law (bonds.model: parallel)"});
  EXPECT_EQ(problemsOf(base + "bonds: {model: parallel}\nbond_types:\n  pith_axial: {normal_stiffness_per_area: 10 MPa}\n"),
            std::vector<std::string>{"test.yaml:4: bond_types.pith_axial.normal_stiffness_per_area = 10 MPa: wrong "
                                     "dimension: expected stiffness per area (N/m^3, Pa/m), got pressure (Pa, MPa)"});
}

// bonds.shear_stress (docs/bonds.md, "Breakage"): every bond type takes it; `mean` by default.
TEST(CalibratedScenario, ShearStressKey) {
  const std::string base = "include: charpy_cutting.yaml\n";
  const Prepared mean = prepare(load("charpy_cutting.yaml"), nullptr);
  for (const auto& t : mean.sim.world.bondTypes) EXPECT_EQ(t.shearStress, dem::BondShearStress::MeanOverSection) << t.name;
  const Prepared peak = prepare(loadScenarioText(base + "bonds: {shear_stress: solid_peak}\n", "test.yaml", kScenarios.string()), nullptr);
  for (const auto& t : peak.sim.world.bondTypes) EXPECT_EQ(t.shearStress, dem::BondShearStress::SolidSectionPeak) << t.name;
  EXPECT_EQ(problemsOf(base + "bonds: {shear_stress: peak}\n"),
            std::vector<std::string>{"test.yaml:2: bonds.shear_stress = peak: must be one of: mean, solid_peak"});
}

}  // namespace
}  // namespace app
