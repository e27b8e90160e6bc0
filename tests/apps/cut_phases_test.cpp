// The cut's work by phase (apps/cut_phases.h) against a synthetic cut whose phases are known in
// closed form, and the scenario keys that set it up (test.edge, test.blade_depth, test.end,
// test.full_pass_margin) with their messages (instant: no run).
//
// The synthetic cut: an edge moving at a constant speed v across a stalk of diameter D from
// depth s0 (before the near side), a cutting force rising linearly, f(t) = a t. The trapezoid
// rule is exact for a linear force, so the impulse of a phase is a/2 (t1^2 - t0^2) between its
// step boundaries; the phases' boundaries, s = D/2 (the far side) and s = D/2 + blade_depth (the
// full thickness past it), fall between two steps, so each phase is right to one step's
// impulse (a t dt), and the three add up to the whole-run impulse to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "apps/cut_phases.h"
#include "apps/scenario_yaml.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const fs::path kScenarios = fs::path(AGRIDEM_SOURCE_DIR) / "scenarios";

// The study's stalk and wedge: D = 24.8 mm, full thickness 18.66 mm behind the edge.
CutGeometry studyGeometry() {
  CutGeometry g;
  g.edgeInPart = dem::Vec3(0.0, 0.0, -0.815);
  g.stalkPoint = dem::Vec3::Zero();
  g.across = dem::Vec3::UnitX();
  g.halfDiameter = 12.4e-3;
  g.bladeDepth = 18.66e-3;
  return g;
}

struct SyntheticCut {
  double v = 3.47;        // m/s
  double s0 = -17.07e-3;  // m, the edge's depth at t = 0
  double a = 2.0e4;       // N/s: f = a t
  double dt = 2.5e-6;     // s
  double depth(double t) const { return s0 + v * t; }
  double force(double t) const { return a * t; }
  double impulse(double t0, double t1) const { return 0.5 * a * (t1 * t1 - t0 * t0); }
  // When the edge is at depth s (unit: s).
  double timeAt(double s) const { return (s - s0) / v; }
};

// Runs the booking over `steps` steps of the synthetic cut; returns the whole-run impulse
// booked as apps/run_measure.cpp books it.
double runSynthetic(const SyntheticCut& c, CutPhaseBook& book, const CutGeometry& g, int steps) {
  book.start(g, 0.0, c.depth(0.0));
  double total = 0.0, lastForce = c.force(0.0);
  for (int k = 1; k <= steps; ++k) {
    const double t = k * c.dt;
    const double f = c.force(t);
    const double segment = 0.5 * (f + lastForce) * c.dt;
    total += segment;
    lastForce = f;
    book.step(t, c.depth(t), f, segment);
  }
  return total;
}

TEST(CutPhases, ASyntheticCutBooksEachPhaseAsTheClosedForm) {
  const SyntheticCut c;
  const CutGeometry g = studyGeometry();
  CutPhaseBook book;
  const int steps = 20000;  // 50 ms: the edge ends 156 mm past the axis
  const double total = runSynthetic(c, book, g, steps);
  const double tEnd = steps * c.dt;
  const double tMeet = c.timeAt(-g.halfDiameter), tFar = c.timeAt(g.halfDiameter),
               tFull = c.timeAt(g.halfDiameter + g.bladeDepth);
  // One step's impulse at the largest force of the phase: where a boundary falls in a step.
  const double resolution = c.a * tEnd * c.dt;
  EXPECT_NEAR(book.impulse(kCrossing), c.impulse(0.0, tFar), c.a * tFar * c.dt);
  EXPECT_NEAR(book.impulse(kWedgePassing), c.impulse(tFar, tFull), c.a * tFull * c.dt);
  EXPECT_NEAR(book.impulse(kAfter), c.impulse(tFull, tEnd), resolution);
  // The phases are disjoint and cover the run: they add up to the whole.
  const double sum = book.impulse(kCrossing) + book.impulse(kWedgePassing) + book.impulse(kAfter);
  EXPECT_NEAR(sum, total, 1e-12 * total);
  EXPECT_NEAR(total, c.impulse(0.0, tEnd), 1e-9 * total);  // the trapezoid is exact for a linear force
  // Times interpolated between two steps: exact for an edge at constant speed (to round-off).
  EXPECT_NEAR(book.edgeMeetsStalkTime(), tMeet, 1e-12);
  EXPECT_NEAR(book.edgePastFarSideTime(), tFar, 1e-12);
  EXPECT_NEAR(book.fullThicknessPastFarSideTime(), tFull, 1e-12);
  // The peak while crossing: the rising force at the last step end before the far side.
  EXPECT_LE(book.peakCrossing(), c.force(tFar));
  EXPECT_GT(book.peakCrossing(), c.force(tFar - c.dt));
  // Without test.end: full_pass the booking never ends a run.
  EXPECT_FALSE(book.fullPassReached());
  EXPECT_FALSE(cutPhasesLine(book, 3.47).empty());
}

