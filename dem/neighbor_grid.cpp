// Broadphase: a uniform cell grid with a Verlet skin. The sphere-sphere candidate list holds
// every pair closer than r_i + r_j + skin and the sphere-wall list every (sphere, triangle)
// closer than r + skin; both stay valid until a sphere has moved, or a wall's vertex has
// moved, far enough to close the skin (neighborListsExpired). The tangential history of the
// pairs is carried across a rebuild by merging the old and new lists, both sorted by (i, j).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "dem/world_state.h"

namespace dem {

namespace {

int clampInt(int v, int lo, int hi) { return std::max(lo, std::min(v, hi)); }

std::array<int, 3> cellCoords(const WorldState& s, const Vec3& p) {
  std::array<int, 3> c{};
  for (int a = 0; a < 3; ++a) {
    c[a] = clampInt(static_cast<int>(std::floor((p[a] - s.gridOrigin[a]) / s.cellSize)), 0, s.gridDims[a] - 1);
  }
  return c;
}

int cellIndex(const WorldState& s, int x, int y, int z) {
  return (z * s.gridDims[1] + y) * s.gridDims[0] + x;
}

// Bins the spheres into the grid (counting sort by cell).
void binSpheres(WorldState& s) {
  const int sphereCount = static_cast<int>(s.spherePos.size());
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Vec3& p : s.spherePos) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (sphereCount == 0) lo = hi = Vec3::Zero();
  // Cells at least as large as the largest interaction distance, and not more cells than
  // a few per sphere (sparse systems would otherwise allocate huge empty grids).
  s.cellSize = std::max(2.0 * s.maxRadius + s.def.skin, 1e-9);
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
  s.sphereCell.resize(sphereCount);
  for (int i = 0; i < sphereCount; ++i) {
    const auto c = cellCoords(s, s.spherePos[i]);
    s.sphereCell[i] = cellIndex(s, c[0], c[1], c[2]);
    ++s.cellStart[s.sphereCell[i] + 1];
  }
  for (int c = 0; c < cellCount; ++c) s.cellStart[c + 1] += s.cellStart[c];
  s.cellSpheres.resize(sphereCount);
  std::vector<int>& fill = s.scratchStart;  // reused as a cursor per cell
  fill.assign(s.cellStart.begin(), s.cellStart.end() - 1);
  for (int i = 0; i < sphereCount; ++i) s.cellSpheres[fill[s.sphereCell[i]]++] = i;
}

bool isExcluded(const WorldState& s, int i, int j) {
  if (s.excludedPairs.empty()) return false;
  const uint64_t key = (static_cast<uint64_t>(i) << 32) | static_cast<uint32_t>(j);
  return std::binary_search(s.excludedPairs.begin(), s.excludedPairs.end(), key);
}

// Sphere-sphere candidates, then the history merge.
void buildPairList(WorldState& s) {
  const int sphereCount = static_cast<int>(s.spherePos.size());
  const double skin = s.def.skin;
  std::vector<int> newStart(sphereCount + 1, 0);
  std::vector<int>& newOther = s.scratchOther;
  newOther.clear();
  for (int i = 0; i < sphereCount; ++i) {
    const Vec3& pi = s.spherePos[i];
    const double ri = s.radius[i];
    const int oi = s.owner[i];
    const auto c = cellCoords(s, pi);
    const size_t segmentBegin = newOther.size();
    for (int z = std::max(c[2] - 1, 0); z <= std::min(c[2] + 1, s.gridDims[2] - 1); ++z) {
      for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, s.gridDims[1] - 1); ++y) {
        for (int x = std::max(c[0] - 1, 0); x <= std::min(c[0] + 1, s.gridDims[0] - 1); ++x) {
          const int cell = cellIndex(s, x, y, z);
          for (int k = s.cellStart[cell]; k < s.cellStart[cell + 1]; ++k) {
            const int j = s.cellSpheres[k];
            if (j <= i || s.owner[j] == oi) continue;
            const double reach = ri + s.radius[j] + skin;
            if ((s.spherePos[j] - pi).squaredNorm() >= reach * reach) continue;
            if (isExcluded(s, i, j)) continue;
            newOther.push_back(j);
          }
        }
      }
    }
    std::sort(newOther.begin() + static_cast<std::ptrdiff_t>(segmentBegin), newOther.end());
    newStart[i + 1] = static_cast<int>(newOther.size());
  }

  // Carry the tangential history of pairs present in both lists (both sorted by (i, j)).
  std::vector<Vec3>& newShear = s.scratchShear;
  newShear.assign(newOther.size(), Vec3::Zero());
  const bool hasOld = s.pairStart.size() == static_cast<size_t>(sphereCount) + 1;
  if (hasOld) {
    for (int i = 0; i < sphereCount; ++i) {
      int a = s.pairStart[i];
      const int aEnd = s.pairStart[i + 1];
      for (int b = newStart[i]; b < newStart[i + 1] && a < aEnd; ++b) {
        while (a < aEnd && s.pairOther[a] < newOther[b]) ++a;
        if (a < aEnd && s.pairOther[a] == newOther[b]) newShear[b] = s.pairShear[a];
      }
    }
  }
  s.pairStart.swap(newStart);
  s.pairOther.swap(newOther);
  s.pairShear.swap(newShear);

  // Effective radius and mass of each candidate, once per rebuild (two divisions fewer per
  // contact and step).
  s.pairEffRadius.resize(s.pairOther.size());
  s.pairEffMass.resize(s.pairOther.size());
  for (int i = 0; i < sphereCount; ++i) {
    for (int k = s.pairStart[i]; k < s.pairStart[i + 1]; ++k) {
      const int j = s.pairOther[k];
      s.pairEffRadius[k] = s.radius[i] * s.radius[j] / (s.radius[i] + s.radius[j]);
      s.pairEffMass[k] = 1.0 / (s.invMass[s.owner[i]] + s.invMass[s.owner[j]]);
    }
  }
}

