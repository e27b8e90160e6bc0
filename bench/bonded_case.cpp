// agridem_bench_bonded: the peers' "bonded" benchmark (three-point bending of a bonded stalk
// internode, YADE only among the peers) run in agridem on the same inputs and parameters.
//
//   agridem_bench_bonded [--steps N] [--inputs DIR] [--law parallel|timoshenko]
//
// Inputs (the peers' gen/make_inputs.py; read from DIR, default "."):
//   stalk_atoms.txt   276 spheres, one a line: x y z r (SI)
//   stalk_bonds.txt   632 bonds, one a line: i j (0-based sphere indices)
//   supports.stl      the two fixed support cylinders (r = 10 mm, x = +-50 mm)
//   indenter.stl      the indenter cylinder, moved down at 0.1 m/s (kinematic)
// Steps: --steps, else the environment variable STEPS, else 100000. The bond law: --law,
// else BOND_LAW, else "parallel" (the law YADE runs: see below). THREADS is read and ignored.
//
// Parameters (peers' README, case (b), and yade_bonded.py): E = 2.5e8 Pa, nu = 0.25 (G = 1e8
// Pa), rho = 2650 kg/m^3, bond radius = r, L = 2r; bonds undamped and unbreakable
// (strengths 1e12 Pa); g = 9.81 m/s^2 along -z; dt = 1e-6 s; skin 0.5 mm (YADE's verletDist).
// The parallel bond then has exactly YADE's CohFrictPhys stiffnesses: k_n = EA/L = 1.0117e6
// N/m, k_s = GA/L = 4.0467e5 N/m, k_bend = EI/L = 1.6786 N m, k_twist = GJ/L = 1.3429 N m,
// incremental as YADE's useIncrementalForm. The Timoshenko law uses the same E and nu.
// Contacts (non-bonded pairs and tools): agridem's Hertz-Mindlin without damping (e = 1;
// YADE's are undamped linear springs), mu = 0.3, no rolling friction; the tools are steel
// (E = 2.1e11 Pa, nu = 0.3; model.md §4), YADE's are linear springs of kn = 4/3 young r.
//
// Output, on stdout, the line the peers' run_all.sh parses:
//   RESULT N=<n> steps=<s> loop_s=<seconds> bonds=<n> peak_force_N=<F> [k=v ...]
// then STATE (a fingerprint of the final state, to compare builds) and PROFILE (seconds per stage).
// loop_s is the wall-clock time of the stepping loop (the indenter force is read every 100
// steps inside it, as YADE's PyRunner does). peak_force_N is the largest upward force of the
// particles on the indenter at those samples.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/dem.h"
#include "machine/mesh_import.h"

namespace {

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr, "agridem_bench_bonded: %s\nusage: agridem_bench_bonded [--steps N] [--inputs DIR] [--law parallel|timoshenko]\n", why);
  std::exit(2);
}

int64_t parseSteps(const char* text, const char* what) {
  char* end = nullptr;
  const long long v = std::strtoll(text, &end, 10);
  if (!end || *end != '\0' || v < 0) {
    std::fprintf(stderr, "agridem_bench_bonded: %s = '%s': must be an integer >= 0\n", what, text);
    std::exit(2);
  }
  return v;
}

