// Bond creation, the two bond laws, the break test and the bonds' critical time step.
// Formulation and sources: header of dem/bonds.h and docs/bonds.md.
#include "dem/bonds.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <random>
#include <sstream>
#include <utility>

#include <Eigen/Eigenvalues>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "dem/dem.h"
#include "dem/world_state.h"

namespace dem {

namespace {

uint64_t pairKey(int i, int j) {
  const int lo = std::min(i, j), hi = std::max(i, j);
  return (static_cast<uint64_t>(lo) << 32) | static_cast<uint32_t>(hi);
}

std::string itemName(const char* kind, size_t index, const std::string& name = "") {
  std::ostringstream t;
  t << kind << "[" << index << "]";
  if (!name.empty()) t << " '" << name << "'";
  return t.str();
}

template <typename T>
std::string problem(const std::string& item, const std::string& field, const T& value, const std::string& rule) {
  std::ostringstream line;
  line << item << ": " << field << " = " << value << ": " << rule;
  return line.str();
}

/// Scalar inverse rotational inertia of a particle for the damping and the time step: the
/// largest of the principal inverses (the smallest moment of inertia; exact for spheres).
/// The body-frame inverse inertia is constant, so for clumps it is the largest eigenvalue
/// computed at creation (BondTable::clumpInverseInertia); spheres read the live value.
/// Rotation taking the unit vector u to the unit vector v by the shortest arc:
/// normalise(1 + u.v, u x v). (Eigen's FromTwoVectors normalises both inputs again.) u and v
/// are bond normals one step apart, never opposite.
Quat shortestArc(const Vec3& u, const Vec3& v) {
  const Vec3 axis = u.cross(v);
  return Quat(1.0 + u.dot(v), axis.x(), axis.y(), axis.z()).normalized();
}

double scalarInverseInertia(const WorldState& s, int i) {
  if (s.isotropic[i]) return s.invInertiaIso[i];
  if (static_cast<size_t>(i) < s.bonds.clumpInverseInertia.size()) return s.bonds.clumpInverseInertia[i];
  Eigen::SelfAdjointEigenSolver<Mat3> eig(s.invInertiaBody[i], Eigen::EigenvaluesOnly);
  return eig.eigenvalues().maxCoeff();
}

/// Truncated normal draw (> 0) of mean 1 and standard deviation `cov`, by Box-Muller on
/// uniform doubles from the 53 high bits of mt19937_64 outputs. The sequence is the same on
/// every platform (std::normal_distribution is not: its algorithm is unspecified).
double drawStrengthFactor(std::mt19937_64& rng, double cov) {
  if (cov <= 0.0) return 1.0;
  auto uniform = [&rng]() { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const double u1 = uniform(), u2 = uniform();
    const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    const double factor = 1.0 + cov * z;
    if (factor > 0.0) return factor;
  }
  return 1.0;  // unreachable in practice (P(reject)^1000 with cov < 10)
}

/// Bond type of a particle pair from the template-pair rules, -1 when none.
int ruleBondType(const WorldDef& def, int templateA, int templateB) {
  for (const BondTypeRuleDef& r : def.bondTypeRules) {
    if ((r.templateA == templateA && r.templateB == templateB) ||
        (r.templateA == templateB && r.templateB == templateA))
      return r.bondType;
  }
  return -1;
}

/// Smallest surface gap |d| - r_i - r_j over the sphere pairs of two particles; writes the pair.
double closestSpheres(const WorldState& s, int a, int b, int* sa, int* sb) {
  double best = 1e300;
  for (int i = s.firstSphere[a]; i < s.firstSphere[a + 1]; ++i) {
    for (int j = s.firstSphere[b]; j < s.firstSphere[b + 1]; ++j) {
      const double gap = (s.spherePos[j] - s.spherePos[i]).norm() - s.radius[i] - s.radius[j];
      if (gap < best) {
        best = gap;
        *sa = i;
        *sb = j;
      }
    }
  }
  return best;
}

struct BondCandidate {
  int particleA, particleB, sphereA, sphereB, type;
};

/// Touching sphere pairs of different particles with a bond rule, one per particle pair
/// (the closest sphere pair), by a uniform grid of cell size 2 r_max (1 + tolerance).
std::vector<BondCandidate> findTouchingPairs(const WorldState& s) {
  const WorldDef& def = s.def;
  const int sphereCount = static_cast<int>(s.spherePos.size());
  std::vector<BondCandidate> out;
  if (sphereCount == 0) return out;
  const double cell = std::max(2.0 * s.maxRadius * (1.0 + def.bondGapTolerance), 1e-12);
  Vec3 lo = Vec3::Constant(1e300);
  for (const Vec3& p : s.spherePos) lo = lo.cwiseMin(p);
  auto coord = [&](const Vec3& p, int a) { return static_cast<int64_t>(std::floor((p[a] - lo[a]) / cell)); };
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return static_cast<int64_t>((static_cast<uint64_t>(x + 1) << 42) ^ (static_cast<uint64_t>(y + 1) << 21) ^
                                static_cast<uint64_t>(z + 1));
  };
  std::vector<std::pair<int64_t, int>> cells(sphereCount);
  for (int i = 0; i < sphereCount; ++i)
    cells[i] = {key(coord(s.spherePos[i], 0), coord(s.spherePos[i], 1), coord(s.spherePos[i], 2)), i};
  std::sort(cells.begin(), cells.end());
  std::map<uint64_t, std::pair<double, std::pair<int, int>>> best;  // particle pair -> (gap, spheres)
  for (int i = 0; i < sphereCount; ++i) {
    const int64_t cx = coord(s.spherePos[i], 0), cy = coord(s.spherePos[i], 1), cz = coord(s.spherePos[i], 2);
    for (int64_t dz = -1; dz <= 1; ++dz)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dx = -1; dx <= 1; ++dx) {
          const int64_t k = key(cx + dx, cy + dy, cz + dz);
          auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(k, -1));
          for (; it != cells.end() && it->first == k; ++it) {
            const int j = it->second;
            if (j <= i || s.owner[j] == s.owner[i]) continue;
            const double gap = (s.spherePos[j] - s.spherePos[i]).norm() - s.radius[i] - s.radius[j];
            if (std::abs(gap) > def.bondGapTolerance * std::min(s.radius[i], s.radius[j])) continue;
            const uint64_t pk = pairKey(s.owner[i], s.owner[j]);
            auto found = best.find(pk);
            if (found == best.end() || gap < found->second.first) best[pk] = {gap, {i, j}};
          }
        }
  }
  for (const auto& [pk, value] : best) {
    const int a = static_cast<int>(pk >> 32), b = static_cast<int>(pk & 0xffffffffu);
    int sa = value.second.first, sb = value.second.second;
    if (s.owner[sa] != a) std::swap(sa, sb);
    const int type = ruleBondType(def, s.templateIndex[a], s.templateIndex[b]);
    if (type < 0) continue;
    out.push_back(BondCandidate{a, b, sa, sb, type});
  }
  return out;
}

/// Lays out the blocks of the step (BondTable::blocks) from the filled bond table: the lane
/// kind of every bond, its constants, the parallel bond's history at rest, zero loads.
void fillBondBlocks(WorldState& s) {
  BondTable& bt = s.bonds;
  const int n = static_cast<int>(bt.particleA.size());
  bt.blocks.assign((n + kBondBlockSize - 1) / kBondBlockSize, BondBlock{});
  bt.historyOffset = 0;
  for (int k = 0; k < n; ++k) {
    BondBlock& blk = bt.blocks[k / kBondBlockSize];
    const int c = k % kBondBlockSize;
    const BondTypeDef& t = s.def.bondTypes[bt.type[k]];
    const bool parallel = t.law == BondLaw::ParallelBond;
    // The centred kernels take both attachment points at the centres of mass (every bond of
    // single-sphere particles) and the FractionOfCritical dashpots; the rest the general one.
    const bool centred = bt.localAttachA[k] == Vec3::Zero() && bt.localAttachB[k] == Vec3::Zero() &&
                         !(t.dampingCoefficient > 0.0 && t.dampingConvention == BondDampingConvention::LocalForceFraction);
    blk.laneCount = c + 1;
    blk.lane[c] = parallel ? (centred ? BondLane::ParallelCentred : BondLane::ParallelGeneral)
                           : (centred ? BondLane::TimoshenkoCentred : BondLane::TimoshenkoGeneral);
    if (blk.lane[c] == BondLane::ParallelCentred) ++blk.parallelCentredCount;
    if (blk.lane[c] == BondLane::TimoshenkoCentred) ++blk.timoshenkoCentredCount;
    if (!centred) ++blk.generalCount;
    blk.particleA[c] = bt.particleA[k];
    blk.particleB[c] = bt.particleB[k];
    blk.maxParticle = std::max({blk.maxParticle, bt.particleA[k], bt.particleB[k]});
    auto& f = blk.field;
    const std::array<double, 6>& kk = bt.stiffness[k];
    f[kAxialStiffness][c] = kk[0];
    f[kTwistStiffness][c] = kk[3];
    f[kBendStiffness][c] = kk[4];
    f[kBendCoupling][c] = kk[5];
    f[kShearCompliance][c] = 1.0 / kk[1];
    f[kShearStepStiffness][c] = kk[1] * s.dt;
    f[kTwistStepStiffness][c] = kk[3] * s.dt;
    f[kBendStepStiffness][c] = kk[4] * s.dt;
    f[kTwistCompliance][c] = 1.0 / kk[3];
    f[kBendCompliance][c] = 1.0 / kk[4];
    f[kRestLength][c] = bt.restLength[k];
    f[kContactFraction][c] = bt.contactFraction[k];
    for (int i = 0; i < 6; ++i) f[kBreakScale0 + i][c] = bt.breakScale[k][i];
    for (int i = 0; i < 4; ++i) f[kDashpotAxial + i][c] = bt.dashpot[k][i];
    const Quat& qa = bt.localFrameA[k];
    const Quat& qb = bt.localFrameB[k];
    const double frames[8] = {qa.w(), qa.x(), qa.y(), qa.z(), qb.w(), qb.x(), qb.y(), qb.z()};
    for (int i = 0; i < 8; ++i) f[kFrameAW + i][c] = frames[i];
    // The parallel bond starts unloaded, its normal the chord at creation (history copy 0).
    const Vec3 normal = (s.spherePos[bt.sphereB[k]] - s.spherePos[bt.sphereA[k]]) / bt.restLength[k];
    for (int i = 0; i < 3; ++i) f[kNormalX + i][c] = normal[i];
  }
}

}  // namespace

Vec3 rotationVectorFromQuat(const Quat& qIn) {
  Quat q = qIn;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double sinHalf2 = v.squaredNorm();
  if (sinHalf2 < 1e-6 * q.w() * q.w()) {
    // angle / sin(angle/2) = (2/w) atan(t)/t with t = |v|/w < 1e-3: the series to t^4 is
    // exact to round-off (next term t^6/7 < 2e-19), without atan2 and sqrt in the loop.
    const double t2 = sinHalf2 / (q.w() * q.w());
    return (2.0 / q.w()) * (1.0 - t2 * (1.0 / 3.0) + t2 * t2 * 0.2) * v;
  }
  const double sinHalf = std::sqrt(sinHalf2);
  const double angle = 2.0 * std::atan2(sinHalf, q.w());
  return (angle / sinHalf) * v;
}

std::array<double, 6> bondStiffness(const BondTypeDef& t, double L, double rb) {
  const double area = M_PI * rb * rb, inertia = 0.25 * M_PI * rb * rb * rb * rb, polar = 2.0 * inertia;
  const double E = t.youngsModulus, G = E / (2.0 * (1.0 + t.poissonRatio));
  if (t.law == BondLaw::ParallelBond) {
    const double kn = t.normalStiffnessPerArea > 0.0 ? t.normalStiffnessPerArea : E / L;
    const double ks = t.shearStiffnessPerArea > 0.0 ? t.shearStiffnessPerArea : G / L;
    return {kn * area, ks * area, 0.0, ks * polar, kn * inertia, 0.0};
  }
  // Timoshenko element (model.md §5): phi = 12 E I / (kappa G A L^2), Cowper's kappa.
  const double kappa = cowperShearCoefficient(t.poissonRatio);
  const double phi = 12.0 * E * inertia / (kappa * G * area * L * L);
  const double EI = E * inertia;
  return {E * area / L,
          12.0 * EI / (L * L * L * (1.0 + phi)),
          6.0 * EI / (L * L * (1.0 + phi)),
          G * polar / L,
          (4.0 + phi) * EI / (L * (1.0 + phi)),
          (2.0 - phi) * EI / (L * (1.0 + phi))};
}

