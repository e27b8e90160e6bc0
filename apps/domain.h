// The domain of a run (docs/scenarios.md, solver.domain; docs/dem.md, "The domain"): the box
// the particles are kept in, from the scenario or by the default rule, and the watch over the
// particles that leave it (a warning each, the count for summary.json, the stop when too many
// of the specimen's have left).
#pragma once

#include <ostream>
#include <string>

#include "apps/output_h5.h"
#include "apps/scenario.h"
#include "coupling/simulation.h"
#include "dem/dem.h"

namespace app {

/// The default domain's margin: on each side, this share of the largest extent of the box
/// around the parts (with their sweep) and the specimen.
inline constexpr double kDefaultDomainMargin = 0.5;

/// The default domain (unit: m, world): the bounding box of the specimen's spheres and of every
/// part's mesh at its start pose, with the sweep of its motion where it is simple (a kinematic
/// part: its mesh also moved by velocity x duration, or by the stop displacement along its
/// velocity when the duration is open; a hinged part: the sphere of its farthest vertex about
/// the pivot, every angle; a free dynamic part: its start only), grown on each side by
/// kDefaultDomainMargin of the box's largest extent. `duration`: the run's (s), may be infinite.
/// Not enabled (no box) for a scenario without parts: nothing holds its specimen, whose free
/// flight is then the point of the run (a verification case).
dem::DomainBox defaultDomain(const ScenarioDef& def, const coupling::SimulationDef& sim, double duration);

/// Sets sim.world.domain from solver.domain, or to defaultDomain. Returns the log's note line
/// ("domain: ..."). A given box that does not hold every sphere centre of the specimen is a
/// ScenarioError naming solver.domain's file and line, the first particles outside and the rule.
std::string setUpDomain(const ScenarioDef& def, coupling::SimulationDef& sim, double duration);

/// Marks in a frame what the domain took out: particleActive per particle, and the bonds that
/// went with a removed particle (intact 0, mode 4, the time it left).
void markRemovedInFrame(const dem::World& world, FrameData& frame);

/// Watches the particles a run takes out of its domain (dem::World::particleRemovalHistory):
/// a warning line for each (time, particle id, position, energy), the first kMaxListed of them
/// and then one per batch; the count; and the stop when more than solver.max_removed_fraction
/// of the particles have left.
class DomainWatch {
 public:
  static constexpr int kMaxListed = 20;

  /// `box`: the world's domain (Prepared sim.world.domain, set by setUpDomain).
  DomainWatch(const ScenarioDef& def, const dem::World& world, const dem::DomainBox& box);
  /// After each advance: logs the removals since the last call (a line break first when the
  /// progress line is on a terminal). Returns true when the run must stop (stopMessage()).
  bool update(std::ostream& log, bool progressOnTerminal);
  int removedCount() const { return m_seen; }
  /// Why the run stopped: how many left, of how many, where and through which faces, what to
  /// check. Empty while it goes on.
  const std::string& stopMessage() const { return m_stop; }
  /// What the watch has counted (removals seen, per face: x min, x max, y min, y max, z min,
  /// z max), for the checkpoint (apps/run_checkpoint.h) and its restore.
  struct Tally {
    int seen = 0;
    int faceCount[6] = {};
  };
  Tally tally() const;
  void restoreTally(const Tally& t);
  /// The log's closing line ("particles removed: ..."); empty when none left.
  std::string closingLine() const;

 private:
  const dem::World& m_world;
  dem::DomainBox m_box;
  double m_maxFraction = 0.2;
  int m_seen = 0;
  int m_faceCount[6] = {};  ///< removals through x min, x max, y min, y max, z min, z max
  std::string m_stop;
  std::string whereText() const;
};

}  // namespace app
