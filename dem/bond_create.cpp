// Bond creation from the defs (explicit bonds and touching pairs), the field checks, the
// bonds' critical time step, the step's block layout, and World's bond views. Formulation and
// sources: header of dem/bonds.h and docs/bonds.md; the stage: dem/bond_stage.cpp.
#include "dem/bonds.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <map>
#include <random>
#include <sstream>
#include <utility>

#include <Eigen/Eigenvalues>

#include "dem/bond_internal.h"
#include "dem/dem.h"
#include "dem/world_state.h"

namespace dem {

namespace {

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
  bt.slotOfBond.resize(static_cast<size_t>(n));
  bt.inactiveLanes = 0;
  bt.historyOffset = 0;
  for (int k = 0; k < n; ++k) {
    BondBlock& blk = bt.blocks[k / kBondBlockSize];
    const int c = k % kBondBlockSize;
    const BondTypeDef& t = s.def.bondTypes[bt.type[k]];
    const bool parallel = t.law == BondLaw::ParallelBond;
    // The lane kernels take any attachment points (centres of mass, or points of clumps) and
    // the FractionOfCritical dashpots; local damping takes the general kernel.
    const bool lanes = !(t.dampingCoefficient > 0.0 && t.dampingConvention == BondDampingConvention::LocalForceFraction);
    blk.laneCount = c + 1;
    blk.lane[c] = parallel ? (lanes ? BondLane::ParallelLanes : BondLane::ParallelGeneral)
                           : (lanes ? BondLane::TimoshenkoLanes : BondLane::TimoshenkoGeneral);
    if (blk.lane[c] == BondLane::ParallelLanes) ++blk.parallelLaneCount;
    if (blk.lane[c] == BondLane::TimoshenkoLanes) ++blk.timoshenkoLaneCount;
    if (!lanes) ++blk.generalCount;
    if (lanes && (bt.localAttachA[k] != Vec3::Zero() || bt.localAttachB[k] != Vec3::Zero())) ++blk.offsetCount;
    blk.bond[c] = k;
    bt.slotOfBond[static_cast<size_t>(k)] = k;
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
    for (int i = 0; i < 3; ++i) {
      f[kAttachAX + i][c] = bt.localAttachA[k][i];
      f[kAttachBX + i][c] = bt.localAttachB[k][i];
    }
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
    // The transverse force's shear stress: |V|/A (mean) or 4/3 |V|/A (a solid section's peak).
    const double shearFactor = t.shearStress == BondShearStress::SolidSectionPeak ? 4.0 / 3.0 : 1.0;
    bt.breakScale[k] = {1.0 / (area * bt.tensileStrength[k]), rb / (inertia * bt.tensileStrength[k]),
                        1.0 / (area * bt.compressiveStrength[k]), rb / (inertia * bt.compressiveStrength[k]),
                        shearFactor / (area * bt.shearStrength[k]), rb / (polar * bt.shearStrength[k])};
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
  if (!s.particleActive[i]) return;  // taken out of the domain: no load moves it again
  if (s.loadForce.empty()) {
    s.loadForce.assign(s.position.size(), Vec3::Zero());
    s.loadTorque.assign(s.position.size(), Vec3::Zero());
  }
  s.loadForce[i] = force;
  s.loadTorque[i] = torque;
}

}  // namespace dem
