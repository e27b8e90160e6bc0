// The walls' displacement bound (dem/wall_motion_bound.h; docs/dem.md, "Neighbour search").
#include "dem/wall_motion_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace dem {

namespace {

/// A tetrahedron of references is taken when its fourth vertex is farther than this fraction
/// of the mesh's diameter from the plane of the other three; a flat mesh uses three.
constexpr double kTetrahedronHeight = 1e-3;
/// Three references span a plane when the third is farther than this fraction of the diameter
/// from the line of the first two; a flat mesh whose vertices leave that plane by more than
/// this fraction of its radius gets no bound (its residual would make it useless).
constexpr double kTriangleHeight = 1e-6;
constexpr double kFlatResidual = 1e-6;
/// Round-off allowances, generous by a thousand and more: of the affine coordinates' residual
/// (relative to the radius), of the bound's own arithmetic (relative), and of the vertices' r l + t
/// (relative to their distance from the origin).
constexpr double kResidualRoundOff = 1e-13;
constexpr double kRelativeSlack = 1e-12;
constexpr double kVertexRoundOff = 1e-12;
/// Of the corners' affine coordinates (relative; their conditioning is bounded by the
/// references' spread, kTetrahedronHeight and kTriangleHeight).
constexpr double kCoordinateRoundOff = 1e-9;
/// Bound on |(r - r') e| / |e| for two pose rotations r, r' (each of norm one, to round-off).
constexpr double kRotationDifferenceNorm = 2.01;

int farthestFrom(const std::vector<Vec3>& l, const Vec3& p) {
  int best = 0;
  double bestDistance2 = -1.0;
  for (size_t v = 0; v < l.size(); ++v) {
    const double d2 = (l[v] - p).squaredNorm();
    if (d2 > bestDistance2) {
      bestDistance2 = d2;
      best = static_cast<int>(v);
    }
  }
  return best;
}

}  // namespace

