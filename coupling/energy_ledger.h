// The energy ledger of a coupled run (model.md §8; every term, its source and its sign in
// docs/energy.md). All terms in J. Stored terms are values now; dissipated and work terms are
// accumulated since the dem::World and the machine::Machine were created.
//
//   total    = particles' kinetic (translation + rotation) + particles' potential
//            + strain in contacts (normal + tangential springs) + strain in intact bonds
//            + all dissipation so far (contact normal and tangential dashpots, Coulomb sliding,
//              rolling friction, bond dashpots, strain energy lost at bond breaks)
//            + kinetic + potential energy of the dynamic machine bodies
//            + the energy particles carried out of the domain (kinetic, potential and bond
//              strain of each particle taken out, at the step it left)
//   residual = (total - reference total) - (work input by the kinematic drives since the
//              reference) - (work of walls bound to no body since the reference)
//              - (energy the contact laws made since the reference: contactLawEnergy)
//
// The work each bound body does on the particles (dem wallWork) is an exchange inside the
// system: it moves energy between a body and the particles and is listed, not added.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "coupling/wall_binding.h"
#include "dem/dem.h"
#include "machine/machine.h"

namespace coupling {

/// One machine body's entry in the ledger.
struct BodyEnergy {
  std::string name;                                      ///< BodyDef::name
  machine::MotionType motion = machine::MotionType::Static;  ///< static, kinematic or dynamic
  double kinetic = 0.0;          ///< 1/2 m v^2 + 1/2 w.I w (dynamic bodies; else 0)
  double potential = 0.0;        ///< -m g.x_com (dynamic bodies; else 0)
  double workOnParticles = 0.0;  ///< dem::World::wallWork of its wall: work done BY the body ON the
                                 ///< particles since creation (> 0: the body pushed them along); 0 if unbound
  double driveWork = 0.0;        ///< machine::Machine::driveWork: work done by the drive on the body
                                 ///< (kinematic bodies; else 0); > 0: the drive put energy in
};

/// The ledger at one instant (unit: J unless stated).
struct EnergyLedger {
  double time = 0.0;                       ///< machine time (unit: s)
  // ---- particles (dem::World::energy) ----
  double particleKineticTranslational = 0.0;  ///< sum 1/2 m v^2, stored now
  double particleKineticRotational = 0.0;     ///< sum 1/2 w.L about each COM, stored now
  double particlePotential = 0.0;          ///< -sum m g.x (zero at the world origin), stored now
  double contactNormalStrain = 0.0;        ///< Hertz springs, stored now
  double contactTangentialStrain = 0.0;    ///< Mindlin springs, stored now
  double bondStrain = 0.0;                 ///< intact bonds, stored now
  double dissipatedNormalDamping = 0.0;    ///< contact normal dashpots, accumulated (>= 0)
  double dissipatedTangentialDamping = 0.0;///< contact tangential dashpots, accumulated (>= 0)
  double dissipatedFriction = 0.0;         ///< Coulomb sliding, accumulated (>= 0)
  double dissipatedRollingFriction = 0.0;  ///< rolling-friction torques, accumulated
  double dissipatedBondDamping = 0.0;      ///< bond dashpots (the trapezoid of their loads), accumulated
  /// strain energy of bonds where they last held, less their loads' work over the half step to
  /// the break (docs/energy.md), accumulated
  double lostBondBreakage = 0.0;
  /// Energy of the particles taken out of the domain (kinetic + potential + their bonds'
  /// strain when they left), accumulated: it left the system, like heat, but is not heat.
  double carriedOutOfDomain = 0.0;
  double workByWalls = 0.0;                ///< work of all walls on the particles (dem), accumulated
  double workByUnboundWalls = 0.0;         ///< part of workByWalls done by walls bound to no body
  /// Contact normal and tangential strain + the work of the Hertz forces and the Mindlin
  /// springs on the particles (dem contactElasticWork) + the friction: its change since the
  /// reference is the energy the contact laws made beyond the work of their forces (> 0:
  /// made), an input like a drive's work (docs/energy.md, "Energy made by the contact laws").
  double contactLawEnergy = 0.0;
  // ---- machine bodies, indexed by machine::BodyIndex ----
  std::vector<BodyEnergy> bodies;          ///< one per machine body, indexed by machine::BodyIndex
  double bodyKinetic = 0.0;                ///< sum over bodies
  double bodyPotential = 0.0;              ///< sum over bodies
  double driveWork = 0.0;                  ///< sum of driveWork over kinematic bodies
  // ---- balance ----
  double stored = 0.0;      ///< kinetic + potential + strain of particles and bodies
  double dissipated = 0.0;  ///< sum of the dissipated and lost terms
  double total = 0.0;       ///< stored + dissipated + carriedOutOfDomain
  double referenceTotal = 0.0;  ///< total of the reference ledger (the run's start)
  /// (total - referenceTotal) - (driveWork - reference driveWork) - (workByUnboundWalls -
  /// reference workByUnboundWalls) - (contactLawEnergy - its reference): energy created (> 0) or
  /// lost (< 0) by the integrator's numerics.
  double residual = 0.0;
  /// Scale of the energy that moved since the reference: sum over bodies of |workOnParticles
  /// change| + sum over kinematic bodies of |driveWork change| + |workByUnboundWalls change|
  /// + (dissipated - reference dissipated) + (carriedOutOfDomain - its reference) (docs/energy.md).
  double energyExchanged = 0.0;
  /// residual / energyExchanged; 0 when both are 0, +-infinity when only the residual is not.
  double relativeResidual = 0.0;
};

/// The ledger of `world` and `machine` now. `bindings` says which wall belongs to which body.
/// `reference` is the ledger at the start of the run (its total and work terms are the
/// zero of the residual); nullptr makes this ledger its own reference (residual 0).
EnergyLedger computeEnergyLedger(const dem::World& world, const machine::Machine& machine,
                                 std::span<const WallBinding> bindings, const EnergyLedger* reference);

}  // namespace coupling