Eigen::Matrix<double, 12, 12> bondLocalStiffness(BondLaw law, const std::array<double, 6>& k,
                                                 double L, double contactFraction) {
  using Mat12 = Eigen::Matrix<double, 12, 12>;
  using Vec12 = Eigen::Matrix<double, 12, 1>;
  Mat12 K = Mat12::Zero();
  auto addSpring = [&K](const Vec12& g, double stiffness) { K += stiffness * g * g.transpose(); };
  Vec12 g;
  // Axial and torsion are the same in both laws: springs on u_B - u_A and theta_xB - theta_xA.
  g.setZero(); g(6) = 1.0; g(0) = -1.0; addSpring(g, k[0]);
  g.setZero(); g(9) = 1.0; g(3) = -1.0; addSpring(g, k[3]);
  if (law == BondLaw::ParallelBond) {
    // Shear spring at the contact point c = A + f L x: relative displacement of the two
    // material points there, delta_y = v_B - v_A - f L theta_zA - (1-f) L theta_zB and
    // delta_z = w_B - w_A + f L theta_yA + (1-f) L theta_yB; bending springs on theta_B - theta_A.
    const double f = contactFraction;
    g.setZero(); g(7) = 1.0; g(1) = -1.0; g(5) = -f * L; g(11) = -(1.0 - f) * L; addSpring(g, k[1]);
    g.setZero(); g(8) = 1.0; g(2) = -1.0; g(4) = f * L; g(10) = (1.0 - f) * L; addSpring(g, k[1]);
    g.setZero(); g(10) = 1.0; g(4) = -1.0; addSpring(g, k[4]);
    g.setZero(); g(11) = 1.0; g(5) = -1.0; addSpring(g, k[4]);
    return K;
  }
  // Timoshenko beam element (Przemieniecki 1968; Brown et al. 2014), with the corrected sign
  // of K[7,5] (Chen et al. 2022): the rows of each transverse force sum to zero.
  const double k2 = k[1], k3 = k[2], k5 = k[4], k6 = k[5];
  Mat12 U = Mat12::Zero();  // upper triangle of the bending blocks
  // x-y plane: v (1, 7) and theta_z (5, 11).
  U(1, 1) = k2;  U(1, 5) = k3;  U(1, 7) = -k2; U(1, 11) = k3;
  U(5, 5) = k5;  U(5, 7) = -k3; U(5, 11) = k6;
  U(7, 7) = k2;  U(7, 11) = -k3;
  U(11, 11) = k5;
  // x-z plane: w (2, 8) and theta_y (4, 10); a positive theta_y turns x towards -z.
  U(2, 2) = k2;  U(2, 4) = -k3; U(2, 8) = -k2; U(2, 10) = -k3;
  U(4, 4) = k5;  U(4, 8) = k3;  U(4, 10) = k6;
  U(8, 8) = k2;  U(8, 10) = k3;
  U(10, 10) = k5;
  Mat12 diagonal = Mat12::Zero();
  diagonal.diagonal() = U.diagonal();
  K += U + U.transpose() - diagonal;
  return K;
}

std::vector<std::string> checkBondDefs(const WorldDef& def) {
  std::vector<std::string> lines;
  const int typeCount = static_cast<int>(def.bondTypes.size());
  const int templateCount = static_cast<int>(def.templates.size());
  const int particleCount = static_cast<int>(def.particles.size());
  auto positive = [&](const std::string& item, const char* field, double v, const char* unit) {
    if (!(v > 0.0) || !std::isfinite(v)) lines.push_back(problem(item, field, v, std::string("must be finite and > 0 ") + unit));
  };
  for (size_t t = 0; t < def.bondTypes.size(); ++t) {
    const BondTypeDef& b = def.bondTypes[t];
    const std::string item = itemName("bondTypes", t, b.name);
    positive(item, "youngsModulus", b.youngsModulus, "Pa");
    if (!(b.poissonRatio > -1.0 && b.poissonRatio < 0.5))
      lines.push_back(problem(item, "poissonRatio", b.poissonRatio, "must be in (-1, 0.5)"));
    positive(item, "maxCompressiveStress", b.maxCompressiveStress, "Pa");
    positive(item, "maxTensileStress", b.maxTensileStress, "Pa");
    positive(item, "maxShearStress", b.maxShearStress, "Pa");
    positive(item, "radiusMultiplier", b.radiusMultiplier, "(bond radius / smaller sphere radius)");
    if (!(b.dampingCoefficient >= 0.0) || !std::isfinite(b.dampingCoefficient))
      lines.push_back(problem(item, "dampingCoefficient", b.dampingCoefficient, "must be finite and >= 0"));
    if (b.dampingConvention == BondDampingConvention::LocalForceFraction && b.dampingCoefficient >= 1.0)
      lines.push_back(problem(item, "dampingCoefficient", b.dampingCoefficient,
                              "must be < 1 for LocalForceFraction (a fraction of the elastic force)"));
    if (!(b.strengthCoV >= 0.0) || !std::isfinite(b.strengthCoV))
      lines.push_back(problem(item, "strengthCoV", b.strengthCoV, "must be finite and >= 0"));
    if (!(b.normalStiffnessPerArea >= 0.0) || !std::isfinite(b.normalStiffnessPerArea))
      lines.push_back(problem(item, "normalStiffnessPerArea", b.normalStiffnessPerArea, "must be finite and >= 0 Pa/m (0: E/L)"));
    if (!(b.shearStiffnessPerArea >= 0.0) || !std::isfinite(b.shearStiffnessPerArea))
      lines.push_back(problem(item, "shearStiffnessPerArea", b.shearStiffnessPerArea, "must be finite and >= 0 Pa/m (0: G/L)"));
  }
  for (size_t r = 0; r < def.bondTypeRules.size(); ++r) {
    const BondTypeRuleDef& rule = def.bondTypeRules[r];
    const std::string item = itemName("bondTypeRules", r);
    if (rule.templateA < 0 || rule.templateA >= templateCount)
      lines.push_back(problem(item, "templateA", rule.templateA, "must name one of the templates"));
    if (rule.templateB < 0 || rule.templateB >= templateCount)
      lines.push_back(problem(item, "templateB", rule.templateB, "must name one of the templates"));
    if (rule.bondType < 0 || rule.bondType >= typeCount)
      lines.push_back(problem(item, "bondType", rule.bondType, "must name one of the bond types"));
  }
  for (size_t k = 0; k < def.bonds.size(); ++k) {
    const BondDef& b = def.bonds[k];
    const std::string item = itemName("bonds", k);
    bool particlesOk = true;
    if (b.particleA < 0 || b.particleA >= particleCount) {
      lines.push_back(problem(item, "particleA", b.particleA, "must name one of the particles"));
      particlesOk = false;
    }
    if (b.particleB < 0 || b.particleB >= particleCount) {
      lines.push_back(problem(item, "particleB", b.particleB, "must name one of the particles"));
      particlesOk = false;
    }
    if (particlesOk && b.particleA == b.particleB)
      lines.push_back(problem(item, "particleB", b.particleB, "must differ from particleA (a bond joins two particles)"));
    if (b.bondType < -1 || b.bondType >= typeCount)
      lines.push_back(problem(item, "bondType", b.bondType, "must name one of the bond types, or be -1 (from bondTypeRules)"));
    if (!particlesOk) continue;
    auto sphereOk = [&](int particle, int sphere, const char* field) {
      const int t = def.particles[particle].templateIndex;
      if (t < 0 || t >= templateCount) return;
      const int n = static_cast<int>(def.templates[t].spheres.size());
      if (sphere < -1 || sphere >= n)
        lines.push_back(problem(item, field, sphere, "must index a sphere of the particle's template, or be -1 (closest)"));
    };
    sphereOk(b.particleA, b.sphereA, "sphereA");
    sphereOk(b.particleB, b.sphereB, "sphereB");
  }
  if (!(def.bondGapTolerance >= 0.0) || !std::isfinite(def.bondGapTolerance))
    lines.push_back(problem("world", "bondGapTolerance", def.bondGapTolerance, "must be finite and >= 0"));
  if (!(def.maxStepFractionOfBondCriticalStep > 0.0) || !std::isfinite(def.maxStepFractionOfBondCriticalStep))
    lines.push_back(problem("world", "maxStepFractionOfBondCriticalStep", def.maxStepFractionOfBondCriticalStep,
                            "must be finite and > 0"));
  return lines;
}

