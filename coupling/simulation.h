// The coupled run: a dem::World of particles and a machine::Machine of rigid parts, each part
// whose mesh the particles touch bound to a DEM wall, forces passing both ways (model.md §8).
//
// One advance() is one machine step of H = n dt (dt: the DEM step, n =
// demStepsPerMachineStep), in this order (docs/coupling.md, "The loop" and "Timing"):
//   1  every bound body's state at T (pose of the body frame, velocities)
//   2  the wrench of the particles on each body, predicted for the coming step from the last
//      two step-averages of the DEM wrench (WrenchPrediction), applied to the machine
//   3  machine.step(H): the bodies move to T + H
//   4  for s = 1..n: each wall is placed on the body's motion at T + s dt (interpolated between
//      the states at T and T + H; exactly the body's state at T + H for s = n), the DEM steps
//      once (it evaluates its forces at the end of its step, with the wall where the body is
//      then), and the wall wrenches are summed
//   5  the step-average of the wrench (force; torque about the centre of mass) is kept
// With SimulationDef::wallDampingMass = Body each dynamic body's wall gets its mass model
// (dem::WallMassModel: a hinge's at creation, a free body's with every placement in 4).
// Between calls the DEM and the machine stand at the same time, with every wall exactly at
// its body's pose.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "coupling/energy_ledger.h"
#include "coupling/error.h"
#include "coupling/wall_binding.h"
#include "dem/dem.h"
#include "dem/types.h"
#include "machine/machine.h"
#include "machine/types.h"

namespace coupling {

/// One machine part of a coupled run.
struct PartDef {
  machine::BodyDef body;   ///< the rigid part (mesh, motion, mass, joint), as machine::Machine takes it
  /// Whether the particles touch it: then its mesh becomes a DEM wall (makeWallDef) bound to
  /// the body. false: a body of the machine only (e.g. a counterweight without a mesh).
  bool coupled = true;
  int wallMaterial = 0;    ///< coupled parts: index into SimulationDef::world.materials
};

/// How the wrench for the coming machine step is taken from the DEM's past wrenches.
enum class WrenchPrediction {
  /// Linear extrapolation of the last two step-averages to the time the body's integrator
  /// wants it (mid-step for velocity Verlet and prescribed motion, step start for
  /// semi-implicit Euler): second order in H. The default.
  Extrapolated,
  /// The last step-average as it is: a lag of about H/2 (first order), kept for comparison.
  HoldPrevious,
};

/// Everything a coupled run needs at creation.
struct SimulationDef {
  /// The particle system. Walls for the coupled parts are appended to `world.walls` (named
  /// after the bodies); walls already there stay fixed at their initialPose, bound to nothing.
  /// world.timeStep is the DEM step dt (unit: s).
  dem::WorldDef world;
  /// Gravity and solver settings of the machine; gravity must equal world.gravity.
  machine::MachineDef machine;
  /// The machine parts, added in this order: parts[i] is machine::BodyIndex i.
  std::vector<PartDef> parts;
  /// n >= 1: DEM steps per machine step, H = n dt (sub-cycling; docs/coupling.md).
  int demStepsPerMachineStep = 1;
  WrenchPrediction wrenchPrediction = WrenchPrediction::Extrapolated;
  /// The mass a dynamic body opposes to the damping of its wall's contacts: its effective mass
  /// at the contact (Body, the default) or infinite (Infinite, EDEM's reading). Static and
  /// kinematic bodies are infinitely heavy either way.
  WallDampingMass wallDampingMass = WallDampingMass::Body;
};

/// Force and torque of the particles on one body (unit: N, N m; world frame; torque about the
/// body's centre of mass at the instant the accessor names).
struct BodyWrench {
  dem::Vec3 force = dem::Vec3::Zero();
  dem::Vec3 torque = dem::Vec3::Zero();
};

/// Wall-clock time spent in the parts of advance(), accumulated (unit: s).
struct CouplingProfile {
  double machine = 0.0;     ///< machine::Machine::step
  double dem = 0.0;         ///< dem::World::step (its stages: dem::World::profile)
  double coupling = 0.0;    ///< states, prediction, wall placement, wrench sums
  int64_t advanceCount = 0; ///< advance() calls so far
};

/// A coupled run. Owns its dem::World and machine::Machine; not copyable.
class Simulation {
 public:
  /// Builds the machine from def.parts, the walls of the coupled parts from their meshes in
  /// the body frame, then the DEM world. Throws CouplingError (all problems of `def` found,
  /// one per line), dem::DefinitionError or machine::MachineError (from the two modules).
  explicit Simulation(const SimulationDef& def);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// One machine step of machineTimeStep() = n DEM steps (file comment). Returns the OR of the
  /// dem::StepStatus flags of the DEM steps (dem::kStepOk when fine); never throws. The first
  /// call takes the energy reference (referenceLedger) before it moves anything.
  uint32_t advance();
  /// advance() until time() >= endTime - H/2; stops early at the first step whose status is not
  /// dem::kStepOk and returns that status.
  uint32_t advanceTo(double endTime);

