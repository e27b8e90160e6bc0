// agridem_bench_case: the peers' "settle" and "packed" DEM benchmarks run in agridem, on the
// same input files and with the same material and contact parameters, so that the stepping
// speed can be compared with LIGGGHTS, LAMMPS and YADE on the same work (docs/performance.md).
//
//   agridem_bench_case settle|packed [--steps N] [--inputs DIR] [--checkpoints] [--stray]
//                      [--stray-depth METRES]
//
// Inputs (written by the peers' gen/make_inputs.py, read from DIR, default "."):
//   settle_atoms.txt / packed_atoms.txt   one sphere a line: x y z radius vx vy vz (SI)
//   plate.stl / box.stl                   the floor plate / the open box (metres)
// The number of steps comes from --steps, else from the environment variable STEPS, else
// 20000. THREADS: the step's threads (World::setThreadCount, default 1), reported.
//
// Output, on stdout: the line the peers' run_all.sh parses,
//   RESULT N=<n> steps=<s> loop_s=<seconds> pair_contacts=<..> wall_contacts=<..> ke=<J> ...
// with loop_s the wall-clock time of the stepping loop only (no set-up, no counting), then
// one PROFILE line with World::profile() (seconds per stage, rebuilds) and costs per item.
// With --checkpoints, a CHECK line every 1000 steps (outside the timed loop) with the same
// figures the peers' README tabulates, and the peers' values beside them where it has them.
// With --stray, one more sphere (the first one's radius) starts --stray-depth (default
// kStrayDepth) below the lowest sphere, falling at kStraySpeed and touching nothing: the
// neighbour search must neither stretch its grid to it nor rebuild everyone's lists for it
// (docs/performance.md, "Neighbour search"). The peers' counts then hold for the other
// spheres only.
//
// Counting. The peers count a pair contact when the centre distance is < r_i + r_j
// (LIGGGHTS/LAMMPS `compute contact/atom`), and a wall contact when a sphere centre is within
// r of a wall plane (LIGGGHTS regions; for settle "particles with z < r"). pair_contacts and
// wall_contacts use that criterion on the final state; agridem_pair_contacts and
// agridem_wall_contacts are World's own counts (overlap > 0 in the last step's force pass).
// KE is translational, sum 1/2 m v^2, as LIGGGHTS's and LAMMPS's thermo `ke`.
//
// Parameters (peers' README §3a): E = 2.5e8 Pa, nu = 0.25, e = 0.5, mu = 0.3, no rolling
// friction, rho = 2650 kg/m^3, dt = 1e-6 s, skin 1 mm, g = 9.81 m/s^2 along -z, attractive
// damped normal force allowed (LIGGGHTS's default). The walls are NOT rigid: LIGGGHTS's
// wall/gran mixes the wall's material with the particle's exactly as two particles do, so the
// wall gets the particles' E and nu, E* = E/(2(1-nu^2)) and G* = G/(2(2-nu)), with R* = r and
// m* = m (infinite wall radius and mass).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/dem.h"
#include "machine/mesh_import.h"