// Sphere-wall candidates: every (sphere, triangle) within r + skin, gathered per triangle
// through the cells its inflated bounding box covers, then sorted by sphere (CSR).
void buildWallList(WorldState& s) {
  const int sphereCount = static_cast<int>(s.spherePos.size());
  const double skin = s.def.skin;
  struct Candidate { int sphere, wall, triangle; };
  std::vector<Candidate> found;
  for (int w = 0; w < static_cast<int>(s.walls.size()); ++w) {
    const WallState& wall = s.walls[w];
    if (wall.isPlane) {
      for (int i = 0; i < sphereCount; ++i) {
        const double d = std::abs((s.spherePos[i] - wall.planePoint).dot(wall.planeNormal));
        if (d < s.radius[i] + skin) found.push_back({i, w, -1});
      }
      continue;
    }
    const double inflate = s.maxRadius + skin;
    for (int t = 0; t < static_cast<int>(wall.triangles.size()); ++t) {
      const auto& tri = wall.triangles[t];
      const Vec3 lo = wall.vertices[tri[0]].cwiseMin(wall.vertices[tri[1]]).cwiseMin(wall.vertices[tri[2]]) - Vec3::Constant(inflate);
      const Vec3 hi = wall.vertices[tri[0]].cwiseMax(wall.vertices[tri[1]]).cwiseMax(wall.vertices[tri[2]]) + Vec3::Constant(inflate);
      std::array<int, 3> c0{}, c1{};
      bool outside = false;
      for (int a = 0; a < 3; ++a) {
        const double gridHi = s.gridOrigin[a] + s.gridDims[a] * s.cellSize;
        if (hi[a] < s.gridOrigin[a] - s.cellSize || lo[a] > gridHi + s.cellSize) outside = true;
        c0[a] = clampInt(static_cast<int>(std::floor((lo[a] - s.gridOrigin[a]) / s.cellSize)), 0, s.gridDims[a] - 1);
        c1[a] = clampInt(static_cast<int>(std::floor((hi[a] - s.gridOrigin[a]) / s.cellSize)), 0, s.gridDims[a] - 1);
      }
      if (outside) continue;
      for (int z = c0[2]; z <= c1[2]; ++z) {
        for (int y = c0[1]; y <= c1[1]; ++y) {
          for (int x = c0[0]; x <= c1[0]; ++x) {
            const int cell = cellIndex(s, x, y, z);
            for (int k = s.cellStart[cell]; k < s.cellStart[cell + 1]; ++k) {
              const int i = s.cellSpheres[k];
              const double reach = s.radius[i] + skin;
              Vec3 closest;
              if (wallFeatureDistanceSquared(wall, t, s.spherePos[i], &closest) < reach * reach) {
                found.push_back({i, w, t});
              }
            }
          }
        }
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
}

/// Largest |p_i - q_i|^2 over n points (flat x, y, z arrays). The maximum is taken over the
/// bit patterns as unsigned integers, which order non-negative doubles as their values do: an
/// integer maximum vectorises, a floating-point one does not without relaxed math.
AGRIDEM_HOT_CLONES double maxSquaredDisplacement(int n, const double* __restrict p, const double* __restrict q) {
  uint64_t largest = 0;
  for (int i = 0; i < n; ++i) {
    const double dx = p[3 * i] - q[3 * i], dy = p[3 * i + 1] - q[3 * i + 1], dz = p[3 * i + 2] - q[3 * i + 2];
    const uint64_t bits = doubleBits(dx * dx + dy * dy + dz * dz);
    largest = bits > largest ? bits : largest;
  }
  double result;
  std::memcpy(&result, &largest, sizeof result);
  return result;
}

}  // namespace

bool neighborListsExpired(const WorldState& s) {
  // A pair stays covered while the two displacements together stay below the skin.
  const double maxSphere2 = maxSquaredDisplacement(static_cast<int>(s.spherePos.size()), s.spherePos.data()->data(),
                                                   s.spherePosAtBuild.data()->data());
  const double maxSphere = std::sqrt(maxSphere2);
  if (2.0 * maxSphere > s.def.skin) return true;
  double maxWall = 0.0;  // largest displacement of a wall point since the rebuild (m)
  for (const WallState& w : s.walls) {
    if (!w.movedSinceBuild) continue;
    if (w.isPlane) {
      // An infinite plane that turns moves without bound far away: any turn rebuilds.
      if ((w.planeNormal - w.planeNormalAtBuild).squaredNorm() > 1e-24) return true;
      maxWall = std::max(maxWall, std::abs((w.planePoint - w.planePointAtBuild).dot(w.planeNormal)));
      continue;
    }
    double maxVertex2 = 0.0;
    for (size_t v = 0; v < w.vertices.size(); ++v) {
      maxVertex2 = std::max(maxVertex2, (w.vertices[v] - w.verticesAtBuild[v]).squaredNorm());
    }
    maxWall = std::max(maxWall, std::sqrt(maxVertex2));
  }
  return maxSphere + maxWall > s.def.skin;
}

void buildNeighborLists(WorldState& s) {
  binSpheres(s);
  buildPairList(s);
  buildWallList(s);
  s.spherePosAtBuild = s.spherePos;
  for (WallState& w : s.walls) {
    w.verticesAtBuild = w.vertices;
    w.planePointAtBuild = w.planePoint;
    w.planeNormalAtBuild = w.planeNormal;
    w.movedSinceBuild = false;
  }
}

}  // namespace dem
