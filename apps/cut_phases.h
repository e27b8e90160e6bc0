// The cut's work by phase (docs/output.md, "summary.json"; docs/scenarios.md, `test.edge`): a
// `test.kind: cutting` with `test.edge` books the trapezoid impulse of the cutting force, step
// by step, into three phases of the blade edge's travel across the stalk:
//   crossing       the edge not yet past the stalk's far side (it includes the approach, where
//                  the blade touches nothing and the force is zero),
//   wedge_passing  the edge past the far side, the blade's full thickness (test.blade_depth
//                  behind the edge) not yet,
//   after          the full thickness past the far side.
// The same segments as the whole-run figure (apps/run_measure.cpp), so the three add up to
// cutting_work_trapezoid_J to round-off. Plain numbers: no type of the run, so that the booking
// is tested on its own (tests/apps/cut_phases_test.cpp). Internal to the runner.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "apps/scenario.h"
#include "dem/math.h"

namespace app {

/// Where the stalk is and where the blade's edge is on its part, from the scenario.
struct CutGeometry {
  dem::Vec3 edgeInPart = dem::Vec3::Zero();  ///< the edge point in test.part's frame (unit: m)
  dem::Vec3 stalkPoint = dem::Vec3::Zero();  ///< a point of the stalk's axis: specimen.center (unit: m, world)
  /// test.direction with its component along the stalk's axis taken out, normalized: the edge's
  /// depth into the stalk is measured along it (unit vector, world).
  dem::Vec3 across = dem::Vec3::UnitX();
  double halfDiameter = 0.0;   ///< D / 2 of the specimen (unit: m): the near side at -D/2, the far side at +D/2
  double bladeDepth = 0.0;     ///< test.blade_depth: edge to the full thickness (unit: m)
  bool endAtFullPass = false;  ///< test.end: full_pass
  double fullPassMargin = 0.0; ///< test.full_pass_margin (unit: m)
};

/// The cut's geometry of a scenario, or empty when it has no phases (not a cutting test, or no
/// test.edge). The scenario is a validated one (apps/scenario_yaml.cpp checks the keys).
std::optional<CutGeometry> cutGeometry(const ScenarioDef& def);

/// The edge's depth along `across` from the stalk's axis (unit: m; negative before the axis)
/// for the part frame at `partPosition`, `partOrientation` (world).
double edgeDepth(const CutGeometry& g, const dem::Vec3& partPosition, const dem::Quat& partOrientation);

enum CutPhase : int { kCrossing = 0, kWedgePassing = 1, kAfter = 2 };

/// The phase of an edge at depth `depth` (unit: m).
CutPhase phaseAt(const CutGeometry& g, double depth);

/// The booking, step by step.
class CutPhaseBook {
 public:
  bool enabled() const { return m_geometry.has_value(); }
  const CutGeometry& geometry() const { return *m_geometry; }

  /// The state at the run's start: time (unit: s) and the edge's depth (unit: m).
  void start(const CutGeometry& g, double t, double depth);
  /// After a step ending at time `t` with the edge at `depth`, the cutting force `force` (unit:
  /// N) now, and the step's trapezoid impulse `segmentImpulse` (unit: N s): the impulse goes to
  /// the phase the edge was in at the step's start; the peak while crossing is taken at the
  /// step's end; the times the edge meets the near side, passes the far side and the full
  /// thickness passes it, interpolated linearly between the two ends of the step.
  void step(double t, double depth, double force, double segmentImpulse);

  /// The impulse booked to a phase (unit: N s).
  double impulse(CutPhase p) const { return m_impulse[static_cast<size_t>(p)]; }
  /// The largest cutting force at a step's end with the edge crossing (unit: N; 0 before any).
  double peakCrossing() const { return m_peakCrossing; }
  /// (unit: s) NaN until it happens.
  double edgeMeetsStalkTime() const { return m_meetTime; }
  double edgePastFarSideTime() const { return m_farTime; }
  double fullThicknessPastFarSideTime() const { return m_fullTime; }
  /// test.end: full_pass: the full thickness is past the far side by the margin.
  bool fullPassReached() const;

  /// The booked state as numbers, copied bit for bit by the checkpoint (apps/run_checkpoint.cpp),
  /// and back; restore returns false when `v` is not such a state.
  std::vector<double> saved() const;
  bool restore(const std::vector<double>& v);

 private:
  static constexpr double kNoTime = std::numeric_limits<double>::quiet_NaN();
  std::optional<CutGeometry> m_geometry;
  std::array<double, 3> m_impulse{};
  double m_peakCrossing = 0.0;
  double m_meetTime = kNoTime, m_farTime = kNoTime, m_fullTime = kNoTime;
  double m_lastTime = 0.0, m_lastDepth = 0.0;
};

/// The line the run prints at its end: the work of each phase at `speed` (unit: m/s, the
/// trapezoid method's), the peak while crossing and the times, and whether a full pass asked
/// for (test.end: full_pass) was not reached; empty when not enabled.
std::string cutPhasesLine(const CutPhaseBook& book, double speed);

}  // namespace app