namespace {

using dem::Vec3;
using Clock = std::chrono::steady_clock;

// ---- the peers' parameters ----
constexpr double kYoungsModulus = 2.5e8;  // E (unit: Pa)
constexpr double kPoissonRatio = 0.25;    // nu
constexpr double kRestitution = 0.5;      // e
constexpr double kFriction = 0.3;         // mu
constexpr double kDensity = 2650.0;       // rho (unit: kg/m^3)
constexpr double kTimeStep = 1e-6;        // dt (unit: s)
constexpr double kSkin = 1e-3;            // Verlet skin (unit: m)
constexpr double kGravity = 9.81;         // along -z (unit: m/s^2)
constexpr int64_t kDefaultSteps = 20000;
constexpr int64_t kCheckpointInterval = 1000;
constexpr double kStrayDepth = 10.0;      // below the lowest sphere centre (unit: m)
constexpr double kStraySpeed = 50.0;      // downwards (unit: m/s)

/// One sphere of the input file.
struct Atom {
  Vec3 position = Vec3::Zero();  ///< centre (unit: m)
  double radius = 0.0;           ///< (unit: m)
  Vec3 velocity = Vec3::Zero();  ///< (unit: m/s)
};

/// Reads `x y z radius vx vy vz` per line; blank lines and lines starting with '#' skipped.
std::vector<Atom> readAtoms(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the particle file");
  std::vector<Atom> atoms;
  std::string line;
  int lineNumber = 0;
  while (std::getline(in, line)) {
    ++lineNumber;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Atom a;
    if (!(fields >> a.position.x() >> a.position.y() >> a.position.z() >> a.radius >> a.velocity.x() >>
          a.velocity.y() >> a.velocity.z())) {
      throw std::runtime_error(path + ":" + std::to_string(lineNumber) +
                               ": expected 7 numbers (x y z radius vx vy vz)");
    }
    if (!(a.radius > 0.0)) {
      throw std::runtime_error(path + ":" + std::to_string(lineNumber) + ": radius must be > 0");
    }
    atoms.push_back(a);
  }
  if (atoms.empty()) throw std::runtime_error(path + ": no particles");
  return atoms;
}

/// A wall plane for the peers' wall-contact count: a centre x with |normal . x - offset| <= r (LIGGGHTS's regions include their bounds)
/// counts as touching. Unsigned, because the peers' box.stl does not orient all of its walls
/// towards the particles (the x = +w and y = -w walls face outward).
struct CountPlane {
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;  ///< normal . (a point of the plane) (unit: m)
};

/// The distinct planes of a mesh's triangles (normals by the right-hand rule).
std::vector<CountPlane> distinctPlanes(const machine::TriangleMesh& mesh) {
  std::vector<CountPlane> planes;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[t[0]];
    const Vec3 n = (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).normalized();
    const double offset = n.dot(a);
    const bool known = std::any_of(planes.begin(), planes.end(), [&](const CountPlane& p) {
      return (p.normal - n).norm() < 1e-9 && std::abs(p.offset - offset) < 1e-9;
    });
    if (!known) planes.push_back({n, offset});
  }
  return planes;
}

/// Pairs of spheres whose centre distance is < r_i + r_j + extra (sweep along x).
int64_t countPairsWithin(std::span<const Vec3> x, std::span<const double> r, double extra) {
  const int n = static_cast<int>(x.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return x[a].x() < x[b].x(); });
  const double maxRadius = *std::max_element(r.begin(), r.end());
  int64_t count = 0;
  for (int a = 0; a < n; ++a) {
    const int i = order[a];
    for (int b = a + 1; b < n; ++b) {
      const int j = order[b];
      if (x[j].x() - x[i].x() >= r[i] + maxRadius + extra) break;
      const double reach = r[i] + r[j] + extra;
      if ((x[j] - x[i]).squaredNorm() < reach * reach) ++count;
    }
  }
  return count;
}

/// Figures of one state, as the peers report them.
struct Snapshot {
  int64_t step = 0;
  double kineticTranslational = 0.0;  ///< sum 1/2 m v^2 (unit: J)
  double kineticRotational = 0.0;     ///< (unit: J)
  int64_t pairContacts = 0;           ///< centre distance < r_i + r_j
  int64_t wallContacts = 0;           ///< centre within r of a wall plane, summed over planes
  int agridemPairContacts = 0;        ///< World's count, last step
  int agridemWallContacts = 0;        ///< World's count, last step
  double maxDisplacement = 0.0;       ///< largest distance from the initial centre (unit: m)
};

Snapshot takeSnapshot(const dem::World& world, const std::vector<CountPlane>& planes,
                      const std::vector<Vec3>& initial) {
  Snapshot s;
  s.step = world.stepCount();
  const auto x = world.positions();
  const auto r = world.sphereRadii();  // single-sphere particles: sphere i = particle i
  const auto v = world.velocities();
  for (int i = 0; i < world.particleCount(); ++i) {
    s.kineticTranslational += 0.5 * world.particleMass(i) * v[i].squaredNorm();
    s.maxDisplacement = std::max(s.maxDisplacement, (x[i] - initial[i]).norm());
    for (const CountPlane& p : planes) {
      if (std::abs(p.normal.dot(x[i]) - p.offset) <= r[i]) ++s.wallContacts;
    }
  }
  const dem::EnergyTerms e = world.energy();
  s.kineticRotational = e.kineticRotational;
  s.pairContacts = countPairsWithin(x, r, 0.0);
  s.agridemPairContacts = world.pairContactCount();
  s.agridemWallContacts = world.wallContactCount();
  return s;
}