WallMotionBound makeWallMotionBound(const std::vector<Vec3>& l) {
  WallMotionBound b;
  b.vertexCount = l.size();
  if (l.size() < kMinVerticesForBound) return b;
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : l) {
    centroid += p;
    b.localRadius = std::max(b.localRadius, p.norm());
  }
  centroid /= static_cast<double>(l.size());
  // Well-spread references: the vertex farthest from the centroid, the one farthest from it,
  // the one farthest from their line, the one farthest from the plane of the three.
  const int k0 = farthestFrom(l, centroid);
  const int k1 = farthestFrom(l, l[k0]);
  const Vec3 e1 = l[k1] - l[k0];
  const double diameter = e1.norm();
  if (!(diameter > 0.0)) return b;
  int k2 = 0;
  double lineDistance = -1.0;
  for (size_t v = 0; v < l.size(); ++v) {
    const double d = (l[v] - l[k0]).cross(e1).norm() / diameter;
    if (d > lineDistance) {
      lineDistance = d;
      k2 = static_cast<int>(v);
    }
  }
  if (!(lineDistance > kTriangleHeight * diameter)) return b;  // a line: no bound
  const Vec3 e2 = l[k2] - l[k0];
  const Vec3 planeNormal = e1.cross(e2).normalized();
  int k3 = 0;
  double planeDistance = -1.0;
  for (size_t v = 0; v < l.size(); ++v) {
    const double d = std::abs((l[v] - l[k0]).dot(planeNormal));
    if (d > planeDistance) {
      planeDistance = d;
      k3 = static_cast<int>(v);
    }
  }
  const bool tetrahedron = planeDistance > kTetrahedronHeight * diameter;
  b.references = {k0, k1, k2, tetrahedron ? k3 : k0};
  b.referenceCount = tetrahedron ? 4 : 3;
  // The box: a solid mesh's in its own frame (a CAD part is mostly drawn along its axes); a
  // flat mesh's in the plane of its references, with the largest distance off that plane.
  std::array<Vec3, 3> axes = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  if (!tetrahedron) {
    // Along the mesh frame's axis that lies most in the plane, and across it in the plane.
    int inPlaneAxis = 0;
    for (int a = 1; a < 3; ++a)
      if (std::abs(planeNormal[a]) < std::abs(planeNormal[inPlaneAxis])) inPlaneAxis = a;
    const Vec3 axis = Vec3::Unit(inPlaneAxis);
    axes[0] = (axis - axis.dot(planeNormal) * planeNormal).normalized();
    axes[1] = planeNormal.cross(axes[0]);
  }
  const int boxAxes = tetrahedron ? 3 : 2;
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  double residual = 0.0;
  for (const Vec3& p : l) {
    const Vec3 offset = p - l[k0];
    Vec3 inPlane = Vec3::Zero();
    for (int a = 0; a < boxAxes; ++a) {
      const double x = offset.dot(axes[a]);
      lo[a] = std::min(lo[a], x);
      hi[a] = std::max(hi[a], x);
      inPlane += x * axes[a];
    }
    if (!tetrahedron) residual = std::max(residual, (offset - inPlane).norm());
  }
  if (!tetrahedron && residual > kFlatResidual * b.localRadius) {
    b.referenceCount = 0;  // not flat enough for three references, too flat for four
    return b;
  }
  // Affine coordinates of the corners: c - l_k0 = sum_k mu_k (l_k - l_k0), lambda = (1 - sum
  // mu, mu); for a flat mesh by least squares in the plane, where the corners lie.
  Eigen::Matrix<double, 3, Eigen::Dynamic> edges(3, b.referenceCount - 1);
  for (int k = 1; k < b.referenceCount; ++k) edges.col(k - 1) = l[b.references[k]] - l[k0];
  const Eigen::MatrixXd solve = (edges.transpose() * edges).inverse() * edges.transpose();
  b.cornerCount = 1 << boxAxes;
  double coordinateSum = 1.0;
  for (int c = 0; c < b.cornerCount; ++c) {
    Vec3 offset = Vec3::Zero();
    for (int a = 0; a < boxAxes; ++a) offset += ((c >> a) & 1 ? hi[a] : lo[a]) * axes[a];
    const Eigen::VectorXd mu = solve * offset;
    b.cornerCoordinates[c] = {1.0 - mu.sum(), mu[0], mu[1], tetrahedron ? mu[2] : 0.0};
    double sum = 0.0;
    for (const double lambda : b.cornerCoordinates[c]) sum += std::abs(lambda);
    coordinateSum = std::max(coordinateSum, sum);
  }
  b.coordinateSum = coordinateSum;
  b.residual = residual + kResidualRoundOff * (coordinateSum + 1.0) * b.localRadius;
  return b;
}

double wallDisplacementBound(const WallMotionBound& b, const std::vector<Vec3>& vertices,
                             const std::vector<Vec3>& verticesAtBuild) {
  std::array<Vec3, 4> d;
  double referenceDisplacement2 = 0.0;
  for (int k = 0; k < b.referenceCount; ++k) {
    const size_t v = static_cast<size_t>(b.references[k]);
    d[k] = vertices[v] - verticesAtBuild[v];
    referenceDisplacement2 = std::max(referenceDisplacement2, d[k].squaredNorm());
  }
  if (b.referenceCount == 3) d[3] = Vec3::Zero();
  double corner2 = 0.0;
  for (int c = 0; c < b.cornerCount; ++c) {
    const std::array<double, 4>& lambda = b.cornerCoordinates[c];
    const Vec3 corner = lambda[0] * d[0] + lambda[1] * d[1] + lambda[2] * d[2] + lambda[3] * d[3];
    corner2 = std::max(corner2, corner.squaredNorm());
  }
  const size_t v0 = static_cast<size_t>(b.references[0]);
  // The vertices' round-off: each is r l + t to a few units in the last place of |l| + |t|,
  // and |t| <= |vertex| + |l| (|r| about one) at either pose.
  const double vertexScale = vertices[v0].norm() + verticesAtBuild[v0].norm() + 9.0 * b.localRadius;
  return (std::sqrt(corner2) + kCoordinateRoundOff * b.coordinateSum * std::sqrt(referenceDisplacement2) +
          kRotationDifferenceNorm * b.residual) *
             (1.0 + kRelativeSlack) +
         kVertexRoundOff * (b.coordinateSum + 1.0) * vertexScale;
}

}  // namespace dem
