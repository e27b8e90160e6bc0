// The HDF5 result file of a run (layout: docs/output.md). Written as the run goes, at a cost
// that never dominates the step loop: time-series rows are kept in memory and written in
// chunks of rows, frames are written when they come, and the file is flushed on a wall-clock
// interval (flushInterval, default kDefaultFlushInterval) and at the end, not per append. A
// run that dies leaves a readable file holding everything up to its last flush.
// HDF5 types stay in output_h5.cpp.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <utility>
#include <memory>
#include <string>
#include <vector>

#include "dem/math.h"

namespace app {

/// Schema version of the result file, root attribute `schema_version`. Bump on any change of
/// the layout in docs/output.md.
inline constexpr int kResultSchemaVersion = 1;

/// Wall-clock time between two flushes of the result file (unit: s). A run that is killed
/// loses at most the output of this long; a flush takes a few tenths of a millisecond in the
/// Charpy case (docs/performance.md §7), so every 5 s it costs nothing measurable.
inline constexpr double kDefaultFlushInterval = 5.0;

/// Time-series rows kept in memory before they are written as one block (one hyperslab per
/// dataset), unless the flush interval comes first.
inline constexpr int64_t kSeriesBufferRows = 1024;

/// Thrown when the result file cannot be created or written (path and HDF5 message).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A machine part as it appears in the file: name and mesh in the part frame.
struct BodyLayout {
  std::string name;
  std::string motion;                          ///< "static", "kinematic" or "dynamic"
  std::vector<dem::Vec3> vertices;             ///< (unit: m, part frame)
  std::vector<std::array<int, 3>> triangles;   ///< indices into vertices
};

/// What is fixed for the whole run: created with the file.
struct ResultLayout {
  std::string scenarioName;
  std::vector<std::pair<std::string, std::string>> sources;  ///< scenario files (name, text)
  std::vector<BodyLayout> bodies;
  std::vector<std::string> energyTerms;        ///< names of the ledger terms, in row order
  // Particles (fixed count for the run) and their spheres.
  std::vector<int64_t> particleId;             ///< stable id (tag) per particle
  std::vector<int32_t> particleType;           ///< template index per particle
  std::vector<double> particleRadius;          ///< bounding radius per particle (unit: m)
  std::vector<std::string> templateNames;      ///< by template index
  std::vector<int32_t> sphereParticle;         ///< owning particle per sphere
  std::vector<double> sphereRadius;            ///< per sphere (unit: m)
  // Bonds.
  std::vector<std::array<int32_t, 2>> bondEnds;  ///< particle indices
  std::vector<int32_t> bondType;               ///< index into bondTypeNames
  std::vector<std::string> bondTypeNames;
};

/// One row of the time series.
struct SeriesRow {
  double time = 0.0;                           ///< (unit: s)
  /// Per body, in layout order.
  std::vector<dem::Vec3> position;             ///< part frame origin (unit: m, world)
  std::vector<dem::Quat> orientation;          ///< part frame -> world
  std::vector<dem::Vec3> velocity;             ///< of the centre of mass (unit: m/s)
  std::vector<dem::Vec3> angularVelocity;      ///< (unit: rad/s)
  std::vector<dem::Vec3> force;                ///< of the particles on the body (unit: N)
  std::vector<dem::Vec3> torque;               ///< about the centre of mass (unit: N m)
  std::vector<dem::Vec3> driveDisplacement;    ///< kinematic drive travel (unit: m)
  std::vector<double> energy;                  ///< per ledger term (unit: J), layout order
  double energyResidual = 0.0;                 ///< ledger residual (unit: J)
  int64_t bondsBroken = 0;                     ///< so far
  int64_t steps = 0;
};

/// One output frame: particle, sphere, bond and mesh states.
struct FrameData {
  double time = 0.0;                           ///< (unit: s)
  std::vector<dem::Vec3> particlePosition;     ///< centre of mass (unit: m)
  std::vector<dem::Quat> particleOrientation;
  std::vector<dem::Vec3> particleVelocity;     ///< (unit: m/s)
  std::vector<dem::Vec3> particleAngularVelocity;  ///< (unit: rad/s)
  std::vector<dem::Vec3> spherePosition;       ///< (unit: m)
  /// Per particle: 1 in the run, 0 taken out of the domain (at rest where it left); empty: all 1.
  std::vector<uint8_t> particleActive;
  std::vector<uint8_t> bondIntact;             ///< 1 intact, 0 broken, per bond
  std::vector<double> bondBreakTime;           ///< (unit: s), NaN while intact
  /// 0 intact, 1 tension, 2 compression, 3 shear, 4 removed with a particle that left the domain
  std::vector<int8_t> bondBreakMode;
  std::vector<std::vector<dem::Vec3>> bodyVertices;  ///< per body, world positions (unit: m)
};

/// Wall-clock time the writer spent, accumulated (unit: s). series, frames and flush are the
/// caller's time in the writer's calls: with the writer's own thread (writeInBackground) that
/// is handing the data over and waiting for it, and `background` is the thread's own time,
/// spent beside the caller's.
struct WriterProfile {
  double series = 0.0;      ///< buffering rows and writing (or handing over) the blocks of rows
  double frames = 0.0;      ///< writing (or handing over) frames
  double flush = 0.0;       ///< H5Fflush of the whole file (or waiting for the writer's thread)
  double background = 0.0;  ///< the writer's thread at work (0 without one)
  int64_t flushes = 0;      ///< flushes (the one at creation not counted)
};

/// Time-series rows handed to the writer's thread as one block (writeInBackground): a quarter
/// of kSeriesBufferRows, so that what is left for the end of a run is small.
inline constexpr int64_t kBackgroundBlockRows = 256;

/// Jobs (blocks of rows, frames, flushes) that may wait for the writer's thread before the
/// caller waits for it: the memory a slow disk can take is bounded.
inline constexpr size_t kBackgroundQueueJobs = 64;

/// Where a re-opened result file goes on (agridem resume): the rows and frames it keeps.
struct ResultAppendPoint {
  int64_t seriesRows = 0;
  int64_t frames = 0;
};

/// The result file. Not copyable.
class ResultWriter {
 public:
  /// Creates `path` + ".tmp", writes the fixed layout, flushes, calls `beforePublish` (when
  /// set: e.g. removing an old result) and renames the file to `path`, replacing one there.
  /// `flushInterval`: the wall-clock time between flushes (unit: s; 0: after every append).
  /// Throws OutputError (then no temporary file is left).
  ResultWriter(const std::string& path, const ResultLayout& layout, bool writeParticles, bool writeBonds,
               double flushInterval = kDefaultFlushInterval, const std::function<void()>& beforePublish = {});
  /// Re-opens the result file at `path` for appending (agridem resume): every time-series
  /// dataset cut to `at.seriesRows` rows and every frame dataset to `at.frames` (what a killed
  /// run wrote after its checkpoint is dropped), status `running`, flushed. `layout`: the run's
  /// (body and energy-term names, in row order; the counts). Throws OutputError when the file
  /// lacks a dataset of the layout or holds fewer rows or frames than asked.
  ResultWriter(const std::string& path, const ResultLayout& layout, const ResultAppendPoint& at, bool writeParticles,
               bool writeBonds, double flushInterval);
  /// Writes the rows still in memory and flushes; errors are swallowed here (call setStatus
  /// or flush first to see them).
  ~ResultWriter();
  ResultWriter(const ResultWriter&) = delete;
  ResultWriter& operator=(const ResultWriter&) = delete;

