// The domain of a run: the box from solver.domain or the default rule, and the watch over the
// particles that leave it (apps/domain.h).
#include "apps/domain.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace app {
namespace {

std::string vecText(const dem::Vec3& v) {
  std::ostringstream s;
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

/// The specimen's spheres in the world at the start: centre and radius (unit: m).
template <class Visit>
void forEachSpecimenSphere(const dem::WorldDef& w, Visit&& visit) {
  for (size_t p = 0; p < w.particles.size(); ++p) {
    const dem::ParticleDef& pd = w.particles[p];
    const dem::TemplateDef& t = w.templates[static_cast<size_t>(pd.templateIndex)];
    for (const dem::SphereDef& s : t.spheres) visit(static_cast<int>(p), pd.position + pd.orientation * s.localCenter, s.radius);
  }
}

struct Bounds {
  dem::Vec3 lo = dem::Vec3::Constant(1e300);
  dem::Vec3 hi = dem::Vec3::Constant(-1e300);
  void add(const dem::Vec3& p, double grow = 0.0) {
    lo = lo.cwiseMin(p - dem::Vec3::Constant(grow));
    hi = hi.cwiseMax(p + dem::Vec3::Constant(grow));
  }
  bool empty() const { return lo.x() > hi.x(); }
};

}  // namespace

dem::DomainBox defaultDomain(const ScenarioDef& def, const coupling::SimulationDef& sim, double duration) {
  // Without a part nothing holds the specimen: its free flight is what such a run is about (a
  // verification case), so there is no box unless solver.domain gives one.
  bool anyMesh = false;
  for (const coupling::PartDef& part : sim.parts) anyMesh = anyMesh || !part.body.mesh.vertices.empty();
  if (!anyMesh) return dem::DomainBox{};
  Bounds b;
  forEachSpecimenSphere(sim.world, [&](int, const dem::Vec3& c, double r) { b.add(c, r); });
  for (size_t i = 0; i < sim.parts.size(); ++i) {
    const machine::BodyDef& body = sim.parts[i].body;
    const std::vector<dem::Vec3>& vertices = body.mesh.vertices;
    if (vertices.empty()) continue;
    if (body.motion == machine::MotionType::Dynamic && body.joint == machine::JointType::Hinge) {
      // Any angle about the pivot: the sphere of the farthest vertex (the initial angle, the
      // swing and a full turn all inside).
      double reach = 0.0;
      for (const dem::Vec3& v : vertices) reach = std::max(reach, (body.pose.transformPoint(v) - body.hinge.pivot).norm());
      b.add(body.hinge.pivot, reach);
      continue;
    }
    dem::Vec3 sweep = dem::Vec3::Zero();  // the travel of a kinematic part over the run (unit: m)
    if (body.motion == machine::MotionType::Kinematic) {
      const dem::Vec3 v = body.kinematic.velocity;
      if (std::isfinite(duration)) {
        sweep = v * duration;
      } else if (i < def.parts.size() && def.parts[i].name == def.solver.stopPart && v.norm() > 0.0) {
        sweep = v.normalized() * def.solver.stopDisplacement;
      }
    }
    for (const dem::Vec3& v : vertices) {
      const dem::Vec3 p = body.pose.transformPoint(v);
      b.add(p);
      b.add(p + sweep);
    }
  }
  dem::DomainBox box;
  if (b.empty()) return box;  // no particles and no parts: nothing to keep
  const double margin = kDefaultDomainMargin * std::max((b.hi - b.lo).maxCoeff(), 1e-3);
  box.min = b.lo - dem::Vec3::Constant(margin);
  box.max = b.hi + dem::Vec3::Constant(margin);
  // A part placed beyond finite coordinates (its own trouble, reported by the run) gives no box.
  box.enabled = box.min.allFinite() && box.max.allFinite();
  return box;
}

std::string setUpDomain(const ScenarioDef& def, coupling::SimulationDef& sim, double duration) {
  std::ostringstream note;
  dem::DomainBox& box = sim.world.domain;
  if (!def.solver.domain) {
    box = defaultDomain(def, sim, duration);
    if (!box.enabled)
      return "domain: none (no default box: no part with a mesh, or parts beyond finite coordinates; solver.domain "
             "sets one)";
    note << "domain: " << vecText(box.min) << " .. " << vecText(box.max)
         << " m (default: the parts with their sweep and the specimen, " << 100.0 * kDefaultDomainMargin
         << " % of the largest extent added on each side)";
    return note.str();
  }
  box.enabled = true;
  box.min = def.solver.domain->first;
  box.max = def.solver.domain->second;
  // The specimen inside: every sphere centre (so every particle's centre of mass, which lies
  // between its sphere centres).
  std::vector<std::string> problems;
  int outside = 0;
  forEachSpecimenSphere(sim.world, [&](int particle, const dem::Vec3& c, double) {
    if (box.contains(c)) return;
    if (++outside > 5) return;
    const SourceRef& at = def.solver.domainRef;
    problems.push_back(at.file + ":" + std::to_string(at.line) + ": " + at.path + " = " + vecText(box.min) + " .. " +
                       vecText(box.max) + " m: must hold the specimen; particle " + std::to_string(particle) +
                       " has a sphere centre at " + vecText(c) + " m");
  });
  if (outside > 5) problems.push_back("... and " + std::to_string(outside - 5) + " more sphere centres outside");
  if (!problems.empty()) throw ScenarioError(problems);
  note << "domain: " << vecText(box.min) << " .. " << vecText(box.max) << " m (solver.domain)";
  return note.str();
}

void markRemovedInFrame(const dem::World& world, FrameData& frame) {
  const auto active = world.particleActive();
  if (!frame.particlePosition.empty()) frame.particleActive.assign(active.begin(), active.end());
  if (world.removedParticleCount() == 0 || frame.bondIntact.empty()) return;
  std::vector<double> leftAt(active.size(), 0.0);  // per particle: when it left (unit: s)
  for (const dem::ParticleRemovedEvent& e : world.particleRemovalHistory()) leftAt[static_cast<size_t>(e.particle)] = e.time;
  for (int b = 0; b < world.bondCount(); ++b) {
    const size_t i = static_cast<size_t>(b);
    if (frame.bondIntact[i] == 0) continue;  // broken by load: as the break history says
    const dem::BondInfo info = world.bondInfo(b);
    if (info.intact) continue;
    const size_t pa = static_cast<size_t>(info.particleA), pb = static_cast<size_t>(info.particleB);
    frame.bondIntact[i] = 0;
    frame.bondBreakMode[i] = 4;
    frame.bondBreakTime[i] = active[pa] ? leftAt[pb] : (active[pb] ? leftAt[pa] : std::min(leftAt[pa], leftAt[pb]));
  }
}

DomainWatch::DomainWatch(const ScenarioDef& def, const dem::World& world, const dem::DomainBox& box)
    : m_world(world), m_box(box), m_maxFraction(def.solver.maxRemovedFraction) {}

DomainWatch::Tally DomainWatch::tally() const {
  Tally t;
  t.seen = m_seen;
  for (int f = 0; f < 6; ++f) t.faceCount[f] = m_faceCount[f];
  return t;
}

void DomainWatch::restoreTally(const Tally& t) {
  m_seen = t.seen;
  for (int f = 0; f < 6; ++f) m_faceCount[f] = t.faceCount[f];
}

bool DomainWatch::update(std::ostream& log, bool progressOnTerminal) {
  const auto history = m_world.particleRemovalHistory();
  const int total = static_cast<int>(history.size());
  if (total == m_seen) return false;
  if (progressOnTerminal) log << "\n";
  for (int k = m_seen; k < total; ++k) {
    const dem::ParticleRemovedEvent& e = history[static_cast<size_t>(k)];
    for (int a = 0; a < 3; ++a) {
      if (e.position[a] < m_box.min[a]) ++m_faceCount[2 * a];
      if (e.position[a] > m_box.max[a]) ++m_faceCount[2 * a + 1];
    }
    if (k < kMaxListed) {
      log << "warning: t = " << e.time << " s: particle " << e.particle << " left the domain at "
          << vecText(e.position) << " m, speed " << e.velocity.norm() << " m/s, carrying " << e.energy()
          << " J out; taken out of the run\n";
    }
  }
  if (total > kMaxListed) {
    const dem::ParticleRemovedEvent& last = history.back();
    log << "warning: t = " << last.time << " s: " << total - std::max(m_seen, kMaxListed)
        << " more particles left the domain (" << total << " so far; last: particle " << last.particle << " at "
        << vecText(last.position) << " m)\n";
  }
  m_seen = total;
  const int count = m_world.particleCount();
  if (count > 0 && static_cast<double>(total) > m_maxFraction * count) {
    std::ostringstream s;
    s << total << " of the specimen's " << count << " particles (" << 100.0 * total / count
      << " %) left the domain by t = " << history.back().time << " s, more than solver.max_removed_fraction = "
      << m_maxFraction << " (" << whereText()
      << "); check for a missing support or gripper, the gravity (solver.gravity), the motion of the parts, "
         "or a domain too small (solver.domain)";
    m_stop = s.str();
    return true;
  }
  return false;
}

std::string DomainWatch::whereText() const {
  static const char* faces[6] = {"x min", "x max", "y min", "y max", "z min", "z max"};
  std::ostringstream s;
  s << "through ";
  bool first = true;
  for (int f = 0; f < 6; ++f) {
    if (m_faceCount[f] == 0) continue;
    s << (first ? "" : ", ") << "the face " << faces[f] << ": " << m_faceCount[f];
    first = false;
  }
  s << "; domain " << vecText(m_box.min) << " .. " << vecText(m_box.max) << " m";
  return s.str();
}

std::string DomainWatch::closingLine() const {
  if (m_seen == 0) return "";
  std::ostringstream s;
  s << "particles removed: " << m_seen << " of " << m_world.particleCount() << " left the domain (" << whereText()
    << "), their energy booked as carried out (" << m_world.energy().carriedOutOfDomain << " J)";
  return s.str();
}

}  // namespace app
