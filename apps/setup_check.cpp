// The set-up check (apps/setup_check.h): overlaps at t = 0, clearances over the motion, where the
// test part meets the specimen, steps and wall time, time settings that would hang, warnings.
#include "apps/setup_check.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>

#include <Eigen/Geometry>

#include "apps/mesh_distance.h"
#include "apps/run_values.h"

namespace app {
namespace {

using Vec3 = Eigen::Vector3d;
using Iso = Eigen::Isometry3d;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = M_PI / 180.0;
/// The test part "meets" the specimen when its surface is this close to a sphere's (unit: m).
constexpr double kMeetGap = 1e-6;
/// RK4 steps of the free swing of a hinged part over the run.
constexpr int kSwingSteps = 4000;

std::string num(double v, int digits = 4) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}
std::string mm(double metres) { return num(metres * 1e3) + " mm"; }
std::string mmPoint(const Vec3& p) {
  // A stream, not "(" + ...: GCC 12 warns falsely (-Wrestrict) on operator+(const char*, string&&).
  std::ostringstream s;
  s << std::setprecision(4) << "(" << p.x() * 1e3 << ", " << p.y() * 1e3 << ", " << p.z() * 1e3 << ") mm";
  return s.str();
}
std::string timeText(double t) {
  if (t == 0.0) return "0 s";
  if (t < 1e-9) return num(t) + " s";
  if (t < 1e-3) return num(t * 1e6) + " us";
  if (t < 1.0) return num(t * 1e3) + " ms";
  return num(t) + " s";
}

Iso toIso(const machine::Pose& p) {
  Iso x = Iso::Identity();
  x.translate(p.position);
  x.rotate(p.orientation);
  return x;
}

// How one part moves during the run (no specimen: the prescribed velocity, or the hinge's free
// swing under gravity; the cut only slows a swinging part).
struct PartMotionModel {
  std::string name;
  const PartSpec* spec = nullptr;
  std::unique_ptr<MeshProximity> shape;
  Iso pose0 = Iso::Identity();  // part frame -> world at t = 0
  enum class Kind { Fixed, Sliding, Swinging } kind = Kind::Fixed;
  Vec3 velocity = Vec3::Zero();  // Sliding (unit: m/s, after the speed-up)
  // Swinging: angle about the axis through the pivot relative to t = 0, sampled over [0, T].
  Vec3 pivot = Vec3::Zero(), axis = Vec3::UnitY();
  double angle0 = 0.0;             // hinge angle at t = 0 (unit: rad)
  std::vector<double> swingAngle;  // relative angle at t = k T / kSwingSteps (unit: rad)
  double swingEnd = 0.0;           // T (unit: s)
  double maxPointSpeed = 0.0;      // fastest point of the part (unit: m/s)

  bool moves() const { return kind != Kind::Fixed; }
  double relativeAngle(double t) const {
    if (swingAngle.empty() || swingEnd <= 0.0) return 0.0;
    const double x = std::clamp(t / swingEnd, 0.0, 1.0) * kSwingSteps;
    const int k = std::min(static_cast<int>(x), kSwingSteps - 1);
    const double f = x - k;
    return (1.0 - f) * swingAngle[static_cast<size_t>(k)] + f * swingAngle[static_cast<size_t>(k + 1)];
  }
  Iso poseAt(double t) const {
    switch (kind) {
      case Kind::Fixed: return pose0;
      case Kind::Sliding: return Eigen::Translation3d(velocity * t) * pose0;
      case Kind::Swinging:
        return Eigen::Translation3d(pivot) * Eigen::AngleAxisd(relativeAngle(t), axis) * Eigen::Translation3d(-pivot) *
               pose0;
    }
    return pose0;
  }
  std::string angleAt(double t) const {
    return kind == Kind::Swinging ? " (hinge angle " + num((angle0 + relativeAngle(t)) / kDeg) + " deg)" : "";
  }
};

// The hinged part's swing without the specimen: I_O theta'' = axis . (r x m g), RK4.
void integrateSwing(PartMotionModel& m, const machine::Machine& mach, int b, double T) {
  const double inertia = mach.hingeMomentOfInertia(b), mass = mach.mass(b);
  const Vec3 arm0 = mach.centerOfMass(b) - m.pivot, weight = mass * mach.gravity();
  auto accel = [&](double rel) {
    const Vec3 r = Eigen::AngleAxisd(rel, m.axis) * arm0;
    return inertia > 0.0 ? m.axis.dot(r.cross(weight)) / inertia : 0.0;
  };
  double theta = 0.0, omega = mach.hingeAngularVelocity(b), maxOmega = std::abs(omega);
  const double h = T / kSwingSteps;
  m.swingAngle.assign(kSwingSteps + 1, 0.0);
  for (int k = 1; k <= kSwingSteps; ++k) {
    const double k1t = omega, k1w = accel(theta);
    const double k2t = omega + 0.5 * h * k1w, k2w = accel(theta + 0.5 * h * k1t);
    const double k3t = omega + 0.5 * h * k2w, k3w = accel(theta + 0.5 * h * k2t);
    const double k4t = omega + h * k3w, k4w = accel(theta + h * k3t);
    theta += h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
    omega += h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
    maxOmega = std::max(maxOmega, std::abs(omega));
    m.swingAngle[static_cast<size_t>(k)] = theta;
  }
  m.swingEnd = T;
  double reach = 0.0;  // farthest vertex from the hinge axis (unit: m)
  for (const Vec3& v : m.shape->mesh().vertices) {
    const Vec3 r = m.pose0 * v - m.pivot;
    reach = std::max(reach, (r - r.dot(m.axis) * m.axis).norm());
  }
  m.maxPointSpeed = maxOmega * reach;
}

class SetupChecker {
 public:
  SetupChecker(const ScenarioDef& def, const dem::World& world, const machine::Machine& mach, const SetupRunParams& p)
      : m_def(def), m_world(world), m_mach(mach), m_params(p) {}

