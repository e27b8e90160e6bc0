// A bound on the largest displacement of a mesh wall's vertices since the wall list's build,
// from the displacements of three or four of its vertices (docs/dem.md, "Neighbour search",
// *The walls' displacement*). The expiry test of the lists (dem/neighbor_grid.cpp) needs that
// largest displacement every step; the loop over every vertex then runs only where the bound
// cannot decide.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "dem/math.h"

namespace dem {

/// Reference vertices of a mesh in its own frame, and the affine coordinates of the corners
/// of a box around its vertices in them. A wall's vertices are `r l + t` (r, t: its pose; l:
/// the local vertex), so their displacement between two poses, `d(l) = (r - r') l + (t - t')`,
/// is an affine function of l, fixed by its values at four affinely independent vertices (or
/// at three, for a flat mesh, with `|(r - r') e| <= 2.01 |e|` for the part e off their plane):
/// at a corner c, `d(c) = sum_k lambda_ck d_k`. |d| is convex and the box holds every vertex,
/// so no vertex moves more than the farthest-moving corner. Everything here depends on the
/// local vertices alone, which a wall keeps for its life: none of it is run state.
struct WallMotionBound {
  size_t vertexCount = 0;               ///< the local vertices it was made for; 0: not made
  int referenceCount = 0;               ///< 0: no bound (too few vertices, or a degenerate mesh)
  std::array<int, 4> references{};      ///< vertex indices
  int cornerCount = 0;                  ///< 8 (a box), or 4 (a rectangle in a flat mesh's plane)
  std::array<std::array<double, 4>, 8> cornerCoordinates{};  ///< lambda_ck per corner c
  double coordinateSum = 0.0;           ///< Lambda = max_c sum_k |lambda_ck| (>= 1)
  double residual = 0.0;                ///< a flat mesh's largest distance off the plane, with round-off (m)
  double localRadius = 0.0;             ///< max_v |l_v| (unit: m)
};

/// The reference vertices and coordinates of a mesh of local vertices (unit: m, wall frame).
/// Meshes of fewer than kMinVerticesForBound vertices get none (their loop is as cheap).
WallMotionBound makeWallMotionBound(const std::vector<Vec3>& localVertices);
inline constexpr size_t kMinVerticesForBound = 16;

/// An upper bound (unit: m) on max_v |vertices[v] - verticesAtBuild[v]| as that loop computes
/// it (round-off included) for a wall whose vertices are r l + t of its local vertices at both
/// poses, with pose rotations of norm at most about one (unit quaternions). `bound` must have
/// referenceCount > 0 and be made for these vertices.
double wallDisplacementBound(const WallMotionBound& bound, const std::vector<Vec3>& vertices,
                             const std::vector<Vec3>& verticesAtBuild);

}  // namespace dem
