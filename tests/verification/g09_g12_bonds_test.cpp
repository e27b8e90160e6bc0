// G9-G12 of verification.md: chains of bonded spheres against beam theory, for the
// Timoshenko-beam bond (model default) and for the parallel bond, each against the value
// verification.md gives for that law. Tolerances are verification.md's.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <functional>
#include <vector>

#include "dem/dem.h"
#include "dem/world_state.h"

namespace dem {
namespace {

constexpr double kR = 5e-3;       // sphere radius and bond radius (m)
constexpr double kE = 1e9;        // bond E (Pa)
constexpr double kNu = 0.3;       // bond nu
constexpr double kRho = 1000.0;   // kg/m^3
constexpr double kEI = kE * M_PI * kR * kR * kR * kR / 4.0;  // 0.490874 N m^2

/// A straight chain of `count` touching spheres along +x from the origin, consecutive spheres
/// bonded (found as touching pairs at creation), no gravity.
WorldDef chainDef(int count, BondLaw law, double damping, double tensile = 1e300, double shear = 1e300) {
  WorldDef def;
  def.materials.push_back(MaterialDef{"sphere", kRho, kE, kNu});
  def.interactions.push_back(InteractionDef{0, 0, 0.5, 0.3, 0.0});
  def.templates.push_back(TemplateDef{"sphere", {SphereDef{Vec3::Zero(), kR}}, 0});
  for (int i = 0; i < count; ++i)
    def.particles.push_back(ParticleDef{0, Vec3(2.0 * kR * i, 0, 0), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  BondTypeDef bond;
  bond.name = "chain";
  bond.law = law;
  bond.youngsModulus = kE;
  bond.poissonRatio = kNu;
  bond.maxTensileStress = tensile;
  bond.maxShearStress = shear;
  bond.dampingCoefficient = damping;
  def.bondTypes.push_back(bond);
  def.bondTypeRules.push_back(BondTypeRuleDef{0, 0, 0});
  def.bondTouchingSpheres = true;
  def.gravity.setZero();
  def.timeStep = 1e-6;
  return def;
}

/// Holds particle i fixed in space (position and rotation): infinite mass and inertia.
void clamp(World& world, int i) {
  WorldState& s = world.stateUnchecked();
  s.invMass[i] = 0.0;
  s.invInertiaIso[i] = 0.0;
  s.invInertiaBody[i].setZero();
  s.isotropic[i] = 1;
  s.velocity[i].setZero();
  s.angularMomentum[i].setZero();
  s.angularVelocity[i].setZero();
  fillCoordinateArrays(s);  // the integrator's per-coordinate copies
}

/// Pins particle i: position components `axes` (x, y, z mask) held at their initial value,
/// rotation free. Call after every step: it also drops the held components of the force
/// that the next step's first half kick would use, so the pinned particle does not move at
/// all in that step (the incremental parallel bond sees the same motion as the positions).
void pin(World& world, int i, const Vec3& initial, const std::array<bool, 3>& axes) {
  WorldState& s = world.stateUnchecked();
  for (int a = 0; a < 3; ++a) {
    if (!axes[a]) continue;
    s.position[i][a] = initial[a];
    s.velocity[i][a] = 0.0;
    s.force[i][a] = 0.0;
  }
}

/// A step no larger than 40 % of the bonds' critical step and `cap`.
double chainStep(BondLaw law, int count, double damping, double cap) {
  WorldDef def = chainDef(count, law, damping);
  def.timeStep = 1e-9;
  World probe(def);
  return std::min(cap, 0.4 * probe.bondCriticalTimeStep());
}

/// Runs the G9 cantilever: ramp the tip load to F over `ramp`, hold, then average the tip
/// deflection and rotation over `window` (bond damping removes the ringing meanwhile).
struct CantileverResult { double deflection, rotation; };
CantileverResult cantilever(BondLaw law) {
  const int n = 11;
  const double damping = 0.7;
  WorldDef def = chainDef(n, law, damping);
  def.timeStep = chainStep(law, n, damping, 2e-6);
  World world(def);
  EXPECT_EQ(world.bondCount(), 10);
  clamp(world, 0);
  const double F = 1.0, ramp = 0.03, hold = 0.25, window = 0.05;
  const int tip = n - 1;
  const Vec3 tip0 = world.positions()[tip];
  double sumZ = 0.0, sumRot = 0.0;
  int samples = 0;
  while (world.time() < ramp + hold + window) {
    const double f = F * std::min(world.time() / ramp, 1.0);
    world.setParticleLoad(tip, Vec3(0, 0, f), Vec3::Zero());
    EXPECT_EQ(world.step(), kStepOk);
    if (world.time() > ramp + hold) {
      sumZ += world.positions()[tip].z() - tip0.z();
      const Eigen::AngleAxisd aa(world.orientations()[tip]);
      sumRot += (aa.angle() * aa.axis()).y();
      ++samples;
    }
  }
  return {sumZ / samples, sumRot / samples};
}

TEST(Verification, G09_CantileverTipLoad_Timoshenko) {
  // Timoshenko with Cowper's kappa = 0.8864 (nu = 0.3): delta = 6.8280e-4 m, +-1 %;
  // tip rotation F L^2 / (2 EI) = 1.01859e-2 rad, +-0.5 % (a +z load turns x towards +z: -y).
  const CantileverResult r = cantilever(BondLaw::TimoshenkoBeam);
  std::printf("G9 Timoshenko: deflection %.6e m, tip rotation %.6e rad\n", r.deflection, -r.rotation);
  EXPECT_NEAR(r.deflection, 6.8280e-4, 0.01 * 6.8280e-4);
  EXPECT_NEAR(-r.rotation, 1.01859e-2, 0.005 * 1.01859e-2);
  EXPECT_NEAR(1.0 * 0.1 * 0.1 * 0.1 / (3.0 * kEI), 6.7906e-4, 1e-8);  // bending-only part
}

TEST(Verification, G09_CantileverTipLoad_ParallelBond) {
  // PFC-style chain: delta = FL^3/(3EI)(1 - 1/(4N^2)) + FL/(GA) = 6.8067e-4 m, +-1 %.
  const CantileverResult r = cantilever(BondLaw::ParallelBond);
  std::printf("G9 parallel bond: deflection %.6e m, tip rotation %.6e rad\n", r.deflection, -r.rotation);
  EXPECT_NEAR(r.deflection, 6.8067e-4, 0.01 * 6.8067e-4);
  EXPECT_NEAR(-r.rotation, 1.01859e-2, 0.005 * 1.01859e-2);
}

/// G10: 21 spheres, ends pinned (z held; sphere 0 also x), F = 1 N on sphere 11 (index 10).
double threePointBending(BondLaw law) {
  const int n = 21;
  const double damping = 0.7;
  WorldDef def = chainDef(n, law, damping);
  def.timeStep = chainStep(law, n, damping, 2e-6);
  World world(def);
  const Vec3 left = world.positions()[0], right = world.positions()[n - 1];
  const int mid = 10;
  const double z0 = world.positions()[mid].z();
  const double F = 1.0, ramp = 0.05, hold = 0.35, window = 0.05;
  double sum = 0.0;
  int samples = 0;
  while (world.time() < ramp + hold + window) {
    world.setParticleLoad(mid, Vec3(0, 0, -F * std::min(world.time() / ramp, 1.0)), Vec3::Zero());
    EXPECT_EQ(world.step(), kStepOk);
    pin(world, 0, left, {true, true, true});
    pin(world, n - 1, right, {false, true, true});
    if (world.time() > ramp + hold) {
      sum += z0 - world.positions()[mid].z();
      ++samples;
    }
  }
  return sum / samples;
}

TEST(Verification, G10_ThreePointBending_Timoshenko) {
  const double delta = threePointBending(BondLaw::TimoshenkoBeam);
  std::printf("G10 Timoshenko: deflection %.6e m\n", delta);
  EXPECT_NEAR(delta, 3.41398e-4, 0.01 * 3.41398e-4);  // kappa = 0.8864
}

TEST(Verification, G10_ThreePointBending_ParallelBond) {
  const double delta = threePointBending(BondLaw::ParallelBond);
  std::printf("G10 parallel bond: deflection %.6e m\n", delta);
  EXPECT_NEAR(delta, 3.40337e-4, 0.01 * 3.40337e-4);  // PFC-style chain, derived
}

/// Frequency of the largest peak of the Hann-windowed spectrum of x(t) in [fLo, fHi] (Hz):
/// a grid search, then golden-section refinement of |X(f)|.
double spectralPeak(const std::vector<double>& x, double sampleStep, double fLo, double fHi) {
  const size_t n = x.size();
  double mean = 0.0;
  for (double v : x) mean += v / n;
  auto magnitude = [&](double f) {
    std::complex<double> sum = 0.0;
    for (size_t k = 0; k < n; ++k) {
      const double w = 0.5 - 0.5 * std::cos(2.0 * M_PI * k / (n - 1));
      sum += w * (x[k] - mean) * std::exp(std::complex<double>(0.0, -2.0 * M_PI * f * k * sampleStep));
    }
    return std::abs(sum);
  };
  const double duration = n * sampleStep;
  const double df = 0.1 / duration;
  double best = fLo, bestMag = -1.0;
  for (double f = fLo; f <= fHi; f += df) {
    const double m = magnitude(f);
    if (m > bestMag) {
      bestMag = m;
      best = f;
    }
  }
  double a = best - df, b = best + df;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 40; ++it) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (magnitude(c) > magnitude(d)) b = d; else a = c;
  }
  return 0.5 * (a + b);
}

/// G11: G9 chain, undamped; a small tip velocity kick; spectrum of the tip deflection.
std::pair<double, double> cantileverFrequencies(BondLaw law) {
  const int n = 11;
  WorldDef def = chainDef(n, law, 0.0);
  def.timeStep = chainStep(law, n, 0.0, 2e-6);
  World world(def);
  clamp(world, 0);
  world.setParticleVelocity(n - 1, Vec3(0, 0, 0.01), Vec3::Zero());  // amplitude ~ 10 um
  const int every = 5;
  const double duration = 0.2;  // 31 periods of f1
  std::vector<double> tip;
  while (world.time() < duration) {
    EXPECT_EQ(world.step(), kStepOk);
    if (world.stepCount() % every == 0) tip.push_back(world.positions()[n - 1].z());
  }
  const double h = every * def.timeStep;
  return {spectralPeak(tip, h, 100.0, 300.0), spectralPeak(tip, h, 600.0, 1500.0)};
}

TEST(Verification, G11_CantileverFrequency_Timoshenko) {
  // Discrete chain, Timoshenko bonds: f1 = 154.81 Hz (+-1 %), f2 = 942.0 Hz (+-2 %).
  const auto [f1, f2] = cantileverFrequencies(BondLaw::TimoshenkoBeam);
  std::printf("G11 Timoshenko: f1 %.3f Hz, f2 %.2f Hz\n", f1, f2);
  EXPECT_NEAR(f1, 154.81, 0.01 * 154.81);
  EXPECT_NEAR(f2, 942.0, 0.02 * 942.0);
}

TEST(Verification, G11_CantileverFrequency_ParallelBond) {
  // Discrete chain, PFC-style bonds: f1 = 155.15 Hz (+-1 %), f2 = 955.8 Hz (+-2 %).
  const auto [f1, f2] = cantileverFrequencies(BondLaw::ParallelBond);
  std::printf("G11 parallel bond: f1 %.3f Hz, f2 %.2f Hz\n", f1, f2);
  EXPECT_NEAR(f1, 155.15, 0.01 * 155.15);
  EXPECT_NEAR(f2, 955.8, 0.02 * 955.8);
}

/// G12 (a): two bonded spheres pulled apart by a slowly ramped force; returns the force
/// at the step the bond broke and the stretch then.
struct BreakResult { double load = 0.0; double stretch = 0.0; int bond = -1; BondBreakMode mode = BondBreakMode::Shear; };
BreakResult pullApart(BondLaw law) {
  const double damping = 0.7;
  WorldDef def = chainDef(2, law, damping, 1.0e6, 1.0e6);
  def.timeStep = chainStep(law, 2, damping, 1e-6);
  World world(def);
  clamp(world, 0);
  const double rate = 100.0 / 5e-3;  // N/s: 100 N in 5 ms, 100 axial periods
  BreakResult out;
  while (world.time() < 5e-3) {
    const double f = rate * world.time();
    world.setParticleLoad(1, Vec3(f, 0, 0), Vec3::Zero());
    EXPECT_EQ(world.step(), kStepOk);
    if (!world.bondBrokenEvents().empty()) {
      out.load = f;
      out.stretch = world.positions()[1].x() - world.positions()[0].x() - 2.0 * kR;
      out.mode = world.bondBrokenEvents()[0].mode;
      out.bond = world.bondBrokenEvents()[0].bondIndex;
      break;
    }
  }
  return out;
}

/// G12 (b): G9 cantilever, tip load ramped slowly; the load at the first break.
BreakResult cantileverToFailure(BondLaw law) {
  const int n = 11;
  const double damping = 0.7;
  WorldDef def = chainDef(n, law, damping, 1.0e6, 1.0e6);
  def.timeStep = chainStep(law, n, damping, 2e-6);
  World world(def);
  clamp(world, 0);
  const double rate = 1.0 / 0.3;  // N/s: 1 N in 0.3 s (46 periods of the first mode)
  BreakResult out;
  while (world.time() < 0.5) {
    const double f = rate * world.time();
    world.setParticleLoad(n - 1, Vec3(0, 0, f), Vec3::Zero());
    EXPECT_EQ(world.step(), kStepOk);
    if (!world.bondBrokenEvents().empty()) {
      out.load = f;
      out.mode = world.bondBrokenEvents()[0].mode;
      out.bond = world.bondBrokenEvents()[0].bondIndex;
      const BondInfo info = world.bondInfo(out.bond);
      out.stretch = std::min(info.particleA, info.particleB);  // the root bond joins 0 and 1
      break;
    }
  }
  return out;
}

TEST(Verification, G12_BondBreakage_Timoshenko) {
  const BreakResult a = pullApart(BondLaw::TimoshenkoBeam);
  EXPECT_EQ(a.mode, BondBreakMode::Tension);
  EXPECT_NEAR(a.load, 78.54, 0.01 * 78.54);        // sigma_t A
  EXPECT_NEAR(a.stretch, 1.0e-5, 0.01 * 1.0e-5);   // F L_b / (E A)
  // The Timoshenko bond evaluates the moment at its ends (sphere centres): lever arm
  // a = L = 0.100 m at the clamped sphere, F = sigma_t I / (r_b a) = 0.98175 N.
  const BreakResult b = cantileverToFailure(BondLaw::TimoshenkoBeam);
  std::printf("G12 Timoshenko: pull breaks at %.4f N (stretch %.5e m), cantilever at %.5f N (bond %d)\n", a.load,
              a.stretch, b.load, b.bond);
  EXPECT_EQ(b.mode, BondBreakMode::Tension);
  EXPECT_EQ(b.stretch, 0.0);  // root bond (particles 0 and 1)
  EXPECT_NEAR(b.load, 0.98175, 0.01 * 0.98175);
}

TEST(Verification, G12_BondBreakage_ParallelBond) {
  const BreakResult a = pullApart(BondLaw::ParallelBond);
  EXPECT_EQ(a.mode, BondBreakMode::Tension);
  EXPECT_NEAR(a.load, 78.54, 0.01 * 78.54);
  EXPECT_NEAR(a.stretch, 1.0e-5, 0.01 * 1.0e-5);
  // The parallel bond's moment acts at the contact point (bond mid-point): a = 0.095 m,
  // F = 1.03342 N.
  const BreakResult b = cantileverToFailure(BondLaw::ParallelBond);
  std::printf("G12 parallel bond: pull breaks at %.4f N (stretch %.5e m), cantilever at %.5f N (bond %d)\n", a.load,
              a.stretch, b.load, b.bond);
  EXPECT_EQ(b.mode, BondBreakMode::Tension);
  EXPECT_EQ(b.stretch, 0.0);
  EXPECT_NEAR(b.load, 1.03342, 0.01 * 1.03342);
}

}  // namespace
}  // namespace dem
