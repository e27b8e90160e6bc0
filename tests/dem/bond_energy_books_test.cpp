// The bond dampers' books against the integrator (docs/energy.md, "What the books take from the
// integrator"): velocity Verlet changes the kinetic energy over a step by the trapezoid of each
// force over the step's displacement, so the dashpots of a bond book
// -1/2 (F_d(t) + F_d(t + dt)) . du (and the same of their moments over the turn). Three bonded
// spheres are set vibrating, no gravity, no contact, no wall: the energy they lose (kinetic +
// bond strain) is all the dashpots', so the booked damping must equal it to round-off at every
// time step, and not, as with the end-of-step rule F_d(t + dt) . du, by an error that grows
// with dt.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "dem/bonds.h"
#include "dem/dem.h"
#include "dem/world_state.h"

namespace dem {
namespace {

constexpr double kRadius = 5e-3;  // (unit: m)

struct Ringdown {
  double energyLost = 0.0;  ///< kinetic + bond strain at the start less at the end (unit: J)
  double damping = 0.0;     ///< booked (unit: J)
  double start = 0.0;       ///< kinetic + bond strain at the start (unit: J)
};

/// Three spheres in a row (E = 1e9 Pa, 1000 kg/m^3), bonded by `bond` where they touch, set
/// vibrating by velocities of two of them (translations and spins); `steps` steps of dt.
/// laws: the two bonds' laws (a block of both laws when they differ); generalOnly: every bond
/// through the general kernel (BondTable::generalKernelOnly).
Ringdown ringdown(BondLaw lawA, BondLaw lawB, BondDampingConvention convention, double damping, double dt,
                  int steps, bool generalOnly) {
  WorldDef def;
  def.materials.push_back(MaterialDef{"sphere", 1000.0, 1e9, 0.3});
  def.interactions.push_back(InteractionDef{0, 0, 0.5, 0.3, 0.0});
  def.templates.push_back(TemplateDef{"sphere", {SphereDef{Vec3::Zero(), kRadius}}, 0});
  for (int i = 0; i < 3; ++i)
    def.particles.push_back(ParticleDef{0, Vec3(2 * kRadius * i, 0, 0), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  for (const BondLaw law : {lawA, lawB}) {
    BondTypeDef b;
    b.name = law == BondLaw::TimoshenkoBeam ? "beam" : "parallel";
    b.law = law;
    b.youngsModulus = 1e9;
    b.poissonRatio = 0.3;
    b.dampingCoefficient = damping;
    b.dampingConvention = convention;
    def.bondTypes.push_back(b);
  }
  def.bonds.push_back(BondDef{0, 1, -1, -1, 0});
  def.bonds.push_back(BondDef{1, 2, -1, -1, 1});
  def.gravity.setZero();
  def.timeStep = dt;
  World world(def);
  EXPECT_EQ(world.bondCount(), 2);
  world.stateUnchecked().bonds.generalKernelOnly = generalOnly;
  world.setParticleVelocity(2, Vec3(0.01, 0.02, -0.01), Vec3(1.0, -2.0, 3.0));
  world.setParticleVelocity(0, Vec3(-0.01, 0.0, 0.01), Vec3(0.0, 1.0, 0.0));
  const auto stored = [&world]() {
    const EnergyTerms e = world.energy();
    return e.kineticTranslational + e.kineticRotational + e.bondElastic;
  };
  Ringdown r;
  r.start = stored();
  for (int step = 0; step < steps; ++step) EXPECT_EQ(world.step(), kStepOk) << world.statusMessage();
  EXPECT_EQ(world.bondCount(), 2);
  EXPECT_EQ(world.brokenBondCount(), 0);
  r.energyLost = r.start - stored();
  r.damping = world.energy().dissipatedBondDamping;
  return r;
}

TEST(BondEnergyBooks, DampingBookedIsTheEnergyLostAtEveryTimeStep) {
  // Fraction of critical 0.5 (the internode's): 4 ms of ring-down, the same at three steps.
  // Both laws, their block of both laws, the lane kernels and the general kernel.
  struct Case {
    BondLaw a, b;
    bool generalOnly;
    const char* name;
  };
  const Case cases[] = {{BondLaw::TimoshenkoBeam, BondLaw::TimoshenkoBeam, false, "beam"},
                        {BondLaw::ParallelBond, BondLaw::ParallelBond, false, "parallel"},
                        {BondLaw::TimoshenkoBeam, BondLaw::ParallelBond, false, "both laws"},
                        {BondLaw::TimoshenkoBeam, BondLaw::ParallelBond, true, "both laws, general kernel"}};
  for (const Case& c : cases) {
    for (const double dt : {1e-7, 2e-7, 4e-7}) {
      const int steps = static_cast<int>(std::lround(4e-4 / dt));
      const Ringdown r = ringdown(c.a, c.b, BondDampingConvention::FractionOfCritical, 0.5, dt, steps, c.generalOnly);
      const double gap = r.damping - r.energyLost;
      std::printf("[bond damping, %s] dt %.1e s: energy lost %.12e J, damping booked %.12e J, gap %.2e (of the lost)\n",
                  c.name, dt, r.energyLost, r.damping, gap / r.energyLost);
      // The dampers took the vibration's energy (the rest is the trio's rigid motion).
      EXPECT_GT(r.energyLost, 0.3 * r.start) << c.name;
      // What is left is of second order a step: the last step's dashpot loads taken with this
      // step's lever arms, the laws' own trapezoid error, Verlet's dt^2/(8 m) |F|^2 (measured
      // 4e-9 .. 2.5e-8 of the energy lost). The end-of-step rule F_d(t + dt) . du is off by
      // about zeta omega dt, 1e-3 .. 1e-2 here.
      EXPECT_LT(std::abs(gap), 1e-7 * r.energyLost) << c.name << " dt " << dt;
    }
  }
}

TEST(BondEnergyBooks, LocalDampingBookedIsTheEnergyLost) {
  // The other convention (alpha |elastic load| against each rate; the general kernel): a force
  // that flips sign with the rate, booked by the same trapezoid.
  for (const BondLaw law : {BondLaw::TimoshenkoBeam, BondLaw::ParallelBond}) {
    for (const double dt : {1e-7, 4e-7}) {
      const int steps = static_cast<int>(std::lround(4e-4 / dt));
      const Ringdown r = ringdown(law, law, BondDampingConvention::LocalForceFraction, 0.3, dt, steps, false);
      const double gap = r.damping - r.energyLost;
      std::printf("[local bond damping, law %d] dt %.1e s: energy lost %.12e J, damping booked %.12e J, gap %.2e\n",
                  static_cast<int>(law), dt, r.energyLost, r.damping, gap / r.energyLost);
      EXPECT_GT(r.energyLost, 0.1 * r.start);
      // Measured 1.5e-8 .. 2.4e-7 (the force jumps where a rate changes sign, inside a step).
      EXPECT_LT(std::abs(gap), 1e-6 * r.energyLost) << "law " << static_cast<int>(law) << " dt " << dt;
    }
  }
}

/// Two bonded spheres thrown apart (and shorn and spun): the bond (tension strength 3e5 Pa,
/// damping 0.5 of critical) breaks in its first stretch, and they fly apart without touching.
/// What they lost (kinetic + strain) must be the damping booked plus what the break took.
struct Breakup {
  double energyLost = 0.0, damping = 0.0, breakage = 0.0, start = 0.0;
  int broken = 0;
};

Breakup breakup(BondLaw law, double dt) {
  WorldDef def;
  def.materials.push_back(MaterialDef{"sphere", 1000.0, 1e9, 0.3});
  def.interactions.push_back(InteractionDef{0, 0, 0.5, 0.3, 0.0});
  def.templates.push_back(TemplateDef{"sphere", {SphereDef{Vec3::Zero(), kRadius}}, 0});
  for (int i = 0; i < 2; ++i)
    def.particles.push_back(ParticleDef{0, Vec3(2 * kRadius * i, 0, 0), Quat::Identity(), Vec3::Zero(), Vec3::Zero()});
  BondTypeDef b;
  b.name = "weak";
  b.law = law;
  b.youngsModulus = 1e9;
  b.poissonRatio = 0.3;
  b.dampingCoefficient = 0.5;
  b.maxTensileStress = 3e5;
  def.bondTypes.push_back(b);
  def.bonds.push_back(BondDef{0, 1, -1, -1, 0});
  def.gravity.setZero();
  def.timeStep = dt;
  World world(def);
  world.setParticleVelocity(0, Vec3(-0.5, 0.05, 0.0), Vec3(0.0, 0.0, 20.0));
  world.setParticleVelocity(1, Vec3(0.5, 0.0, -0.05), Vec3(10.0, 0.0, 0.0));
  const auto stored = [&world]() {
    const EnergyTerms e = world.energy();
    return e.kineticTranslational + e.kineticRotational + e.bondElastic;
  };
  Breakup r;
  r.start = stored();
  const int steps = static_cast<int>(std::lround(1e-4 / dt));
  for (int step = 0; step < steps; ++step) EXPECT_EQ(world.step(), kStepOk) << world.statusMessage();
  r.broken = world.brokenBondCount();
  EXPECT_EQ(world.energy().contactNormalElastic, 0.0);  // apart, not touching
  r.energyLost = r.start - stored();
  r.damping = world.energy().dissipatedBondDamping;
  r.breakage = world.energy().lostBondBreakage;
  return r;
}

TEST(BondEnergyBooks, BreakBooksTheLastHalfStep) {
  // The break takes U(t) - 1/2 W(t) (the strain energy where it last held, less its loads' work
  // over the half step after), booked to second order; the strain energy at the break alone was
  // off by about 1/2 F dx, first order in dt.
  for (const BondLaw law : {BondLaw::TimoshenkoBeam, BondLaw::ParallelBond}) {
    for (const double dt : {1e-7, 4e-7}) {
      const Breakup r = breakup(law, dt);
      ASSERT_EQ(r.broken, 1);
      const double gap = r.damping + r.breakage - r.energyLost;
      std::printf("[bond break, law %d] dt %.1e s: energy lost %.12e J, damping %.6e J, break %.6e J, gap %.2e (of the "
                  "break)\n",
                  static_cast<int>(law), dt, r.energyLost, r.damping, r.breakage, gap / r.breakage);
      EXPECT_GT(r.breakage, 1e-3 * r.start);
      // Measured 3e-8 .. 1.5e-7; the strain energy at the break alone, without the damping's
      // last half step, is off by about 1/2 F v dt, 0.1 of the break here.
      EXPECT_LT(std::abs(gap), 1e-6 * r.breakage) << "law " << static_cast<int>(law) << " dt " << dt;
    }
  }
}

}  // namespace
}  // namespace dem