void createBonds(WorldState& s) {
  const WorldDef& def = s.def;
  BondTable& bt = s.bonds;
  std::vector<std::string> problems;
  std::vector<BondCandidate> candidates;
  std::map<uint64_t, size_t> bonded;  // particle pair -> explicit bond index

  // Explicit bonds: resolve spheres and types.
  for (size_t k = 0; k < def.bonds.size(); ++k) {
    const BondDef& b = def.bonds[k];
    BondCandidate c{b.particleA, b.particleB, -1, -1, b.bondType};
    int closestA = -1, closestB = -1;
    closestSpheres(s, b.particleA, b.particleB, &closestA, &closestB);
    c.sphereA = b.sphereA >= 0 ? s.firstSphere[b.particleA] + b.sphereA : closestA;
    c.sphereB = b.sphereB >= 0 ? s.firstSphere[b.particleB] + b.sphereB : closestB;
    if (c.type < 0) c.type = ruleBondType(def, s.templateIndex[b.particleA], s.templateIndex[b.particleB]);
    const std::string item = itemName("bonds", k);
    if (c.type < 0) {
      std::ostringstream v;
      v << "-1 (templates " << s.templateIndex[b.particleA] << " and " << s.templateIndex[b.particleB] << ")";
      problems.push_back(problem(item, "bondType", v.str(), "no bondTypeRules entry for this template pair: give the type"));
      continue;
    }
    const uint64_t pk = pairKey(b.particleA, b.particleB);
    if (auto it = bonded.find(pk); it != bonded.end()) {
      std::ostringstream rule;
      rule << "the particles are already bonded by bonds[" << it->second << "] (one bond per particle pair)";
      problems.push_back(problem(item, "particleB", b.particleB, rule.str()));
      continue;
    }
    if ((s.spherePos[c.sphereB] - s.spherePos[c.sphereA]).norm() <= 0.0) {
      problems.push_back(problem(item, "sphereB", b.sphereB, "the two attachment spheres coincide (bond length 0)"));
      continue;
    }
    bonded[pk] = k;
    candidates.push_back(c);
  }
  if (!problems.empty()) {
    std::ostringstream all;
    all << "invalid DEM definition (" << problems.size() << (problems.size() == 1 ? " problem" : " problems") << "):";
    for (const std::string& l : problems) all << "\n  " << l;
    throw DefinitionError(all.str());
  }
  // Touching pairs found at creation (not already bonded explicitly).
  if (def.bondTouchingSpheres) {
    for (const BondCandidate& c : findTouchingPairs(s)) {
      if (bonded.count(pairKey(c.particleA, c.particleB))) continue;
      candidates.push_back(c);
    }
  }

  // Fill the table: geometry at creation, frames, stiffness, strengths.
  std::mt19937_64 rng(def.bondSeed);
  const size_t n = candidates.size();
  for (const BondCandidate& c : candidates) {
    const int a = c.particleA, b = c.particleB;
    const BondTypeDef& t = def.bondTypes[c.type];
    const Vec3 d = s.spherePos[c.sphereB] - s.spherePos[c.sphereA];
    const double L = d.norm();
    const double rb = t.radiusMultiplier * std::min(s.radius[c.sphereA], s.radius[c.sphereB]);
    const Quat frame = Quat::FromTwoVectors(Vec3::UnitX(), d / L);
    bt.particleA.push_back(a);
    bt.particleB.push_back(b);
    bt.sphereA.push_back(c.sphereA);
    bt.sphereB.push_back(c.sphereB);
    bt.type.push_back(c.type);
    bt.state.push_back(BondState::Intact);
    bt.localAttachA.push_back(s.sphereLocal[c.sphereA]);
    bt.localAttachB.push_back(s.sphereLocal[c.sphereB]);
    bt.localFrameA.push_back((s.orientation[a].conjugate() * frame).normalized());
    bt.localFrameB.push_back((s.orientation[b].conjugate() * frame).normalized());
    bt.restLength.push_back(L);
    bt.radius.push_back(rb);
    bt.contactFraction.push_back(s.radius[c.sphereA] / (s.radius[c.sphereA] + s.radius[c.sphereB]));
    bt.stiffness.push_back(bondStiffness(t, L, rb));
    // Strengths: independent truncated-normal factors for tension, compression and shear.
    bt.tensileStrength.push_back(t.maxTensileStress * drawStrengthFactor(rng, t.strengthCoV));
    bt.compressiveStrength.push_back(t.maxCompressiveStress * drawStrengthFactor(rng, t.strengthCoV));
    bt.shearStrength.push_back(t.maxShearStress * drawStrengthFactor(rng, t.strengthCoV));
    bt.loads.push_back(BondLoads{});
  }
  bt.intactCount = static_cast<int>(n);
  bt.clumpInverseInertia.assign(s.position.size(), 0.0);
  bt.endLoadSums.assign(s.position.size(), EndLoadSum{});
  for (size_t i = 0; i < s.position.size(); ++i) {
    if (s.isotropic[i]) continue;
    Eigen::SelfAdjointEigenSolver<Mat3> eig(s.invInertiaBody[i], Eigen::EigenvaluesOnly);
    bt.clumpInverseInertia[i] = eig.eigenvalues().maxCoeff();
  }
  // A bond turns with its ends: every particle's orientation is needed, spheres included.
  if (n > 0) s.def.trackSphereOrientation = true;

  // Bonded particles meet through the bond only: exclude all their sphere pairs from contact.
  for (size_t k = 0; k < n; ++k) {
    const int a = bt.particleA[k], b = bt.particleB[k];
    for (int i = s.firstSphere[a]; i < s.firstSphere[a + 1]; ++i)
      for (int j = s.firstSphere[b]; j < s.firstSphere[b + 1]; ++j) s.excludedPairs.push_back(pairKey(i, j));
  }
  std::sort(s.excludedPairs.begin(), s.excludedPairs.end());
  s.excludedPairs.erase(std::unique(s.excludedPairs.begin(), s.excludedPairs.end()), s.excludedPairs.end());
  s.needRebuild = true;

  // Per-bond constants of the step: break-test scales and dashpot coefficients (end masses and
  // inertias do not change).
  bt.breakScale.resize(n);
  bt.dashpot.resize(n);
  for (size_t k = 0; k < n; ++k) {
    const BondTypeDef& t = def.bondTypes[bt.type[k]];
    const double rb = bt.radius[k];
    const double area = M_PI * rb * rb, inertia = 0.25 * M_PI * rb * rb * rb * rb, polar = 2.0 * inertia;
    bt.breakScale[k] = {1.0 / (area * bt.tensileStrength[k]), rb / (inertia * bt.tensileStrength[k]),
                        1.0 / (area * bt.compressiveStrength[k]), rb / (inertia * bt.compressiveStrength[k]),
                        1.0 / (area * bt.shearStrength[k]), rb / (polar * bt.shearStrength[k])};
    bt.dashpot[k] = {0.0, 0.0, 0.0, 0.0};
    if (t.dampingCoefficient > 0.0 && t.dampingConvention == BondDampingConvention::FractionOfCritical) {
      const int a = bt.particleA[k], b = bt.particleB[k];
      const std::array<double, 6>& kk = bt.stiffness[k];
      const double bendStiffness = t.law == BondLaw::ParallelBond ? kk[4] : 0.5 * (kk[4] - kk[5]);  // EI/L
      const double invM = s.invMass[a] + s.invMass[b];
      const double invI = scalarInverseInertia(s, a) + scalarInverseInertia(s, b);
      const double zeta2 = 2.0 * t.dampingCoefficient;
      bt.dashpot[k] = {invM > 0.0 ? zeta2 * std::sqrt(kk[0] / invM) : 0.0, invM > 0.0 ? zeta2 * std::sqrt(kk[1] / invM) : 0.0,
                       invI > 0.0 ? zeta2 * std::sqrt(kk[3] / invI) : 0.0,
                       invI > 0.0 ? zeta2 * std::sqrt(bendStiffness / invI) : 0.0};
    }
  }

  fillBondBlocks(s);

  // Time step against the bonds' critical step.
  if (n > 0) {
    bt.criticalTimeStep = bondCriticalTimeStep(s, &bt.criticalBond);
    const double limit = def.maxStepFractionOfBondCriticalStep * bt.criticalTimeStep;
    if (def.timeStep > limit) {
      const int k = bt.criticalBond;
      std::ostringstream line;
      line << "invalid DEM definition (1 problem):\n  world: timeStep = " << def.timeStep << " s: must be <= "
           << def.maxStepFractionOfBondCriticalStep << " x the bonds' critical time step " << bt.criticalTimeStep
           << " s, i.e. <= " << limit << " s (set by bond " << k << " of type '" << def.bondTypes[bt.type[k]].name
           << "' between particles " << bt.particleA[k] << " and " << bt.particleB[k] << ")";
      throw DefinitionError(line.str());
    }
  }
}

double bondCriticalTimeStep(const WorldState& s, int* limitingBond) {
  const BondTable& bt = s.bonds;
  const int n = static_cast<int>(bt.particleA.size());
  if (limitingBond) *limitingBond = -1;
  if (n == 0) return 1e300;
  // Bonds per particle, for Irons' split of the lumped masses among the elements.
  std::vector<int> bondsOf(s.position.size(), 0);
  for (int k = 0; k < n; ++k) {
    if (bt.state[k] != BondState::Intact) continue;
    ++bondsOf[bt.particleA[k]];
    ++bondsOf[bt.particleB[k]];
  }
  double best = 1e300;
  for (int k = 0; k < n; ++k) {
    if (bt.state[k] != BondState::Intact) continue;
    const BondTypeDef& t = s.def.bondTypes[bt.type[k]];
    const Eigen::Matrix<double, 12, 12> K =
        bondLocalStiffness(t.law, bt.stiffness[k], bt.restLength[k], bt.contactFraction[k]);
    // Lumped end masses. An attachment point off the centre of mass (clump) sees the
    // smaller mass 1/(1/m + a^2/I_min) for a force across its arm: the conservative choice.
    Eigen::Matrix<double, 12, 1> invSqrtMass;
    const int ends[2] = {bt.particleA[k], bt.particleB[k]};
    const Vec3 arms[2] = {bt.localAttachA[k], bt.localAttachB[k]};
    for (int e = 0; e < 2; ++e) {
      const int p = ends[e];
      const double invI = scalarInverseInertia(s, p);
      const double share = static_cast<double>(std::max(bondsOf[p], 1));
      const double invM = (1.0 / s.mass[p] + arms[e].squaredNorm() * invI) * share;
      const double invRot = invI * share;
      for (int i = 0; i < 3; ++i) {
        invSqrtMass(6 * e + i) = std::sqrt(invM);
        invSqrtMass(6 * e + 3 + i) = std::sqrt(invRot);
      }
    }
    const Eigen::Matrix<double, 12, 12> A = invSqrtMass.asDiagonal() * K * invSqrtMass.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>> eig(A, Eigen::EigenvaluesOnly);
    const double omegaMax = std::sqrt(std::max(eig.eigenvalues().maxCoeff(), 0.0));
    if (!(omegaMax > 0.0)) continue;
    double dtCrit = 2.0 / omegaMax;
    if (t.dampingConvention == BondDampingConvention::FractionOfCritical && t.dampingCoefficient > 0.0) {
      const double z = t.dampingCoefficient;
      dtCrit *= std::sqrt(1.0 + z * z) - z;  // central difference with viscous damping
    }
    if (dtCrit < best) {
      best = dtCrit;
      if (limitingBond) *limitingBond = k;
    }
  }
  return best;
}

