// The cost of the result file's writer (apps/output_h5.h) at the Charpy case's size: 3 bodies,
// 17 ledger terms, 295 particles, 475 spheres, 830 bonds, 3 meshes of 1000 vertices. One
// appended series row (buffered; the block writes every kSeriesBufferRows rows amortised), one
// frame, one flush after a second's worth of the case's output (250 rows, 5 frames). Speed is
// measured here, never asserted.
//
//   agridem_bench_output [--benchmark_filter=...] [--benchmark_repetitions=N]
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "apps/output_h5.h"

namespace {

namespace fs = std::filesystem;
using dem::Vec3;

constexpr int kBodies = 3, kParticles = 295, kSpheres = 475, kBonds = 830, kVertices = 1000;
constexpr int kEnergyTerms = 17;

std::string scratchFile() {
  return (fs::temp_directory_path() / ("agridem_bench_output_" + std::to_string(getpid()) + ".h5")).string();
}

app::ResultLayout charpyLayout() {
  app::ResultLayout l;
  l.scenarioName = "bench";
  for (int b = 0; b < kBodies; ++b) {
    app::BodyLayout body;
    body.name = "body" + std::to_string(b);
    body.motion = "dynamic";
    for (int v = 0; v < kVertices; ++v) body.vertices.push_back(Vec3(v, 0, 0));
    for (int t = 0; t + 2 < kVertices; t += 3) body.triangles.push_back({t, t + 1, t + 2});
    l.bodies.push_back(body);
  }
  for (int e = 0; e < kEnergyTerms; ++e) l.energyTerms.push_back("term" + std::to_string(e));
  for (int p = 0; p < kParticles; ++p) {
    l.particleId.push_back(p);
    l.particleType.push_back(0);
    l.particleRadius.push_back(1e-3);
  }
  l.templateNames = {"ball"};
  for (int s = 0; s < kSpheres; ++s) {
    l.sphereParticle.push_back(s % kParticles);
    l.sphereRadius.push_back(1e-3);
  }
  for (int b = 0; b < kBonds; ++b) {
    l.bondEnds.push_back({b % kParticles, (b + 1) % kParticles});
    l.bondType.push_back(0);
  }
  l.bondTypeNames = {"glue"};
  return l;
}

app::SeriesRow row(double t) {
  app::SeriesRow r;
  r.time = t;
  for (int b = 0; b < kBodies; ++b) {
    r.position.push_back(Vec3(t, 0, 0));
    r.orientation.push_back(dem::Quat::Identity());
    r.velocity.push_back(Vec3(1, 0, 0));
    r.angularVelocity.push_back(Vec3::Zero());
    r.force.push_back(Vec3(0, 0, t));
    r.torque.push_back(Vec3::Zero());
    r.driveDisplacement.push_back(Vec3::Zero());
  }
  r.energy.assign(kEnergyTerms, t);
  return r;
}

app::FrameData frame(double t) {
  app::FrameData f;
  f.time = t;
  f.particlePosition.assign(kParticles, Vec3(t, 0, 0));
  f.particleOrientation.assign(kParticles, dem::Quat::Identity());
  f.particleVelocity.assign(kParticles, Vec3::Zero());
  f.particleAngularVelocity.assign(kParticles, Vec3::Zero());
  f.spherePosition.assign(kSpheres, Vec3(t, 0, 0));
  f.bondIntact.assign(kBonds, 1);
  f.bondBreakTime.assign(kBonds, std::nan(""));
  f.bondBreakMode.assign(kBonds, 0);
  f.bodyVertices.assign(kBodies, std::vector<Vec3>(kVertices, Vec3(t, 0, 0)));
  return f;
}

// One series row appended (the row itself made beforehand, as the runner makes it).
void BM_AppendSeriesRow(benchmark::State& state) {
  const std::string path = scratchFile();
  {
    app::ResultWriter w(path, charpyLayout(), true, true, 3600.0);
    const app::SeriesRow r = row(0.5);
    for (auto _ : state) w.appendSeries(r);
    state.counters["flushes"] = static_cast<double>(w.flushCount());
  }
  fs::remove(path);
}
BENCHMARK(BM_AppendSeriesRow)->Iterations(20480);

// One frame appended (not flushed).
void BM_AppendFrame(benchmark::State& state) {
  const std::string path = scratchFile();
  {
    app::ResultWriter w(path, charpyLayout(), true, true, 3600.0);
    const app::FrameData f = frame(0.5);
    for (auto _ : state) w.appendFrame(f);
  }
  fs::remove(path);
}
BENCHMARK(BM_AppendFrame)->Iterations(200);

// One flush after 250 rows and 5 frames (the rows' block write included).
void BM_FlushAfterOutput(benchmark::State& state) {
  const std::string path = scratchFile();
  {
    app::ResultWriter w(path, charpyLayout(), true, true, 3600.0);
    const app::SeriesRow r = row(0.5);
    const app::FrameData f = frame(0.5);
    for (auto _ : state) {
      state.PauseTiming();
      for (int i = 0; i < 250; ++i) w.appendSeries(r);
      for (int i = 0; i < 5; ++i) w.appendFrame(f);
      state.ResumeTiming();
      w.flush();
    }
  }
  fs::remove(path);
}
BENCHMARK(BM_FlushAfterOutput)->Iterations(40);

}  // namespace

BENCHMARK_MAIN();
