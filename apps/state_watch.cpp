// Non-finite state of bodies, walls, bonds and the ledger (apps/state_watch.h).
#include "apps/state_watch.h"

#include <cmath>
#include <sstream>

#include "dem/dem.h"
#include "dem/load_watch.h"
#include "machine/machine.h"

namespace app {
namespace {

bool finite(const Eigen::Vector3d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }
bool finite(const Eigen::Quaterniond& q) { return finite(q.vec()) && std::isfinite(q.w()); }

std::string text(const Eigen::Vector3d& v, const char* unit) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ") " << unit;
  return s.str();
}
std::string text(const Eigen::Quaterniond& q) {
  std::ostringstream s;
  s << "(w " << q.w() << ", " << q.x() << ", " << q.y() << ", " << q.z() << ")";
  return s.str();
}

}  // namespace

std::string findNonFiniteBodyOrWall(const machine::Machine& machine, const dem::World& world) {
  // Checked after every step: the names are put together only for a message (a string built
  // per body and wall and step was most of this function's instructions).
  for (int b = 0; b < machine.bodyCount(); ++b) {
    const auto who = [&] { return "body '" + machine.bodyName(b) + "': "; };
    const machine::Pose pose = machine.partPose(b);
    if (!finite(pose.position)) return who() + "position = " + text(pose.position, "m");
    if (!finite(pose.orientation)) return who() + "orientation = " + text(pose.orientation);
    const Eigen::Vector3d v = machine.linearVelocity(b), w = machine.angularVelocity(b);
    if (!finite(v)) return who() + "velocity = " + text(v, "m/s");
    if (!finite(w)) return who() + "angular velocity = " + text(w, "rad/s");
  }
  for (int i = 0; i < world.wallCount(); ++i) {
    const dem::WallId id{i};
    const auto who = [i] { return "wall " + std::to_string(i) + ": "; };
    const dem::Transform pose = world.wallPose(id);
    if (!finite(pose.position)) return who() + "position = " + text(pose.position, "m");
    if (!finite(pose.rotation)) return who() + "orientation = " + text(pose.rotation);
    const dem::WallWrench& wr = world.wallWrench(id);
    if (!finite(wr.force)) return who() + "force of the particles = " + text(wr.force, "N");
    if (!finite(wr.torque)) return who() + "torque of the particles = " + text(wr.torque, "N m");
  }
  return {};
}

std::string findNonFiniteBond(const dem::World& world) {
  // The bonds one by one (their load views, filled from the bond stage's blocks) only where
  // the sums that their loads and energy enter are not (dem/load_watch.h): the scan decides.
  if (dem::bondLoadSumsFinite(world)) return {};
  const auto loads = world.bondLoads();
  for (size_t b = 0; b < loads.size(); ++b) {
    const dem::BondLoads& l = loads[b];
    const bool ok = finite(l.forceOnA) && finite(l.torqueOnA) && finite(l.forceOnB) && finite(l.torqueOnB) &&
                    std::isfinite(l.strainEnergy);
    if (ok) continue;
    const dem::BondInfo info = world.bondInfo(static_cast<int>(b));
    std::ostringstream s;
    s << "bond " << b << " (particles " << info.particleA << " and " << info.particleB << "): force on A = "
      << text(l.forceOnA, "N") << ", torque on A = " << text(l.torqueOnA, "N m") << ", strain energy = "
      << l.strainEnergy << " J";
    return s.str();
  }
  return {};
}

std::string findNonFiniteLedger(const std::vector<std::string>& names, const std::vector<double>& values,
                                double residual) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) continue;
    std::ostringstream s;
    s << "energy ledger: " << (i < names.size() ? names[i] : "term " + std::to_string(i)) << " = " << values[i] << " J";
    return s.str();
  }
  if (!std::isfinite(residual)) {
    std::ostringstream s;
    s << "energy ledger: residual = " << residual << " J";
    return s.str();
  }
  return {};
}

}  // namespace app