namespace {

/// Elastic loads of one bond in world frame: forces on the two ends, applied at pointA and
/// pointB (world), and moments (couples) on the two ends. Plus the stress measures.
struct BondKernelOut {
  Vec3 forceOnB = Vec3::Zero();
  Vec3 pointA = Vec3::Zero(), pointB = Vec3::Zero();  ///< where forceOnA = -forceOnB, forceOnB act
  Vec3 momentOnA = Vec3::Zero(), momentOnB = Vec3::Zero();
  double axial = 0.0, shear = 0.0, torsion = 0.0, bending = 0.0, energy = 0.0;
  // damping inputs
  Vec3 axis = Vec3::UnitX();   ///< unit, A -> B
  Vec3 dampingPoint = Vec3::Zero();
  Vec3 shearRate = Vec3::Zero();  ///< objective transverse rate at dampingPoint (unit: m/s)
  double axialRate = 0.0;         ///< (unit: m/s)
};

/// Timoshenko beam, total co-rotated formulation (header of dem/bonds.h).
void timoshenkoKernel(const WorldState& s, int k, const Vec3& pA, const Vec3& pB, BondKernelOut& out) {
  const BondTable& bt = s.bonds;
  const int a = bt.particleA[k], b = bt.particleB[k];
  const std::array<double, 6>& kk = bt.stiffness[k];
  const Vec3 d = pB - pA;
  const double l = d.norm();
  const Vec3 e1 = d / l;
  // End frames, their mean, and the element frame whose x axis is the chord.
  const Quat frameA = s.orientation[a] * bt.localFrameA[k];
  const Quat frameB = s.orientation[b] * bt.localFrameB[k];
  const Vec3 relative = rotationVectorFromQuat(frameA.conjugate() * frameB);
  const Quat mean = frameA * quatFromRotationVector(0.5 * relative);
  const Quat element = Quat::FromTwoVectors(mean * Vec3::UnitX(), e1) * mean;
  const Quat elementInv = element.conjugate();
  const Vec3 thA = rotationVectorFromQuat(elementInv * frameA);
  const Vec3 thB = rotationVectorFromQuat(elementInv * frameB);
  // Local loads: stretch, torsion, bending in the two planes (moments the bond exerts).
  const double u = l - bt.restLength[k];
  const double N = kk[0] * u;
  const double T = kk[3] * (thB.x() - thA.x());
  const double mAz = kk[4] * thA.z() + kk[5] * thB.z(), mBz = kk[5] * thA.z() + kk[4] * thB.z();
  const double mAy = kk[4] * thA.y() + kk[5] * thB.y(), mBy = kk[5] * thA.y() + kk[4] * thB.y();
  // Transverse end forces from moment equilibrium about the current chord (= the 12x12
  // values k3 (theta_A + theta_B) at l = L; exact sum F = 0 and sum M = 0 at any l).
  const double vyB = (mAz + mBz) / l, vzB = -(mAy + mBy) / l;
  const Mat3 R = element.toRotationMatrix();
  out.forceOnB = R * Vec3(-N, vyB, vzB);
  out.momentOnA = R * Vec3(T, -mAy, -mAz);
  out.momentOnB = R * Vec3(-T, -mBy, -mBz);
  out.pointA = pA;
  out.pointB = pB;
  out.axial = N;
  out.shear = std::sqrt(vyB * vyB + vzB * vzB);
  out.torsion = std::abs(T);
  out.bending = std::sqrt(std::max(mAy * mAy + mAz * mAz, mBy * mBy + mBz * mBz));
  out.energy = 0.5 * kk[0] * u * u + 0.5 * kk[3] * (thB.x() - thA.x()) * (thB.x() - thA.x()) +
               0.5 * (kk[4] * (thA.z() * thA.z() + thB.z() * thB.z()) + 2.0 * kk[5] * thA.z() * thB.z()) +
               0.5 * (kk[4] * (thA.y() * thA.y() + thB.y() * thB.y()) + 2.0 * kk[5] * thA.y() * thB.y());
  // Damping inputs at the chord mid-point: rates that vanish under rigid motion.
  out.axis = e1;
  out.dampingPoint = 0.5 * (pA + pB);
  const Vec3 vA = s.velocity[a] + s.angularVelocity[a].cross(pA - s.position[a]);
  const Vec3 vB = s.velocity[b] + s.angularVelocity[b].cross(pB - s.position[b]);
  const Vec3 meanSpin = 0.5 * (s.angularVelocity[a] + s.angularVelocity[b]);
  const Vec3 rate = (vB - vA) - meanSpin.cross(d);
  out.axialRate = (vB - vA).dot(e1);
  out.shearRate = rate - rate.dot(e1) * e1;
}

/// Parallel bond, incremental (Potyondy & Cundall 2004), history re-projected each step. The
/// history lives in the bond's lane of its block.
void parallelBondKernel(WorldState& s, int k, BondBlock& blk, int lane, const Vec3& pA, const Vec3& pB,
                        BondKernelOut& out) {
  const BondTable& bt = s.bonds;
  const int a = bt.particleA[k], b = bt.particleB[k];
  const std::array<double, 6>& kk = bt.stiffness[k];
  // History: read from the current copy, written to the other.
  auto& f = blk.field;
  const int current = bt.historyOffset, next = kHistoryRows - bt.historyOffset;
  auto loadVec = [&](int row) { return Vec3(f[row + current][lane], f[row + current + 1][lane], f[row + current + 2][lane]); };
  auto storeVec = [&](int row, const Vec3& v) {
    for (int i = 0; i < 3; ++i) f[row + next + i][lane] = v[i];
  };
  const double dt = s.dt;
  const Vec3 d = pB - pA;
  const double l = d.norm();
  const Vec3 n = d / l;
  const Vec3 c = pA + bt.contactFraction[k] * d;
  const Vec3 meanSpin = 0.5 * (s.angularVelocity[a] + s.angularVelocity[b]);
  // Re-project the stored shear force and bending moment onto the current bond plane: turn
  // them with the normal (the smallest rotation from the last normal to this one) and about
  // the normal by the mean spin, then drop any normal part left by round-off.
  const Quat turn = quatFromRotationVector(meanSpin.dot(n) * dt * n) * shortestArc(loadVec(kNormalX), n);
  Vec3 fs = turn * loadVec(kShearForceX);
  Vec3 mb = turn * loadVec(kBendingMomentX);
  fs -= fs.dot(n) * n;
  mb -= mb.dot(n) * n;
  storeVec(kNormalX, n);
  // Increments from the relative motion of the two material points at the contact point.
  const Vec3 vA = s.velocity[a] + s.angularVelocity[a].cross(c - s.position[a]);
  const Vec3 vB = s.velocity[b] + s.angularVelocity[b].cross(c - s.position[b]);
  const Vec3 vRel = vB - vA;
  const Vec3 vShear = vRel - vRel.dot(n) * n;
  const Vec3 wRel = s.angularVelocity[b] - s.angularVelocity[a];
  const double wTwist = wRel.dot(n);
  const Vec3 wBend = wRel - wTwist * n;
  fs -= (kk[1] * dt) * vShear;
  mb -= (kk[4] * dt) * wBend;
  double mt = f[kTwistMoment + current][lane] - kk[3] * dt * wTwist;
  storeVec(kShearForceX, fs);
  storeVec(kBendingMomentX, mb);
  f[kTwistMoment + next][lane] = mt;
  // Normal force from the total stretch (the incremental sum of PFC, without its drift).
  const double N = kk[0] * (l - bt.restLength[k]);
  out.forceOnB = -N * n + fs;
  out.pointA = c;
  out.pointB = c;
  out.momentOnB = mb + mt * n;
  out.momentOnA = -out.momentOnB;
  out.axial = N;
  out.shear = fs.norm();
  out.torsion = std::abs(mt);
  out.bending = mb.norm();
  out.energy = 0.5 * (N * N / kk[0] + fs.squaredNorm() / kk[1] + mb.squaredNorm() / kk[4] + mt * mt / kk[3]);
  out.axis = n;
  out.dampingPoint = c;
  out.axialRate = vRel.dot(n);
  out.shearRate = vShear;
}

/// Sums of the stage over the bonds.
struct BondTotals {
  double elastic = 0.0, damping = 0.0, breakage = 0.0;
};

/// Breaks bond k (lane `lane` of `blk`) with its loads `out`: event, state, lane, the contact
/// exclusions of its two particles.
void breakBond(WorldState& s, int k, BondBlock& blk, int lane, const BondKernelOut& out, double worst, double ratioT,
               double ratioC, const Vec3& pA, const Vec3& pB, BondTotals& totals) {
  BondTable& bt = s.bonds;
  const int a = bt.particleA[k], b = bt.particleB[k];
  BondBrokenEvent e;
  e.bondIndex = k;
  e.particleA = a;
  e.particleB = b;
  e.mode = worst == ratioT ? BondBreakMode::Tension : (worst == ratioC ? BondBreakMode::Compression : BondBreakMode::Shear);
  e.time = s.time + s.dt;
  e.position = 0.5 * (pA + pB);
  e.strainEnergy = out.energy;
  e.stressRatio = worst;
  bt.events.push_back(e);
  bt.history.push_back(e);
  bt.state[k] = BondState::Broken;
  if (blk.lane[lane] == BondLane::ParallelCentred) --blk.parallelCentredCount;
  if (blk.lane[lane] == BondLane::TimoshenkoCentred) --blk.timoshenkoCentredCount;
  if (blk.lane[lane] == BondLane::ParallelGeneral || blk.lane[lane] == BondLane::TimoshenkoGeneral)
    --blk.generalCount;
  blk.lane[lane] = BondLane::Inactive;
  --bt.intactCount;
  totals.breakage += out.energy;
  // From now on the two particles meet through the contact law.
  for (int i = s.firstSphere[a]; i < s.firstSphere[a + 1]; ++i) {
    for (int j = s.firstSphere[b]; j < s.firstSphere[b + 1]; ++j) {
      auto it = std::lower_bound(s.excludedPairs.begin(), s.excludedPairs.end(), pairKey(i, j));
      if (it != s.excludedPairs.end() && *it == pairKey(i, j)) s.excludedPairs.erase(it);
    }
  }
  s.needRebuild = true;
}

/// One bond by the general kernels: attachment points anywhere on the bodies, both damping
/// conventions. Adds its loads to the particles and writes them to its lane, or breaks it.
/// The centred kernels below hand over the bonds they do not cover exactly (see there).
void generalBond(WorldState& s, int k, BondBlock& blk, int lane, BondTotals& totals) {
  BondTable& bt = s.bonds;
  const double dt = s.dt;
  const int a = bt.particleA[k], b = bt.particleB[k];
  const BondTypeDef& t = s.def.bondTypes[bt.type[k]];
  const Vec3 pA = s.position[a] + s.orientation[a] * bt.localAttachA[k];
  const Vec3 pB = s.position[b] + s.orientation[b] * bt.localAttachB[k];
  BondKernelOut out;
  if (t.law == BondLaw::ParallelBond) parallelBondKernel(s, k, blk, lane, pA, pB, out);
  else timoshenkoKernel(s, k, pA, pB, out);

  // Break test on the elastic loads (model.md §5), largest end values:
  // tension N/A + |M_b| r_b/I, compression -N/A + |M_b| r_b/I, shear |V|/A + |T| r_b/J,
  // each over its strength (scales precomputed in breakScale).
  const std::array<double, 6>& sc = bt.breakScale[k];
  const double ratioT = out.axial * sc[0] + out.bending * sc[1];
  const double ratioC = -out.axial * sc[2] + out.bending * sc[3];
  const double ratioS = out.shear * sc[4] + out.torsion * sc[5];
  const double worst = std::max({ratioT, ratioC, ratioS});
  if (worst >= 1.0) {
    breakBond(s, k, blk, lane, out, worst, ratioT, ratioC, pA, pB, totals);
    return;
  }

  // Damping per degree of freedom, on rates that vanish under rigid motion; applied at
  // the damping point (forces) and as couples (moments), so sum F = sum M = 0.
  Vec3 dampForceOnB = Vec3::Zero(), dampMomentOnB = Vec3::Zero();
  if (t.dampingCoefficient > 0.0) {
    const Vec3 wRel = s.angularVelocity[b] - s.angularVelocity[a];
    const double wTwist = wRel.dot(out.axis);
    const Vec3 wBend = wRel - wTwist * out.axis;
    if (t.dampingConvention == BondDampingConvention::FractionOfCritical) {
      const auto [cn, cs, ct, cb] = bt.dashpot[k];
      dampForceOnB = -cn * out.axialRate * out.axis - cs * out.shearRate;
      dampMomentOnB = -ct * wTwist * out.axis - cb * wBend;
      totals.damping += (cn * out.axialRate * out.axialRate + cs * out.shearRate.squaredNorm() +
                         ct * wTwist * wTwist + cb * wBend.squaredNorm()) * dt;
    } else {
      // Local damping: alpha |elastic load| against the rate of each degree of freedom.
      const double alpha = t.dampingCoefficient;
      auto direction = [](const Vec3& v) { const double m = v.norm(); return m > 0.0 ? Vec3(v / m) : Vec3::Zero(); };
      const double sgnAxial = out.axialRate > 0.0 ? 1.0 : (out.axialRate < 0.0 ? -1.0 : 0.0);
      const double sgnTwist = wTwist > 0.0 ? 1.0 : (wTwist < 0.0 ? -1.0 : 0.0);
      dampForceOnB = -alpha * std::abs(out.axial) * sgnAxial * out.axis - alpha * out.shear * direction(out.shearRate);
      dampMomentOnB = -alpha * out.torsion * sgnTwist * out.axis - alpha * out.bending * direction(wBend);
      totals.damping += alpha * (std::abs(out.axial * out.axialRate) + out.shear * out.shearRate.norm() +
                                 out.torsion * std::abs(wTwist) + out.bending * wBend.norm()) * dt;
    }
  }

  // Gather onto the two particles: torques about each centre of mass.
  const Vec3 forceOnB = out.forceOnB + dampForceOnB;
  const Vec3 torqueOnB = (out.pointB - s.position[b]).cross(out.forceOnB) + out.momentOnB +
                         (out.dampingPoint - s.position[b]).cross(dampForceOnB) + dampMomentOnB;
  const Vec3 torqueOnA = (out.pointA - s.position[a]).cross(-out.forceOnB) + out.momentOnA -
                         (out.dampingPoint - s.position[a]).cross(dampForceOnB) - dampMomentOnB;
  auto& f = blk.field;
  for (int i = 0; i < 3; ++i) {
    f[kForceOnBX + i][lane] = forceOnB[i];
    f[kTorqueOnAX + i][lane] = torqueOnA[i];
    f[kTorqueOnBX + i][lane] = torqueOnB[i];
  }
  f[kAxialForce][lane] = out.axial;
  f[kShearMagnitude][lane] = out.shear;
  f[kTorsion][lane] = out.torsion;
  f[kBendingMagnitude][lane] = out.bending;
  f[kStrainEnergy][lane] = out.energy;
  s.force[a] -= forceOnB;
  s.force[b] += forceOnB;
  s.torque[a] += torqueOnA;
  s.torque[b] += torqueOnB;
  totals.elastic += out.energy;
}

// ---- The centred kernels ----
//
// Bonds whose two ends are attached at the centres of mass (all bonds between single-sphere
// particles) with no local damping: the same formulation as the general kernels, with
// p_A = x_A, p_B = x_B, written lane by lane over the SoA rows of a block, so that the compiler
// runs four or eight bonds at once. Per lane they read the end particles' data gathered into a
// BondGather, and write the lane's loads (and history) only where they keep the lane. They hand
// a lane to generalBond (which recomputes it from the unchanged inputs) where their short
// forms of a rotation are not exact to round-off (a turn of more than 0.01 rad in a step, a
// bend of more than 0.1 rad, an end rotated more than 90 degrees from the chord) and where the
// bond breaks, so that every break is booked by one piece of code.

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

AGRIDEM_ALWAYS_INLINE V3 row3(const double (&f)[kBondFieldCount][kBondBlockSize], int row, int c) {
  return {f[row][c], f[row + 1][c], f[row + 2][c]};
}
AGRIDEM_ALWAYS_INLINE void setRow3(double (&f)[kBondFieldCount][kBondBlockSize], int row, int c, const V3& v) {
  f[row][c] = v.x;
  f[row + 1][c] = v.y;
  f[row + 2][c] = v.z;
}

/// Rotation vector of the quaternion q (any positive multiple of a unit one) with q.w > 0 and
/// t^2 = |q.v|^2 / q.w^2 < 1e-2 (an angle below 0.2 rad), given 1/q.w and t^2: angle/sin(angle/2)
/// times the unit v is (2/w) atan(t)/t v, by the series of atan(t)/t to t^16 (the first omitted
/// term, t^18/19, is below 6e-21: exact to round-off), without atan2 and sqrt.
AGRIDEM_ALWAYS_INLINE V3 smallRotationVector(const Q4& q, double invW, double t2) {
  // Estrin's scheme (pairs of terms in t^2, then t^4 and t^8): four dependent multiply-adds
  // instead of Horner's nine, on the kernel's longest dependency chain.
  const double t4 = t2 * t2, t8 = t4 * t4;
  const double p0 = 1.0 - t2 * (1.0 / 3.0), p1 = 1.0 / 5.0 - t2 * (1.0 / 7.0);
  const double p2 = 1.0 / 9.0 - t2 * (1.0 / 11.0), p3 = 1.0 / 13.0 - t2 * (1.0 / 15.0);
  const double series = (p0 + t4 * p1) + t8 * ((p2 + t4 * p3) + t8 * (1.0 / 17.0));
  const double scale = 2.0 * invW * series;
  return {scale * q.x, scale * q.y, scale * q.z};
}

/// The centred kernels run over groups of this many lanes: a loop of fixed length inside the
/// loop over the groups, which GCC vectorises with one base address for all the block's rows
/// (over the lanes as one loop, it kept a pointer per row and spilled them). kBondBlockSize is
/// a multiple of it.
inline constexpr int kLaneGroup = 8;
static_assert(kBondBlockSize % kLaneGroup == 0);

/// The end particles' data of a block's lanes (world frame).
struct BondGather {
  /// Lanes the kernels compute: the block's, rounded up to whole groups; the gather fills the
  /// ones past the last bond with a copy of its data (finite, and dropped).
  int laneCount = 0;
  double dx[kBondBlockSize], dy[kBondBlockSize], dz[kBondBlockSize];     ///< x_B - x_A (unit: m)
  double dvx[kBondBlockSize], dvy[kBondBlockSize], dvz[kBondBlockSize];  ///< v_B - v_A (unit: m/s)
  double wAx[kBondBlockSize], wAy[kBondBlockSize], wAz[kBondBlockSize];  ///< w_A (unit: rad/s)
  double wBx[kBondBlockSize], wBy[kBondBlockSize], wBz[kBondBlockSize];  ///< w_B
  double qA[4][kBondBlockSize], qB[4][kBondBlockSize];                  ///< orientations as w, x, y, z
  double keep[kBondBlockSize];     ///< 1: the lane is of the kernel's kind (in); kept by it (out)
  /// dashpot dissipation of the lane in the step (unit: J); written only where a bond type is damped
  double dampingPower[kBondBlockSize];
};

/// Parallel bond of two centred ends (parallelBondKernel with p = x, c = x_A + f d). The
/// re-projection of the history: the smallest rotation from n0 to n, R v = v + k x v +
/// k x (k x v) / (1 + n0.n) with k = n0 x n, is for a vector v in the old bond plane (v.n0 = 0,
/// as the stored shear force and bending moment are) R v = v - (n.v) (n0 + n) / (1 + n0.n):
/// 7 multiplies instead of 15, and no part along n to drop (a round-off part along n0 is not
/// carried over). Then the turn about n by phi = (w_A + w_B)/2 . n dt: cos(phi) v +
/// sin(phi) n x v, the two from their series to phi^6 (|phi| < 0.01; first omitted terms below
/// 3e-21). The kernel runs on a hot stage: without bond damping (Damped false) the dashpot
/// terms are left out, the increments' stiffnesses are taken times dt from the block, and the
/// torque on B is the sum's complement.
template <int Current, bool Damped>
AGRIDEM_ALWAYS_INLINE void parallelCentredLanes(BondBlock& blk, BondGather& g, double dt) {
  // The history copy read (Current) and written (Next), known at compile time: the vectoriser
  // then sees that the rows written are not the rows read.
  constexpr int Next = kHistoryRows - Current;
  auto& f = blk.field;
  const double halfDt = 0.5 * dt;
  for (int c0 = 0; c0 < g.laneCount; c0 += kLaneGroup)  // groups of lanes (kLaneGroup), one body:
  for (int c = c0; c < c0 + kLaneGroup; ++c) {
    const V3 d{g.dx[c], g.dy[c], g.dz[c]};
    const V3 wA{g.wAx[c], g.wAy[c], g.wAz[c]}, wB{g.wBx[c], g.wBy[c], g.wBz[c]};
    const double l = std::sqrt(dot(d, d));
    const V3 n = (1.0 / l) * d;
    const double fraction = f[kContactFraction][c];
    // Turn with the normal.
    const V3 n0 = row3(f, kNormalX + Current, c);
    const double cosTurn = dot(n0, n);
    const double arcScale = 1.0 / (1.0 + cosTurn);
    const V3 arcAxis = n0 + n;
    const V3 fs0 = row3(f, kShearForceX + Current, c), mb0 = row3(f, kBendingMomentX + Current, c);
    V3 fs = fs0 - (arcScale * dot(n, fs0)) * arcAxis;
    V3 mb = mb0 - (arcScale * dot(n, mb0)) * arcAxis;
    // Turn about the normal.
    const double phi = dot(wA + wB, n) * halfDt, phi2 = phi * phi;
    const double cosPhi = 1.0 - phi2 * (1.0 / 2.0 - phi2 * (1.0 / 24.0 - phi2 * (1.0 / 720.0)));
    const double sinPhi = phi * (1.0 - phi2 * (1.0 / 6.0 - phi2 * (1.0 / 120.0 - phi2 * (1.0 / 5040.0))));
    fs = cosPhi * fs + sinPhi * cross(n, fs);
    mb = cosPhi * mb + sinPhi * cross(n, mb);
    // Increments from the relative motion of the material points at the contact point:
    // v_B + w_B x (c - x_B) - v_A - w_A x (c - x_A), with c - x_A = f d, c - x_B = (f - 1) d,
    // so the spin term is ((f - 1) w_B - f w_A) x d = (f (w_B - w_A) - w_B) x d.
    const V3 wRel = wB - wA;
    const V3 vRel = V3{g.dvx[c], g.dvy[c], g.dvz[c]} + cross(fraction * wRel - wB, d);
    const double axialRate = dot(vRel, n);
    const V3 vShear = vRel - axialRate * n;
    const double wTwist = dot(wRel, n);
    const V3 wBend = wRel - wTwist * n;
    fs = fs - f[kShearStepStiffness][c] * vShear;
    mb = mb - f[kBendStepStiffness][c] * wBend;
    const double mt = f[kTwistMoment + Current][c] - f[kTwistStepStiffness][c] * wTwist;
    const double stretch = l - f[kRestLength][c];
    const double N = f[kAxialStiffness][c] * stretch;
    const V3 force = fs - N * n;
    const V3 moment = mb + mt * n;
    const double shear2 = dot(fs, fs), bending2 = dot(mb, mb);
    // N^2 / k_n = N u, and the compliances for the rest.
    const double energy = 0.5 * (N * stretch + shear2 * f[kShearCompliance][c] + bending2 * f[kBendCompliance][c] +
                                 mt * mt * f[kTwistCompliance][c]);
    const double shear = std::sqrt(shear2), bending = std::sqrt(bending2), torsion = std::abs(mt);
    // Break test (generalBond books the breaks).
    const double ratioT = N * f[kBreakScale0][c] + bending * f[kBreakScale0 + 1][c];
    const double ratioC = -N * f[kBreakScale0 + 2][c] + bending * f[kBreakScale0 + 3][c];
    const double ratioS = shear * f[kBreakScale0 + 4][c] + torsion * f[kBreakScale0 + 5][c];
    const double worst = larger(ratioT, larger(ratioC, ratioS));
    // Torques about the centres: (c - x_B) x F + M and (c - x_A) x (-F) - M.
    V3 totalForce = force, totalMoment = moment;
    double power = 0.0;
    if constexpr (Damped) {
      // Dashpots at the contact point.
      const double cn = f[kDashpotAxial][c], cs = f[kDashpotAxial + 1][c], ct = f[kDashpotAxial + 2][c],
                   cb = f[kDashpotAxial + 3][c];
      totalForce = force - (cn * axialRate) * n - cs * vShear;
      totalMoment = moment - (ct * wTwist) * n - cb * wBend;
      power = (cn * axialRate * axialRate + cs * dot(vShear, vShear) + ct * wTwist * wTwist +
               cb * dot(wBend, wBend)) * dt;
    }
    // Their sum is -d x F (no multiplies for the second).
    const V3 dCrossF = cross(d, totalForce);
    const V3 torqueOnA = -(fraction * dCrossF) - totalMoment;
    const V3 torqueOnB = -dCrossF - torqueOnA;
    // Written in every lane (a conditional store would keep a branch in the loop body, which
    // must stay straight to vectorise): the history into the copy that the step writes, the
    // loads over what a lane of another kind had (generalBond rewrites the lanes dropped). &
    // and not &&, likewise. A lane whose normal turned by 60 degrees or more in the step goes
    // to the general kernel too (1 / (1 + n0.n) would lose digits).
    const bool keep = (g.keep[c] != 0.0) & (worst < 1.0) & (phi2 < 1e-4) & (cosTurn > 0.5);
    setRow3(f, kNormalX + Next, c, n);
    setRow3(f, kShearForceX + Next, c, fs);
    setRow3(f, kBendingMomentX + Next, c, mb);
    f[kTwistMoment + Next][c] = mt;
    setRow3(f, kForceOnBX, c, totalForce);
    setRow3(f, kTorqueOnAX, c, torqueOnA);
    setRow3(f, kTorqueOnBX, c, torqueOnB);
    // Not the magnitudes of the shear force and moments: updateBondLoads takes them from the
    // history (three stores fewer per bond: the bond stage 1.03x, docs/performance.md §6.4).
    f[kAxialForce][c] = N;
    f[kStrainEnergy][c] = energy;
    if constexpr (Damped) g.dampingPower[c] = power;
    g.keep[c] = keep ? 1.0 : 0.0;
  }
}

/// Timoshenko beam of two centred ends (timoshenkoKernel with p = x). With the end frames
/// E_A, E_B, the relative rotation q = E_A^-1 E_B and its half h = sqrt(q) (the mean frame
/// E_m = E_A h), and a the smallest rotation from x to the chord in the mean frame, E_m^-1 e1:
/// the element frame is E = E_m a, and the end rotations are theta_A = log(E^-1 E_A) =
/// log(a^-1 h^-1), theta_B = log(E^-1 E_B) = log(a^-1 h). The same quantities as
/// timoshenkoKernel's, without its atan2, its general two-vector arc, and without normalising
/// h, a and E: each is kept as a multiple of the unit quaternion, which every step below
/// allows (a rotation vector depends on v/w only, a sandwich q v q* is |q|^2 R v), so that the
/// loop has one square root (the length) and three divisions on its dependency chain.
template <bool Damped>
AGRIDEM_ALWAYS_INLINE void timoshenkoCentredLanes(BondBlock& blk, BondGather& g, double dt) {
  auto& f = blk.field;
  for (int c0 = 0; c0 < g.laneCount; c0 += kLaneGroup)  // groups of lanes (kLaneGroup), one body:
  for (int c = c0; c < c0 + kLaneGroup; ++c) {
    const V3 d{g.dx[c], g.dy[c], g.dz[c]};
    const double l = std::sqrt(dot(d, d)), invL = 1.0 / l;  // 1/l: off the chain to the arc
    const V3 e1 = invL * d;
    const Q4 frameA = Q4{g.qA[0][c], g.qA[1][c], g.qA[2][c], g.qA[3][c]} *
                      Q4{f[kFrameAW][c], f[kFrameAW + 1][c], f[kFrameAW + 2][c], f[kFrameAW + 3][c]};
    const Q4 frameB = Q4{g.qB[0][c], g.qB[1][c], g.qB[2][c], g.qB[3][c]} *
                      Q4{f[kFrameBW][c], f[kFrameBW + 1][c], f[kFrameBW + 2][c], f[kFrameBW + 3][c]};
    // Half the relative rotation, of the shorter of q and -q: sqrt(q) = (1 + w, v) / norm.
    Q4 relative = conj(frameA) * frameB;
    const double sign = relative.w < 0.0 ? -1.0 : 1.0;
    const Q4 half{1.0 + sign * relative.w, sign * relative.x, sign * relative.y, sign * relative.z};
    const Q4 mean = frameA * half;  // |mean|^2 = m
    const double m = mean.w * mean.w + mean.x * mean.x + mean.y * mean.y + mean.z * mean.z;
    // The chord in the mean frame times m l: mean* d mean = (w^2 - |v|^2) d + 2 (v.d) v - 2 w v x d
    // (from d, not e1 = d / l: the division stays off the dependency chain).
    const V3 meanV{mean.x, mean.y, mean.z};
    const V3 chord = (mean.w * mean.w - dot(meanV, meanV)) * d + (2.0 * dot(meanV, d)) * meanV -
                     (2.0 * mean.w) * cross(meanV, d);
    // The smallest rotation from x to it: (1 + x.e, x x e) = (1 + e.x, 0, -e.z, e.y) with
    // e = chord / (m l), times m l.
    const Q4 arc{m * l + chord.x, 0.0, -chord.z, chord.y};
    // toA = arc* half* and toB = arc* half share their products (arc.x = 0): with p = arc*,
    // p h = (p_w h_w - p.h, p_w h + h_w p + p x h) and p h* = (p_w h_w + p.h, -p_w h + h_w p - p x h).
    const double pw = arc.w, py = -arc.y, pz = -arc.z;
    const double ww0 = pw * half.w, pDotH = py * half.y + pz * half.z;
    const V3 pwH{pw * half.x, pw * half.y, pw * half.z};
    const V3 hwP{0.0, half.w * py, half.w * pz};
    const V3 pCrossH{py * half.z - pz * half.y, pz * half.x, -py * half.x};
    const Q4 toB{ww0 - pDotH, pwH.x + hwP.x + pCrossH.x, pwH.y + hwP.y + pCrossH.y, pwH.z + hwP.z + pCrossH.z};
    const Q4 toA{ww0 + pDotH, hwP.x - pwH.x - pCrossH.x, hwP.y - pwH.y - pCrossH.y, hwP.z - pwH.z - pCrossH.z};
    const double invWA = 1.0 / toA.w, invWB = 1.0 / toB.w;
    const double tA2 = (toA.x * toA.x + toA.y * toA.y + toA.z * toA.z) * invWA * invWA;
    const double tB2 = (toB.x * toB.x + toB.y * toB.y + toB.z * toB.z) * invWB * invWB;
    const V3 thA = smallRotationVector(toA, invWA, tA2), thB = smallRotationVector(toB, invWB, tB2);
    // Local loads (timoshenkoKernel).
    const double k1 = f[kAxialStiffness][c], k4 = f[kTwistStiffness][c], k5 = f[kBendStiffness][c],
                 k6 = f[kBendCoupling][c];
    const double u = l - f[kRestLength][c];
    const double N = k1 * u;
    const double twist = thB.x - thA.x;
    const double T = k4 * twist;
    const double mAz = k5 * thA.z + k6 * thB.z, mBz = k6 * thA.z + k5 * thB.z;
    const double mAy = k5 * thA.y + k6 * thB.y, mBy = k6 * thA.y + k5 * thB.y;
    const double vyB = (mAz + mBz) * invL, vzB = -(mAy + mBy) * invL;
    // Element frame E = E_m a as a rotation matrix (the sandwich e v e* over |e|^2), and the
    // loads in world. Its x axis is the chord e1 (a turns x onto the chord in the mean frame),
    // so only the y and z columns are formed.
    const Q4 e = mean * arc;
    const double ww = e.w * e.w, xx = e.x * e.x, yy = e.y * e.y, zz = e.z * e.z, xy = e.x * e.y, xz = e.x * e.z,
                 yz = e.y * e.z, wx = e.w * e.x, wy = e.w * e.y, wz = e.w * e.z;
    const double invE2 = 1.0 / (ww + xx + yy + zz), twoInvE2 = 2.0 * invE2;
    const V3 axisY{(xy - wz) * twoInvE2, (ww - xx + yy - zz) * invE2, (yz + wx) * twoInvE2};
    const V3 axisZ{(xz + wy) * twoInvE2, (yz - wx) * twoInvE2, (ww - xx - yy + zz) * invE2};
    const V3 force = -N * e1 + vyB * axisY + vzB * axisZ;
    const V3 momentOnA = T * e1 - mAy * axisY - mAz * axisZ;
    const V3 momentOnB = -T * e1 - mBy * axisY - mBz * axisZ;
    const double shear = std::sqrt(vyB * vyB + vzB * vzB), torsion = std::abs(T);
    const double bending = std::sqrt(larger(mAy * mAy + mAz * mAz, mBy * mBy + mBz * mBz));
    // Half the deformations times the loads (the element's energy, theta . K theta / 2).
    const double energy = 0.5 * (N * u + T * twist + mAy * thA.y + mBy * thB.y + mAz * thA.z + mBz * thB.z);
    const double ratioT = N * f[kBreakScale0][c] + bending * f[kBreakScale0 + 1][c];
    const double ratioC = -N * f[kBreakScale0 + 2][c] + bending * f[kBreakScale0 + 3][c];
    const double ratioS = shear * f[kBreakScale0 + 4][c] + torsion * f[kBreakScale0 + 5][c];
    const double worst = larger(ratioT, larger(ratioC, ratioS));
    V3 totalForce = force, torqueOnA = momentOnA, torqueOnB = momentOnB;
    double power = 0.0;
    if constexpr (Damped) {
      // Dashpots at the chord mid-point on rates that vanish under rigid motion.
      const V3 dv{g.dvx[c], g.dvy[c], g.dvz[c]};
      const V3 wA{g.wAx[c], g.wAy[c], g.wAz[c]}, wB{g.wBx[c], g.wBy[c], g.wBz[c]};
      const V3 rate = dv - cross(0.5 * (wA + wB), d);
      const double axialRate = dot(dv, e1);
      const V3 shearRate = rate - dot(rate, e1) * e1;
      const V3 wRel = wB - wA;
      const double wTwist = dot(wRel, e1);
      const V3 wBend = wRel - wTwist * e1;
      const double cn = f[kDashpotAxial][c], cs = f[kDashpotAxial + 1][c], ct = f[kDashpotAxial + 2][c],
                   cb = f[kDashpotAxial + 3][c];
      const V3 dampForce = -(cn * axialRate) * e1 - cs * shearRate;
      const V3 dampMoment = -(ct * wTwist) * e1 - cb * wBend;
      power = (cn * axialRate * axialRate + cs * dot(shearRate, shearRate) + ct * wTwist * wTwist +
               cb * dot(wBend, wBend)) * dt;
      // Torques of the dashpot force at the mid-point: (mid - x_B) x F_d = -d/2 x F_d, and
      // -(mid - x_A) x F_d = -d/2 x F_d.
      const V3 halfDCrossF = cross(0.5 * d, dampForce);
      totalForce = force + dampForce;
      torqueOnB = momentOnB - halfDCrossF + dampMoment;
      torqueOnA = momentOnA - halfDCrossF - dampMoment;
    }
    // Written in every lane, as in parallelCentredLanes.
    const bool keep = (g.keep[c] != 0.0) & (worst < 1.0) & (chord.x > 0.0) & (toA.w > 0.0) & (toB.w > 0.0) &
                      (tA2 < 1e-2) & (tB2 < 1e-2);
    setRow3(f, kForceOnBX, c, totalForce);
    setRow3(f, kTorqueOnAX, c, torqueOnA);
    setRow3(f, kTorqueOnBX, c, torqueOnB);
    f[kAxialForce][c] = N;
    f[kShearMagnitude][c] = shear;
    f[kTorsion][c] = torsion;
    f[kBendingMagnitude][c] = bending;
    f[kStrainEnergy][c] = energy;
    if constexpr (Damped) g.dampingPower[c] = power;
    g.keep[c] = keep ? 1.0 : 0.0;
  }
}

// The gather of the ends' data by groups of four lanes with AVX2 (GCC and Clang on x86-64):
// one load per particle vector, a 4 x 4 transpose, one store per row of four lanes, instead of
// a load and a store per coordinate and lane (12 % off the bond stage). A separate function
// with its own target (the hot functions' baseline build cannot hold AVX2 code), called where
// the processor has AVX2.
#if AGRIDEM_X86_AVX2

/// Rows x, y, z of four (x, y, z, *) vectors.
__attribute__((target("avx2"))) inline void storeRows3(__m256d d0, __m256d d1, __m256d d2, __m256d d3, double* rowX,
                                                        double* rowY, double* rowZ) {
  const __m256d xz01 = _mm256_unpacklo_pd(d0, d1), y01 = _mm256_unpackhi_pd(d0, d1);
  const __m256d xz23 = _mm256_unpacklo_pd(d2, d3), y23 = _mm256_unpackhi_pd(d2, d3);
  _mm256_storeu_pd(rowX, _mm256_permute2f128_pd(xz01, xz23, 0x20));
  _mm256_storeu_pd(rowY, _mm256_permute2f128_pd(y01, y23, 0x20));
  _mm256_storeu_pd(rowZ, _mm256_permute2f128_pd(xz01, xz23, 0x31));
}

/// The 3-vector at p as (x, y, z, *): with `Masked`, the fourth double is masked off (0), so
/// that nothing past the array's end is read; else it is the next vector's x (one plain load:
/// the masked load is the slower).
template <bool Masked>
__attribute__((target("avx2"))) inline __m256d load3(const double* p) {
  if constexpr (Masked) return _mm256_maskload_pd(p, _mm256_set_epi64x(0, -1, -1, -1));
  else return _mm256_loadu_pd(p);
}

/// Rows x, y, z of the four 3-vectors p[b[j]] - p[a[j]] (flat array p; a and b as offsets in
/// doubles, 3 times the particle index).
template <bool Masked>
__attribute__((target("avx2"))) inline void storeDifferenceRows(const double* p, const std::ptrdiff_t (&a)[4],
                                                                 const std::ptrdiff_t (&b)[4], double* rowX,
                                                                 double* rowY, double* rowZ) {
  storeRows3(_mm256_sub_pd(load3<Masked>(p + b[0]), load3<Masked>(p + a[0])),
             _mm256_sub_pd(load3<Masked>(p + b[1]), load3<Masked>(p + a[1])),
             _mm256_sub_pd(load3<Masked>(p + b[2]), load3<Masked>(p + a[2])),
             _mm256_sub_pd(load3<Masked>(p + b[3]), load3<Masked>(p + a[3])), rowX, rowY, rowZ);
}

/// Rows x, y, z of the four 3-vectors p[ends[j]] (offsets as above).
template <bool Masked>
__attribute__((target("avx2"))) inline void storeVectorRows(const double* p, const std::ptrdiff_t (&ends)[4],
                                                             double* rowX, double* rowY, double* rowZ) {
  storeRows3(load3<Masked>(p + ends[0]), load3<Masked>(p + ends[1]), load3<Masked>(p + ends[2]),
             load3<Masked>(p + ends[3]), rowX, rowY, rowZ);
}

/// processBondBlock's gather for lanes [0, laneCount), laneCount a multiple of 4: x_B - x_A,
/// and with `spins` v_B - v_A, w_A, w_B, and with `quats` both orientations (flat arrays:
/// Vec3 three doubles, Quat x, y, z, w). `Masked` where an end is the last particle.
template <bool Masked>
__attribute__((target("avx2"))) void gatherFourLanesAvx2(const double* x, const double* v, const double* w,
                                                         const double* q, const int* endA, const int* endB,
                                                         int laneCount, bool spins, bool quats, BondGather& g) {
  for (int c = 0; c < laneCount; c += 4) {
    const int* a = endA + c;
    const int* b = endB + c;
    // The ends' offsets once for the three arrays (the index arithmetic per load was a third
    // of the gather's instructions).
    const std::ptrdiff_t offsetA[4] = {3 * std::ptrdiff_t{a[0]}, 3 * std::ptrdiff_t{a[1]}, 3 * std::ptrdiff_t{a[2]},
                                       3 * std::ptrdiff_t{a[3]}};
    const std::ptrdiff_t offsetB[4] = {3 * std::ptrdiff_t{b[0]}, 3 * std::ptrdiff_t{b[1]}, 3 * std::ptrdiff_t{b[2]},
                                       3 * std::ptrdiff_t{b[3]}};
    storeDifferenceRows<Masked>(x, offsetA, offsetB, g.dx + c, g.dy + c, g.dz + c);
    if (spins) {
      storeDifferenceRows<Masked>(v, offsetA, offsetB, g.dvx + c, g.dvy + c, g.dvz + c);
      storeVectorRows<Masked>(w, offsetA, g.wAx + c, g.wAy + c, g.wAz + c);
      storeVectorRows<Masked>(w, offsetB, g.wBx + c, g.wBy + c, g.wBz + c);
    }
    if (quats) {
      for (const int* ends : {a, b}) {
        double(&rows)[4][kBondBlockSize] = ends == a ? g.qA : g.qB;
        const __m256d e0 = _mm256_loadu_pd(q + 4 * ends[0]), e1 = _mm256_loadu_pd(q + 4 * ends[1]);
        const __m256d e2 = _mm256_loadu_pd(q + 4 * ends[2]), e3 = _mm256_loadu_pd(q + 4 * ends[3]);
        const __m256d xz01 = _mm256_unpacklo_pd(e0, e1), yw01 = _mm256_unpackhi_pd(e0, e1);
        const __m256d xz23 = _mm256_unpacklo_pd(e2, e3), yw23 = _mm256_unpackhi_pd(e2, e3);
        _mm256_storeu_pd(rows[0] + c, _mm256_permute2f128_pd(yw01, yw23, 0x31));
        _mm256_storeu_pd(rows[1] + c, _mm256_permute2f128_pd(xz01, xz23, 0x20));
        _mm256_storeu_pd(rows[2] + c, _mm256_permute2f128_pd(yw01, yw23, 0x20));
        _mm256_storeu_pd(rows[3] + c, _mm256_permute2f128_pd(xz01, xz23, 0x31));
      }
    }
  }
}

/// Four lanes of rows x, y, z (from rowX ... + 0..3) as four (x, y, z, 0) vectors, lanes off
/// `mask` as zeros: the inverse of storeRows3.
__attribute__((target("avx2"))) inline void loadColumns3(const double* rowX, const double* rowY, const double* rowZ,
                                                          __m256d mask, __m256d (&v)[4]) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d rx = _mm256_and_pd(_mm256_loadu_pd(rowX), mask), ry = _mm256_and_pd(_mm256_loadu_pd(rowY), mask);
  const __m256d rz = _mm256_and_pd(_mm256_loadu_pd(rowZ), mask);
  const __m256d xy02 = _mm256_unpacklo_pd(rx, ry), xy13 = _mm256_unpackhi_pd(rx, ry);  // x0 y0 x2 y2, x1 y1 x3 y3
  const __m256d z02 = _mm256_unpacklo_pd(rz, zero), z13 = _mm256_unpackhi_pd(rz, zero);  // z0 0 z2 0, z1 0 z3 0
  v[0] = _mm256_permute2f128_pd(xy02, z02, 0x20);
  v[1] = _mm256_permute2f128_pd(xy13, z13, 0x20);
  v[2] = _mm256_permute2f128_pd(xy02, z02, 0x31);
  v[3] = _mm256_permute2f128_pd(xy13, z13, 0x31);
}

