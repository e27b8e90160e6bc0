// Broadphase: a uniform cell grid with a Verlet skin of its own per sphere. Sphere i has a
// margin h_i (skin/2, or more for a sphere much faster than the bulk at the rebuild); the
// sphere-sphere candidate list holds every pair closer than r_i + r_j + h_i + h_j and the
// sphere-wall list every (sphere, triangle) closer than r_i + 2 h_i. Both stay valid while each
// sphere has moved by at most its own margin since the pair list's build, and by at most 2 h_i
// less the largest wall displacement since the wall list's build (listsExpired; the proof is in
// docs/dem.md, "Neighbour search"). The wall list has a reference of its own: a moving wall
// that uses up the spheres' wall margins refreshes the wall list alone (refreshWallList), not
// the sphere pairs.
// The grid spans the robust extent of the spheres, not their bounding box, and no more than the
// domain box when there is one: a stray far away is clamped into a boundary cell and neither
// stretches the cells nor adds any. The spheres of particles taken out of the domain
// (WorldState::sphereActive) are in no cell and no list. The
// tangential history of the pairs is carried across a rebuild by merging the old and new
// lists, both sorted by (i, j).
#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/parallel.h"
#include "dem/world_state.h"

namespace dem {

namespace {

/// Fraction of the spheres left out at each end of each axis when the robust extent of the
/// bulk is taken (1 %), and the margin added to that extent on each side, as a fraction of
/// its length (50 %): a uniform bar or a normal cloud is then covered whole, while a few
/// strays are clamped into the boundary cells whatever their distance.
constexpr double kExtentQuantile = 0.01;
constexpr double kExtentMargin = 0.5;
/// The bulk's speed is the 90th percentile of the sphere speeds; a sphere up to twice as fast
/// keeps the base margin (it expires the lists at about half the bulk's time).
constexpr double kBulkSpeedQuantile = 0.9;
constexpr double kWideSpeedRatio = 2.0;
/// The box and plane pretests of a wall candidate (buildWallList) are widened by this factor,
/// so that their round-off can never drop a (sphere, triangle) that the exact distance keeps.
constexpr double kPretestSlack = 1.0 + 1e-9;
/// A bound, generous by more than ten, on the angular error (rad) of a face normal times the
/// sine of its triangle's angle: the round-off of the cross product, its normalisation and
/// the turn into the world frame.
constexpr double kNormalRoundOff = 1e-14;

/// Cell coordinate along one axis, clamped to [0, dims - 1] before the conversion to int (a
/// far stray would overflow an int). Clamping is monotone and does not increase the distance
/// between two coordinates, so two spheres in neighbouring cells before clamping are in the
/// same or neighbouring cells after it: no pair within one cell size is missed.
int cellCoord(const WorldState& s, double x, int axis) {
  const double c = std::floor((x - s.gridOrigin[axis]) / s.cellSize);
  return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(s.gridDims[axis] - 1)));
}

std::array<int, 3> cellCoords(const WorldState& s, const Vec3& p) {
  return {cellCoord(s, p[0], 0), cellCoord(s, p[1], 1), cellCoord(s, p[2], 2)};
}

int cellIndex(const WorldState& s, int x, int y, int z) {
  return (z * s.gridDims[1] + y) * s.gridDims[0] + x;
}

