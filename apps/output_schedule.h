// When the next time-series row or frame of a run falls due (apps/run_loop.cpp).
#pragma once

#include <cmath>
#include <limits>

namespace app {

/// Intervals added in one catch-up before the schedule gives up adding: an interval at least
/// this many times below the step keeps its exact sums; any shorter one writes at every step.
inline constexpr int kMaxOutputCatchUp = 1 << 16;

/// The time (unit: s) the next row or frame is due, after one was written at the step ending at
/// simulated time `t` (step `dt`): `next` moved on by whole `interval`s past t + dt/2, as the
/// run has always done. An interval so far below the step that this would take more than
/// kMaxOutputCatchUp additions (1e-30 s against a 1e-6 s step: 1e24 of them, a loop that never
/// ends; or one that vanishes in the rounding of `next`) instead makes the next step due: one
/// row or frame per step, never a loop that does not end.
inline double nextOutputTime(double next, double interval, double t, double dt) {
  const double now = t + 0.5 * dt;
  for (int i = 0; i < kMaxOutputCatchUp && next <= now; ++i) next += interval;
  if (next > now) return next;
  return std::nextafter(now, std::numeric_limits<double>::infinity());
}

}  // namespace app