/// The peers' cross-check values (their README, §3a and §3c), for one step.
struct PeerValue {
  const char* code;
  double ke;            ///< J; < 0: not given
  int pairContacts;     ///< < 0: not given
  int wallContacts;     ///< settle: particles with z < r (YADE: floor contacts); < 0: not given
  double maxDisplacementUm;  ///< < 0: not given
};
struct PeerCheckpoint {
  int64_t step;
  std::vector<PeerValue> values;
};

std::vector<PeerCheckpoint> peerCheckpoints(const std::string& caseName) {
  if (caseName == "settle") {
    return {{2000, {{"liggghts", 0.249487, 1200, 394, -1}, {"lammps", 0.249491, 1200, 392, -1},
                    {"yade", 0.24833, 1200, 398, -1}}},
            {20000, {{"liggghts", 0.0107, 349, 218, -1}, {"lammps", 0.0112, 308, 227, -1},
                     {"yade", 0.0108, 362, 225, -1}}}};
  }
  return {{0, {{"liggghts", 0.0, 21660, 1000, 0}, {"lammps", 0.0, 21660, 1000, 0}, {"yade", 0.0, 21660, -1, 0}}},
          {1000, {{"liggghts", 2.879e-6, 20872, 1000, -1}, {"lammps", 2.835e-6, 20864, 1000, -1},
                  {"yade", 2.785e-6, 20872, 1000, -1}}},
          {2000, {{"liggghts", 2.103e-6, 21480, 1000, -1}, {"lammps", 2.065e-6, 21492, 1000, -1},
                  {"yade", 1.919e-6, 21480, 1000, -1}}},
          {20000, {{"liggghts", 1.326e-8, 21660, 1000, 4.83}, {"lammps", 1.400e-8, 21656, 1000, 4.82},
                   {"yade", 1.151e-8, 21660, 1000, 4.80}}}};
}

void printCheck(const Snapshot& s, const std::vector<PeerCheckpoint>& peers) {
  std::printf("CHECK step=%lld ke=%.6g ke_rot=%.4g pair_contacts=%lld wall_contacts=%lld "
              "agridem_pair_contacts=%d agridem_wall_contacts=%d max_disp_um=%.4g",
              static_cast<long long>(s.step), s.kineticTranslational, s.kineticRotational,
              static_cast<long long>(s.pairContacts), static_cast<long long>(s.wallContacts),
              s.agridemPairContacts, s.agridemWallContacts, 1e6 * s.maxDisplacement);
  for (const PeerCheckpoint& c : peers) {
    if (c.step != s.step) continue;
    for (const PeerValue& v : c.values) {
      std::printf(" | %s ke=%.6g pairs=%d walls=%d", v.code, v.ke, v.pairContacts, v.wallContacts);
      if (v.maxDisplacementUm >= 0.0) std::printf(" disp_um=%.3g", v.maxDisplacementUm);
    }
  }
  std::printf("\n");
  std::fflush(stdout);
}

dem::WorldDef buildWorldDef(const std::vector<Atom>& atoms, const machine::TriangleMesh& mesh,
                            const std::string& wallName) {
  dem::WorldDef def;
  def.materials.push_back(dem::MaterialDef{"particle", kDensity, kYoungsModulus, kPoissonRatio});
  // The wall material: the particles' E and nu (LIGGGHTS wall/gran, see the file comment).
  def.materials.push_back(dem::MaterialDef{"wall", kDensity, kYoungsModulus, kPoissonRatio});
  def.interactions.push_back(dem::InteractionDef{0, 0, kRestitution, kFriction, 0.0});
  def.interactions.push_back(dem::InteractionDef{0, 1, kRestitution, kFriction, 0.0});
  std::map<double, int> templateOfRadius;
  for (const Atom& a : atoms) {
    auto it = templateOfRadius.find(a.radius);
    if (it == templateOfRadius.end()) {
      def.templates.push_back(dem::TemplateDef{"sphere", {dem::SphereDef{Vec3::Zero(), a.radius}}, 0});
      it = templateOfRadius.emplace(a.radius, static_cast<int>(def.templates.size()) - 1).first;
    }
    dem::ParticleDef p;
    p.templateIndex = it->second;
    p.position = a.position;
    p.velocity = a.velocity;
    def.particles.push_back(p);
  }
  dem::WallDef wall;
  wall.name = wallName;
  wall.material = 1;
  wall.localVertices.assign(mesh.vertices.begin(), mesh.vertices.end());
  wall.triangles = mesh.triangles;
  def.walls.push_back(wall);
  def.gravity = Vec3(0.0, 0.0, -kGravity);
  def.timeStep = kTimeStep;
  def.skin = kSkin;
  def.allowAttractiveNormalForce = true;
  return def;
}

