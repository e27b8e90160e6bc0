// Names over Eigen for the small fixed-size algebra of the DEM. This is the one dem header
// that other modules (machine/, coupling/) may use for their own vectors too.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include <Eigen/Core>
#include <Eigen/Geometry>

/// Forces inlining of small hot functions in the step loop (GCC and Clang decide against it
/// for the contact law, which then costs a call and a result written through memory).
#if defined(__GNUC__) || defined(__clang__)
#define AGRIDEM_ALWAYS_INLINE [[gnu::always_inline]] inline
#else
#define AGRIDEM_ALWAYS_INLINE inline
#endif

/// AGRIDEM_X86_AVX2: x86-64 with GCC or Clang, where hand-written AVX2 loops (functions with
/// target("avx2"), for the transposes that the vectoriser does not find) can be built, each run
/// only where cpuHasAvx2() (a plain loop does the work elsewhere), and where the stage timers
/// read the time-stamp counter (dem/world.cpp).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define AGRIDEM_X86_AVX2 1
inline bool cpuHasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
#else
#define AGRIDEM_X86_AVX2 0
#endif

/// Compiles a hot function for x86-64-v4 (AVX-512) and x86-64-v3 (AVX2, FMA) besides the
/// baseline and dispatches at load time to the best one the processor runs (GCC's function
/// multi-versioning); elsewhere a plain function. On an AVX-512 processor the v4 build of the
/// bond stage is 1.2x (parallel bond) to 1.5x (Timoshenko beam) the v3 one: 32 vector
/// registers, far fewer spills (docs/performance.md §6).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define AGRIDEM_HOT_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define AGRIDEM_HOT_CLONES
#endif

namespace dem {

/// The bit pattern of a double. Tests on it (an exponent of all ones; the order of non-negative
/// values) are integer operations, which vectorise where floating-point reductions do not.
AGRIDEM_ALWAYS_INLINE uint64_t doubleBits(double v) {
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits;
}

using Vec3 = Eigen::Vector3d;       ///< 3-vector (unit and frame stated where used)
using Quat = Eigen::Quaterniond;    ///< unit quaternion: body frame -> world frame
using Mat3 = Eigen::Matrix3d;       ///< 3x3 matrix (inertia tensors: kg m^2)

/// Rigid transform of a frame: world = rotation * local + position.
struct Transform {
  Vec3 position = Vec3::Zero();            ///< origin of the frame in world (unit: m)
  Quat rotation = Quat::Identity();        ///< orientation of the frame in world
  Vec3 apply(const Vec3& local) const { return rotation * local + position; }
};

/// Quaternion of the rotation by the rotation vector `phi` (unit: rad), exact for any angle.
/// Below 0.01 rad (every step of a DEM run) the half-angle sine and cosine come from their
/// Taylor series, whose first omitted terms are below 1e-17: exact to round-off, and without
/// the cost of sin, cos and a normalisation in the step loop.
inline Quat quatFromRotationVector(const Vec3& phi) {
  const double angle2 = phi.squaredNorm();
  if (angle2 < 1e-4) {
    // cos(a/2) = 1 - a^2/8 + a^4/384 - ...;  sin(a/2)/a = 1/2 - a^2/48 + a^4/3840 - ...
    const double c = 1.0 - angle2 * (1.0 / 8.0) + angle2 * angle2 * (1.0 / 384.0);
    const double k = 0.5 - angle2 * (1.0 / 48.0) + angle2 * angle2 * (1.0 / 3840.0);
    return Quat(c, k * phi.x(), k * phi.y(), k * phi.z());
  }
  const double angle = std::sqrt(angle2);
  return Quat(Eigen::AngleAxisd(angle, phi / angle));
}

}  // namespace dem
