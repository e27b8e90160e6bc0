// Plain-double 3-vectors and quaternions for the vectorised lane loops of dem/ (the bond
// lanes, the clump integrator): the loop bodies must be straight scalar code for GCC to run
// four or eight lanes at once, which Eigen's types do not give. Internal to dem/.
#pragma once

#include "dem/math.h"

namespace dem {

/// 3-vector of one lane (plain doubles: the loop body must be straight scalar code to vectorise).
struct V3 {
  double x, y, z;
};
AGRIDEM_ALWAYS_INLINE V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
AGRIDEM_ALWAYS_INLINE V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
AGRIDEM_ALWAYS_INLINE V3 operator-(const V3& a) { return {-a.x, -a.y, -a.z}; }
AGRIDEM_ALWAYS_INLINE V3 operator*(double s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
AGRIDEM_ALWAYS_INLINE double dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
AGRIDEM_ALWAYS_INLINE V3 cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// Quaternion of one lane: w + (x, y, z).
struct Q4 {
  double w, x, y, z;
};
AGRIDEM_ALWAYS_INLINE Q4 operator*(const Q4& p, const Q4& q) {
  return {p.w * q.w - p.x * q.x - p.y * q.y - p.z * q.z, p.w * q.x + p.x * q.w + p.y * q.z - p.z * q.y,
          p.w * q.y - p.x * q.z + p.y * q.w + p.z * q.x, p.w * q.z + p.x * q.y - p.y * q.x + p.z * q.w};
}
AGRIDEM_ALWAYS_INLINE Q4 conj(const Q4& q) { return {q.w, -q.x, -q.y, -q.z}; }
/// q v q^-1 for a unit q (Eigen's form: t = 2 q.v x v, v + w t + q.v x t).
AGRIDEM_ALWAYS_INLINE V3 rotate(const Q4& q, const V3& v) {
  const V3 u{q.x, q.y, q.z};
  const V3 t = 2.0 * cross(u, v);
  return v + q.w * t + cross(u, t);
}

/// std::max by value: std::max returns a reference, which keeps a branch in the loop body.
AGRIDEM_ALWAYS_INLINE double larger(double a, double b) { return a < b ? b : a; }

}  // namespace dem