/// processBondBlock's scatter for lanes [0, laneCount), laneCount a multiple of 4: the loads
/// of the kept lanes (keep != 0) added to `sums` of their two ends, a vector load, add and
/// store per end and load (the other lanes add zeros); their strain energy and dashpot
/// dissipation (`power`, none if null) added to `elastic` and `damping`. Returns the number of
/// lanes kept.
__attribute__((target("avx2"))) int scatterFourLanesAvx2(const BondBlock& blk, const double* keep, const double* power,
                                                         int laneCount, EndLoadSum* sums, double* elastic,
                                                         double* damping) {
  const auto& f = blk.field;
  __m256d energySum = _mm256_setzero_pd(), powerSum = _mm256_setzero_pd();
  int keptCount = 0;
  for (int c = 0; c < laneCount; c += 4) {
    const __m256d mask = _mm256_cmp_pd(_mm256_loadu_pd(keep + c), _mm256_setzero_pd(), _CMP_NEQ_OQ);
    keptCount += __builtin_popcount(static_cast<unsigned>(_mm256_movemask_pd(mask)));
    energySum = _mm256_add_pd(energySum, _mm256_and_pd(_mm256_loadu_pd(f[kStrainEnergy] + c), mask));
    if (power) powerSum = _mm256_add_pd(powerSum, _mm256_and_pd(_mm256_loadu_pd(power + c), mask));
    __m256d forceOnB[4], torqueOnA[4], torqueOnB[4];
    loadColumns3(f[kForceOnBX] + c, f[kForceOnBX + 1] + c, f[kForceOnBX + 2] + c, mask, forceOnB);
    loadColumns3(f[kTorqueOnAX] + c, f[kTorqueOnAX + 1] + c, f[kTorqueOnAX + 2] + c, mask, torqueOnA);
    loadColumns3(f[kTorqueOnBX] + c, f[kTorqueOnBX + 1] + c, f[kTorqueOnBX + 2] + c, mask, torqueOnB);
    for (int j = 0; j < 4; ++j) {
      EndLoadSum& a = sums[blk.particleA[c + j]];
      EndLoadSum& b = sums[blk.particleB[c + j]];
      _mm256_store_pd(a.force, _mm256_sub_pd(_mm256_load_pd(a.force), forceOnB[j]));
      _mm256_store_pd(a.torque, _mm256_add_pd(_mm256_load_pd(a.torque), torqueOnA[j]));
      _mm256_store_pd(b.force, _mm256_add_pd(_mm256_load_pd(b.force), forceOnB[j]));
      _mm256_store_pd(b.torque, _mm256_add_pd(_mm256_load_pd(b.torque), torqueOnB[j]));
    }
  }
  alignas(32) double e[4], d[4];
  _mm256_store_pd(e, energySum);
  _mm256_store_pd(d, powerSum);
  *elastic += (e[0] + e[1]) + (e[2] + e[3]);
  *damping += (d[0] + d[1]) + (d[2] + d[3]);
  return keptCount;
}