  /// From now on the file is written by a thread of the writer's own (the HDF5 calls are
  /// made there and nowhere else): appends hand their data over and return; flush() and
  /// setStatus() wait until everything handed over is on disk. An error of that thread is
  /// thrown, as the same OutputError, by the next call. Results are the same bytes either way.
  void writeInBackground();
  /// Appends one row to the time series: kept in memory, written with the next block of
  /// kSeriesBufferRows rows (kBackgroundBlockRows in the background) or the next flush. Flushes
  /// when the interval has passed. Throws OutputError.
  void appendSeries(const SeriesRow& row);
  /// Writes one frame now, or hands it over in the background (not flushed); flushes when the
  /// interval has passed. Throws OutputError.
  void appendFrame(const FrameData& frame);
  void appendFrame(FrameData&& frame);
  /// Writes the rows in memory and flushes the file: what has been appended is on disk.
  /// Throws OutputError.
  void flush();
  /// Sets the root attribute `status` ("running", "completed", "interrupted", "failed: ...")
  /// and flushes (with the rows in memory); what has been appended is on disk.
  void setStatus(const std::string& status);
  /// Frames and series rows appended so far (rows in memory included).
  int64_t frameCount() const;
  int64_t seriesCount() const;
  /// Flushes so far, the one at creation included.
  int64_t flushCount() const;
  /// Time spent writing so far.
  WriterProfile profile() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

/// What `agridem info` prints: a summary of a result file. Throws OutputError.
std::string describeResultFile(const std::string& path);

/// Reads a 1-D double dataset (e.g. "/series/time") of a result file, for tests and tools.
std::vector<double> readResultSeries(const std::string& path, const std::string& dataset);
/// Reads a string attribute of the root group (e.g. "status"); empty when missing.
std::string readResultAttribute(const std::string& path, const std::string& name);

}  // namespace app