/// The value of rank k (0-based) of `values` (reordered).
double valueOfRank(std::vector<double>& values, size_t k) {
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

/// Per-sphere margins from the speeds at the rebuild. With v_b the bulk's speed, v_max the
/// largest and K = maxSkinFactor, the target speed is v_t = max(kWideSpeedRatio v_b, v_max / K);
/// a sphere faster than v_t gets h_i = h0 v_i / v_t (<= K h0), the others h0 = skin / 2. At
/// their speeds now, every margin then lasts at least h0 / (v_t dt) steps, and no sphere is
/// widened that would not expire the lists before that anyway. The speed of a sphere of a
/// clump is bounded by |v| + |w| |c| (c: its centre from the centre of mass).
void assignMargins(WorldState& s) {
  const int sphereCount = static_cast<int>(s.spherePos.size());
  const double baseMargin = 0.5 * s.def.skin;
  const double maxFactor = s.def.maxSkinFactor;
  s.sphereMargin.assign(sphereCount, baseMargin);
  s.sphereWide.assign(sphereCount, 0);
  if (sphereCount == 0 || !(maxFactor > 1.0) || !(baseMargin > 0.0)) return;
  std::vector<double>& speed = s.scratchValues;
  speed.resize(sphereCount);
  double maxSpeed = 0.0;
  for (int i = 0; i < sphereCount; ++i) {
    const int o = s.owner[i];
    speed[i] = s.velocity[o].norm() + s.angularVelocity[o].norm() * s.sphereLocal[i].norm();
    maxSpeed = std::max(maxSpeed, speed[i]);
  }
  // The bulk's speed among the spheres still in the run (the removed ones rest, speed 0).
  std::vector<double> sorted;
  if (s.removedParticleCount == 0) {
    sorted = speed;
  } else {
    for (int i = 0; i < sphereCount; ++i)
      if (s.sphereActive[i]) sorted.push_back(speed[i]);
    if (sorted.empty()) return;
  }
  const int activeCount = static_cast<int>(sorted.size());
  const double bulkSpeed = valueOfRank(sorted, static_cast<size_t>(kBulkSpeedQuantile * (activeCount - 1)));
  const double targetSpeed = std::max(kWideSpeedRatio * bulkSpeed, maxSpeed / maxFactor);
  if (!(targetSpeed > 0.0)) return;  // all at rest
  for (int i = 0; i < sphereCount; ++i) {
    if (!(speed[i] > targetSpeed)) continue;
    s.sphereMargin[i] = baseMargin * std::min(maxFactor, speed[i] / targetSpeed);
    s.sphereWide[i] = 1;
  }
}

/// Bins the spheres into the grid (counting sort by cell). The grid spans the robust extent of
/// the centres (kExtentQuantile, kExtentMargin) within their bounding box; spheres outside it
/// go to the boundary cells (cellCoord).
void binSpheres(WorldState& s) {
  const int allSpheres = static_cast<int>(s.spherePos.size());
  // The spheres in the run (all but those of removed particles).
  std::vector<int> activeSpheres;
  if (s.removedParticleCount > 0) {
    for (int i = 0; i < allSpheres; ++i)
      if (s.sphereActive[i]) activeSpheres.push_back(i);
  }
  const bool all = s.removedParticleCount == 0;
  const int sphereCount = all ? allSpheres : static_cast<int>(activeSpheres.size());
  auto sphereAt = [&](int k) { return all ? k : activeSpheres[static_cast<size_t>(k)]; };
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (int k = 0; k < sphereCount; ++k) {
    const Vec3& p = s.spherePos[sphereAt(k)];
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (sphereCount == 0) lo = hi = Vec3::Zero();
  s.sphereBoundsLo = lo;
  s.sphereBoundsHi = hi;
  // Cells at least as large as the largest interaction distance of two spheres of base
  // margin (wide spheres search further, buildPairList).
  s.cellSize = std::max(2.0 * s.maxRadius + s.def.skin, 1e-9);
  const size_t outliers = static_cast<size_t>(kExtentQuantile * std::max(sphereCount - 1, 0));
  if (outliers > 0) {
    std::vector<double>& coordinate = s.scratchValues;
    for (int a = 0; a < 3; ++a) {
      coordinate.resize(sphereCount);
      for (int k = 0; k < sphereCount; ++k) coordinate[k] = s.spherePos[sphereAt(k)][a];
      const double qLo = valueOfRank(coordinate, outliers);
      const double qHi = valueOfRank(coordinate, sphereCount - 1 - outliers);
      const double margin = kExtentMargin * (qHi - qLo) + s.cellSize;
      lo[a] = std::max(lo[a], qLo - margin);
      hi[a] = std::min(hi[a], qHi + margin);
    }
  }
  // Within the domain: the centres of the particles in the run are inside it (a sphere of a
  // clump may reach out by its offset, and is clamped into a boundary cell).
  if (s.def.domain.enabled) {
    lo = lo.cwiseMax(s.def.domain.min);
    hi = hi.cwiseMin(s.def.domain.max);
    hi = hi.cwiseMax(lo);
  }
  // Not more cells than a few per sphere (sparse systems would otherwise allocate huge empty
  // grids).
  const double maxCells = std::max(64.0, 8.0 * sphereCount);
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
      s.gridDims[a] = static_cast<int>(std::floor((hi[a] - lo[a]) / s.cellSize)) + 1;
      total *= s.gridDims[a];
    }
    if (total <= maxCells) break;
    s.cellSize *= std::cbrt(total / maxCells) * 1.01;
  }
  s.gridOrigin = lo;
  const int cellCount = s.gridDims[0] * s.gridDims[1] * s.gridDims[2];
  s.cellStart.assign(cellCount + 1, 0);
  s.sphereCell.assign(allSpheres, -1);  // -1: a removed sphere, in no cell
  for (int k = 0; k < sphereCount; ++k) {
    const int i = sphereAt(k);
    const auto c = cellCoords(s, s.spherePos[i]);
    s.sphereCell[i] = cellIndex(s, c[0], c[1], c[2]);
    ++s.cellStart[s.sphereCell[i] + 1];
  }
  for (int c = 0; c < cellCount; ++c) s.cellStart[c + 1] += s.cellStart[c];
  s.cellSpheres.resize(sphereCount);
  std::vector<int>& fill = s.scratchStart;  // reused as a cursor per cell
  fill.assign(s.cellStart.begin(), s.cellStart.end() - 1);
  for (int k = 0; k < sphereCount; ++k) {
    const int i = sphereAt(k);
    s.cellSpheres[fill[s.sphereCell[i]]++] = i;
  }
}