/// Four (x, y, z, *) vectors as the twelve packed doubles of four 3-vectors.
__attribute__((target("avx2"))) inline void packFour3(__m256d r0, __m256d r1, __m256d r2, __m256d r3, __m256d& p0,
                                                       __m256d& p1, __m256d& p2) {
  // p0 = x0 y0 z0 x1, p1 = y1 z1 x2 y2, p2 = z2 x3 y3 z3.
  p0 = _mm256_blend_pd(r0, _mm256_permute4x64_pd(r1, 0x00), 0x8);
  p1 = _mm256_blend_pd(_mm256_permute4x64_pd(r1, 0x09), _mm256_permute4x64_pd(r2, 0x40), 0xc);
  p2 = _mm256_blend_pd(_mm256_permute4x64_pd(r2, 0x02), _mm256_permute4x64_pd(r3, 0x90), 0xe);
}

/// The vectorised scatter's sums added to the particles' loads (flat arrays of packed
/// 3-vectors), four particles at a time, and zeroed for the next step.
__attribute__((target("avx2"))) void addEndLoadSums(int particleCount, EndLoadSum* sums, double* force,
                                                    double* torque) {
  const __m256d zero = _mm256_setzero_pd();
  int i = 0;
  for (; i + 4 <= particleCount; i += 4) {
    EndLoadSum* q = sums + i;
    __m256d f0, f1, f2, t0, t1, t2;
    packFour3(_mm256_load_pd(q[0].force), _mm256_load_pd(q[1].force), _mm256_load_pd(q[2].force),
              _mm256_load_pd(q[3].force), f0, f1, f2);
    packFour3(_mm256_load_pd(q[0].torque), _mm256_load_pd(q[1].torque), _mm256_load_pd(q[2].torque),
              _mm256_load_pd(q[3].torque), t0, t1, t2);
    double* fp = force + 3 * i;
    double* tp = torque + 3 * i;
    _mm256_storeu_pd(fp, _mm256_add_pd(_mm256_loadu_pd(fp), f0));
    _mm256_storeu_pd(fp + 4, _mm256_add_pd(_mm256_loadu_pd(fp + 4), f1));
    _mm256_storeu_pd(fp + 8, _mm256_add_pd(_mm256_loadu_pd(fp + 8), f2));
    _mm256_storeu_pd(tp, _mm256_add_pd(_mm256_loadu_pd(tp), t0));
    _mm256_storeu_pd(tp + 4, _mm256_add_pd(_mm256_loadu_pd(tp + 4), t1));
    _mm256_storeu_pd(tp + 8, _mm256_add_pd(_mm256_loadu_pd(tp + 8), t2));
    for (int j = 0; j < 4; ++j) {
      _mm256_store_pd(q[j].force, zero);
      _mm256_store_pd(q[j].torque, zero);
    }
  }
  for (; i < particleCount; ++i) {
    EndLoadSum& sum = sums[i];
    for (int a = 0; a < 3; ++a) {
      force[3 * i + a] += sum.force[a];
      torque[3 * i + a] += sum.torque[a];
    }
    sum = EndLoadSum{};
  }
}
#endif

