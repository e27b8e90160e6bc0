// The progress line (apps/progress.h).
#include "apps/progress.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>

#include "apps/run_values.h"

namespace app {
namespace {

constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

// "t = 0.5120 / 2.0000 s | 25 % | 37000 steps/s": the part every line has.
std::string head(const ProgressFigures& f, int percent) {
  std::ostringstream line;
  line << "t = " << std::fixed << std::setprecision(4) << f.time << " / " << f.endTime << " s | " << percent
       << " % | ";
  if (std::isfinite(f.stepsPerSecond)) line << std::setprecision(0) << f.stepsPerSecond;
  else line << "--";
  line << " steps/s";
  return line.str();
}

}  // namespace

RateEstimator::RateEstimator(double windowSeconds) : m_window(windowSeconds) {}

void RateEstimator::add(double wallSeconds, double simTime, int64_t steps) {
  m_samples.push_back({wallSeconds, simTime, steps});
  // The front stays the base: drop it while the next one is old enough to be the base.
  while (m_samples.size() > 2 && m_samples[1].wall <= wallSeconds - m_window) m_samples.pop_front();
}

double RateEstimator::stepsPerSecond() const {
  if (m_samples.size() < 2) return kUnknown;
  const Sample& a = m_samples.front();
  const Sample& b = m_samples.back();
  const double wall = b.wall - a.wall;
  return wall > 0.0 ? static_cast<double>(b.steps - a.steps) / wall : kUnknown;
}

double RateEstimator::secondsLeft(double endTime) const {
  if (m_samples.empty()) return kUnknown;
  const Sample& b = m_samples.back();
  if (b.sim >= endTime) return 0.0;
  if (m_samples.size() < 2) return kUnknown;
  const Sample& a = m_samples.front();
  const double wall = b.wall - a.wall, sim = b.sim - a.sim;
  if (!(wall > 0.0) || !(sim > 0.0)) return kUnknown;
  return (endTime - b.sim) / (sim / wall);
}

std::string formatProgressLine(const ProgressFigures& f) {
  const double share = f.endTime > 0.0 ? 100.0 * f.time / f.endTime : 0.0;
  const int percent = std::isfinite(share) ? static_cast<int>(std::clamp(std::floor(share), 0.0, 99.0)) : 0;
  return head(f, percent) + " | left " + formatDuration(f.secondsLeft) + " | bonds broken " +
         std::to_string(f.bondsBroken);
}

std::string formatProgressEnd(const ProgressFigures& f, double wallSeconds, bool completed, const std::string& status) {
  ProgressFigures end = f;
  int percent = 100;
  if (completed) {
    // Ended where it was to end (or earlier, at solver.stop): that end is the run's end.
    end.endTime = f.time;
  } else {
    const double share = f.endTime > 0.0 ? 100.0 * f.time / f.endTime : 0.0;
    percent = std::isfinite(share) ? static_cast<int>(std::clamp(std::floor(share), 0.0, 99.0)) : 0;
  }
  return head(end, percent) + " | took " + formatDuration(wallSeconds) + " | bonds broken " +
         std::to_string(f.bondsBroken) + " | " + status;
}

ProgressReporter::ProgressReporter(std::ostream& log, bool terminal, double endTime)
    : m_log(log), m_terminal(terminal), m_endTime(endTime) {}

double ProgressReporter::interval() const { return m_terminal ? kProgressTerminalInterval : kProgressPipeInterval; }

void ProgressReporter::print(const std::string& line) {
  if (m_terminal) {
    m_log << "\r" << line << "   " << std::flush;
    m_lineOpen = true;
  } else {
    m_log << line << "\n" << std::flush;
  }
}

void ProgressReporter::start(double simTime, int64_t bondsBroken) {
  m_rate.add(0.0, simTime, 0);
  print(formatProgressLine({simTime, m_endTime, kUnknown, kUnknown, bondsBroken}));
}

void ProgressReporter::step(double wallSeconds, double simTime, int64_t steps, int64_t bondsBroken) {
  // The rate is sampled at the terminal's interval in both modes, so that a pipe's line, every
  // 10 s, has the same recent rate.
  if (wallSeconds - m_lastSample < kProgressTerminalInterval) return;
  m_lastSample = wallSeconds;
  m_rate.add(wallSeconds, simTime, steps);
  if (wallSeconds - m_lastLine < interval()) return;
  m_lastLine = wallSeconds;
  print(formatProgressLine({simTime, m_endTime, m_rate.stepsPerSecond(), m_rate.secondsLeft(m_endTime), bondsBroken}));
}

void ProgressReporter::finish(double wallSeconds, double simTime, int64_t steps, int64_t bondsBroken, bool completed,
                              const std::string& status) {
  const double mean = wallSeconds > 0.0 ? static_cast<double>(steps) / wallSeconds : kUnknown;
  const std::string line = formatProgressEnd({simTime, m_endTime, mean, 0.0, bondsBroken}, wallSeconds, completed, status);
  if (m_terminal) {
    m_log << "\r" << line << "   \n" << std::flush;
  } else {
    m_log << line << "\n" << std::flush;
  }
  m_lineOpen = false;
}

}  // namespace app