bool isExcluded(const WorldState& s, int i, int j) {
  if (s.excludedPairs.empty()) return false;
  const uint64_t key = (static_cast<uint64_t>(i) << 32) | static_cast<uint32_t>(j);
  return std::binary_search(s.excludedPairs.begin(), s.excludedPairs.end(), key);
}

uint64_t pairKeyOf(int i, int j) { return (static_cast<uint64_t>(i) << 32) | static_cast<uint32_t>(j); }

double effectiveRadiusOf(const WorldState& s, int i, int j) {
  return s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
}
double effectiveMassOf(const WorldState& s, int i, int j) {
  return 1.0 / (s.invMass[s.owner[i]] + s.invMass[s.owner[j]]);
}

/// Pairs with a wide sphere w (margin above the base one): its reach r_w + h_w + r_j + h_j can
/// exceed one cell, so it searches the cells of the box p_w +- (r_w + h_w + r_max + h_max)
/// (clamped like the centres, so no sphere in the box is missed). A pair of two wide spheres
/// is taken from the lower index's search. Keys (i << 32 | j, i < j), sorted.
void gatherWidePairs(WorldState& s, double maxMargin) {
  std::vector<uint64_t>& pairs = s.scratchWidePairs;
  pairs.clear();
  const int sphereCount = static_cast<int>(s.spherePos.size());
  for (int w = 0; w < sphereCount; ++w) {
    if (!s.sphereWide[w]) continue;
    const Vec3& pw = s.spherePos[w];
    const double rw = s.radius[w], hw = s.sphereMargin[w];
    const int ow = s.owner[w];
    const double boxHalf = rw + hw + s.maxRadius + maxMargin;
    std::array<int, 3> c0{}, c1{};
    for (int a = 0; a < 3; ++a) {
      c0[a] = cellCoord(s, pw[a] - boxHalf, a);
      c1[a] = cellCoord(s, pw[a] + boxHalf, a);
    }
    for (int z = c0[2]; z <= c1[2]; ++z) {
      for (int y = c0[1]; y <= c1[1]; ++y) {
        for (int x = c0[0]; x <= c1[0]; ++x) {
          const int cell = cellIndex(s, x, y, z);
          for (int k = s.cellStart[cell]; k < s.cellStart[cell + 1]; ++k) {
            const int j = s.cellSpheres[k];
            if (j == w || s.owner[j] == ow || (s.sphereWide[j] && j < w)) continue;
            const double reach = rw + s.radius[j] + hw + s.sphereMargin[j];
            if ((s.spherePos[j] - pw).squaredNorm() >= reach * reach) continue;
            const int i = std::min(w, j), jj = std::max(w, j);
            if (isExcluded(s, i, jj)) continue;
            pairs.push_back(pairKeyOf(i, jj));
          }
        }
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
}

/// The candidates j > i of rows [begin, end) appended to `other`, each row sorted by j, and
/// rowEnd[i - begin] = other.size() after row i. Pairs of two spheres of base margin come from
/// the 27 cells around the lower index (their reach r_i + r_j + skin is at most one cell);
/// pairs with a wide sphere from `widePairs` (gatherWidePairs). The bonded partners j > i of
/// row i are marked (bondedMark[j] == i, a mark left by another row never matches) from
/// excludedPairs, sorted by (lo, hi), as the rows go: a candidate costs one load instead of a
/// binary search of all bonded pairs. The same pairs are left out as by isExcluded. A row's
/// candidates depend only on the row, so any split of the rows gives the same list.
void collectPairRows(const WorldState& s, int begin, int end, const std::vector<uint64_t>& widePairs,
                     std::vector<int>& bondedMark, std::vector<int>& other, int* rowEnd) {
  const uint64_t firstKey = static_cast<uint64_t>(begin) << 32;
  size_t bondedCursor = static_cast<size_t>(
      std::lower_bound(s.excludedPairs.begin(), s.excludedPairs.end(), firstKey) - s.excludedPairs.begin());
  size_t wideCursor = static_cast<size_t>(std::lower_bound(widePairs.begin(), widePairs.end(), firstKey) - widePairs.begin());
  const double skin = s.def.skin;
  for (int i = begin; i < end; ++i) {
    const size_t segmentBegin = other.size();
    for (; bondedCursor < s.excludedPairs.size() && static_cast<int>(s.excludedPairs[bondedCursor] >> 32) <= i;
         ++bondedCursor) {
      if (static_cast<int>(s.excludedPairs[bondedCursor] >> 32) == i) {
        bondedMark[static_cast<size_t>(s.excludedPairs[bondedCursor] & 0xffffffffu)] = i;
      }
    }
    if (!s.sphereWide[i] && s.sphereActive[i]) {
      const Vec3& pi = s.spherePos[i];
      const double ri = s.radius[i];
      const int oi = s.owner[i];
      const auto c = cellCoords(s, pi);
      const int x0 = std::max(c[0] - 1, 0), x1 = std::min(c[0] + 1, s.gridDims[0] - 1);
      for (int z = std::max(c[2] - 1, 0); z <= std::min(c[2] + 1, s.gridDims[2] - 1); ++z) {
        for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, s.gridDims[1] - 1); ++y) {
          // The cells x0..x1 of one row are contiguous in cellSpheres: one range.
          const int kEnd = s.cellStart[cellIndex(s, x1, y, z) + 1];
          for (int k = s.cellStart[cellIndex(s, x0, y, z)]; k < kEnd; ++k) {
            const int j = s.cellSpheres[k];
            if (j <= i || s.owner[j] == oi || s.sphereWide[j]) continue;
            const double reach = ri + s.radius[j] + skin;
            if ((s.spherePos[j] - pi).squaredNorm() >= reach * reach) continue;
            if (bondedMark[static_cast<size_t>(j)] == i) continue;  // bonded: isExcluded(s, i, j)
            other.push_back(j);
          }
        }
      }
    }
    for (; wideCursor < widePairs.size() && static_cast<int>(widePairs[wideCursor] >> 32) == i; ++wideCursor) {
      other.push_back(static_cast<int>(widePairs[wideCursor] & 0xffffffffu));
    }
    std::sort(other.begin() + static_cast<std::ptrdiff_t>(segmentBegin), other.end());
    rowEnd[i - begin] = static_cast<int>(other.size());
  }
}

/// For each candidate k of rows [begin, end) of the new list: the tangential history of the
/// pair carried from the old list (both sorted by (i, j)), or none, and its effective radius
/// and mass (once per rebuild: two divisions fewer per contact and step). The histories are
/// 152 bytes a pair, the spring 24 more: set here, on the threads, rather than cleared for
/// the whole list first.
void fillNewPairRows(WorldState& s, int begin, int end, const std::vector<int>& newStart, const std::vector<int>& newOther,
                     bool hasOld) {
  std::fill(s.scratchShear.begin() + newStart[begin], s.scratchShear.begin() + newStart[end], Vec3::Zero());
  std::fill(s.scratchLoadHistory.begin() + newStart[begin], s.scratchLoadHistory.begin() + newStart[end],
            ContactLoadHistory{});
  for (int i = begin; i < end; ++i) {
    if (hasOld) {
      int a = s.pairStart[i];
      const int aEnd = s.pairStart[i + 1];
      for (int b = newStart[i]; b < newStart[i + 1] && a < aEnd; ++b) {
        while (a < aEnd && s.pairOther[a] < newOther[b]) ++a;
        if (a < aEnd && s.pairOther[a] == newOther[b]) {
          s.scratchShear[b] = s.pairShear[a];
          s.scratchLoadHistory[b] = s.pairLoadHistory[a];
        }
      }
    }
    for (int k = newStart[i]; k < newStart[i + 1]; ++k) {
      const int j = newOther[k];
      s.pairEffRadius[k] = effectiveRadiusOf(s, i, j);
      s.pairEffMass[k] = effectiveMassOf(s, i, j);
    }
  }
}

// Sphere-sphere candidates (collectPairRows), then the history merge and the pairs' effective
// radius and mass (fillNewPairRows). With several threads both run in chunks of
// WorldState::pairListChunkRows rows: each chunk's candidates into a list of its own, put one
// after the other in chunk order, so the list is the same for every thread count (docs/dem.md,
// "Threads").
void buildPairList(WorldState& s) {
  const int sphereCount = static_cast<int>(s.spherePos.size());
  double maxMargin = 0.0;
  bool anyWide = false;
  for (int i = 0; i < sphereCount; ++i) {
    maxMargin = std::max(maxMargin, s.sphereMargin[i]);
    anyWide = anyWide || s.sphereWide[i];
  }
  if (anyWide) {
    gatherWidePairs(s, maxMargin);
  } else {
    s.scratchWidePairs.clear();
  }
  const std::vector<uint64_t>& widePairs = s.scratchWidePairs;
  std::vector<int> newStart(sphereCount + 1, 0);
  std::vector<int>& newOther = s.scratchOther;
  newOther.clear();
  const int chunkRows = std::max(1, s.pairListChunkRows);
  const int chunkCount = (sphereCount + chunkRows - 1) / chunkRows;
  const int threads = std::min(stageThreads(s, sphereCount), chunkCount);
  auto rowsOf = [&](int chunk, int* begin, int* end) {
    *begin = chunk * chunkRows;
    *end = std::min(sphereCount, *begin + chunkRows);
  };
  if (threads <= 1) {
    std::vector<int>& bondedMark = s.scratchStart;  // binSpheres' cursor, done with
    bondedMark.assign(sphereCount, -1);
    collectPairRows(s, 0, sphereCount, widePairs, bondedMark, newOther, newStart.data() + 1);
  } else {
    s.scratchChunkOther.resize(static_cast<size_t>(chunkCount));
    s.scratchThreadMarks.resize(static_cast<size_t>(threads));
    for (std::vector<int>& marks : s.scratchThreadMarks) marks.assign(sphereCount, -1);
    forEachChunk(chunkCount, threads, [&](int c) {
      int begin = 0, end = 0;
      rowsOf(c, &begin, &end);
      std::vector<int>& other = s.scratchChunkOther[static_cast<size_t>(c)];
      other.clear();
      collectPairRows(s, begin, end, widePairs, s.scratchThreadMarks[static_cast<size_t>(chunkThread())], other,
                      newStart.data() + begin + 1);
    });
    // Each chunk's row ends are relative to its own list: shifted by the lists before it.
    std::vector<int> chunkOffset(static_cast<size_t>(chunkCount) + 1, 0);
    for (int c = 0; c < chunkCount; ++c)
      chunkOffset[c + 1] = chunkOffset[c] + static_cast<int>(s.scratchChunkOther[static_cast<size_t>(c)].size());
    newOther.resize(static_cast<size_t>(chunkOffset[chunkCount]));
    forEachChunk(chunkCount, threads, [&](int c) {
      int begin = 0, end = 0;
      rowsOf(c, &begin, &end);
      const std::vector<int>& other = s.scratchChunkOther[static_cast<size_t>(c)];
      std::copy(other.begin(), other.end(), newOther.begin() + chunkOffset[c]);
      for (int i = begin; i < end; ++i) newStart[i + 1] += chunkOffset[c];
    });
  }

  std::vector<Vec3>& newShear = s.scratchShear;
  newShear.resize(newOther.size());  // set by fillNewPairRows
  std::vector<ContactLoadHistory>& newHistory = s.scratchLoadHistory;  // the energy books' (contact_ledger.h)
  newHistory.resize(newOther.size());
  s.pairLoadHistory.resize(s.pairShear.size());
  s.pairEffRadius.resize(newOther.size());
  s.pairEffMass.resize(newOther.size());
  const bool hasOld = s.pairStart.size() == static_cast<size_t>(sphereCount) + 1;
  forEachChunk(chunkCount, threads, [&](int c) {
    int begin = 0, end = 0;
    rowsOf(c, &begin, &end);
    fillNewPairRows(s, begin, end, newStart, newOther, hasOld);
  });
  s.pairStart.swap(newStart);
  s.pairOther.swap(newOther);
  s.pairShear.swap(newShear);
  s.pairLoadHistory.swap(newHistory);
}

// Sphere-wall candidates: every (sphere, triangle) within r_i + 2 h_i, gathered per triangle:
// spheres of base margin through the cells its bounding box inflated by r_max + 3 h0 covers
// (clamped like the centres), wide spheres by a test of their centre against the box inflated
// by their own reach; then sorted by sphere (CSR). A triangle whose inflated box misses the
// spheres' bounding box has no candidate among the spheres of base margin.
// The grid and the bounding box hold the positions of the pair list's build, and a refresh of
// the wall list alone comes while every sphere is within its margin h_i of those (the pair
// list is valid): a sphere of base margin within r_i + 2 h0 of the triangle now was within
// r_i + 3 h0 of it when it was binned, so the extra h0 in the inflation finds it.
void buildWallList(WorldState& s) {
  const int sphereCount = static_cast<int>(s.spherePos.size());
  for (WallState& w : s.walls) turnAllFaceNormals(w);
  std::vector<int> wideSpheres;
  // The box of the wide spheres' centres, each widened by its reach r_i + 2 h_i: a triangle
  // whose box misses it has no wide candidate (the test of every wide sphere against each of
  // a mesh's triangles is skipped).
  Vec3 wideLo = Vec3::Constant(std::numeric_limits<double>::infinity()), wideHi = -wideLo;
  for (int i = 0; i < sphereCount; ++i) {
    if (!s.sphereWide[i]) continue;
    wideSpheres.push_back(i);
    const double reach = kPretestSlack * (s.radius[i] + 2.0 * s.sphereMargin[i]);
    wideLo = wideLo.cwiseMin(s.spherePos[i] - Vec3::Constant(reach));
    wideHi = wideHi.cwiseMax(s.spherePos[i] + Vec3::Constant(reach));
  }
  struct Candidate { int sphere, wall, triangle; };
  std::vector<Candidate> found;
  for (int w = 0; w < static_cast<int>(s.walls.size()); ++w) {
    const WallState& wall = s.walls[w];
    if (wall.isPlane) {
      for (int i = 0; i < sphereCount; ++i) {
        if (!s.sphereActive[i]) continue;
        const double d = std::abs((s.spherePos[i] - wall.planePoint).dot(wall.planeNormal));
        if (d < s.radius[i] + 2.0 * s.sphereMargin[i]) found.push_back({i, w, -1});
      }
      continue;
    }
    // r + 2 h0 of any sphere of base margin, and h0 that it may have moved since its binning
    const double inflate = s.maxRadius + 1.5 * s.def.skin;
    for (int t = 0; t < static_cast<int>(wall.triangles.size()); ++t) {
      const auto& tri = wall.triangles[t];
      const Vec3 triLo = wall.vertices[tri[0]].cwiseMin(wall.vertices[tri[1]]).cwiseMin(wall.vertices[tri[2]]);
      const Vec3 triHi = wall.vertices[tri[0]].cwiseMax(wall.vertices[tri[1]]).cwiseMax(wall.vertices[tri[2]]);
      const Vec3 lo = triLo - Vec3::Constant(inflate);
      const Vec3 hi = triHi + Vec3::Constant(inflate);
      Vec3 closest;
      // Most of a mesh (the Charpy arm's hub and rim) is far from the spheres: the box test
      // first, before any cell is looked at.
      const bool outside = (hi.array() < s.sphereBoundsLo.array()).any() || (lo.array() > s.sphereBoundsHi.array()).any();
      if (!outside) {
        std::array<int, 3> c0{}, c1{};
        for (int a = 0; a < 3; ++a) {
          c0[a] = cellCoord(s, lo[a], a);
          c1[a] = cellCoord(s, hi[a], a);
        }
        const Vec3& triPoint = wall.vertices[tri[0]];
        const Vec3& normal = wall.faceNormals[t];  // unit; all turned above (turnAllFaceNormals)
        // The face normal's direction is good to a few round-offs of its cross product over
        // the sine of the triangle's angle (a sliver's normal is poor): the plane test is
        // widened by that error times the largest distance of a centre that passes the box
        // test from the triangle's vertex (the inflated box's diagonal); none for a triangle
        // of zero area.
        const Vec3 edge1 = wall.vertices[tri[1]] - triPoint, edge2 = wall.vertices[tri[2]] - triPoint;
        const double doubleArea = edge1.cross(edge2).norm();
        const double planeSlack = doubleArea > 0.0
                                      ? kNormalRoundOff * edge1.norm() * edge2.norm() / doubleArea * (hi - lo).norm()
                                      : std::numeric_limits<double>::infinity();
        for (int z = c0[2]; z <= c1[2]; ++z) {
          for (int y = c0[1]; y <= c1[1]; ++y) {
            // The cells of one row of x are contiguous in cellSpheres: one range.
            const int kBegin = s.cellStart[cellIndex(s, c0[0], y, z)];
            const int kEnd = s.cellStart[cellIndex(s, c1[0], y, z) + 1];
            for (int k = kBegin; k < kEnd; ++k) {
              const int i = s.cellSpheres[k];
              if (s.sphereWide[i]) continue;
              const double reach = s.radius[i] + 2.0 * s.sphereMargin[i];
              const Vec3& p = s.spherePos[i];
              // A triangle is no closer than its box and its plane: a centre farther than
              // the reach from either is no candidate, without the closest-point search. The
              // relative 1e-9 (a picometre on a millimetre) is far above the round-off of
              // these tests, so they never drop a candidate the exact distance keeps.
              const double bound = kPretestSlack * reach;
              if ((p.array() < triLo.array() - bound).any() || (p.array() > triHi.array() + bound).any()) continue;
              const double h = (p - triPoint).dot(normal);
              const double planeBound = bound + planeSlack;
              if (h * h > planeBound * planeBound) continue;
              if (wallFeatureDistanceSquared(wall, t, p, &closest) < reach * reach) found.push_back({i, w, t});
            }
          }
        }
      }
      if ((triHi.array() < wideLo.array()).any() || (triLo.array() > wideHi.array()).any()) continue;
      for (const int i : wideSpheres) {
        const double reach = s.radius[i] + 2.0 * s.sphereMargin[i];
        const Vec3& p = s.spherePos[i];
        if ((p.array() < triLo.array() - reach).any() || (p.array() > triHi.array() + reach).any()) continue;
        if (wallFeatureDistanceSquared(wall, t, p, &closest) < reach * reach) found.push_back({i, w, t});
      }
    }
  }
  s.wallCandStart.assign(sphereCount + 1, 0);
  for (const Candidate& c : found) ++s.wallCandStart[c.sphere + 1];
  for (int i = 0; i < sphereCount; ++i) s.wallCandStart[i + 1] += s.wallCandStart[i];
  s.wallCandWall.resize(found.size());
  s.wallCandTri.resize(found.size());
  std::vector<int> cursor(s.wallCandStart.begin(), s.wallCandStart.end() - 1);
  for (const Candidate& c : found) {
    const int slot = cursor[c.sphere]++;
    s.wallCandWall[slot] = c.wall;
    s.wallCandTri[slot] = c.triangle;
  }
  s.wallCandSpheres.clear();
  for (int i = 0; i < sphereCount; ++i)
    if (s.wallCandStart[i + 1] > s.wallCandStart[i]) s.wallCandSpheres.push_back(i);
  // The triangles of each wall's candidates: the ones whose normals follow a turning wall.
  std::vector<uint8_t> active;
  for (int w = 0; w < static_cast<int>(s.walls.size()); ++w) {
    WallState& wall = s.walls[w];
    wall.activeTriangles.clear();
    wall.activeTrianglesValid = !wall.isPlane;
    if (wall.isPlane) continue;
    active.assign(wall.triangles.size(), 0);
    for (const Candidate& c : found)
      if (c.wall == w && c.triangle >= 0) active[static_cast<size_t>(c.triangle)] = 1;
    for (int t = 0; t < static_cast<int>(active.size()); ++t)
      if (active[static_cast<size_t>(t)]) wall.activeTriangles.push_back(t);
  }
}

/// Which lists expired, with flat x, y, z arrays of n points: the pair list when some
/// |p_i - a_i| > h_i (a: positions at the pair list's build), the wall list when some
/// |p_i - b_i| > 2 h_i - wallShift (b: positions at the wall list's build; any negative limit
/// counts as exceeded). Flags over all spheres instead of maxima: a straight loop the compiler
/// vectorises. SameReference: the wall list was built with the pair list (b = a), one distance.
struct Expiry {
  bool pairs = false, walls = false;
};
template <bool SameReference>
AGRIDEM_ALWAYS_INLINE Expiry marginsExceeded(int n, const double* __restrict p, const double* __restrict a,
                                             const double* __restrict b, const double* __restrict margin,
                                             double wallShift) {
  // Integer flags (as the integrator's finite check): a bool OR keeps GCC from vectorising.
  uint64_t pairs = 0, walls = 0;
  for (int i = 0; i < n; ++i) {
    const double ax = p[3 * i] - a[3 * i], ay = p[3 * i + 1] - a[3 * i + 1], az = p[3 * i + 2] - a[3 * i + 2];
    const double a2 = ax * ax + ay * ay + az * az;
    double b2 = a2;
    if constexpr (!SameReference) {
      const double bx = p[3 * i] - b[3 * i], by = p[3 * i + 1] - b[3 * i + 1], bz = p[3 * i + 2] - b[3 * i + 2];
      b2 = bx * bx + by * by + bz * bz;
    }
    const double h = margin[i];
    const double wallLimit = 2.0 * h - wallShift;
    pairs |= static_cast<uint64_t>(a2 > h * h);
    walls |= static_cast<uint64_t>(wallLimit < 0.0) | static_cast<uint64_t>(b2 > wallLimit * wallLimit);
  }
  return {pairs != 0, walls != 0};
}
AGRIDEM_HOT_CLONES Expiry marginsExceededOneReference(int n, const double* __restrict p, const double* __restrict a,
                                                      const double* __restrict margin, double wallShift) {
  return marginsExceeded<true>(n, p, a, nullptr, margin, wallShift);
}
AGRIDEM_HOT_CLONES Expiry marginsExceededTwoReferences(int n, const double* __restrict p, const double* __restrict a,
                                                       const double* __restrict b, const double* __restrict margin,
                                                       double wallShift) {
  return marginsExceeded<false>(n, p, a, b, margin, wallShift);
}

/// The largest displacement of a wall point since the wall list's build (m): of a mesh, the
/// largest of its vertices' (exact: every vertex; else a bound from its reference vertices,
/// dem/wall_motion_bound.h, at least the exact value), of a plane along its normal; infinite
/// for a plane that turned (it moves without bound far away).
double largestWallDisplacement(const WorldState& s, bool exact) {
  double maxWall = 0.0;
  for (const WallState& w : s.walls) {
    if (!w.movedSinceBuild) continue;
    if (w.isPlane) {
      if ((w.planeNormal - w.planeNormalAtBuild).squaredNorm() > 1e-24) return std::numeric_limits<double>::infinity();
      maxWall = std::max(maxWall, std::abs((w.planePoint - w.planePointAtBuild).dot(w.planeNormal)));
      continue;
    }
    if (!exact && w.motionBound.referenceCount > 0 && w.motionBound.vertexCount == w.localVertices.size()) {
      maxWall = std::max(maxWall, wallDisplacementBound(w.motionBound, w.vertices, w.verticesAtBuild));
      continue;
    }
    double maxVertex2 = 0.0;
    for (size_t v = 0; v < w.vertices.size(); ++v) {
      maxVertex2 = std::max(maxVertex2, (w.vertices[v] - w.verticesAtBuild[v]).squaredNorm());
    }
    maxWall = std::max(maxWall, std::sqrt(maxVertex2));
  }
  return maxWall;
}

Expiry marginsExceededWith(const WorldState& s, double maxWall) {
  const int n = static_cast<int>(s.spherePos.size());
  if (s.wallListRefreshedAlone) {
    return marginsExceededTwoReferences(n, s.spherePos.data()->data(), s.spherePosAtBuild.data()->data(),
                                        s.spherePosAtWallBuild.data()->data(), s.sphereMargin.data(), maxWall);
  }
  return marginsExceededOneReference(n, s.spherePos.data()->data(), s.spherePosAtBuild.data()->data(),
                                     s.sphereMargin.data(), maxWall);
}

/// Which lists expired (docs/dem.md, "Neighbour search"): sphere i may move by h_i since the
/// pair list's build (a pair stays covered while d_i + d_j <= h_i + h_j), and by 2 h_i - d_w
/// since the wall list's build (d_w: the largest wall displacement since then). The test is
/// first made with the meshes' bounds of d_w: the wall flag only rises with d_w, so where it
/// stays down the exact d_w would keep it down too; where it rises (and the pair list has not
/// expired, which rebuilds both lists whatever d_w) the test is made again with the exact d_w.
/// Both give the flags of the exact d_w alone.
Expiry listsExpired(const WorldState& s) {
  const Expiry bounded = marginsExceededWith(s, largestWallDisplacement(s, false));
  if (bounded.pairs || !bounded.walls) return bounded;
  return marginsExceededWith(s, largestWallDisplacement(s, true));
}

/// The walls' and spheres' positions of the wall list just built: the reference of its expiry.
void markWallListBuilt(WorldState& s) {
  s.spherePosAtWallBuild = s.spherePos;
  for (WallState& w : s.walls) {
    if (!w.isPlane && w.motionBound.vertexCount != w.localVertices.size()) {
      w.motionBound = makeWallMotionBound(w.localVertices);
    }
    w.verticesAtBuild = w.vertices;
    w.planePointAtBuild = w.planePoint;
    w.planeNormalAtBuild = w.planeNormal;
    w.movedSinceBuild = false;
  }
}

}  // namespace