  SetupFindings run() {
    const bool timesOk = checkTimes();
    buildMotions();
    collectGeometry();
    checkOverlapAtStart();
    if (timesOk && std::isfinite(m_end)) {
      checkClearance();
      checkTestPartMeetsSpecimen();
    }
    warnSpeeds();
    for (const std::string& b : m_def.bareNumbers) m_out.warnings.push_back(b);
    return std::move(m_out);
  }

 private:
  std::string at(const std::string& path) const { return keyLocation(m_def, path); }

  // Time settings: steps, intervals, a duration that can be reached. Sets m_end (the end of
  // the motion: the duration, or when the stop part has moved its displacement).
  bool checkTimes() {
    const double dt = m_params.demTimeStep, H = m_params.machineTimeStep;
    bool ok = true;
    m_end = m_params.duration;
    if (!m_def.solver.stopPart.empty()) {
      const int i = m_def.partIndex(m_def.solver.stopPart);
      const double speed = i >= 0 ? m_def.parts[static_cast<size_t>(i)].velocity.norm() * m_params.speedup : 0.0;
      if (speed > 0.0) {
        m_end = std::min(m_end, m_def.solver.stopDisplacement / speed);
      } else if (!std::isfinite(m_params.duration)) {
        m_out.errors.push_back(at("solver.stop.part") + " = " + m_def.solver.stopPart +
                               ": the part does not move (velocity 0), so it never reaches solver.stop.displacement = " +
                               mm(m_def.solver.stopDisplacement) + " and the run (no solver.duration) would never end");
        ok = false;
      }
    }
    if (!(dt > 0.0) || !(H > 0.0)) return false;
    if (m_def.output.interval < H) {
      m_out.errors.push_back(at("output.interval") + " = " + timeText(m_def.output.interval) +
                             ": must be >= the time step of a coupled step (" + timeText(H) + ")");
      ok = false;
    }
    const double series = m_def.output.seriesInterval > 0.0 ? m_def.output.seriesInterval : m_def.output.interval / 10.0;
    if (series < H && m_def.output.interval >= H) {
      m_out.errors.push_back(at(m_def.output.seriesInterval > 0.0 ? "output.series_interval" : "output.interval") +
                             " = " + timeText(series) + ": the time-series interval must be >= the time step of a " +
                             "coupled step (" + timeText(H) + ")");
      ok = false;
    }
    if (std::isfinite(m_end)) {
      const double steps = m_end / dt;
      std::ostringstream s;
      if (steps > kMaxRunSteps) {
        s << at("solver.time_step") << " = " << timeText(dt) << ": the run of " << timeText(m_end) << " would take "
          << num(steps, 3) << " steps: at most " << num(kMaxRunSteps, 3) << " (a larger time step, or a shorter run)";
        m_out.errors.push_back(s.str());
        ok = false;
      } else {
        const double wall = steps * std::max(1, m_world.particleCount()) * kSecondsPerParticleStep;
        m_out.wallTimeEstimate = wall;
        s << "estimate: " << std::llround(steps) << " DEM steps (" << timeText(m_end) << " / "
          << timeText(dt) << "), about " << (wall < 60.0 ? num(wall, 2) + " s" : formatDuration(wall)) << " of wall time on one thread ("
          << num(kSecondsPerParticleStep * 1e6, 2) << " us per particle-step; an estimate, docs/cli.md)";
        m_out.notes.push_back(s.str());
      }
    }
    return ok;
  }

