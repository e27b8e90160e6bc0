// The set-up check: what `agridem check` reports and `agridem run` refuses before it starts
// (docs/cli.md, "What the check looks at"). It looks at the scenario as validated and at the
// particle system and machine built from it, at t = 0 and over the prescribed or hinged motion
// of the run: parts overlapping the specimen, clearances between parts, when the test part meets
// the specimen, the number of steps and an estimate of the wall time, time settings that would
// make the run hang, and values that were probably meant otherwise.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "apps/scenario.h"
#include "dem/dem.h"
#include "machine/machine.h"

namespace app {

/// Most DEM steps a run may take; more is refused (a time step too small for the duration).
inline constexpr double kMaxRunSteps = 1e9;
/// Penetration of a sphere into a part at t = 0 above which it is an overlap (unit: m): far
/// above round-off at the rigs' size (1e-17 m at 0.1 m), far below any overlap that loads a
/// contact (a sphere of the internode, r = 2.6 mm, is loaded by 1 N at about 1 um).
inline constexpr double kOverlapTolerance = 1e-9;
/// Most samples of one pair of parts' motion for the clearance; beyond it the samples are spaced
/// by the run's duration / kMaxClearanceSamples, and the note says so.
inline constexpr int kMaxClearanceSamples = 20000;
/// Wall-time estimate: seconds per particle-step of a whole run on one thread (the Charpy cut,
/// 68.9 us per step for 295 particles, docs/performance.md §9), rounded up.
inline constexpr double kSecondsPerParticleStep = 0.25e-6;
/// Speed of a tool in a quasi-static test (bending, compression) above which the check warns
/// (unit: m/s), after the loading speed-up: the laboratory's rates are mm/min.
inline constexpr double kQuasiStaticSpeedLimit = 1.0;

/// What the run will use, beyond the scenario (command-line overrides applied).
struct SetupRunParams {
  double demTimeStep = 0.0;      ///< dt (unit: s)
  double machineTimeStep = 0.0;  ///< H, one coupled step = n dt (unit: s)
  double duration = 0.0;         ///< simulated time (unit: s); +infinity: until solver.stop
  double speedup = 1.0;          ///< loading speed-up applied to kinematic velocities
};

/// A part as drawn by `agridem preview`: its triangles in the world frame.
struct SetupPartGeometry {
  std::string name;
  std::vector<Eigen::Vector3d> vertices;            ///< at t = 0 (unit: m, world)
  std::vector<std::array<int, 3>> triangles;
  std::vector<Eigen::Vector3d> verticesAtImpact;    ///< hinged test part: where it meets the specimen; else empty
};

/// The smallest clearance of a moving part to another part over the run's motion.
struct PartClearance {
  std::string moving, other;  ///< part names
  double distance = 0.0;      ///< (unit: m); 0 when they overlap
  bool overlapping = false;
  double time = 0.0;          ///< when (unit: s)
};

/// What the check found.
struct SetupFindings {
  std::vector<std::string> errors;    ///< the run cannot work: refused (each located where a key is at fault)
  std::vector<std::string> warnings;  ///< probably meant otherwise
  std::vector<std::string> notes;     ///< what was measured (clearances, impact, estimate)
  std::optional<double> wallTimeEstimate;  ///< of the whole run on one thread (unit: s), as the note says
  std::vector<PartClearance> clearances;  ///< every moving part against every other part
  std::optional<double> impactTime;   ///< when the test part first touches the specimen (unit: s)
  std::vector<SetupPartGeometry> parts;
  std::vector<Eigen::Vector3d> sphereCenters;  ///< the specimen at t = 0 (unit: m, world)
  std::vector<double> sphereRadii;             ///< (unit: m)
};

/// Runs every check on `def` as built into `world` and `machine` (before the first step).
SetupFindings checkSetup(const ScenarioDef& def, const dem::World& world, const machine::Machine& machine,
                         const SetupRunParams& params);

/// Where a key was written, as a message prefix "file:line: key" (the scenario file alone when
/// the key was not written: a default).
std::string keyLocation(const ScenarioDef& def, const std::string& path);

}  // namespace app