void buildNeighborLists(WorldState& s) {
  assignMargins(s);
  binSpheres(s);
  buildPairList(s);
  buildWallList(s);
  s.spherePosAtBuild = s.spherePos;
  markWallListBuilt(s);
  s.wallListRefreshedAlone = false;
}

void insertUnbondedPair(WorldState& s, int i, int j) {
  // No list yet, or one about to be rebuilt: the build lists the pair if it is within reach.
  if (s.needRebuild || s.pairStart.size() != s.spherePos.size() + 1) return;
  const int lo = std::min(i, j), hi = std::max(i, j);
  const auto rowBegin = s.pairOther.begin() + s.pairStart[lo], rowEnd = s.pairOther.begin() + s.pairStart[lo + 1];
  const auto at = std::lower_bound(rowBegin, rowEnd, hi);
  if (at != rowEnd && *at == hi) return;
  // Listed whatever its distance: the list then holds every pair within reach, as it must
  // (a pair left out at the build must have been out of reach, and this one was left out as
  // bonded). Its place in the row is the one a rebuild would give it (j ascending), so the
  // contacts are summed in the same order.
  const std::ptrdiff_t k = at - s.pairOther.begin();
  s.pairOther.insert(at, hi);
  s.pairShear.insert(s.pairShear.begin() + k, Vec3::Zero());
  s.pairLoadHistory.resize(s.pairShear.size() - 1);
  s.pairLoadHistory.insert(s.pairLoadHistory.begin() + k, ContactLoadHistory{});
  s.pairEffRadius.insert(s.pairEffRadius.begin() + k, effectiveRadiusOf(s, lo, hi));
  s.pairEffMass.insert(s.pairEffMass.begin() + k, effectiveMassOf(s, lo, hi));
  for (size_t row = static_cast<size_t>(lo) + 1; row < s.pairStart.size(); ++row) ++s.pairStart[row];
  ++s.pairListVersion;  // what is derived from the list follows (the threads' incoming pairs)
}

bool updateNeighborLists(WorldState& s) {
  const Expiry e = s.needRebuild ? Expiry{true, true} : listsExpired(s);
  if (e.pairs) {
    buildNeighborLists(s);
    s.needRebuild = false;
    return true;
  }
  if (e.walls) {
    // The pair list and its grid stay; only the wall candidates follow the walls.
    buildWallList(s);
    markWallListBuilt(s);
    s.wallListRefreshedAlone = true;
    ++s.wallListRefreshCount;
  }
  return false;
}

}  // namespace dem
