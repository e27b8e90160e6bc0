// coupling::Simulation: set-up of the coupled run and the co-simulation loop (header comment;
// derivation of the timing scheme in docs/coupling.md).
#include "coupling/simulation.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "coupling/simulation_binding_state.h"

namespace coupling {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string vecText(const dem::Vec3& v) {
  std::ostringstream out;
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

std::string partItem(size_t index, const std::string& name) {
  std::ostringstream out;
  out << "parts[" << index << "] (body \"" << name << "\")";
  return out.str();
}

// Every problem of the coupling's own fields, one per line (the modules check theirs).
void validateSimulationDef(const SimulationDef& def) {
  std::vector<std::string> problems;
  auto add = [&](const std::string& line) { problems.push_back(line); };
  if (def.demStepsPerMachineStep < 1) {
    add("simulation: demStepsPerMachineStep = " + std::to_string(def.demStepsPerMachineStep) +
        ": must be an integer >= 1 (machine step = n DEM steps)");
  }
  if (def.world.gravity != def.machine.gravity) {
    add("simulation: world.gravity = " + vecText(def.world.gravity) + " m/s^2 and machine.gravity = " +
        vecText(def.machine.gravity) + " m/s^2: must be equal (one gravity for particles and bodies)");
  }
  const int materialCount = static_cast<int>(def.world.materials.size());
  for (size_t i = 0; i < def.parts.size(); ++i) {
    const PartDef& part = def.parts[i];
    if (!part.coupled) continue;
    const std::string item = partItem(i, part.body.name);
    if (part.wallMaterial < 0 || part.wallMaterial >= materialCount) {
      add(item + ": wallMaterial = " + std::to_string(part.wallMaterial) + ": must name one of the " +
          std::to_string(materialCount) + " world materials (0.." + std::to_string(materialCount - 1) + ")");
    }
    if (part.body.mesh.triangles.empty()) {
      add(item + ": coupled = true but mesh has 0 triangles: a part the particles touch needs a triangle mesh "
          "(or set coupled = false)");
    }
    for (const dem::WallDef& wall : def.world.walls) {
      if (wall.name == part.body.name) {
        add(item + ": name \"" + part.body.name + "\" is also the name of a wall in world.walls: the wall of a "
            "coupled part takes the body's name, which must be unique among the walls");
      }
    }
    for (size_t k = 0; k < i; ++k) {
      if (def.parts[k].coupled && def.parts[k].body.name == part.body.name) {
        add(item + ": name \"" + part.body.name + "\" is also the name of parts[" + std::to_string(k) +
            "]: coupled parts need unique names (their walls are named after them)");
      }
    }
  }
  if (!problems.empty()) {
    std::string message;
    for (size_t k = 0; k < problems.size(); ++k) message += (k ? "\n" : "") + problems[k];
    throw CouplingError(message);
  }
}

}  // namespace

// The definition is checked before the machine is built from it (comma operator in the
// initializer: validateSimulationDef throws, or the machine gets def.machine).
Simulation::Simulation(const SimulationDef& def) : m_machine((validateSimulationDef(def), def.machine)) {
  m_substeps = def.demStepsPerMachineStep;
  m_prediction = def.wrenchPrediction;

  // Machine parts first: a dynamic body's frame (centre of mass, principal axes) is known only
  // once the machine has its mass properties.
  dem::WorldDef worldDef = def.world;
  std::vector<BodyIntegration> integration;
  for (const PartDef& part : def.parts) {
    m_machine.addBody(part.body);
    integration.push_back(bodyIntegration(part.body));
  }
  m_bindingOfBody.assign(def.parts.size(), -1);
  for (size_t i = 0; i < def.parts.size(); ++i) {
    if (!def.parts[i].coupled) continue;
    const machine::BodyIndex body = static_cast<machine::BodyIndex>(i);
    worldDef.walls.push_back(makeWallDef(m_machine, body, def.parts[i].wallMaterial));
    WallBinding binding;
    binding.body = body;
    binding.wall = dem::WallId{static_cast<int>(worldDef.walls.size()) - 1};
    binding.integration = integration[i];
    binding.inertia = bodyInertia(m_machine, body, def.wallDampingMass);
    m_bindingOfBody[i] = static_cast<int>(m_bindings.size());
    m_bindings.push_back(binding);
  }
  m_world = std::make_unique<dem::World>(worldDef);
  // A hinge's mass model is fixed (its pivot and axis do not move); a free body's follows its
  // pose and is set with every placement of its wall (advance).
  for (const WallBinding& binding : m_bindings) {
    dem::WallMassModel model;
    if (wallMassModelAt(binding.inertia, bodyState(m_machine, binding.body), model)) {
      m_world->setWallMassModel(binding.wall, model);
    }
  }
  m_bindingStates.resize(m_bindings.size());
  m_machineStep = m_substeps * m_world->timeStep();
}

Simulation::~Simulation() = default;

void Simulation::takeReferenceIfNeeded() {
  if (m_hasReference) return;
  m_reference = computeEnergyLedger(*m_world, m_machine, m_bindings, nullptr);
  m_hasReference = true;
}

uint32_t Simulation::advance() {
  const Clock::time_point begin = Clock::now();
  double machineSeconds = 0.0, demSeconds = 0.0;
  takeReferenceIfNeeded();
  const int n = m_substeps;
  const double h = m_machineStep;
  const size_t bindingCount = m_bindings.size();

  // 1. Body states at T.
  for (size_t b = 0; b < bindingCount; ++b) m_bindingStates[b].start = bodyState(m_machine, m_bindings[b].body);

  // 2. Wrench for the coming machine step. The last step-average W1 belongs to the DEM
  //    steps T - H + s dt (s = 1..n): its centre is T - H (n - 1)/(2n). Extrapolated linearly
  //    with the one before (W0, H earlier) to the time the body's integrator wants: T + H/2 for
  //    velocity Verlet and prescribed motion (the wrench held over [T, T+H] then stands for its
  //    mean), T for semi-implicit Euler (whose kick at T is the whole step's). Derivation in
  //    docs/coupling.md.
  //    Both torques are taken about the same point, the centre of mass at T (where the machine
  //    puts the force for the whole step): then the moment about any fixed point handed to the
  //    machine is the same extrapolation of the DEM's moments about that point, and the angular
  //    impulses telescope to the DEM's as the forces do (docs/coupling.md, "Momentum").
  for (size_t b = 0; b < bindingCount; ++b) {
    BindingState& st = m_bindingStates[b];
    double lead = 0.0;  // (target time - centre of W1) / H
    if (m_prediction == WrenchPrediction::Extrapolated) {
      const double centreLag = (n - 1) / (2.0 * n);
      lead = (m_bindings[b].integration == BodyIntegration::SemiImplicitEuler) ? centreLag : centreLag + 0.5;
    }
    const dem::Vec3 centre = st.start.pose.position;
    const dem::Vec3 lastTorque = st.last.torque + (st.lastCentre - centre).cross(st.last.force);
    const dem::Vec3 previousTorque = st.previous.torque + (st.previousCentre - centre).cross(st.previous.force);
    st.applied.force = st.last.force + lead * (st.last.force - st.previous.force);
    st.applied.torque = lastTorque + lead * (lastTorque - previousTorque);
    m_machine.applyForceTorque(m_bindings[b].body, st.applied.force, st.applied.torque);
  }

  // 3. The machine steps to T + H.
  Clock::time_point t0 = Clock::now();
  m_machine.step(h);
  machineSeconds += secondsSince(t0);

  // 4. Body states at T + H. A semi-implicit Euler body reports the mean velocity of the step
  //    (v at T + H/2): the wall gets v(T) ~ (v_rep(T) + v_rep(T+H))/2 at the start and
  //    v(T+H) ~ v_rep(T+H) + (v_rep(T+H) - v_rep(T))/2 at the end (second order).
  for (size_t b = 0; b < bindingCount; ++b) {
    BindingState& st = m_bindingStates[b];
    st.end = bodyState(m_machine, m_bindings[b].body);
    st.sum = BodyWrench{};
    if (m_bindings[b].integration == BodyIntegration::SemiImplicitEuler) {
      const dem::Vec3 v0 = st.start.linearVelocity, v1 = st.end.linearVelocity;
      const dem::Vec3 w0 = st.start.angularVelocity, w1 = st.end.angularVelocity;
      st.start.linearVelocity = 0.5 * (v0 + v1);
      st.start.angularVelocity = 0.5 * (w0 + w1);
      st.end.linearVelocity = 1.5 * v1 - 0.5 * v0;
      st.end.angularVelocity = 1.5 * w1 - 0.5 * w0;
    }
  }

  // 5. DEM sub-steps: the wall at the body's motion at the end of each DEM step (the DEM
  //    evaluates its forces there), the wrench summed.
  //    The DEM's torque is about the wall-frame origin, the body's centre of mass at that DEM
  //    step; it is moved to the centre of mass at T + H before it is summed.
  uint32_t status = dem::kStepOk;
  for (int s = 1; s <= n; ++s) {
    for (size_t b = 0; b < bindingCount; ++b) {
      BindingState& st = m_bindingStates[b];
      if (m_machine.motionType(m_bindings[b].body) == machine::MotionType::Static) continue;
      const RigidState placed =
          s == n ? st.end : interpolateRigidMotion(st.start, st.end, h, static_cast<double>(s) / n);
      setWallState(*m_world, m_bindings[b].wall, placed);
      if (m_bindings[b].inertia.kind == BodyInertia::Kind::Free) {
        dem::WallMassModel model;
        wallMassModelAt(m_bindings[b].inertia, placed, model);
        m_world->setWallMassModel(m_bindings[b].wall, model);
      }
    }
    t0 = Clock::now();
    status |= m_world->step();
    demSeconds += secondsSince(t0);
    for (size_t b = 0; b < bindingCount; ++b) {
      BindingState& st = m_bindingStates[b];
      const dem::WallWrench& w = m_world->wallWrench(m_bindings[b].wall);
      const dem::Vec3 wallOrigin = m_world->wallPose(m_bindings[b].wall).position;
      st.sum.force += w.force;
      st.sum.torque += w.torque + (wallOrigin - st.end.pose.position).cross(w.force);
    }
  }

  // 6. Step-averages for the next prediction.
  for (size_t b = 0; b < bindingCount; ++b) {
    BindingState& st = m_bindingStates[b];
    st.previous = st.last;
    st.previousCentre = st.lastCentre;
    st.last.force = st.sum.force / n;
    st.last.torque = st.sum.torque / n;
    st.lastCentre = st.end.pose.position;
  }
  m_profile.machine += machineSeconds;
  m_profile.dem += demSeconds;
  m_profile.coupling += secondsSince(begin) - machineSeconds - demSeconds;
  ++m_profile.advanceCount;
  return status;
}

uint32_t Simulation::advanceTo(double endTime) {
  while (time() < endTime - 0.5 * m_machineStep) {
    const uint32_t status = advance();
    if (status != dem::kStepOk) return status;
  }
  return dem::kStepOk;
}

double Simulation::time() const { return m_machine.time(); }
double Simulation::demTimeStep() const { return m_world->timeStep(); }
double Simulation::machineTimeStep() const { return m_machineStep; }
int Simulation::demStepsPerMachineStep() const { return m_substeps; }
std::string Simulation::statusMessage() const { return m_world->statusMessage(); }

const dem::World& Simulation::world() const { return *m_world; }
dem::World& Simulation::worldUnchecked() { return *m_world; }
const machine::Machine& Simulation::machine() const { return m_machine; }

const CouplingProfile& Simulation::profile() const { return m_profile; }
std::span<const WallBinding> Simulation::bindings() const { return m_bindings; }
const WallBinding* Simulation::bindingOf(machine::BodyIndex body) const {
  if (body < 0 || body >= static_cast<int>(m_bindingOfBody.size())) return nullptr;
  const int index = m_bindingOfBody[static_cast<size_t>(body)];
  return index < 0 ? nullptr : &m_bindings[static_cast<size_t>(index)];
}

BodyWrench Simulation::measuredWrench(machine::BodyIndex body) const {
  const WallBinding* binding = bindingOf(body);
  if (!binding) return BodyWrench{};
  return m_bindingStates[static_cast<size_t>(binding - m_bindings.data())].last;
}
BodyWrench Simulation::appliedWrench(machine::BodyIndex body) const {
  const WallBinding* binding = bindingOf(body);
  if (!binding) return BodyWrench{};
  return m_bindingStates[static_cast<size_t>(binding - m_bindings.data())].applied;
}

EnergyLedger Simulation::energyLedger() const {
  if (!m_hasReference) return computeEnergyLedger(*m_world, m_machine, m_bindings, nullptr);
  return computeEnergyLedger(*m_world, m_machine, m_bindings, &m_reference);
}
EnergyLedger Simulation::referenceLedger() const {
  return m_hasReference ? m_reference : computeEnergyLedger(*m_world, m_machine, m_bindings, nullptr);
}

}  // namespace coupling