  void buildMotions() {
    for (int b = 0; b < m_mach.bodyCount(); ++b) {
      PartMotionModel m;
      m.name = m_mach.bodyName(b);
      const int i = m_def.partIndex(m.name);
      m.spec = i >= 0 ? &m_def.parts[static_cast<size_t>(i)] : nullptr;
      m.shape = std::make_unique<MeshProximity>(m_mach.mesh(b));
      m.pose0 = toIso(m_mach.partPose(b));
      if (m.spec != nullptr && m.spec->motion == PartMotion::Kinematic && m.spec->velocity.norm() > 0.0) {
        m.kind = PartMotionModel::Kind::Sliding;
        m.velocity = m.spec->velocity * m_params.speedup;
        m.maxPointSpeed = m.velocity.norm();
      } else if (m.spec != nullptr && m.spec->hinged) {
        m.kind = PartMotionModel::Kind::Swinging;
        m.pivot = m.spec->hingePivot;
        m.axis = m.spec->hingeAxis.normalized();
        m.angle0 = m_mach.hingeAngle(b);
        if (std::isfinite(m_end)) integrateSwing(m, m_mach, b, m_end);
      } else if (m.spec != nullptr && m.spec->motion == PartMotion::Dynamic) {
        m_out.notes.push_back("parts." + m.name + ": a free dynamic part: its motion is not prescribed, so its " +
                              "clearance is checked at t = 0 only");
      }
      m_parts.push_back(std::move(m));
    }
  }

  void collectGeometry() {
    const auto centers = m_world.spherePositions();
    const auto radii = m_world.sphereRadii();
    m_out.sphereCenters.assign(centers.begin(), centers.end());
    m_out.sphereRadii.assign(radii.begin(), radii.end());
    for (const PartMotionModel& m : m_parts) {
      SetupPartGeometry g;
      g.name = m.name;
      for (const Vec3& v : m.shape->mesh().vertices) g.vertices.push_back(m.pose0 * v);
      g.triangles = m.shape->mesh().triangles;
      m_out.parts.push_back(std::move(g));
    }
  }

  // Penetration of sphere (c, r) into the part at `pose`: > 0 when it reaches into it.
  double penetration(const PartMotionModel& m, const Iso& pose, const Vec3& c, double r) const {
    const PointMeshDistance near = distanceToSurface(*m.shape, pose, c, r);
    const bool inside = insideMesh(*m.shape, pose, c);
    if (inside) {
      const double d = std::isfinite(near.distance) ? near.distance : distanceToSurface(*m.shape, pose, c).distance;
      return r + d;
    }
    return std::isfinite(near.distance) ? r - near.distance : -kInf;
  }

