// The run's profile (apps/run_profile.h).
#include "apps/run_profile.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace app {
namespace {

// The DEM's stages as dem::StepProfile has them, one line each: a stage added there is one
// line here, and then in the table and in summary.json.
struct DemStage {
  const char* key;
  const char* label;
  double dem::StepProfile::*seconds;
};
constexpr DemStage kDemStages[] = {
    {"dem_integrate_s", "DEM integrate", &dem::StepProfile::integrate},
    {"dem_walls_s", "DEM wall update", &dem::StepProfile::walls},
    {"dem_broadphase_s", "DEM neighbour search", &dem::StepProfile::broadphase},
    {"dem_pair_forces_s", "DEM pair forces", &dem::StepProfile::pairForces},
    {"dem_bond_forces_s", "DEM bond forces", &dem::StepProfile::bondForces},
    {"dem_wall_forces_s", "DEM wall forces", &dem::StepProfile::wallForces},
};

}  // namespace

RunProfile collectProfile(const dem::StepProfile& dem, const coupling::CouplingProfile& coupling,
                          const WriterProfile& writer, const LoopTimers& loop, double loopSeconds, int64_t demSteps) {
  RunProfile p;
  p.loopSeconds = loopSeconds;
  p.demSteps = demSteps;
  p.neighbourRebuilds = dem.rebuildCount;
  p.flushes = writer.flushes;
  p.outputThreadSeconds = writer.background;
  double demStages = 0.0;
  for (const DemStage& s : kDemStages) {
    p.stages.push_back({s.key, s.label, dem.*s.seconds});
    demStages += dem.*s.seconds;
  }
  // The DEM step's time outside its stages (clock reads, status checks). The two clocks
  // differ by rounding, so a remainder below zero is shown as zero.
  p.stages.push_back({"dem_other_s", "DEM other", std::max(0.0, coupling.dem - demStages)});
  p.stages.push_back({"machine_s", "machine (Bullet)", coupling.machine});
  p.stages.push_back({"coupling_s", "coupling", coupling.coupling});
  p.stages.push_back({"measurements_s", "measurements", loop.measurements});
  p.stages.push_back({"ledger_s", "energy ledger", loop.ledger});
  p.stages.push_back({"output_series_s", "output: series rows", loop.seriesRows + writer.series});
  p.stages.push_back({"output_frames_s", "output: frames", loop.frames + writer.frames});
  p.stages.push_back({"output_flush_s", "output: flushes", writer.flush});
  double covered = 0.0;
  for (const ProfileStage& s : p.stages) covered += s.seconds;
  p.stages.push_back({"other_s", "other", std::max(0.0, loopSeconds - covered)});
  return p;
}

std::string formatProfile(const RunProfile& p) {
  std::ostringstream out;
  char line[160];
  std::snprintf(line, sizeof line, "profile: %lld DEM steps in %.3f s (%d neighbour rebuilds, %lld flushes)\n",
                static_cast<long long>(p.demSteps), p.loopSeconds, p.neighbourRebuilds,
                static_cast<long long>(p.flushes));
  out << line;
  std::snprintf(line, sizeof line, "  %-22s %10s %8s %12s\n", "stage", "seconds", "% loop", "us per step");
  out << line;
  auto row = [&](const std::string& label, double seconds) {
    const double share = p.loopSeconds > 0.0 ? 100.0 * seconds / p.loopSeconds : 0.0;
    const double perStep = p.demSteps > 0 ? 1e6 * seconds / static_cast<double>(p.demSteps) : 0.0;
    std::snprintf(line, sizeof line, "  %-22s %10.4f %8.1f %12.2f\n", label.c_str(), seconds, share, perStep);
    out << line;
  };
  for (const ProfileStage& s : p.stages) row(s.label, s.seconds);
  row("loop", p.loopSeconds);
  if (p.outputThreadSeconds > 0.0) {
    std::snprintf(line, sizeof line, "  (the result file's own thread wrote for %.4f s beside the loop)\n", p.outputThreadSeconds);
    out << line;
  }
  return out.str();
}

SummaryValue profileSummary(const RunProfile& p) {
  std::vector<SummaryValue> members;
  members.emplace_back("loop_s", p.loopSeconds, std::nullopt);
  members.emplace_back("dem_steps", static_cast<double>(p.demSteps), std::nullopt);
  members.emplace_back("neighbour_rebuilds", static_cast<double>(p.neighbourRebuilds), std::nullopt);
  members.emplace_back("flushes", static_cast<double>(p.flushes), std::nullopt);
  for (const ProfileStage& s : p.stages) members.emplace_back(s.key, s.seconds, std::nullopt);
  members.emplace_back("output_thread_s", p.outputThreadSeconds, std::nullopt);
  return SummaryValue::object("profile", std::move(members));
}

}  // namespace app
