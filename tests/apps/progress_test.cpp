// The progress line's rate and time left against synthetic timings, its lines in a pipe and on
// a terminal, and the output schedule that never spins (apps/progress.h, apps/output_schedule.h).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "apps/output_schedule.h"
#include "apps/progress.h"
#include "apps/run_values.h"

namespace app {
namespace {

int countLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

// A run whose steps get three times dearer after 30 s of wall-clock time (3000 steps/s, then
// 1000: the blade has reached the stalk), sampled every 0.5 s; dt = 1e-6 s, 1 s to simulate.
struct SyntheticRun {
  static constexpr double kDt = 1e-6;
  static double steps(double wall) { return wall <= 30.0 ? 3000.0 * wall : 90000.0 + 1000.0 * (wall - 30.0); }
};

TEST(RateEstimator, FollowsAChangeOfRateWithinItsWindow) {
  RateEstimator rate(20.0);
  EXPECT_TRUE(std::isnan(rate.stepsPerSecond()));
  EXPECT_TRUE(std::isnan(rate.secondsLeft(1.0)));
  for (int i = 0; i <= 200; ++i) {  // 0 .. 100 s
    const double wall = 0.5 * i;
    const double steps = SyntheticRun::steps(wall);
    rate.add(wall, steps * SyntheticRun::kDt, static_cast<int64_t>(steps));
    if (wall == 20.0) {
      EXPECT_DOUBLE_EQ(rate.stepsPerSecond(), 3000.0);
      // 60 000 steps done, 940 000 to go at 3000/s.
      EXPECT_NEAR(rate.secondsLeft(1.0), 940000.0 / 3000.0, 1e-6);
    }
  }
  // 100 s: 160 000 steps; the last 20 s all at 1000 steps/s. The rate since the start (1600/s)
  // would say 525 s left; the truth is 840 s.
  EXPECT_DOUBLE_EQ(rate.stepsPerSecond(), 1000.0);
  EXPECT_NEAR(rate.secondsLeft(1.0), 840.0, 1e-6);
  // Reached: nothing left.
  EXPECT_EQ(rate.secondsLeft(0.1), 0.0);
}

TEST(RateEstimator, HalfwayThroughTheChangeItIsBetweenTheTwoRates) {
  RateEstimator rate(20.0);
  for (int i = 0; i <= 80; ++i) {  // to 40 s: the window holds 10 s at each rate
    const double wall = 0.5 * i;
    const double steps = SyntheticRun::steps(wall);
    rate.add(wall, steps * SyntheticRun::kDt, static_cast<int64_t>(steps));
  }
  EXPECT_DOUBLE_EQ(rate.stepsPerSecond(), (30000.0 + 10000.0) / 20.0);
}

TEST(RateEstimator, NoTimeOrNoProgressGivesNoEstimate) {
  RateEstimator rate;
  rate.add(1.0, 0.5, 10);
  rate.add(1.0, 0.5, 10);
  EXPECT_TRUE(std::isnan(rate.stepsPerSecond()));
  EXPECT_TRUE(std::isnan(rate.secondsLeft(1.0)));
  rate.add(2.0, 0.5, 10);  // a second passed, nothing simulated
  EXPECT_EQ(rate.stepsPerSecond(), 0.0);
  EXPECT_TRUE(std::isnan(rate.secondsLeft(1.0)));
}

TEST(ProgressLine, SaysHundredPercentOnlyAtTheEnd) {
  ProgressFigures f{1.9999, 2.0, 37000.0, 0.4, 12};
  EXPECT_EQ(formatProgressLine(f), "t = 1.9999 / 2.0000 s | 99 % | 37000 steps/s | left 00:00:00 | bonds broken 12");
  f.time = 0.512;
  f.secondsLeft = 40.2;
  EXPECT_EQ(formatProgressLine(f), "t = 0.5120 / 2.0000 s | 25 % | 37000 steps/s | left 00:00:40 | bonds broken 12");
  f.stepsPerSecond = std::nan("");
  f.secondsLeft = std::nan("");
  EXPECT_EQ(formatProgressLine(f), "t = 0.5120 / 2.0000 s | 25 % | -- steps/s | left --:--:-- | bonds broken 12");
  // Past the expected end (a tool that slowed down before its stop displacement): still 99 %.
  f.time = 2.5;
  EXPECT_NE(formatProgressLine(f).find("| 99 % |"), std::string::npos);
  // A completed run: 100 %, its own end; an interrupted one: the share it reached.
  const ProgressFigures end{1.25, 2.0, 36500.0, 0.0, 3};
  EXPECT_EQ(formatProgressEnd(end, 55.0, true, "completed (stop displacement reached)"),
            "t = 1.2500 / 1.2500 s | 100 % | 36500 steps/s | took 00:00:55 | bonds broken 3 | completed (stop "
            "displacement reached)");
  EXPECT_EQ(formatProgressEnd(end, 55.0, false, "interrupted"),
            "t = 1.2500 / 2.0000 s | 62 % | 36500 steps/s | took 00:00:55 | bonds broken 3 | interrupted");
}

TEST(ProgressLine, DurationsOfAnySize) {
  EXPECT_EQ(formatDuration(0.4), "00:00:00");
  EXPECT_EQ(formatDuration(3723.0), "01:02:03");
  EXPECT_EQ(formatDuration(-1.0), "--:--:--");
  EXPECT_EQ(formatDuration(std::nan("")), "--:--:--");
  // A rate of nearly nothing: 1e300 s left is said, not cast to an integer.
  EXPECT_EQ(formatDuration(1e300), "> 999999 h");
  EXPECT_EQ(formatDuration(999998.0 * 3600.0), "999998:00:00");
}

TEST(ProgressReporter, InAPipeAStartLineALineEveryTenSecondsAndAnEndLine) {
  // A short run (2 s of wall-clock time): a start and an end line, nothing between.
  {
    std::ostringstream log;
    ProgressReporter p(log, false, 1.0);
    p.start(0.0, 0);
    for (int i = 1; i <= 2000; ++i) p.step(0.001 * i, 0.0005 * i, i, 0);
    p.finish(2.0, 1.0, 2000, 0, true, "completed");
    EXPECT_EQ(countLines(log.str()), 2) << log.str();
    EXPECT_EQ(log.str().rfind("t = 0.0000 / 1.0000 s | 0 % | -- steps/s | left --:--:-- | bonds broken 0\n", 0), 0u)
        << log.str();
    EXPECT_NE(log.str().find("t = 1.0000 / 1.0000 s | 100 % | 1000 steps/s | took 00:00:02 | bonds broken 0 | completed\n"),
              std::string::npos)
        << log.str();
  }
  // 35 s (samples at exact binary times, 1/64 s apart): lines at 10, 20 and 30 s between the two.
  {
    std::ostringstream log;
    ProgressReporter p(log, false, 1.0);
    p.start(0.0, 0);
    for (int i = 1; i <= 35 * 64; ++i) p.step(i / 64.0, 0.02 * (i / 64.0), i, 0);
    p.finish(35.0, 0.7, 35 * 64, 0, false, "interrupted");
    EXPECT_EQ(countLines(log.str()), 5) << log.str();
    EXPECT_EQ(log.str().find('\r'), std::string::npos);
    // At 10 s: 0.2 s simulated at 0.02 s per second, 0.8 s to go: 40 s left.
    EXPECT_NE(log.str().find("t = 0.2000 / 1.0000 s | 20 % | 64 steps/s | left 00:00:40 | bonds broken 0\n"),
              std::string::npos)
        << log.str();
    EXPECT_NE(log.str().find("| 70 % | 64 steps/s | took 00:00:35 | bonds broken 0 | interrupted\n"), std::string::npos)
        << log.str();
  }
}

TEST(ProgressReporter, OnATerminalOneLineUpdatedTwiceASecondAndEnded) {
  std::ostringstream log;
  ProgressReporter p(log, true, 1.0);
  p.start(0.0, 0);
  EXPECT_TRUE(p.lineOpen());
  for (int i = 1; i <= 204; ++i) p.step(i / 64.0, 0.001 * i, i, 0);  // 3.19 s
  p.finish(3.0, 0.3, 300, 0, false, "failed: something");
  EXPECT_FALSE(p.lineOpen());
  const std::string text = log.str();
  EXPECT_EQ(countLines(text), 1) << text;  // one line, ended
  int updates = 0;
  for (char c : text) updates += c == '\r';
  EXPECT_EQ(updates, 1 + 6 + 1);  // start, every 0.5 s for 3 s, end
}

TEST(OutputSchedule, KeepsTheSumsOfUsualIntervals) {
  // 0.1 ms rows with a 1 us step: the next row 0.1 ms on, as repeated sums give it.
  double next = 1e-4;
  double expected = 1e-4;
  for (int step = 1; step <= 1000; ++step) {
    const double t = step * 1e-6;
    if (t >= next - 0.5e-6) {
      next = nextOutputTime(next, 1e-4, t, 1e-6);
      while (expected <= t + 0.5e-6) expected += 1e-4;
      EXPECT_EQ(next, expected) << step;
    }
  }
  // An interval below the step (binary fractions, exact): several intervals at once.
  const double dt = 1.0 / 1024;
  EXPECT_EQ(nextOutputTime(0.25 * dt, 0.25 * dt, dt, dt), 1.75 * dt);
}

TEST(OutputSchedule, AnIntervalFarBelowTheStepMakesTheNextStepDueAndReturnsAtOnce) {
  // output.interval: 1e-30 s against a 1 us step: 1e24 additions before; now the next step.
  const double t = 0.37, dt = 1e-6;
  const double next = nextOutputTime(1e-31, 1e-31, t, dt);
  EXPECT_GT(next, t + 0.5 * dt);
  EXPECT_LT(next, t + dt);
  // And one that vanishes in the rounding of `next`.
  const double absorbed = nextOutputTime(t, 1e-30, t, dt);
  EXPECT_GT(absorbed, t + 0.5 * dt);
  EXPECT_LT(absorbed, t + dt);
}

}  // namespace
}  // namespace app
