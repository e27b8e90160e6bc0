// The run's measurements (apps/run_stages.h): the test's force and travel, the main curve,
// the peak force, the cutting impulse and impact speed, the kinetic-to-strain ratios, and the
// test's figures in summary.json (docs/output.md).
#include <algorithm>
#include <cmath>

#include "apps/run_stages.h"
#include "apps/run_values.h"
#include "dem/dem.h"
#include "machine/machine.h"

namespace app {
namespace {

/// Strain energy below which the kinetic-to-strain ratio is not taken (unit: J): 1 uJ, about
/// the strain of the internode under 1 N.
constexpr double kStrainFloor = 1e-6;

// A figure of summary.json: a number, or null when it could not be computed.
void addNumber(std::vector<SummaryValue>& s, const std::string& key, double v) {
  s.push_back({key, std::isfinite(v) ? std::optional<double>(v) : std::nullopt, std::nullopt});
}

// The cut's work by phase (apps/cut_phases.h): null without test.edge.
void addCutPhaseFigures(const CutPhaseBook& book, double speed, std::vector<SummaryValue>& s) {
  const bool on = book.enabled();
  addNumber(s, "cutting_work_crossing_J", on ? book.impulse(kCrossing) * speed : kNaN);
  addNumber(s, "cutting_work_wedge_passing_J", on ? book.impulse(kWedgePassing) * speed : kNaN);
  addNumber(s, "cutting_work_after_J", on ? book.impulse(kAfter) * speed : kNaN);
  addNumber(s, "peak_force_crossing_N", on ? book.peakCrossing() : kNaN);
  addNumber(s, "edge_meets_stalk_s", on ? book.edgeMeetsStalkTime() : kNaN);
  addNumber(s, "edge_past_far_side_s", on ? book.edgePastFarSideTime() : kNaN);
  addNumber(s, "full_thickness_past_far_side_s", on ? book.fullThicknessPastFarSideTime() : kNaN);
}

}  // namespace

void startMeasuring(RunState& run) {
  const ScenarioDef& def = run.def;
  const machine::Machine& mach = run.machine();
  Measurements& m = run.measured;
  m.testBody = def.test.kind == TestKind::None ? -1 : mach.findBody(def.test.part);
  m.stopBody = def.solver.stopPart.empty() ? -1 : mach.findBody(def.solver.stopPart);
  switch (def.test.kind) {
    case TestKind::Bending: m.curveHeader = {"displacement_m", "force_N"}; break;
    case TestKind::Compression: m.curveHeader = {"deflection_pct", "force_N", "displacement_m"}; break;
    case TestKind::Cutting: m.curveHeader = {"time_s", "cutting_force_N"}; break;
    case TestKind::None: m.curveHeader = {"time_s", "particle_kinetic_J", "wall_contacts"}; break;
  }
  if (m.testBody >= 0) m.bodyEnergy0 = mach.kineticEnergy(m.testBody) + mach.potentialEnergy(m.testBody);
  m.testBinding = m.testBody >= 0 ? run.sim->bindingOf(m.testBody) : nullptr;
  if (const std::optional<CutGeometry> g = cutGeometry(def); g && m.testBody >= 0) {
    const machine::Pose pose = mach.partPose(m.testBody);
    m.cutPhases.start(*g, run.sim->time(), edgeDepth(*g, pose.position, pose.orientation));
  }
}

double testForce(const RunState& run) {
  const int body = run.measured.testBody;
  return body >= 0 ? -run.sim->measuredWrench(body).force.dot(run.def.test.direction) : 0.0;
}

double testDisplacement(const RunState& run) {
  const int body = run.measured.testBody;
  return body >= 0 ? run.machine().drivePosition(body).dot(run.def.test.direction) : 0.0;
}

void measureStep(RunState& run) {
  const ScenarioDef& def = run.def;
  const dem::World& world = run.world();
  const machine::Machine& mach = run.machine();
  Measurements& m = run.measured;
  const double dt = run.dt;
  const double f = testForce(run);
  if (m.testBody >= 0 && f > m.peakForce) {
    m.peakForce = f;
    m.displacementAtPeak = testDisplacement(run);
  }
  if (def.test.kind == TestKind::Cutting) {
    const double segment = 0.5 * (f + m.lastCutForce) * dt;
    m.impulse += segment;
    m.lastCutForce = f;
    if (m.cutPhases.enabled()) {
      const machine::Pose pose = mach.partPose(m.testBody);
      m.cutPhases.step(run.sim->time(), edgeDepth(m.cutPhases.geometry(), pose.position, pose.orientation), f, segment);
    }
    if (std::isnan(m.impactSpeed) && m.testBinding && world.wallWrench(m.testBinding->wall).contactCount > 0)
      m.impactSpeed = mach.linearVelocity(m.testBody).norm() > 0.0
                          ? std::abs(mach.hingeAngularVelocity(m.testBody)) *
                                def.parts[static_cast<size_t>(def.partIndex(def.test.part))].strikerRadius
                          : 0.0;
  }
  // Only while the tool loads the specimen and some strain is stored (kStrainFloor): before
  // that the ratio of the settling particles' motion to a vanishing strain says nothing. The
  // energy terms (a pass over the particles) are taken only then.
  const bool loading = m.testBinding && world.wallWrench(m.testBinding->wall).contactCount > 0;
  if ((def.test.kind == TestKind::Bending || def.test.kind == TestKind::Compression) && loading) {
    const dem::EnergyTerms e = world.energy();
    const double strain = e.contactNormalElastic + e.contactTangentialElastic + e.bondElastic;
    if (strain > kStrainFloor) {
      m.maxKineticToStrain = std::max(m.maxKineticToStrain, (e.kineticTranslational + e.kineticRotational) / strain);
      m.kineticTimeIntegral += (e.kineticTranslational + e.kineticRotational) * dt;
      m.strainTimeIntegral += strain * dt;
    }
  }
}

void recordCurve(RunState& run) {
  Measurements& m = run.measured;
  switch (run.def.test.kind) {
    case TestKind::Bending: m.curve.push_back({testDisplacement(run), testForce(run)}); break;
    case TestKind::Compression: {
      const double d = testDisplacement(run);
      const double extent = run.prep.specimenExtentAlongTest;
      m.curve.push_back({extent > 0 ? 100.0 * d / extent : kNaN, testForce(run), d});
      break;
    }
    case TestKind::Cutting: m.curve.push_back({run.sim->time(), testForce(run)}); break;
    case TestKind::None: {
      const dem::EnergyTerms e = run.world().energy();
      m.curve.push_back({run.sim->time(), e.kineticTranslational + e.kineticRotational,
                         static_cast<double>(run.world().wallContactCount())});
      break;
    }
  }
}

namespace {
// The speed of the trapezoid method: the hinge's impact_speed when given, else the one measured.
double trapezoidSpeed(const RunState& run) {
  const PartSpec& blade = run.def.parts[static_cast<size_t>(run.def.partIndex(run.def.test.part))];
  return blade.impactSpeed ? *blade.impactSpeed : run.measured.impactSpeed;
}
}  // namespace

std::string cutPhasesSummaryLine(const RunState& run) {
  return run.def.test.kind == TestKind::Cutting ? cutPhasesLine(run.measured.cutPhases, trapezoidSpeed(run)) : "";
}

void addTestFigures(const RunState& run, std::vector<SummaryValue>& s) {
  const ScenarioDef& def = run.def;
  const Measurements& m = run.measured;
  const machine::Machine& mach = run.machine();
  const double meanRatio = m.strainTimeIntegral > 0.0 ? m.kineticTimeIntegral / m.strainTimeIntegral : kNaN;
  switch (def.test.kind) {
    case TestKind::Bending:
      addNumber(s, "peak_force_N", m.peakForce);
      addNumber(s, "displacement_at_peak_m", m.displacementAtPeak);
      addNumber(s, "real_loading_speed_m_s", def.test.realSpeed);
      addNumber(s, "max_kinetic_to_strain_ratio", m.maxKineticToStrain);
      addNumber(s, "mean_kinetic_to_strain_ratio", meanRatio);
      break;
    case TestKind::Compression:
      addNumber(s, "force_at_30pct_N", valueAt(m.curve, 30.0));
      addNumber(s, "force_at_75pct_N", valueAt(m.curve, 75.0));
      addNumber(s, "real_loading_speed_m_s", def.test.realSpeed);
      addNumber(s, "max_kinetic_to_strain_ratio", m.maxKineticToStrain);
      addNumber(s, "mean_kinetic_to_strain_ratio", meanRatio);
      break;
    case TestKind::Cutting: {
      const double speed = trapezoidSpeed(run);
      addNumber(s, "cutting_work_trapezoid_J", m.impulse * speed);
      addNumber(s, "flywheel_energy_loss_J",
                m.bodyEnergy0 - (mach.kineticEnergy(m.testBody) + mach.potentialEnergy(m.testBody)));
      addNumber(s, "blade_work_J", m.testBinding ? run.world().wallWork(m.testBinding->wall) : kNaN);
      addNumber(s, "peak_cutting_force_N", m.peakForce);
      addNumber(s, "impact_speed_m_s", std::isnan(m.impactSpeed) ? speed : m.impactSpeed);
      addCutPhaseFigures(m.cutPhases, speed, s);
      break;
    }
    case TestKind::None: break;
  }
}

}  // namespace app