[[noreturn]] void usage(const char* message) {
  std::fprintf(stderr, "agridem_bench_case: %s\nusage: agridem_bench_case settle|packed [--steps N] "
                       "[--inputs DIR] [--checkpoints] [--stray] [--stray-depth METRES]\n", message);
  std::exit(2);
}

int64_t parseSteps(const char* text, const char* what) {
  char* end = nullptr;
  const long long n = std::strtoll(text, &end, 10);
  if (end == text || *end != '\0' || n < 0) {
    std::fprintf(stderr, "agridem_bench_case: %s = '%s': must be an integer >= 0\n", what, text);
    std::exit(2);
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) usage("missing case");
  const std::string caseName = argv[1];
  if (caseName != "settle" && caseName != "packed") usage("case must be settle or packed");
  std::optional<int64_t> stepsArg;
  std::string inputs = ".";
  bool checkpoints = false;
  bool stray = false;
  double strayDepth = kStrayDepth;
  for (int a = 2; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--steps") && a + 1 < argc) {
      stepsArg = parseSteps(argv[++a], "--steps");
    } else if (!std::strcmp(argv[a], "--inputs") && a + 1 < argc) {
      inputs = argv[++a];
    } else if (!std::strcmp(argv[a], "--checkpoints")) {
      checkpoints = true;
    } else if (!std::strcmp(argv[a], "--stray")) {
      stray = true;
    } else if (!std::strcmp(argv[a], "--stray-depth") && a + 1 < argc) {
      char* end = nullptr;
      strayDepth = std::strtod(argv[++a], &end);
      if (end == argv[a] || *end != '\0' || !(strayDepth >= 0.0) || !std::isfinite(strayDepth)) {
        usage((std::string("--stray-depth ") + argv[a] + ": must be a finite number >= 0 (metres)").c_str());
      }
      stray = true;
    } else {
      usage((std::string("unknown argument ") + argv[a]).c_str());
    }
  }
  int64_t steps = kDefaultSteps;
  if (stepsArg) {
    steps = *stepsArg;
  } else if (const char* env = std::getenv("STEPS"); env && *env) {
    steps = parseSteps(env, "STEPS");
  }
  const char* threadsEnv = std::getenv("THREADS");
  const int threadsAsked = threadsEnv && *threadsEnv ? std::atoi(threadsEnv) : 1;

  // ---- set-up (not timed) ----
  const std::string atomsFile = inputs + "/" + caseName + "_atoms.txt";
  const std::string meshFile = inputs + (caseName == "settle" ? "/plate.stl" : "/box.stl");
  std::vector<Atom> atoms;
  machine::TriangleMesh mesh;
  try {
    atoms = readAtoms(atomsFile);
    mesh = machine::importMesh(meshFile, machine::MeshImportOptions{});
    if (stray) {
      double lowest = atoms.front().position.z();
      for (const Atom& a : atoms) lowest = std::min(lowest, a.position.z());
      Atom s = atoms.front();
      s.position.z() = lowest - strayDepth;
      s.velocity = Vec3(0.0, 0.0, -kStraySpeed);
      atoms.push_back(s);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "agridem_bench_case: %s\n", e.what());
    return 1;
  }
  std::optional<dem::World> worldStorage;
  try {
    worldStorage.emplace(buildWorldDef(atoms, mesh, caseName == "settle" ? "plate" : "box"));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "agridem_bench_case: invalid world: %s\n", e.what());
    return 1;
  }
  dem::World& world = *worldStorage;
  for (const std::string& w : world.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
  // THREADS: the step's threads (World::setThreadCount; the results are the same for any count).
  world.setThreadCount(std::max(1, threadsAsked));

  const std::vector<CountPlane> planes = distinctPlanes(mesh);
  const std::vector<Vec3> initial(world.positions().begin(), world.positions().end());
  const std::vector<PeerCheckpoint> peers = peerCheckpoints(caseName);
  const Snapshot start = takeSnapshot(world, planes, initial);
  if (checkpoints) printCheck(start, peers);

  // ---- the timed stepping loop, cut at the checkpoints (counting is outside the timing) ----
  double loopSeconds = 0.0;
  int64_t pairContactSteps = 0, wallContactSteps = 0;  // sums of World's counts over the steps
  uint32_t statusSeen = dem::kStepOk;
  std::string firstProblem;
  int64_t done = 0;
  while (done < steps) {
    const int64_t chunk = checkpoints ? std::min(kCheckpointInterval - done % kCheckpointInterval, steps - done)
                                      : steps - done;
    const auto t0 = Clock::now();
    for (int64_t k = 0; k < chunk; ++k) {
      const uint32_t status = world.step();
      pairContactSteps += world.pairContactCount();
      wallContactSteps += world.wallContactCount();
      if (status != dem::kStepOk && statusSeen == dem::kStepOk) firstProblem = world.statusMessage();
      statusSeen |= status;
    }
    loopSeconds += std::chrono::duration<double>(Clock::now() - t0).count();
    done += chunk;
    if (checkpoints) printCheck(takeSnapshot(world, planes, initial), peers);
  }

  // ---- results ----
  const Snapshot end = takeSnapshot(world, planes, initial);
  const int n = world.particleCount();
  const int64_t candidatePairs = countPairsWithin(world.positions(), world.sphereRadii(), kSkin);
  std::printf("RESULT N=%d steps=%lld loop_s=%.6f pair_contacts=%lld wall_contacts=%lld ke=%.6g "
              "pair_contacts_start=%lld wall_contacts_start=%lld agridem_pair_contacts=%d "
              "agridem_wall_contacts=%d",
              n, static_cast<long long>(steps), loopSeconds, static_cast<long long>(end.pairContacts),
              static_cast<long long>(end.wallContacts), end.kineticTranslational,
              static_cast<long long>(start.pairContacts), static_cast<long long>(start.wallContacts),
              end.agridemPairContacts, end.agridemWallContacts);
  if (caseName == "settle") std::printf(" floor_particles=%lld", static_cast<long long>(end.wallContacts));
  std::printf(" ke_rot=%.4g max_disp_um=%.4g threads=%d status=%s\n", end.kineticRotational,
              1e6 * end.maxDisplacement, world.threadCount(), statusSeen == dem::kStepOk ? "ok" : "problem");

  const dem::StepProfile& p = world.profile();
  const double staged = p.integrate + p.walls + p.broadphase + p.pairForces + p.wallForces;
  const double stepCount = static_cast<double>(std::max<int64_t>(p.stepCount, 1));
  std::printf("PROFILE integrate_s=%.4f walls_s=%.4f broadphase_s=%.4f pair_forces_s=%.4f "
              "wall_forces_s=%.4f unstaged_s=%.4f rebuilds=%d steps=%lld "
              "ns_per_particle_step=%.2f ns_per_pair_contact=%.2f ns_per_candidate_pair=%.2f "
              "ns_per_wall_contact=%.2f broadphase_us_per_rebuild=%.1f mean_pair_contacts=%.1f "
              "mean_wall_contacts=%.1f candidate_pairs_end=%lld\n",
              p.integrate, p.walls, p.broadphase, p.pairForces, p.wallForces, loopSeconds - staged,
              p.rebuildCount, static_cast<long long>(p.stepCount),
              1e9 * loopSeconds / (stepCount * n),
              pairContactSteps > 0 ? 1e9 * p.pairForces / static_cast<double>(pairContactSteps) : 0.0,
              candidatePairs > 0 ? 1e9 * p.pairForces / (static_cast<double>(candidatePairs) * stepCount) : 0.0,
              wallContactSteps > 0 ? 1e9 * p.wallForces / static_cast<double>(wallContactSteps) : 0.0,
              p.rebuildCount > 0 ? 1e6 * p.broadphase / p.rebuildCount : 0.0,
              static_cast<double>(pairContactSteps) / stepCount, static_cast<double>(wallContactSteps) / stepCount,
              static_cast<long long>(candidatePairs));
  if (statusSeen != dem::kStepOk) {
    std::fprintf(stderr, "agridem_bench_case: step status flags 0x%x; first: %s\n", statusSeen,
                 firstProblem.c_str());
    return 3;
  }
  return 0;
}