TEST(CutPhases, AFlatPlateHasNoWedgePhase) {
  const SyntheticCut c;
  CutGeometry g = studyGeometry();
  g.bladeDepth = 0.0;
  CutPhaseBook book;
  const double total = runSynthetic(c, book, g, 8000);
  EXPECT_EQ(book.impulse(kWedgePassing), 0.0);
  EXPECT_NEAR(book.impulse(kCrossing) + book.impulse(kAfter), total, 1e-12 * total);
  EXPECT_EQ(book.edgePastFarSideTime(), book.fullThicknessPastFarSideTime());
}

TEST(CutPhases, TheFullPassEndsWhenTheFullThicknessIsTheMarginPastTheFarSide) {
  const SyntheticCut c;
  CutGeometry g = studyGeometry();
  g.endAtFullPass = true;
  g.fullPassMargin = 2.5e-3;
  CutPhaseBook book;
  book.start(g, 0.0, c.depth(0.0));
  EXPECT_NE(cutPhasesLine(book, 3.47).find("full_pass: not reached"), std::string::npos) << "not yet at the start";
  int k = 0;
  while (!book.fullPassReached() && k < 100000) {
    ++k;
    book.step(k * c.dt, c.depth(k * c.dt), 0.0, 0.0);
  }
  const double tEnd = c.timeAt(g.halfDiameter + g.bladeDepth + g.fullPassMargin);
  // The first step at or past the point: within one step after it.
  EXPECT_GE(k * c.dt, tEnd - 1e-12);
  EXPECT_LT(k * c.dt, tEnd + c.dt);
  EXPECT_EQ(cutPhasesLine(book, 3.47).find("not reached"), std::string::npos) << cutPhasesLine(book, 3.47);
}

TEST(CutPhases, AnEdgeThatStartsInsideTheStalkMetItAtTheStart) {
  CutPhaseBook book;
  book.start(studyGeometry(), 1e-3, 0.0);
  EXPECT_EQ(book.edgeMeetsStalkTime(), 1e-3);
  EXPECT_TRUE(std::isnan(book.edgePastFarSideTime()));
}

TEST(CutPhases, TheSavedStateRestoresTheSameBooking) {
  const SyntheticCut c;
  const CutGeometry g = studyGeometry();
  CutPhaseBook whole, first;
  runSynthetic(c, whole, g, 6000);
  runSynthetic(c, first, g, 3000);
  CutPhaseBook resumed;
  resumed.start(g, 0.0, c.depth(0.0));
  ASSERT_TRUE(resumed.restore(first.saved()));
  double lastForce = c.force(3000 * c.dt);
  for (int k = 3001; k <= 6000; ++k) {
    const double t = k * c.dt;
    const double segment = 0.5 * (c.force(t) + lastForce) * c.dt;
    lastForce = c.force(t);
    resumed.step(t, c.depth(t), c.force(t), segment);
  }
  // Bit for bit: the same sums in the same order.
  EXPECT_EQ(resumed.saved(), whole.saved());
  EXPECT_FALSE(resumed.restore({1.0, 2.0}));
  CutPhaseBook off;
  EXPECT_TRUE(off.restore({}));
  EXPECT_FALSE(off.restore(first.saved()));
}

// ---- the scenario keys ----

ScenarioDef loadCharpy(const std::vector<std::pair<std::string, std::string>>& sets) {
  LoadOptions options;
  options.checkMeshes = false;
  int line = 0;
  for (const auto& [path, value] : sets) options.overrides.push_back(KeyOverride{path, value, "--set", ++line});
  return loadScenario((kScenarios / "charpy_cutting.yaml").string(), options);
}

