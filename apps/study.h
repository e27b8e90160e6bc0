// Parameter studies (docs/studies.md): a study file names a base scenario, the values to vary
// by the scenario's own key paths, the design (grid or Latin hypercube), the outputs, and for a
// calibration the measured targets. This header holds the study file's model, the cases of a
// design, the case scenario files and the results table; running them is apps/study_exec.h.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "apps/scenario.h"
#include "apps/units.h"
#include "apps/yaml_tree.h"

namespace app {

/// One varied key: a list of values, or a range {from, to, scale}.
struct VaryKey {
  std::string path;                 ///< scenario key path, e.g. solver.duration
  std::string file;                 ///< study file and line of the entry, for messages
  int line = 0;
  bool isRange = false;
  std::vector<std::string> values;  ///< list form: the values as written ("8 ms")
  double from = 0.0, to = 0.0;      ///< range form (unit: SI of `dimension`)
  bool logScale = false;            ///< range form: values spaced evenly in log(value)
  std::optional<double> start;      ///< calibration start (unit: SI); none: the global start
  bool numeric = true;              ///< every value is a quantity (else the values are text)
  bool hadUnit = false;             ///< the values carry a unit (then `dimension` is theirs)
  Dimension dimension;
};

/// How the cases are chosen from the varied keys.
struct DesignSpec {
  enum class Kind { Grid, LatinHypercube };
  Kind kind = Kind::Grid;
  int points = 3;       ///< grid: values per range (lists keep their own values)
  int samples = 10;     ///< Latin hypercube: cases
  uint64_t seed = 1;    ///< Latin hypercube: of the permutations and the offsets in the strata
};

/// A measured value a calibration fits: a summary figure (relative error), or a curve of the
/// run's curve CSV against a measured CSV (relative error at each measured point).
struct TargetSpec {
  std::string output;        ///< summary key, or the curve's y column for a curve target
  std::string file;
  int line = 0;
  double value = 0.0;        ///< summary target (unit: SI, as the key's suffix says)
  double weight = 1.0;
  bool isCurve = false;
  std::string curveFile;     ///< measured CSV (x, y), resolved against the study file
  std::string xColumn;       ///< column of the run's curve CSV to interpolate at the measured x
  std::vector<std::pair<double, double>> measured;  ///< (x, y) read from curveFile
};

/// Settings of `agridem calibrate`.
struct CalibrateSpec {
  std::string algorithm = "bobyqa";  ///< bobyqa or nelder_mead (NLopt LN_BOBYQA, LN_NELDERMEAD)
  int startSamples = 4;              ///< global start: a Latin hypercube of this many cases, run at once
  int maxEvaluations = 40;           ///< budget, start samples included
  double tolerance = 1e-3;           ///< stop when the weighted RMS relative error is below this
  uint64_t seed = 1;
};

/// A study file.
struct StudyDef {
  std::string file;                  ///< as given
  std::string scenarioPath;          ///< the base scenario, resolved against the study file
  std::vector<VaryKey> vary;
  DesignSpec design;
  std::vector<std::string> outputs;  ///< summary keys in the table
  std::vector<TargetSpec> targets;   ///< calibrate only
  CalibrateSpec calibrate;
  /// calibrate only: list keys (`replicates:`) run at every point the search asks for, every
  /// combination of their values (e.g. specimen.layout_seed: [0, 1, 2, 3]); the point's
  /// objective is that of the replicates' mean. They are the last entries of `vary` (so the
  /// table, the case files and the plots show them), after the searched ranges.
  int replicateKeys = 0;
  TestKind testKind = TestKind::None;  ///< of the base scenario
  YamlNode baseTree;                 ///< the base scenario's merged tree (includes applied)
};

/// Loads and validates a study file and its base scenario (without overrides). Every problem
/// is thrown at once as ScenarioError (`file:line: key = value: rule`). `forCalibration`:
/// targets are required and every varied key must be a range.
StudyDef loadStudy(const std::string& path, bool forCalibration);

/// The value of one varied key in one case: the text written into the case's scenario, and
/// its SI value for the table (none for text values).
struct CaseValue {
  std::string text;
  std::optional<double> si;
};
using CaseValues = std::vector<CaseValue>;  ///< one per StudyDef::vary entry

/// The cases of the study's design, in order (grid: the first key varies slowest).
std::vector<CaseValues> designCases(const StudyDef& study);

/// Latin hypercube in the unit cube: `samples` points of `dims` coordinates in [0, 1), each
/// coordinate one point per stratum [k/n, (k+1)/n). Deterministic for a seed.
std::vector<std::vector<double>> latinHypercube(int samples, int dims, uint64_t seed);

/// A range key's value at unit coordinate u in [0, 1] (linear or log), in SI.
double rangeValue(const VaryKey& key, double u);
/// Inverse of rangeValue.
double rangeCoordinate(const VaryKey& key, double value);
/// The case value of a range key at SI value `value` (text "<value> <SI unit>").
CaseValue rangeCaseValue(const VaryKey& key, double value);

/// The overrides of one case, located at the study's vary entries.
std::vector<KeyOverride> caseOverrides(const StudyDef& study, const CaseValues& values);

/// Validates every case (the base scenario with the case's overrides, meshes included).
/// Throws ScenarioError with every distinct problem of every case, each prefixed with the case
/// number when the cases differ in it.
void validateCases(const StudyDef& study, const std::vector<CaseValues>& cases, int firstNumber = 1);

/// The scenario file of a case in `caseDir`: an include of the base scenario and the varied
/// keys over it (a list on the way of a key path is written whole). Includable.
std::string caseScenarioText(const StudyDef& study, const CaseValues& values, const std::string& caseDir);
/// The same without the include: a fragment to include after the base (best.yaml).
std::string caseFragmentText(const StudyDef& study, const CaseValues& values);

/// SI unit text of a dimension ("m", "Pa", "kg m^-1"); empty for dimensionless.
std::string siUnitText(const Dimension& d);
/// Shortest text that reads back as the same double.
std::string formatNumber(double v);

/// One row of the results table.
struct CaseResult {
  int number = 0;                    ///< 1-based case number: cases/<number>/
  CaseValues values;
  std::vector<std::optional<double>> outputs;  ///< per StudyDef::outputs
  std::string status;                ///< the run's status, or why there is none
  int exitCode = -1;
  double wallTime = 0.0;             ///< of the whole case, start-up included (unit: s)
  std::optional<double> objective;   ///< calibrate: weighted squared relative error
};

/// Reads cases/<n>/summary.json into `r.outputs` and `r.status` (the status stays as it is
/// when there is no summary).
void readCaseSummary(const StudyDef& study, const std::string& caseDir, CaseResult& r);

/// The table's header: case, varied keys (SI units in the names), outputs, status, exit_code,
/// wall_time_s, and objective when `withObjective`.
std::vector<std::string> resultColumns(const StudyDef& study, bool withObjective);
/// Writes DIR/results.csv and DIR/results.h5 (rows in case order; temp + rename). Throws
/// OutputError.
void writeResults(const StudyDef& study, const std::string& dir, const std::vector<CaseResult>& rows,
                  bool withObjective);
/// The table as aligned text for the terminal.
std::string formatResults(const StudyDef& study, const std::vector<CaseResult>& rows, bool withObjective);

}  // namespace app
