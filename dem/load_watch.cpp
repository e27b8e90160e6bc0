// The bonds' load sums tested for NaN and infinity (dem/load_watch.h).
#include "dem/load_watch.h"

#include <cmath>

#include "dem/dem.h"
#include "dem/math.h"
#include "dem/world_state.h"

namespace dem {

namespace {

/// 1 if one of x[0, count) is NaN or infinite (exponent bits all ones), tested by integer
/// operations OR-ed: a loop that vectorises (a floating-point test or sum would not). Built for
/// x86-64-v4 and -v3 too (the baseline has no 64-bit compare of vectors).
AGRIDEM_HOT_CLONES uint64_t anyNonFinite(const double* __restrict x, size_t count) {
  uint64_t nonFinite = 0;
  for (size_t k = 0; k < count; ++k) nonFinite |= static_cast<uint64_t>(((doubleBits(x[k]) >> 52) & 0x7ff) == 0x7ff);
  return nonFinite;
}

}  // namespace

bool bondLoadSumsFinite(const World& world) {
  const WorldState& s = world.stateUnchecked();
  if (!std::isfinite(s.energy.bondElastic)) return false;
  // The coordinates as flat doubles: Vec3 is three packed doubles.
  return anyNonFinite(s.force.data()->data(), 3 * s.force.size()) == 0 &&
         anyNonFinite(s.torque.data()->data(), 3 * s.torque.size()) == 0;
}

}  // namespace dem