  double time() const;              ///< machine time = DEM time (unit: s)
  double demTimeStep() const;       ///< dt (unit: s)
  double machineTimeStep() const;   ///< H = n dt (unit: s)
  int demStepsPerMachineStep() const;
  /// Explanation of the last non-ok DEM status (dem::World::statusMessage).
  std::string statusMessage() const;

  /// The particle system, read only.
  const dem::World& world() const;
  /// The particle system, writable: for set-up before the first advance() (e.g. particle
  /// velocities); changes then are part of the energy reference. Moving a bound wall through it
  /// breaks the coupling (advance() places the walls again).
  dem::World& worldUnchecked();
  /// The machine, read only (it is stepped by advance() only).
  const machine::Machine& machine() const;

  /// The bound bodies and their walls, in the order of def.parts (coupled ones only).
  std::span<const WallBinding> bindings() const;
  /// The binding of `body`, or nullptr if it is not coupled.
  const WallBinding* bindingOf(machine::BodyIndex body) const;

  /// The particles' wrench on `body` averaged over the DEM steps of the last advance() (what a
  /// load cell on the part reads; zero for an unbound body). Torque about the centre of mass
  /// where it is now (at time()).
  BodyWrench measuredWrench(machine::BodyIndex body) const;
  /// The wrench handed to the machine for the last machine step (the prediction of
  /// WrenchPrediction from measured wrenches; machine::Machine::lastAppliedForce/Torque too).
  /// Torque about the centre of mass at the start of that step.
  BodyWrench appliedWrench(machine::BodyIndex body) const;

  /// Time spent per part of the loop.
  const CouplingProfile& profile() const;

  /// The ledger now, balanced against the reference.
  EnergyLedger energyLedger() const;
  /// The ledger at the start of the first advance() (or now, before it).
  EnergyLedger referenceLedger() const;

  /// Checkpoint (docs/coupling.md, "Checkpoint"): the DEM world's and the machine's states
  /// (dem/world_checkpoint.h, machine::Machine::saveState) and the coupling's own (each
  /// binding's last two step-averaged wrenches and the one applied, the energy reference,
  /// the advance count) as one byte blob. Saved between two advance() calls.
  std::vector<uint8_t> saveState() const;
  /// Puts a saveState blob into this Simulation, built from the same SimulationDef: it then
  /// advances bit-identically to the one that was saved. Throws CouplingError (or the module's
  /// dem::CheckpointError / machine::MachineError) and leaves the Simulation as it was if the
  /// blob is not one, is corrupted, or does not fit.
  void restoreState(std::span<const uint8_t> blob);

 private:
  struct BindingState;
  void takeReferenceIfNeeded();

  machine::Machine m_machine;
  std::unique_ptr<dem::World> m_world;
  std::vector<WallBinding> m_bindings;
  std::vector<BindingState> m_bindingStates;   // parallel to m_bindings
  std::vector<int> m_bindingOfBody;            // per body: index into m_bindings or -1
  int m_substeps = 1;
  double m_machineStep = 0.0;
  WrenchPrediction m_prediction = WrenchPrediction::Extrapolated;
  bool m_hasReference = false;
  EnergyLedger m_reference;
  CouplingProfile m_profile;
};

}  // namespace coupling
