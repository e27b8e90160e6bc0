// The cut's work by phase (apps/cut_phases.h).
#include "apps/cut_phases.h"

#include <cmath>
#include <cstdio>

namespace app {
namespace {

// Where the depth first reaches `threshold` on the step from (t0, d0) to (t1, d1), d0 below
// it and d1 at or above it: the time by linear interpolation (unit: s).
double crossingTime(double t0, double d0, double t1, double d1, double threshold) {
  const double span = d1 - d0;
  return span > 0.0 ? t0 + (t1 - t0) * (threshold - d0) / span : t1;
}

std::string milliseconds(double t) {
  if (std::isnan(t)) return "not reached";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f ms", t * 1e3);
  return text;
}

}  // namespace

std::optional<CutGeometry> cutGeometry(const ScenarioDef& def) {
  const TestSpec& t = def.test;
  if (t.kind != TestKind::Cutting || !t.edge) return std::nullopt;
  CutGeometry g;
  g.edgeInPart = *t.edge;
  g.stalkPoint = def.specimen.center;
  const dem::Vec3 axis = def.specimen.axis.normalized();
  // The loader refuses a direction along the axis, so this has a length.
  g.across = (t.direction - t.direction.dot(axis) * axis).normalized();
  g.halfDiameter = 0.5 * def.specimen.diameter;
  g.bladeDepth = t.bladeDepth;
  g.endAtFullPass = t.endAtFullPass;
  g.fullPassMargin = t.fullPassMargin;
  return g;
}

double edgeDepth(const CutGeometry& g, const dem::Vec3& partPosition, const dem::Quat& partOrientation) {
  const dem::Vec3 edge = partPosition + partOrientation * g.edgeInPart;
  return (edge - g.stalkPoint).dot(g.across);
}

CutPhase phaseAt(const CutGeometry& g, double depth) {
  if (depth <= g.halfDiameter) return kCrossing;
  if (depth - g.bladeDepth <= g.halfDiameter) return kWedgePassing;
  return kAfter;
}

void CutPhaseBook::start(const CutGeometry& g, double t, double depth) {
  m_geometry = g;
  m_impulse = {0.0, 0.0, 0.0};
  m_peakCrossing = 0.0;
  // An edge that starts inside the outline (or past it) met it at the start.
  m_meetTime = depth >= -g.halfDiameter ? t : kNoTime;
  m_farTime = depth > g.halfDiameter ? t : kNoTime;
  m_fullTime = depth - g.bladeDepth > g.halfDiameter ? t : kNoTime;
  m_lastTime = t;
  m_lastDepth = depth;
}

void CutPhaseBook::step(double t, double depth, double force, double segmentImpulse) {
  if (!m_geometry) return;
  const CutGeometry& g = *m_geometry;
  m_impulse[static_cast<size_t>(phaseAt(g, m_lastDepth))] += segmentImpulse;
  if (phaseAt(g, depth) == kCrossing && force > m_peakCrossing) m_peakCrossing = force;
  const double nearSide = -g.halfDiameter, farSide = g.halfDiameter, fullAt = g.halfDiameter + g.bladeDepth;
  if (std::isnan(m_meetTime) && depth >= nearSide) m_meetTime = crossingTime(m_lastTime, m_lastDepth, t, depth, nearSide);
  if (std::isnan(m_farTime) && depth > farSide) m_farTime = crossingTime(m_lastTime, m_lastDepth, t, depth, farSide);
  if (std::isnan(m_fullTime) && depth > fullAt) m_fullTime = crossingTime(m_lastTime, m_lastDepth, t, depth, fullAt);
  m_lastTime = t;
  m_lastDepth = depth;
}

bool CutPhaseBook::fullPassReached() const {
  if (!m_geometry || !m_geometry->endAtFullPass) return false;
  const CutGeometry& g = *m_geometry;
  return m_lastDepth - g.bladeDepth >= g.halfDiameter + g.fullPassMargin;
}

std::vector<double> CutPhaseBook::saved() const {
  if (!m_geometry) return {};
  return {m_impulse[0], m_impulse[1], m_impulse[2], m_peakCrossing, m_meetTime,
          m_farTime,    m_fullTime,   m_lastTime,   m_lastDepth};
}

bool CutPhaseBook::restore(const std::vector<double>& v) {
  if (!m_geometry) return v.empty();
  if (v.size() != 9) return false;
  m_impulse = {v[0], v[1], v[2]};
  m_peakCrossing = v[3];
  m_meetTime = v[4];
  m_farTime = v[5];
  m_fullTime = v[6];
  m_lastTime = v[7];
  m_lastDepth = v[8];
  return true;
}

std::string cutPhasesLine(const CutPhaseBook& book, double speed) {
  if (!book.enabled()) return "";
  char text[256];
  std::snprintf(text, sizeof text,
                "cutting work by phase (trapezoid x %.4g m/s): crossing %.3f J, wedge passing %.3f J, after %.3f J; "
                "peak while crossing %.1f N",
                speed, book.impulse(kCrossing) * speed, book.impulse(kWedgePassing) * speed,
                book.impulse(kAfter) * speed, book.peakCrossing());
  std::string line = std::string(text) + "; the edge meets the stalk: " + milliseconds(book.edgeMeetsStalkTime()) +
                     ", passes its far side: " + milliseconds(book.edgePastFarSideTime()) +
                     ", the full thickness passes it: " + milliseconds(book.fullThicknessPastFarSideTime());
  // A run asked to end at the full pass that ended before it (solver.duration, --steps, a stop).
  if (book.geometry().endAtFullPass && !book.fullPassReached())
    line += "; test.end: full_pass: not reached (the run ended first; solver.duration is the cap)";
  return line;
}

}  // namespace app