/// The bonds of one block: gather the ends, run the centred kernels over the lanes, then in
/// bond order add the kept lanes' loads to the particles and hand the others to generalBond.
/// Built for x86-64-v4 and x86-64-v3 besides the baseline (AGRIDEM_HOT_CLONES): the lane loops
/// then run eight or four bonds at a time.
AGRIDEM_HOT_CLONES void processBondBlock(WorldState& s, int blockIndex, bool anyDamped, BondTotals& totals) {
  BondTable& bt = s.bonds;
  BondBlock& blk = bt.blocks[blockIndex];
  const int count = blk.laneCount;
  const Vec3* position = s.position.data();
  const Vec3* velocity = s.velocity.data();
  const Vec3* angularVelocity = s.angularVelocity.data();
  const Quat* orientation = s.orientation.data();
  BondGather g;
  const bool parallel = blk.parallelCentredCount > 0, timoshenko = blk.timoshenkoCentredCount > 0;
  // Gather. A lane of another kind (or broken) is computed from its particles' data as well
  // and dropped. Groups of four lanes by the AVX2 transpose where the processor has it, the
  // rest (and everything elsewhere) one lane at a time.
  const double* x = position->data();
  const double* v = velocity->data();
  const double* w = angularVelocity->data();
  const double* q = orientation->coeffs().data();  // x, y, z, w
  const bool spins = parallel || anyDamped;
  int gathered = 0;
#if AGRIDEM_X86_AVX2
  if (cpuHasAvx2()) {
    gathered = count - count % 4;
    if (blk.maxParticle + 1 < static_cast<int>(s.position.size()))
      gatherFourLanesAvx2<false>(x, v, w, q, blk.particleA, blk.particleB, gathered, spins, timoshenko, g);
    else
      gatherFourLanesAvx2<true>(x, v, w, q, blk.particleA, blk.particleB, gathered, spins, timoshenko, g);
  }
#endif
  for (int c = gathered; c < count; ++c) {
    const int a = 3 * blk.particleA[c], b = 3 * blk.particleB[c];
    g.dx[c] = x[b] - x[a];
    g.dy[c] = x[b + 1] - x[a + 1];
    g.dz[c] = x[b + 2] - x[a + 2];
    if (spins) {
      g.dvx[c] = v[b] - v[a];
      g.dvy[c] = v[b + 1] - v[a + 1];
      g.dvz[c] = v[b + 2] - v[a + 2];
      g.wAx[c] = w[a];
      g.wAy[c] = w[a + 1];
      g.wAz[c] = w[a + 2];
      g.wBx[c] = w[b];
      g.wBy[c] = w[b + 1];
      g.wBz[c] = w[b + 2];
    }
    if (timoshenko) {
      const int qa = 4 * blk.particleA[c], qb = 4 * blk.particleB[c];
      for (int k = 0; k < 4; ++k) {
        // Rows w, x, y, z from Eigen's x, y, z, w.
        g.qA[k][c] = q[qa + (k + 3) % 4];
        g.qB[k][c] = q[qb + (k + 3) % 4];
      }
    }
  }
  // The lanes past the last bond, up to a whole group, get a copy of its data.
  g.laneCount = (count + kLaneGroup - 1) / kLaneGroup * kLaneGroup;
  for (int c = count; c < g.laneCount; ++c) {
    for (double* row : {g.dx, g.dy, g.dz, g.dvx, g.dvy, g.dvz, g.wAx, g.wAy, g.wAz, g.wBx, g.wBy, g.wBz})
      row[c] = row[count - 1];
    for (int k = 0; k < 4; ++k) {
      g.qA[k][c] = g.qA[k][count - 1];
      g.qB[k][c] = g.qB[k][count - 1];
    }
  }
  const double dt = s.dt;
  // The kernels write every lane of their rows. Saved first: in a block of both laws, the
  // loads that the Timoshenko kernel overwrites in the lanes that the parallel one kept.
  constexpr int kLoadRows = kBondFieldCount - kForceOnBX;
  auto& f = blk.field;
  // g.keep and g.dampingPower end as the lanes kept by a centred kernel and their dashpot
  // dissipation: a kernel's own output in a block of one law; a block of both laws merges the
  // parallel kernel's into the Timoshenko kernel's.
  if (!parallel && !timoshenko) {
    for (int c = 0; c < count; ++c) g.keep[c] = 0.0;
  }
  if (parallel) {
    for (int c = 0; c < g.laneCount; ++c) g.keep[c] = blk.lane[c] == BondLane::ParallelCentred ? 1.0 : 0.0;
    if (anyDamped) {
      if (bt.historyOffset == 0) parallelCentredLanes<0, true>(blk, g, dt);
      else parallelCentredLanes<kHistoryRows, true>(blk, g, dt);
    } else {
      if (bt.historyOffset == 0) parallelCentredLanes<0, false>(blk, g, dt);
      else parallelCentredLanes<kHistoryRows, false>(blk, g, dt);
    }
  }
  if (timoshenko) {
    double savedLoads[kLoadRows][kBondBlockSize];
    double parallelKept[kBondBlockSize], parallelPower[kBondBlockSize];
    if (parallel) {
      for (int c = 0; c < count; ++c) {
        parallelKept[c] = g.keep[c];
        parallelPower[c] = anyDamped ? g.dampingPower[c] : 0.0;
      }
      for (int r = 0; r < kLoadRows; ++r)
        for (int c = 0; c < count; ++c) savedLoads[r][c] = f[kForceOnBX + r][c];
    }
    for (int c = 0; c < g.laneCount; ++c) g.keep[c] = blk.lane[c] == BondLane::TimoshenkoCentred ? 1.0 : 0.0;
    if (anyDamped) timoshenkoCentredLanes<true>(blk, g, dt);
    else timoshenkoCentredLanes<false>(blk, g, dt);
    if (parallel) {
      // The Timoshenko kernel wrote the loads of every lane: the parallel ones kept get theirs back.
      for (int c = 0; c < count; ++c) {
        if (g.keep[c] != 0.0 || parallelKept[c] == 0.0) continue;
        g.keep[c] = 1.0;
        g.dampingPower[c] = parallelPower[c];
        for (int r = 0; r < kLoadRows; ++r) f[kForceOnBX + r][c] = savedLoads[r][c];
      }
    }
  }
  const double* kept = g.keep;
  const double* power = anyDamped ? g.dampingPower : nullptr;  // the kernels write it only then
  // Scatter: groups of four lanes into bt.endLoadSums where the processor has AVX2, the rest
  // one lane at a time into the particles' loads. The energy and dissipation are summed
  // locally: summed bond by bond into `totals` (in memory), they made a chain of dependent
  // adds through the loop.
  int vectorLanes = 0, keptCount = 0;
  double elastic = 0.0, damping = 0.0;
#if AGRIDEM_X86_AVX2
  if (cpuHasAvx2()) {
    vectorLanes = count - count % 4;
    keptCount = scatterFourLanesAvx2(blk, kept, power, vectorLanes, bt.endLoadSums.data(), &elastic, &damping);
  }
#endif
  Vec3* force = s.force.data();
  Vec3* torque = s.torque.data();
  for (int c = vectorLanes; c < count; ++c) {
    if (kept[c] == 0.0) continue;
    ++keptCount;
    elastic += f[kStrainEnergy][c];
    if (power) damping += power[c];
    const int a = blk.particleA[c], b = blk.particleB[c];
    const Vec3 forceOnB(f[kForceOnBX][c], f[kForceOnBX + 1][c], f[kForceOnBX + 2][c]);
    force[a] -= forceOnB;
    force[b] += forceOnB;
    torque[a] += Vec3(f[kTorqueOnAX][c], f[kTorqueOnAX + 1][c], f[kTorqueOnAX + 2][c]);
    torque[b] += Vec3(f[kTorqueOnBX][c], f[kTorqueOnBX + 1][c], f[kTorqueOnBX + 2][c]);
  }
  totals.elastic += elastic;
  totals.damping += damping;
  bt.centredBondSteps += keptCount;
  // The lanes that no centred kernel kept, to the general kernel (which may break a bond and
  // change the block's counts).
  if (keptCount != blk.parallelCentredCount + blk.timoshenkoCentredCount || blk.generalCount > 0) {
    const int firstBond = blockIndex * kBondBlockSize;
    for (int c = 0; c < count; ++c)
      if (kept[c] == 0.0 && blk.lane[c] != BondLane::Inactive) generalBond(s, firstBond + c, blk, c, totals);
  }
}

}  // namespace