// The one message of a scenario that must be refused.
std::string refusal(const std::vector<std::pair<std::string, std::string>>& sets) {
  try {
    loadCharpy(sets);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(CutPhaseKeys, TheShippedCutStatesTheEdgeAndTheWedgesDepth) {
  const ScenarioDef def = loadCharpy({});
  ASSERT_TRUE(def.test.edge.has_value());
  EXPECT_TRUE(def.test.edge->isApprox(dem::Vec3(0.0, 0.0, -0.815)));
  EXPECT_DOUBLE_EQ(def.test.bladeDepth, 18.66e-3);
  EXPECT_FALSE(def.test.endAtFullPass);
  const std::optional<CutGeometry> g = cutGeometry(def);
  ASSERT_TRUE(g.has_value());
  EXPECT_DOUBLE_EQ(g->halfDiameter, 12.4e-3);
  EXPECT_TRUE(g->across.isApprox(dem::Vec3::UnitX()));
  // The arm hanging (the mesh's frame at the pivot, 815 mm up): the edge on the stalk's axis.
  EXPECT_NEAR(edgeDepth(*g, dem::Vec3(0.0, 0.0, 0.815), dem::Quat::Identity()), 0.0, 1e-15);
  // The full-pass variant names the end rule and its margin.
  const ScenarioDef full = loadScenario((kScenarios / "charpy_cutting_full_pass.yaml").string(),
                                        LoadOptions{false, {}});
  EXPECT_TRUE(full.test.endAtFullPass);
  EXPECT_GT(full.test.fullPassMargin, 0.0);
  // The other blades keep the edge and state their own depth.
  EXPECT_DOUBLE_EQ(loadScenario((kScenarios / "charpy_cutting_serrated.yaml").string(), LoadOptions{false, {}})
                       .test.bladeDepth,
                   4e-3);
  EXPECT_DOUBLE_EQ(loadScenario((kScenarios / "charpy_cutting_obj_blade.yaml").string(), LoadOptions{false, {}})
                       .test.bladeDepth,
                   15.875e-3);
}

TEST(CutPhaseKeys, WithoutAnEdgeThereAreNoPhases) {
  const ScenarioDef def = loadCharpy({{"test.edge", "~"}, {"test.blade_depth", "~"}});
  EXPECT_FALSE(def.test.edge.has_value());
  EXPECT_FALSE(cutGeometry(def).has_value());
}

TEST(CutPhaseKeys, BadValuesAreRefusedWithTheirPlaceKeyValueAndRule) {
  struct Case {
    std::vector<std::pair<std::string, std::string>> sets;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{{"test.blade_depth", "-1 mm"}}, "--set 1: test.blade_depth = -1 mm: must be >= 0"},
      {{{"test.edge[2]", "-815 kg"}}, "--set 1: test.edge[2] = -815 kg: "},
      {{{"test.end", "whole"}}, "--set 1: test.end = whole: must be one of: duration, full_pass"},
      {{{"test.end", "full_pass"}}, "test.full_pass_margin: missing required key with test.end: full_pass"},
      {{{"test.full_pass_margin", "2 mm"}}, "--set 1: test.full_pass_margin = 2 mm: only with test.end: full_pass"},
      {{{"test.edge", "~"}, {"test.end", "full_pass"}, {"test.full_pass_margin", "1 mm"}},
       "test.end = full_pass: full_pass needs test.edge"},
      {{{"test.edge", "~"}}, "test.blade_depth = 18.66 mm: only with test.edge"},
      {{{"test.direction[0]", "0"}, {"test.direction[2]", "1"}},
       "test.edge = [0, 0, -815 mm]: test.direction runs along the specimen's axis"},
      {{{"test.kind", "bending"}}, "test.edge = [0, 0, -815 mm]: only for test.kind: cutting"},
  };
  for (const Case& c : cases) {
    const std::string message = refusal(c.sets);
    EXPECT_NE(message.find(c.expected), std::string::npos) << "expected \"" << c.expected << "\" in:\n" << message;
  }
  // Not three lengths: in a file over the shipped one, named by its line.
  try {
    loadScenarioText("include: charpy_cutting.yaml\ntest:\n  edge: [0, 0]\n", "over.yaml", kScenarios.string(),
                     LoadOptions{false, {}});
    ADD_FAILURE() << "test.edge: [0, 0] was taken";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("over.yaml:3: test.edge = [0, 0]: must be a list of 3 values"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace app
