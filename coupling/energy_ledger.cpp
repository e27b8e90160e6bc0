// The energy ledger: gathers the DEM's and the machine's terms and balances them.
#include "coupling/energy_ledger.h"

#include <cmath>
#include <limits>

namespace coupling {

EnergyLedger computeEnergyLedger(const dem::World& world, const machine::Machine& machine,
                                 std::span<const WallBinding> bindings, const EnergyLedger* reference) {
  EnergyLedger l;
  l.time = machine.time();

  // Particles: stored terms now, dissipated and work terms accumulated by the DEM.
  const dem::EnergyTerms e = world.energy();
  l.particleKineticTranslational = e.kineticTranslational;
  l.particleKineticRotational = e.kineticRotational;
  l.particlePotential = e.potentialGravity;
  l.contactNormalStrain = e.contactNormalElastic;
  l.contactTangentialStrain = e.contactTangentialElastic;
  l.bondStrain = e.bondElastic;
  l.dissipatedNormalDamping = e.dissipatedNormalDamping;
  l.dissipatedTangentialDamping = e.dissipatedTangentialDamping;
  l.dissipatedFriction = e.dissipatedFriction;
  l.dissipatedRollingFriction = e.dissipatedRollingFriction;
  l.dissipatedBondDamping = e.dissipatedBondDamping;
  l.lostBondBreakage = e.lostBondBreakage;
  l.carriedOutOfDomain = e.carriedOutOfDomain;
  l.workByWalls = e.workByWalls;
  // Both laws: each's strain + its forces' work on the particles (+ for the tangential law the
  // friction its springs' slip dissipated); constant for laws that make no energy.
  l.contactLawEnergy = e.contactNormalElastic + e.contactTangentialElastic + e.contactElasticWork + e.dissipatedFriction;

  // Bodies: energies and drive work from the machine, the work on the particles from the wall.
  const int bodyCount = machine.bodyCount();
  l.bodies.resize(static_cast<size_t>(bodyCount));
  double boundWallWork = 0.0;
  for (int b = 0; b < bodyCount; ++b) {
    BodyEnergy& be = l.bodies[static_cast<size_t>(b)];
    be.name = machine.bodyName(b);
    be.motion = machine.motionType(b);
    be.kinetic = machine.kineticEnergy(b);
    be.potential = machine.potentialEnergy(b);
    if (be.motion == machine::MotionType::Kinematic) be.driveWork = machine.driveWork(b);
    l.bodyKinetic += be.kinetic;
    l.bodyPotential += be.potential;
    l.driveWork += be.driveWork;
  }
  for (const WallBinding& binding : bindings) {
    const double work = world.wallWork(binding.wall);
    l.bodies.at(static_cast<size_t>(binding.body)).workOnParticles += work;
    boundWallWork += work;
  }
  l.workByUnboundWalls = l.workByWalls - boundWallWork;

  // Balance.
  l.stored = l.particleKineticTranslational + l.particleKineticRotational + l.particlePotential +
             l.contactNormalStrain + l.contactTangentialStrain + l.bondStrain + l.bodyKinetic + l.bodyPotential;
  l.dissipated = l.dissipatedNormalDamping + l.dissipatedTangentialDamping + l.dissipatedFriction +
                 l.dissipatedRollingFriction + l.dissipatedBondDamping + l.lostBondBreakage;
  l.total = l.stored + l.dissipated + l.carriedOutOfDomain;

  const EnergyLedger& ref = reference ? *reference : l;
  l.referenceTotal = ref.total;
  const double driveInput = l.driveWork - ref.driveWork;
  const double unboundInput = l.workByUnboundWalls - ref.workByUnboundWalls;
  l.residual = (l.total - ref.total) - driveInput - unboundInput - (l.contactLawEnergy - ref.contactLawEnergy);

  // Energy exchanged: what went through the works and into dissipation since the reference.
  double exchanged =
      std::abs(unboundInput) + (l.dissipated - ref.dissipated) + (l.carriedOutOfDomain - ref.carriedOutOfDomain);
  for (int b = 0; b < bodyCount; ++b) {
    const size_t i = static_cast<size_t>(b);
    const double refWall = i < ref.bodies.size() ? ref.bodies[i].workOnParticles : 0.0;
    const double refDrive = i < ref.bodies.size() ? ref.bodies[i].driveWork : 0.0;
    exchanged += std::abs(l.bodies[i].workOnParticles - refWall) + std::abs(l.bodies[i].driveWork - refDrive);
  }
  l.energyExchanged = exchanged;
  if (exchanged > 0.0) {
    l.relativeResidual = l.residual / exchanged;
  } else if (l.residual == 0.0) {
    l.relativeResidual = 0.0;
  } else {
    l.relativeResidual = std::copysign(std::numeric_limits<double>::infinity(), l.residual);
  }
  return l;
}

}  // namespace coupling
