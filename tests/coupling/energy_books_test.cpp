// The DEM's energy books against the integrator (dem/contact_ledger.h, docs/energy.md, "What
// the books take from the integrator"): a sphere strikes a fixed analytic plane, no machine part,
// no gravity, so that the kinetic energy the sphere lost is all the contact's.
//
//  * Normal impact (e = 0.5, no friction): the books close to round-off (the ledger's residual),
//    and the booked normal damping equals the kinetic energy lost up to the energy the Hertz law
//    itself made (its trapezoid error), which falls as dt^2.
//  * Oblique sliding impact (mu = 0.3): the booked friction is >= 0 at every step and the same
//    to 1e-3 at three steps (before the trapezoid books it could be negative: docs/energy.md).
//    The Mindlin spring's own error shows as energy the contact law made, not in the residual.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "coupling/energy_ledger.h"
#include "coupling/simulation.h"
#include "coupling_test_util.h"

namespace {

using coupling::EnergyLedger;
using coupling::SimulationDef;
using dem::Vec3;

struct ImpactBooks {
  double kineticLost = 0.0;       ///< kinetic energy (both) before minus after (unit: J)
  double normalDamping = 0.0;     ///< booked (unit: J)
  double tangentialDamping = 0.0; ///< booked (unit: J)
  double friction = 0.0;          ///< booked (unit: J)
  double rolling = 0.0;           ///< booked (unit: J)
  double lawEnergy = 0.0;         ///< made by the contact law (unit: J)
  double residual = 0.0, relativeResidual = 0.0;
  double lowestFriction = 0.0;    ///< the least value the accumulated friction took (unit: J)
  int contactSteps = 0;
};

/// A 5 mm sphere (1000 kg/m^3, E = 1e7 Pa) strikes the plane z = 0 with velocity v0 and leaves
/// it; the run ends 3 ms later. mu: the friction coefficient with the plane; rolling friction 0.
ImpactBooks planeImpact(double dt, const Vec3& v0, double mu, bool allowAttractive) {
  SimulationDef def;
  def.world = coupling::test::makeWorldDef(5e-3, 1000.0, 1e7, dt, Vec3::Zero(), 0.0);
  def.world.interactions[1].friction = mu;
  def.world.allowAttractiveNormalForce = allowAttractive;
  def.machine.gravity = Vec3::Zero();
  dem::ParticleDef particle;
  particle.position = Vec3(0, 0, 5e-3 + 1e-5);
  particle.velocity = v0;
  def.world.particles.push_back(particle);
  dem::WallDef plane;
  plane.name = "plane";
  plane.isPlane = true;
  plane.material = 1;
  def.world.walls.push_back(plane);
  coupling::Simulation sim(def);
  ImpactBooks b;
  const EnergyLedger start = sim.energyLedger();
  while (sim.time() < 3e-3) {
    EXPECT_EQ(sim.advance(), dem::kStepOk) << sim.statusMessage();
    if (sim.world().wallContactCount() > 0) ++b.contactSteps;
    b.lowestFriction = std::min(b.lowestFriction, sim.energyLedger().dissipatedFriction);
  }
  const EnergyLedger l = sim.energyLedger();
  EXPECT_EQ(sim.world().wallContactCount(), 0);  // the sphere has left the plane
  b.kineticLost = (start.particleKineticTranslational + start.particleKineticRotational) -
                  (l.particleKineticTranslational + l.particleKineticRotational);
  b.normalDamping = l.dissipatedNormalDamping;
  b.tangentialDamping = l.dissipatedTangentialDamping;
  b.friction = l.dissipatedFriction;
  b.rolling = l.dissipatedRollingFriction;
  b.lawEnergy = l.contactLawEnergy - sim.referenceLedger().contactLawEnergy;
  b.residual = l.residual;
  b.relativeResidual = l.relativeResidual;
  return b;
}

TEST(CouplingEnergyBooks, NormalImpactBooksCloseAndDampingIsTheKineticEnergyLost) {
  for (const bool attractive : {false, true}) {
    const ImpactBooks coarse = planeImpact(5e-6, Vec3(0, 0, -0.6), 0.0, attractive);
    const ImpactBooks fine = planeImpact(1.25e-6, Vec3(0, 0, -0.6), 0.0, attractive);
    for (const ImpactBooks* b : {&coarse, &fine}) {
      std::printf("[normal impact%s] %d steps per contact: kinetic energy lost %.9e J, normal damping %.9e J, "
                  "made by the Hertz law %.2e J, residual %.2e J (%.2e)\n",
                  attractive ? ", attractive" : "", b->contactSteps, b->kineticLost, b->normalDamping, b->lawEnergy,
                  b->residual, b->relativeResidual);
      EXPECT_GT(b->kineticLost, 0.5 * 0.5 * 1e-6);  // e = 0.5 takes 3/4 of ~0.1 mJ
      // The books close: what is left is the round-off of the sums (and the dt^2/(8 m) F^2
      // term of Verlet's kinetic energy, 0 once the force is 0 again).
      EXPECT_LT(std::abs(b->relativeResidual), 1e-9);
      EXPECT_EQ(b->friction, 0.0);
      EXPECT_EQ(b->tangentialDamping, 0.0);
    }
    // The damping booked is the kinetic energy lost but for the Hertz law's own trapezoid error,
    // second order: 4x finer, >= 10x smaller.
    const double coarseGap = std::abs(coarse.normalDamping - coarse.kineticLost);
    const double fineGap = std::abs(fine.normalDamping - fine.kineticLost);
    EXPECT_NEAR(coarse.normalDamping - coarse.kineticLost, coarse.lawEnergy, 1e-9 * coarse.kineticLost);
    EXPECT_LT(fineGap, coarseGap / 10.0);
    EXPECT_LT(fineGap, 1e-4 * fine.kineticLost);
  }
}

TEST(CouplingEnergyBooks, ObliqueSlidingImpactBooksFrictionThatIsPositiveAndConverges) {
  const Vec3 v0(0.5, 0.0, -0.6);  // slides throughout: mu (1 + e) v_n < v_t (2/7 of it rolls)
  double booked[3];
  const double steps[3] = {4e-6, 2e-6, 1e-6};
  for (int k = 0; k < 3; ++k) {
    const ImpactBooks b = planeImpact(steps[k], v0, 0.3, false);
    std::printf("[oblique impact] dt %.0e s, %d steps per contact: kinetic energy lost %.9e J, normal damping %.6e J, "
                "tangential damping %.3e J, friction %.9e J (least %.2e J), made by the contact law %.2e J, residual "
                "%.2e (%.2e)\n",
                steps[k], b.contactSteps, b.kineticLost, b.normalDamping, b.tangentialDamping, b.friction,
                b.lowestFriction, b.lawEnergy, b.residual, b.relativeResidual);
    EXPECT_GE(b.lowestFriction, 0.0);
    EXPECT_GT(b.friction, 0.05 * b.kineticLost);
    // The Mindlin spring's own error (its stiffness changes with the overlap) is energy the
    // tangential law made, counted with the contact laws' (docs/energy.md): 4.7e-3 of the
    // kinetic energy lost at every dt (the law's, not the integrator's; it was the residual
    // before its spring's work was booked). What is left in the residual is the integrator's:
    // measured 4.2e-6, 2.2e-6, 1.1e-6 (the last step's loads with this step's lever arms).
    EXPECT_NEAR(b.lawEnergy, 4.7e-3 * b.kineticLost, 0.2e-3 * b.kineticLost);
    EXPECT_LT(std::abs(b.relativeResidual), 1e-5);
    booked[k] = b.friction;
  }
  // Converges: the three agree to 1e-3 (measured: 1e-7, then 7e-4 of the friction).
  const double firstChange = std::abs(booked[1] - booked[0]), secondChange = std::abs(booked[2] - booked[1]);
  std::printf("[oblique impact] friction changes %.2e J, then %.2e J\n", firstChange, secondChange);
  EXPECT_LT(firstChange, 1e-3 * booked[2]);
  EXPECT_LT(secondChange, 1e-3 * booked[2]);
}

}  // namespace