void computeBondForces(WorldState& s) {
  BondTable& bt = s.bonds;
  bt.events.clear();
  bt.loadsCurrent = false;
  s.energy.bondElastic = 0.0;
  if (bt.particleA.empty()) return;
  // Dashpots in any bond type: the Timoshenko lanes gather velocities only then.
  bool anyDamped = false;
  for (const BondTypeDef& t : s.def.bondTypes) anyDamped = anyDamped || t.dampingCoefficient > 0.0;
  BondTotals totals;
  const int blockCount = static_cast<int>(bt.blocks.size());
  for (int i = 0; i < blockCount; ++i) {
    BondBlock& blk = bt.blocks[i];
    if (bt.generalKernelOnly) {
      for (int c = 0; c < blk.laneCount; ++c)
        if (blk.lane[c] != BondLane::Inactive) generalBond(s, i * kBondBlockSize + c, blk, c, totals);
    } else {
      processBondBlock(s, i, anyDamped, totals);
    }
  }
#if AGRIDEM_X86_AVX2
  if (cpuHasAvx2())
    addEndLoadSums(static_cast<int>(bt.endLoadSums.size()), bt.endLoadSums.data(), s.force.data()->data(),
                   s.torque.data()->data());
#endif
  bt.historyOffset = kHistoryRows - bt.historyOffset;  // this step's history is now current
  s.energy.bondElastic = totals.elastic;
  s.energy.dissipatedBondDamping += totals.damping;
  s.energy.lostBondBreakage += totals.breakage;
}

void updateBondLoads(WorldState& s) {
  BondTable& bt = s.bonds;
  if (bt.loadsCurrent) return;
  const int n = static_cast<int>(bt.particleA.size());
  for (int k = 0; k < n; ++k) {
    BondLoads& L = bt.loads[k];
    if (bt.state[k] != BondState::Intact) {
      L = BondLoads{};
      continue;
    }
    const auto& f = bt.blocks[k / kBondBlockSize].field;
    const int c = k % kBondBlockSize;
    L.forceOnB = Vec3(f[kForceOnBX][c], f[kForceOnBX + 1][c], f[kForceOnBX + 2][c]);
    L.forceOnA = -L.forceOnB;
    L.torqueOnA = Vec3(f[kTorqueOnAX][c], f[kTorqueOnAX + 1][c], f[kTorqueOnAX + 2][c]);
    L.torqueOnB = Vec3(f[kTorqueOnBX][c], f[kTorqueOnBX + 1][c], f[kTorqueOnBX + 2][c]);
    L.axialForce = f[kAxialForce][c];
    if (s.def.bondTypes[bt.type[k]].law == BondLaw::ParallelBond) {
      // The parallel bond's elastic shear force and moments are its history of the step.
      const int h = bt.historyOffset;
      const auto norm3 = [&](int row) {
        return std::sqrt(f[row][c] * f[row][c] + f[row + 1][c] * f[row + 1][c] + f[row + 2][c] * f[row + 2][c]);
      };
      L.shearForce = norm3(kShearForceX + h);
      L.bendingMoment = norm3(kBendingMomentX + h);
      L.torsion = std::abs(f[kTwistMoment + h][c]);
    } else {
      L.shearForce = f[kShearMagnitude][c];
      L.torsion = f[kTorsion][c];
      L.bendingMoment = f[kBendingMagnitude][c];
    }
    L.strainEnergy = f[kStrainEnergy][c];
  }
  bt.loadsCurrent = true;
}

void applyParticleLoads(WorldState& s) {
  if (s.loadForce.empty()) return;
  const size_t n = s.position.size();
  for (size_t i = 0; i < n; ++i) {
    s.force[i] += s.loadForce[i];
    s.torque[i] += s.loadTorque[i];
  }
}

// ---- World's bond views (declared in dem/dem.h) ----

int World::bondCount() const { return static_cast<int>(m_state->bonds.particleA.size()); }
int World::intactBondCount() const { return m_state->bonds.intactCount; }
BondInfo World::bondInfo(int k) const {
  const BondTable& bt = m_state->bonds;
  BondInfo info;
  info.particleA = bt.particleA.at(k);
  info.particleB = bt.particleB[k];
  info.sphereA = bt.sphereA[k];
  info.sphereB = bt.sphereB[k];
  info.bondType = bt.type[k];
  info.intact = bt.state[k] == BondState::Intact;
  info.restLength = bt.restLength[k];
  info.radius = bt.radius[k];
  info.tensileStrength = bt.tensileStrength[k];
  info.compressiveStrength = bt.compressiveStrength[k];
  info.shearStrength = bt.shearStrength[k];
  return info;
}
std::span<const BondLoads> World::bondLoads() const {
  // Filled from the blocks on the first call after a step (the step itself keeps the loads in
  // its blocks only).
  updateBondLoads(*m_state);
  return m_state->bonds.loads;
}
std::span<const BondBrokenEvent> World::bondBrokenEvents() const { return m_state->bonds.events; }
std::span<const BondBrokenEvent> World::bondBreakHistory() const { return m_state->bonds.history; }
double World::bondCriticalTimeStep() const {
  return m_state->bonds.particleA.empty() ? 1e300 : m_state->bonds.criticalTimeStep;
}
void World::setParticleLoad(int i, const Vec3& force, const Vec3& torque) {
  WorldState& s = *m_state;
  if (i < 0 || i >= static_cast<int>(s.position.size())) return;
  if (s.loadForce.empty()) {
    s.loadForce.assign(s.position.size(), Vec3::Zero());
    s.loadTorque.assign(s.position.size(), Vec3::Zero());
  }
  s.loadForce[i] = force;
  s.loadTorque[i] = torque;
}

}  // namespace dem
