// Micro-benchmarks of the DEM core (Google Benchmark): one Hertz-Mindlin evaluation
// (dem::hertzMindlin, the inner kernel of both force stages), and one World::step of a small
// packed world like the peers' "packed" case (an FCC block with every neighbour pair
// pre-compressed by 4e-4 r, in a box of five planes). Speed is measured here, never asserted.
//
//   agridem_microbench [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "dem/contact_force.h"
#include "dem/dem.h"

namespace {

using dem::Vec3;

constexpr double kRadius = 2.57623e-3;      // peers' sphere radius (unit: m)
constexpr double kDensity = 2650.0;         // (unit: kg/m^3)
constexpr double kYoungsModulus = 2.5e8;    // (unit: Pa)
constexpr double kPoissonRatio = 0.25;

/// Pair parameters of two spheres of the peers' material (E* = E/(2(1-nu^2)), G* = G/(2(2-nu))).
dem::MaterialPairParams peerPairParams() {
  dem::MaterialPairParams p;
  p.effectiveYoungs = 1.0 / (2.0 * dem::youngsCompliance(kYoungsModulus, kPoissonRatio));
  p.effectiveShear = 1.0 / (2.0 * dem::shearCompliance(kYoungsModulus, kPoissonRatio));
  p.dampingFactor = 2.0 * std::sqrt(5.0 / 6.0) * std::abs(dem::dampingBeta(0.5));
  p.sqrtShearToNormal = std::sqrt(4.0 * p.effectiveShear / p.effectiveYoungs);
  p.friction = 0.3;
  p.restitution = 0.5;
  p.defined = true;
  return p;
}

// One contact evaluation; the overlap and velocities vary over a small table so that the
// compiler cannot hoist the work, and the shear spring is carried from call to call.
void BM_HertzMindlin(benchmark::State& state) {
  const dem::MaterialPairParams p = peerPairParams();
  const double mass = kDensity * 4.0 / 3.0 * M_PI * kRadius * kRadius * kRadius;
  constexpr int kTable = 64;
  std::vector<double> overlaps(kTable), speeds(kTable);
  std::vector<Vec3> tangential(kTable), normals(kTable);
  for (int k = 0; k < kTable; ++k) {
    overlaps[k] = 1e-7 * (1 + k % 17);
    speeds[k] = 1e-3 * ((k % 7) - 3);
    tangential[k] = Vec3(1e-3 * (k % 5), -1e-3 * (k % 3), 0.0);
    normals[k] = Vec3(0.01 * (k % 4), 0.0, 1.0).normalized();
  }
  Vec3 shear = Vec3::Zero();
  dem::HertzMindlinResult r;
  int k = 0;
  for (auto _ : state) {
    dem::hertzMindlin(p, 0.5 * kRadius, 0.5 * mass, overlaps[k], speeds[k], tangential[k], normals[k], shear,
                      1e-6, true, r);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(shear);
    k = (k + 1) & (kTable - 1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_HertzMindlin);

/// An FCC block of sites (i, j, k) h, i + j + k even, i, j, k < n, nearest neighbours at
/// 2r(1 - 2e-4), resting in a box of five planes touching its outer spheres.
dem::WorldDef packedWorldDef(int n) {
  dem::WorldDef def;
  def.materials.push_back(dem::MaterialDef{"particle", kDensity, kYoungsModulus, kPoissonRatio});
  def.interactions.push_back(dem::InteractionDef{0, 0, 0.5, 0.3, 0.0});
  def.templates.push_back(dem::TemplateDef{"sphere", {dem::SphereDef{Vec3::Zero(), kRadius}}, 0});
  const double h = 2.0 * kRadius * (1.0 - 2e-4) / std::sqrt(2.0);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        if ((i + j + k) % 2 != 0) continue;
        dem::ParticleDef p;
        p.position = Vec3(i * h, j * h, kRadius + k * h);
        def.particles.push_back(p);
      }
  const double far = (n - 1) * h + kRadius;
  auto plane = [](const char* name, const Vec3& point, const Vec3& normal) {
    dem::WallDef w;
    w.name = name;
    w.isPlane = true;
    w.planePoint = point;
    w.planeNormal = normal;
    return w;
  };
  def.walls.push_back(plane("floor", Vec3::Zero(), Vec3::UnitZ()));
  def.walls.push_back(plane("x0", Vec3(-kRadius, 0, 0), Vec3::UnitX()));
  def.walls.push_back(plane("x1", Vec3(far, 0, 0), -Vec3::UnitX()));
  def.walls.push_back(plane("y0", Vec3(0, -kRadius, 0), Vec3::UnitY()));
  def.walls.push_back(plane("y1", Vec3(0, far, 0), -Vec3::UnitY()));
  return def;
}

// One step of the packed block; items = particles, so items/s is particle-steps/s.
void BM_PackedStep(benchmark::State& state) {
  dem::World world(packedWorldDef(static_cast<int>(state.range(0))));
  for (int k = 0; k < 100; ++k) world.step();  // past the first list build
  for (auto _ : state) {
    benchmark::DoNotOptimize(world.step());
  }
  state.SetItemsProcessed(state.iterations() * world.particleCount());
  state.counters["particles"] = world.particleCount();
  state.counters["pair_contacts"] = world.pairContactCount();
}
BENCHMARK(BM_PackedStep)->Arg(8)->Arg(12);

}  // namespace

BENCHMARK_MAIN();