dem::WallDef wallFromMesh(const std::string& path, const std::string& name, int material) {
  const machine::TriangleMesh mesh = machine::importMesh(path);
  dem::WallDef w;
  w.name = name;
  w.material = material;
  w.localVertices.assign(mesh.vertices.begin(), mesh.vertices.end());
  w.triangles = mesh.triangles;
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  std::string inputs = ".";
  int64_t steps = 100000;
  bool stepsGiven = false;
  std::string law = std::getenv("BOND_LAW") && *std::getenv("BOND_LAW") ? std::getenv("BOND_LAW") : "parallel";
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--steps") && a + 1 < argc) {
      steps = parseSteps(argv[++a], "--steps");
      stepsGiven = true;
    } else if (!std::strcmp(argv[a], "--inputs") && a + 1 < argc) {
      inputs = argv[++a];
    } else if (!std::strcmp(argv[a], "--law") && a + 1 < argc) {
      law = argv[++a];
    } else {
      usage((std::string("unknown argument ") + argv[a]).c_str());
    }
  }
  if (!stepsGiven) {
    if (const char* env = std::getenv("STEPS"); env && *env) steps = parseSteps(env, "STEPS");
  }
  if (law != "parallel" && law != "timoshenko") usage("the bond law must be parallel or timoshenko");

  try {
    // ---- set-up (not timed) ----
    const double E = 2.5e8, nu = 0.25, rho = 2650.0, mu = 0.3;
    dem::WorldDef def;
    def.materials.push_back(dem::MaterialDef{"stalk", rho, E, nu});
    def.materials.push_back(dem::MaterialDef{"steel", 7850.0, 2.1e11, 0.3});
    def.interactions.push_back(dem::InteractionDef{0, 0, 1.0, mu, 0.0});
    def.interactions.push_back(dem::InteractionDef{0, 1, 1.0, mu, 0.0});
    std::ifstream atoms(inputs + "/stalk_atoms.txt");
    if (!atoms) throw std::runtime_error(inputs + "/stalk_atoms.txt: cannot be read");
    double x, y, z, r;
    while (atoms >> x >> y >> z >> r) {
      int t = -1;
      for (size_t k = 0; k < def.templates.size(); ++k)
        if (def.templates[k].spheres[0].radius == r) t = static_cast<int>(k);
      if (t < 0) {
        def.templates.push_back(dem::TemplateDef{"sphere", {dem::SphereDef{dem::Vec3::Zero(), r}}, 0});
        t = static_cast<int>(def.templates.size()) - 1;
      }
      def.particles.push_back(dem::ParticleDef{t, dem::Vec3(x, y, z), dem::Quat::Identity(), dem::Vec3::Zero(), dem::Vec3::Zero()});
    }
    std::ifstream bondsFile(inputs + "/stalk_bonds.txt");
    if (!bondsFile) throw std::runtime_error(inputs + "/stalk_bonds.txt: cannot be read");
    int i, j;
    while (bondsFile >> i >> j) def.bonds.push_back(dem::BondDef{i, j, 0, 0, 0});
    dem::BondTypeDef bond;
    bond.name = law == "parallel" ? "stalk parallel bond" : "stalk Timoshenko beam";
    bond.law = law == "parallel" ? dem::BondLaw::ParallelBond : dem::BondLaw::TimoshenkoBeam;
    bond.youngsModulus = E;
    bond.poissonRatio = nu;
    bond.maxCompressiveStress = bond.maxTensileStress = bond.maxShearStress = 1e12;
    bond.dampingCoefficient = 0.0;
    bond.radiusMultiplier = 1.0;
    def.bondTypes.push_back(bond);
    def.walls.push_back(wallFromMesh(inputs + "/supports.stl", "supports", 1));
    def.walls.push_back(wallFromMesh(inputs + "/indenter.stl", "indenter", 1));
    def.gravity = dem::Vec3(0, 0, -9.81);
    def.timeStep = 1e-6;
    def.skin = 0.5e-3;
    dem::World world(def);
    const dem::WallId indenter = world.findWall("indenter"), supports = world.findWall("supports");
    const dem::Vec3 speed(0, 0, -0.1);

    // ---- timed loop ----
    double peak = 0.0;
    int64_t peakStep = 0;
    uint32_t status = dem::kStepOk;
    const auto t0 = std::chrono::steady_clock::now();
    for (int64_t k = 1; k <= steps; ++k) {
      dem::Transform pose;
      pose.position = speed * (static_cast<double>(world.stepCount() + 1) * def.timeStep);
      world.setWallState(indenter, pose, speed, dem::Vec3::Zero());
      status |= world.step();
      if (k % 100 == 0) {
        const double fz = world.wallWrench(indenter).force.z();
        if (fz > peak) {
          peak = fz;
          peakStep = k;
        }
      }
    }
    const double loop = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // ---- report ----
    std::printf("RESULT N=%d steps=%lld loop_s=%.4f bonds=%d peak_force_N=%.10g law=%s particle_steps_per_s=%.4g "
                "bond_steps_per_s=%.4g bonds_end=%d peak_at_step=%lld indenter_dz_m=%.4g support_fz_end_N=%.4g "
                "tool_contacts=%d status=%u\n",
                world.particleCount(), static_cast<long long>(steps), loop, world.bondCount(), peak, law.c_str(),
                world.particleCount() * steps / std::max(loop, 1e-12), world.bondCount() * steps / std::max(loop, 1e-12),
                world.intactBondCount(), static_cast<long long>(peakStep), world.wallPose(indenter).position.z(),
                world.wallWrench(supports).force.z(), world.wallContactCount(), status);
    // Fingerprint of the final state, to compare two builds on the same STEPS: changes beyond
    // round-off show up here first (the peak force above is printed to 10 digits for the same).
    dem::Vec3 meanPosition = dem::Vec3::Zero(), meanSpin = dem::Vec3::Zero();
    for (int k = 0; k < world.particleCount(); ++k) {
      meanPosition += world.positions()[k] / world.particleCount();
      meanSpin += world.angularVelocities()[k] / world.particleCount();
    }
    std::printf("STATE mean_position_m=%.12g,%.12g,%.12g mean_angular_velocity_rad_s=%.12g,%.12g,%.12g "
                "indenter_fz_end_N=%.12g\n",
                meanPosition.x(), meanPosition.y(), meanPosition.z(), meanSpin.x(), meanSpin.y(), meanSpin.z(),
                world.wallWrench(indenter).force.z());
    const dem::StepProfile& p = world.profile();
    std::printf("PROFILE integrate_s=%.4f walls_s=%.4f broadphase_s=%.4f pair_s=%.4f bond_s=%.4f wall_s=%.4f rebuilds=%d\n",
                p.integrate, p.walls, p.broadphase, p.pairForces, p.bondForces, p.wallForces, p.rebuildCount);
    // kStepLargeOverlap is reported (status= above, message below) but not a failure: near the
    // end of the stroke a Hertz tool contact reaches 20 % of r (docs/bonds.md, "bonded" bench).
    if (status != dem::kStepOk) std::fprintf(stderr, "agridem_bench_bonded: %s\n", world.statusMessage().c_str());
    return (status & ~static_cast<uint32_t>(dem::kStepLargeOverlap)) == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "agridem_bench_bonded: %s\n", e.what());
    return 1;
  }
}
