// The progress line of `agridem run` (docs/cli.md, "Progress"): the simulated time reached, the
// share of the run done, the recent step rate, the wall-clock time left at that rate, the bonds
// broken. On a terminal one line updated twice a second; in a pipe or a file a start line, a
// line every 10 s and an end line, whatever the run's length.
#pragma once

#include <cstdint>
#include <deque>
#include <iosfwd>
#include <string>

namespace app {

/// Wall-clock span over which the step rate is taken (unit: s). The cost of a step changes
/// over a run (the blade reaching the stalk, fragments flying apart), so the rate since the
/// start misjudges the time left; the last 20 s follow such a change within 20 s.
inline constexpr double kProgressRateWindow = 20.0;
/// Wall-clock time between progress lines on a terminal and in a pipe (unit: s).
inline constexpr double kProgressTerminalInterval = 0.5;
inline constexpr double kProgressPipeInterval = 10.0;

/// The rate of a run over its recent past, from samples (wall-clock time, simulated time, steps).
class RateEstimator {
 public:
  explicit RateEstimator(double windowSeconds = kProgressRateWindow);
  /// A sample at `wallSeconds` (since any fixed origin, not decreasing): simulated time `simTime`
  /// (unit: s) and `steps` made so far.
  void add(double wallSeconds, double simTime, int64_t steps);
  /// Steps per wall-clock second between the newest sample and the newest one at least the
  /// window older (or the oldest, early on); NaN with fewer than two samples or no time between.
  double stepsPerSecond() const;
  /// Wall-clock seconds to reach simulated time `endTime` at the recent rate of simulated time;
  /// NaN when unknown (no rate yet, nothing simulated in the window), 0 when reached.
  double secondsLeft(double endTime) const;

 private:
  struct Sample {
    double wall = 0.0, sim = 0.0;
    int64_t steps = 0;
  };
  // The base of the window and every sample after it; the base is the newest sample at least
  // m_window older than the newest.
  std::deque<Sample> m_samples;
  double m_window;
};

/// What a progress line shows.
struct ProgressFigures {
  double time = 0.0;         ///< simulated time reached (unit: s)
  double endTime = 0.0;      ///< where the run is expected to end (unit: s)
  double stepsPerSecond = 0.0;  ///< NaN: not known yet
  double secondsLeft = 0.0;  ///< NaN: not known
  int64_t bondsBroken = 0;
};

/// "t = 0.5120 / 2.0000 s | 25 % | 37000 steps/s | left 00:00:40 | bonds broken 12". The share
/// is floor(100 t / endTime) and at most 99 % while running: 100 % is said only by the end line.
std::string formatProgressLine(const ProgressFigures& f);
/// The end line: "t = 2.0000 / 2.0000 s | 100 % | 36500 steps/s | took 00:00:55 | bonds broken 12
/// | completed". A completed run shows 100 % and its end time as the end; any other the share
/// reached, and `status`. The rate is the run's mean, `wallSeconds` its wall-clock time.
std::string formatProgressEnd(const ProgressFigures& f, double wallSeconds, bool completed, const std::string& status);

/// Prints the progress of one run on `log`: a start line, lines at the interval of a terminal
/// (updated in place with "\r") or of a pipe (one line each), and an end line.
class ProgressReporter {
 public:
  /// `endTime`: the expected end of the run (unit: s); `terminal`: update one line in place.
  ProgressReporter(std::ostream& log, bool terminal, double endTime);
  /// The start line (wall-clock time 0 of the run).
  void start(double simTime, int64_t bondsBroken);
  /// After a step: samples the rate and prints when the interval has passed since the last line.
  void step(double wallSeconds, double simTime, int64_t steps, int64_t bondsBroken);
  /// The end line (a terminal's line is ended with a newline).
  void finish(double wallSeconds, double simTime, int64_t steps, int64_t bondsBroken, bool completed,
              const std::string& status);
  /// Whether a terminal line is open (a message printed now must start on a new line).
  bool lineOpen() const { return m_lineOpen; }
  /// The interval between lines (unit: s).
  double interval() const;

 private:
  void print(const std::string& line);
  std::ostream& m_log;
  bool m_terminal;
  double m_endTime;
  RateEstimator m_rate;
  double m_lastLine = 0.0;    ///< wall-clock time of the last line (unit: s)
  double m_lastSample = 0.0;  ///< of the last rate sample (unit: s)
  bool m_lineOpen = false;
};

}  // namespace app