  void checkOverlapAtStart() {
    const auto owners = m_world.sphereOwners();
    for (const PartMotionModel& m : m_parts) {
      std::vector<std::pair<double, int>> hits;  // (penetration, sphere)
      for (size_t s = 0; s < m_out.sphereCenters.size(); ++s) {
        const double p = penetration(m, m.pose0, m_out.sphereCenters[s], m_out.sphereRadii[s]);
        if (p > kOverlapTolerance) hits.emplace_back(p, static_cast<int>(s));
      }
      if (hits.empty()) continue;
      std::sort(hits.begin(), hits.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
      std::vector<int> particles;
      for (const auto& [p, s] : hits) {
        const int o = owners[static_cast<size_t>(s)];
        if (std::find(particles.begin(), particles.end(), o) == particles.end()) particles.push_back(o);
      }
      std::ostringstream msg;
      msg << at(partKey(m.name)) << ": part '" << m.name << "' overlaps the specimen at t = 0: " << hits.size()
          << (hits.size() == 1 ? " sphere" : " spheres") << " of " << particles.size()
          << (particles.size() == 1 ? " particle" : " particles") << (hits.size() == 1 ? " reaches" : " reach")
          << " into it, the deepest by "
          << mm(hits.front().first) << " (particles ";
      for (size_t k = 0; k < std::min<size_t>(particles.size(), 5); ++k) msg << (k ? ", " : "") << particles[k];
      msg << (particles.size() > 5 ? ", ..." : "") << "; tolerance " << num(kOverlapTolerance * 1e9) << " nm)";
      if (m.spec && m.spec->position.isZero()) msg << "; its position is [0, 0, 0]: forgotten?";
      m_out.errors.push_back(msg.str());
    }
  }

  // The key to blame for a part's place: its position if written, else its mesh.
  std::string partKey(const std::string& name) const {
    for (const SourceRef& r : m_def.keyRefs)
      if (r.path == "parts." + name + ".position") return r.path;
    return "parts." + name + ".mesh";
  }
  std::string motionKey(const PartMotionModel& m) const {
    return m.kind == PartMotionModel::Kind::Sliding ? "parts." + m.name + ".velocity"
           : m.kind == PartMotionModel::Kind::Swinging ? "parts." + m.name + ".hinge"
                                                       : partKey(m.name);
  }

  // Smallest clearance between every moving part and every other part over [0, m_end]. Each
  // pair is sampled so that between two samples no point of the two parts moves more than a
  // tenth of min_clearance, or a quarter of the clearance above min_clearance where that is
  // more: the clearance cannot dip below min_clearance between samples unseen, and near it the
  // smallest found is within a tenth of min_clearance of the true one.
  void checkClearance() {
    const double mc = m_def.solver.minClearance;
    const double spacing = std::max(mc, 1e-6) / 10.0;
    for (size_t a = 0; a < m_parts.size(); ++a)
      for (size_t b = 0; b < m_parts.size(); ++b) {
        if (a == b || !m_parts[a].moves() || (m_parts[b].moves() && b < a)) continue;
        const PartMotionModel &pa = m_parts[a], &pb = m_parts[b];
        const double speed = pa.maxPointSpeed + pb.maxPointSpeed;  // bound on the relative speed of any two points
        MeshClearance best;
        double bestTime = 0.0, t = 0.0;
        int samples = 0;
        bool capped = false;
        while (true) {
          const MeshClearance c = clearanceBetween(*pa.shape, pa.poseAt(t), *pb.shape, pb.poseAt(t));
          ++samples;
          // The first time the smallest clearance is reached (to 1 nm: faces at the same gap differ by round-off).
          if (c.distance < best.distance - kOverlapTolerance || (c.overlapping && !best.overlapping)) {
            best = c;
            bestTime = t;
          }
          if (c.overlapping || !std::isfinite(c.distance) || t >= m_end || !(speed > 0.0)) break;
          double step = std::max(spacing, 0.25 * (c.distance - mc)) / speed;
          if (samples >= kMaxClearanceSamples) {
            step = std::max(step, m_end / kMaxClearanceSamples);
            capped = true;
          }
          t = std::min(m_end, t + step);
        }
        if (!std::isfinite(best.distance)) continue;
        m_out.clearances.push_back({pa.name, pb.name, best.distance, best.overlapping, bestTime});
        std::ostringstream s;
        s << "parts '" << pa.name << "' and '" << pb.name << "' "
          << (best.overlapping ? "overlap" : "come within " + mm(best.distance)) << " at t = " << timeText(bestTime)
          << pa.angleAt(bestTime) << pb.angleAt(bestTime) << ", near " << mmPoint(best.onA);
        if (best.overlapping || best.distance < mc) {
          m_out.errors.push_back(at(motionKey(pa)) + ": " + s.str() + ": the smallest clearance over the motion must be >= " +
                                 "solver.min_clearance = " + mm(mc) +
                                 " (rigid parts do not see each other; particles caught between them are crushed)");
        } else {
          m_out.notes.push_back("clearance: " + s.str() + " (the smallest over " + timeText(m_end) + ", " +
                                std::to_string(samples) + " samples" +
                                (capped ? ", the most: coarser than the rule of docs/cli.md" : "") + ")");
        }
      }
  }

  // Smallest gap between the part at `pose` and any sphere (unit: m); `sphere`, `point` where.
  double gapToSpecimen(const PartMotionModel& m, const Iso& pose, int& sphere, Vec3& point) const {
    double best = kInf;
    for (size_t s = 0; s < m_out.sphereCenters.size(); ++s) {
      const double r = m_out.sphereRadii[s];
      const PointMeshDistance d = distanceToSurface(*m.shape, pose, m_out.sphereCenters[s], best + r);
      if (std::isfinite(d.distance) && d.distance - r < best) {
        best = d.distance - r;
        sphere = static_cast<int>(s);
        point = d.closest;
      }
    }
    return best;
  }

  // When and where the test part first meets the specimen: conservative advancement (no point
  // of the part moves faster than maxPointSpeed, so after a gap g it can advance g / speed).
  void checkTestPartMeetsSpecimen() {
    if (m_def.test.kind == TestKind::None || m_out.sphereCenters.empty()) return;
    const PartMotionModel* m = nullptr;
    for (const PartMotionModel& p : m_parts)
      if (p.name == m_def.test.part) m = &p;
    if (m == nullptr || !m->moves() || !(m->maxPointSpeed > 0.0)) return;
    double t = 0.0;
    int sphere = -1;
    Vec3 point = Vec3::Zero();
    for (int iteration = 0; iteration < 100000 && t <= m_end; ++iteration) {
      const double gap = gapToSpecimen(*m, m->poseAt(t), sphere, point);
      if (!std::isfinite(gap)) break;
      if (gap <= kMeetGap) {
        m_out.impactTime = t;
        const int particle = m_world.sphereOwners()[static_cast<size_t>(sphere)];
        m_out.notes.push_back("test.part '" + m->name + "' meets the specimen at t = " + timeText(t) + m->angleAt(t) +
                              ", at " + mmPoint(point) + " (particle " + std::to_string(particle) + ")");
        if (m->kind == PartMotionModel::Kind::Swinging) {
          const Iso pose = m->poseAt(t);
          for (SetupPartGeometry& g : m_out.parts)
            if (g.name == m->name)
              for (const Vec3& v : m->shape->mesh().vertices) g.verticesAtImpact.push_back(pose * v);
        }
        return;
      }
      t += std::max(gap - 0.5 * kMeetGap, 0.5 * kMeetGap) / m->maxPointSpeed;
    }
    m_out.errors.push_back(at("test.part") + " = " + m->name + ": the part never meets the specimen during the run (" +
                           timeText(m_end) + m->angleAt(m_end) + " at the end" +
                           "): check its position, velocity or hinge, and solver.duration");
  }

  void warnSpeeds() {
    if (m_def.test.kind != TestKind::Bending && m_def.test.kind != TestKind::Compression) return;
    const char* test = m_def.test.kind == TestKind::Bending ? "bending" : "compression";
    for (const PartMotionModel& m : m_parts) {
      if (m.kind != PartMotionModel::Kind::Sliding || m.velocity.norm() <= kQuasiStaticSpeedLimit) continue;
      std::ostringstream s;
      s << at("parts." + m.name + ".velocity") << ": part '" << m.name << "' moves at " << num(m.velocity.norm())
        << " m/s (after the loading speed-up of " << num(m_params.speedup) << ") in a quasi-static " << test
        << " test: above " << num(kQuasiStaticSpeedLimit) << " m/s, far from the laboratory's mm/min (check the unit)";
      m_out.warnings.push_back(s.str());
    }
  }

  const ScenarioDef& m_def;
  const dem::World& m_world;
  const machine::Machine& m_mach;
  SetupRunParams m_params;
  double m_end = kInf;
  std::vector<PartMotionModel> m_parts;
  SetupFindings m_out;
};

}  // namespace

std::string keyLocation(const ScenarioDef& def, const std::string& path) {
  for (const SourceRef& r : def.keyRefs)
    if (r.path == path) return r.file + ":" + std::to_string(r.line) + ": " + path;
  // Not written (a default): the entry above it, if written.
  const size_t dot = path.rfind('.');
  if (dot != std::string::npos) {
    const std::string parent = path.substr(0, dot);
    for (const SourceRef& r : def.keyRefs)
      if (r.path == parent) return r.file + ":" + std::to_string(r.line) + ": " + path;
  }
  return def.file + ": " + path;
}

SetupFindings checkSetup(const ScenarioDef& def, const dem::World& world, const machine::Machine& machine,
                         const SetupRunParams& params) {
  return SetupChecker(def, world, machine, params).run();
}

}  // namespace app
