// Study files: parsing and validation, designs, case scenario files, the results table.
#include "apps/study.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <set>
#include <sstream>

#include "apps/input_file.h"
#include "apps/map_reader.h"
#include "apps/output_h5.h"
#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "apps/study_h5.h"

namespace app {
namespace {

namespace fs = std::filesystem;
using namespace yaml_detail;

// The dimension a summary key has, from its unit suffix (docs/output.md names them so).
Dimension summaryKeyDimension(const std::string& key) {
  auto endsWith = [&key](const std::string& s) {
    return key.size() >= s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0;
  };
  if (endsWith("_m_s")) return dim::kSpeed;
  if (endsWith("_J")) return dim::kEnergy;
  if (endsWith("_N")) return dim::kForce;
  if (endsWith("_m")) return dim::kLength;
  if (endsWith("_s")) return dim::kTime;
  return dim::kDimensionless;
}

// Summary keys a study may read: the numbers of summary.json (not the texts: scenario, status,
// wall_damping_mass). The run's own wall time is left
// out: the table's wall_time_s is the case's, and a figure that changes from run to run would
// make two runs of a study differ.
std::vector<std::string> numericSummaryKeys(TestKind kind) {
  std::vector<std::string> keys;
  for (const std::string& k : summaryKeys(kind))
    if (k != "scenario" && k != "status" && k != "wall_time_s" && k != "wall_damping_mass") keys.push_back(k);
  return keys;
}

// The columns of a run's curve CSV per test kind (written by runScenario, docs/output.md; the
// curve calibration test reads one back through them).
std::vector<std::string> curveColumns(TestKind kind) {
  switch (kind) {
    case TestKind::Bending: return {"displacement_m", "force_N"};
    case TestKind::Compression: return {"deflection_pct", "force_N", "displacement_m"};
    case TestKind::Cutting: return {"time_s", "cutting_force_N"};
    case TestKind::None: break;
  }
  return {"time_s", "particle_kinetic_J", "wall_contacts"};
}

std::string nearest(const std::string& key, const std::vector<std::string>& known) {
  std::string best;
  int bestDistance = 1 << 30;
  for (const std::string& k : known) {
    const int d = editDistance(key, k);
    if (d < bestDistance) {
      bestDistance = d;
      best = k;
    }
  }
  if (!best.empty() && bestDistance <= std::max<int>(2, static_cast<int>(key.size()) / 3))
    return " (did you mean \"" + best + "\"?)";
  std::string list;
  for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
  return " (known: " + list + ")";
}

void parseVary(const YamlNode* n, StudyDef& s, Problems& problems, bool forCalibration) {
  if (n == nullptr) return;
  for (const auto& [path, v] : n->entries) {
    VaryKey k;
    k.path = path;
    k.file = v.file;
    k.line = v.line;
    const std::string where = "vary." + path;
    std::vector<KeyPathSegment> segments;
    std::string error;
    if (!splitKeyPath(path, segments, error)) {
      problems.add(v, where, error);
      continue;
    }
    if (v.kind == Kind::Sequence) {
      if (forCalibration) {
        problems.addValue(v, where, "a calibration varies ranges only: give {from: A, to: B}");
        continue;
      }
      if (v.items.empty()) {
        problems.addValue(v, where, "must list at least one value");
        continue;
      }
      std::optional<Dimension> unitDim;
      for (const YamlNode& item : v.items) {
        if (item.kind != Kind::Scalar) {
          problems.addValue(item, where, "each value must be a single value, e.g. 8 ms");
          k.numeric = false;
          continue;
        }
        k.values.push_back(item.scalar);
        const QuantityParse q = parseQuantity(item.scalar);
        if (!q.quantity) {
          k.numeric = false;  // a name (bonds.model: [timoshenko, parallel]); the scenario checks it
          continue;
        }
        if (q.quantity->hadUnit) {
          if (unitDim && !(*unitDim == q.quantity->dimension))
            problems.addValue(item, where, "every value of one key must have the same dimension: expected " +
                                               describeDimension(*unitDim) + ", got " +
                                               describeDimension(q.quantity->dimension));
          unitDim = q.quantity->dimension;
        }
      }
      if (unitDim) {
        k.hadUnit = true;
        k.dimension = *unitDim;
      }
      s.vary.push_back(k);
    } else if (v.kind == Kind::Map) {
      MapReader r(v, where, problems);
      k.isRange = true;
      const YamlNode* from = r.require("from");
      const YamlNode* to = r.require("to");
      const std::optional<std::string> scale = r.choice("scale", {"linear", "log"}, false);
      const YamlNode* start = r.get("start");
      r.finish();
      k.logScale = scale == "log";
      bool ok = from != nullptr && to != nullptr;
      auto read = [&](const YamlNode* node, const std::string& key) -> std::optional<Quantity> {
        if (node == nullptr) return std::nullopt;
        const QuantityParse q = node->kind == Kind::Scalar ? parseQuantity(node->scalar) : QuantityParse{};
        if (!q.quantity) {
          problems.addValue(*node, where + "." + key, q.error.empty() ? "must be a value with a unit" : q.error);
          ok = false;
        }
        return q.quantity;
      };
      const std::optional<Quantity> qf = read(from, "from"), qt = read(to, "to");
      const std::optional<Quantity> qs = start ? read(start, "start") : std::nullopt;
      if (!ok || !qf || !qt) continue;
      k.hadUnit = qf->hadUnit || qt->hadUnit;
      k.dimension = qf->hadUnit ? qf->dimension : qt->dimension;
      for (const auto& [node, q, key] : {std::tuple{to, qt, "to"}, std::tuple{start, qs, "start"}}) {
        if (q && q->hadUnit && k.hadUnit && !(q->dimension == k.dimension))
          problems.addValue(*node, where + "." + key,
                            "wrong dimension: expected " + describeDimension(k.dimension) + " as `from`, got " +
                                describeDimension(q->dimension));
      }
      k.from = qf->value;
      k.to = qt->value;
      if (!(k.to > k.from)) problems.addValue(*to, where + ".to", "must be larger than `from`");
      if (k.logScale && !(k.from > 0.0)) problems.addValue(*from, where + ".from", "must be > 0 for scale: log");
      if (qs) {
        if (qs->value < k.from || qs->value > k.to)
          problems.addValue(*start, where + ".start", "must be within [from, to]");
        k.start = qs->value;
      }
      s.vary.push_back(k);
    } else {
      problems.addValue(v, where, "must be a list of values [a, b, ...] or a range {from: A, to: B, scale: linear|log}");
    }
  }
  if (s.vary.empty() && problems.list.empty()) problems.add(*n, "vary", "must name at least one key");
}

std::vector<std::pair<double, double>> readTwoColumnCsv(const std::string& path, const YamlNode& at,
                                                        const std::string& where, Problems& problems) {
  std::vector<std::pair<double, double>> points;
  if (const std::string reason = unreadableFileReason(path); !reason.empty()) {
    problems.addValue(at, where, "cannot read " + path + ": " + reason);
    return points;
  }
  std::ifstream in(path);
  std::string line;
  int lineNumber = 0;
  while (std::getline(in, line)) {
    ++lineNumber;
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    double x = 0.0, y = 0.0;
    if (!(fields >> x >> y)) {
      if (lineNumber == 1) continue;  // the header
      problems.add(at, where, path + ":" + std::to_string(lineNumber) + ": must be two numbers x, y");
      return {};
    }
    points.emplace_back(x, y);
  }
  if (points.empty()) problems.addValue(at, where, "the file has no (x, y) rows");
  return points;
}

void parseTargets(const YamlNode* n, StudyDef& s, Problems& problems, const std::string& studyDir) {
  if (n == nullptr) return;
  const std::vector<std::string> known = numericSummaryKeys(s.testKind);
  for (const auto& [key, v] : n->entries) {
    const std::string where = "targets." + key;
    TargetSpec t;
    t.output = key;
    t.file = v.file;
    t.line = v.line;
    if (v.kind != Kind::Map) {
      problems.addValue(v, where, "must be a map {value: 17.57 J, weight: 1} or {curve: FILE.csv, x: COLUMN}");
      continue;
    }
    MapReader r(v, where, problems);
    const YamlNode* value = r.get("value");
    const YamlNode* curve = r.get("curve");
    t.weight = r.quantity("weight", dim::kDimensionless, kPositive, 1.0);
    if (curve != nullptr) {
      t.isCurve = true;
      t.xColumn = r.string("x", true).value_or("");
      const std::vector<std::string> columns = curveColumns(s.testKind);
      if (std::find(columns.begin(), columns.end(), key) == columns.end())
        problems.add(v, where, "not a column of this scenario's curve CSV" + nearest(key, columns));
      if (const YamlNode* x = v.find("x"); x && !t.xColumn.empty() &&
                                           std::find(columns.begin(), columns.end(), t.xColumn) == columns.end())
        problems.addValue(*x, where + ".x", "not a column of this scenario's curve CSV" + nearest(t.xColumn, columns));
      const std::optional<std::string> file = r.string("curve", true);
      if (file) {
        t.curveFile = (fs::path(studyDir) / *file).lexically_normal().string();
        t.measured = readTwoColumnCsv(t.curveFile, *curve, where + ".curve", problems);
      }
      if (value != nullptr) problems.add(*value, where + ".value", "give value or curve, not both");
    } else {
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        problems.add(v, where, "not a summary figure of this scenario" + nearest(key, known));
      } else if (value == nullptr) {
        problems.add(v, where + ".value", "missing required key (or curve)");
      } else {
        const std::optional<double> x = r.readQuantity(*value, where + ".value", summaryKeyDimension(key), kAny);
        if (x && *x == 0.0) problems.addValue(*value, where + ".value", "must not be 0 (the error is relative)");
        t.value = x.value_or(1.0);
      }
    }
    r.finish();
    s.targets.push_back(t);
  }
}

}  // namespace

std::string formatNumber(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

std::string siUnitText(const Dimension& d) {
  if (d == dim::kDimensionless) return "";
  if (d == dim::kLength) return "m";
  if (d == dim::kTime) return "s";
  if (d == dim::kSpeed) return "m/s";
  if (d == dim::kAcceleration) return "m/s^2";
  if (d == dim::kMass) return "kg";
  if (d == dim::kForce) return "N";
  if (d == dim::kPressure) return "Pa";
  if (d == dim::kDensity) return "kg/m^3";
  if (d == dim::kEnergy) return "J";
  if (d == dim::kMomentOfInertia) return "kg m^2";
  if (d == dim::kAngle) return "rad";
  if (d == dim::kAngularSpeed) return "rad/s";
  std::string out;
  auto term = [&out](const char* unit, int power) {
    if (power == 0) return;
    out += (out.empty() ? "" : " ") + std::string(unit) + (power == 1 ? "" : "^" + std::to_string(power));
  };
  term("kg", d.mass);
  term("m", d.length);
  term("s", d.time);
  term("rad", d.angle);
  return out;
}

StudyDef loadStudy(const std::string& path, bool forCalibration) {
  std::vector<std::string> errors;
  const YamlDocument doc = loadYamlDocument(path, errors);
  if (!errors.empty()) throw ScenarioError(errors);
  StudyDef s;
  s.file = path;
  const std::string studyDir = fs::path(path).parent_path().string();
  Problems problems;
  MapReader root(doc.root, "", problems);
  const std::optional<std::string> scenario = root.string("scenario", true);
  const YamlNode* vary = root.map("vary", true);
  const YamlNode* design = root.map("design", false);
  const YamlNode* outputs = root.get("outputs");
  const YamlNode* targets = forCalibration ? root.map("targets", true) : nullptr;
  const YamlNode* calibrate = forCalibration ? root.map("calibrate", false) : nullptr;
  const YamlNode* replicates = forCalibration ? root.map("replicates", false) : nullptr;
  if (!forCalibration) {
    root.get("targets");    // read by agridem calibrate: a sweep of a calibration file is fine
    root.get("calibrate");
    root.get("replicates");
  }
  root.finish();
  if (!problems.list.empty()) throw ScenarioError(problems.list);

  // The base scenario first: its test kind decides the outputs there are.
  s.scenarioPath = (fs::path(studyDir) / *scenario).lexically_normal().string();
  if (const std::string reason = unreadableFileReason(s.scenarioPath); !reason.empty()) {
    problems.addValue(*doc.root.find("scenario"), "scenario", "cannot read " + s.scenarioPath + ": " + reason);
    throw ScenarioError(problems.list);
  }
  const ScenarioDef base = loadScenario(s.scenarioPath);
  s.testKind = base.test.kind;
  s.baseTree = loadYamlDocument(s.scenarioPath, errors).root;

  parseVary(vary, s, problems, forCalibration);
  if (replicates != nullptr) {
    // Lists of values, as a sweep's; after the searched ranges in `vary`.
    const size_t searched = s.vary.size();
    StudyDef listed;
    parseVary(replicates, listed, problems, false);
    for (VaryKey& k : listed.vary) {
      for (const VaryKey& v : s.vary)
        if (v.path == k.path)
          problems.add(*replicates->find(k.path), "replicates." + k.path, "is also a searched key of `vary`: give it in one place");
      if (k.isRange)
        problems.add(*replicates->find(k.path), "replicates." + k.path, "must be a list of values [a, b, ...], run at every point");
      s.vary.push_back(k);
    }
    s.replicateKeys = static_cast<int>(s.vary.size() - searched);
  }
  if (design != nullptr) {
    MapReader r(*design, "design", problems);
    const std::string kind = r.choice("kind", {"grid", "latin_hypercube"}, true).value_or("grid");
    s.design.kind = kind == "latin_hypercube" ? DesignSpec::Kind::LatinHypercube : DesignSpec::Kind::Grid;
    s.design.points = static_cast<int>(r.integer("points", 2, 1000, false).value_or(3));
    s.design.samples = static_cast<int>(r.integer("samples", 1, 100000, s.design.kind == DesignSpec::Kind::LatinHypercube).value_or(10));
    s.design.seed = static_cast<uint64_t>(r.integer("seed", 0, 1LL << 53, false).value_or(1));
    r.finish();
  }
  const std::vector<std::string> known = numericSummaryKeys(s.testKind);
  if (outputs == nullptr) {
    s.outputs = known;
  } else if (outputs->kind != Kind::Sequence || outputs->items.empty()) {
    problems.addValue(*outputs, "outputs", "must be a list of summary figures, e.g. [peak_force_N]");
  } else {
    for (size_t i = 0; i < outputs->items.size(); ++i) {
      const YamlNode& item = outputs->items[i];
      const std::string where = "outputs[" + std::to_string(i) + "]";
      if (item.kind != Kind::Scalar || std::find(known.begin(), known.end(), item.scalar) == known.end())
        problems.addValue(item, where, "not a summary figure of this scenario" + nearest(item.brief(), known));
      else s.outputs.push_back(item.scalar);
    }
  }
  if (forCalibration) {
    parseTargets(targets, s, problems, studyDir);
    if (targets != nullptr && s.targets.empty() && targets->entries.empty())
      problems.add(*targets, "targets", "must name at least one target");
    // Every summary target is an output of the table.
    for (const TargetSpec& t : s.targets)
      if (!t.isCurve && std::find(s.outputs.begin(), s.outputs.end(), t.output) == s.outputs.end())
        s.outputs.push_back(t.output);
    if (calibrate != nullptr) {
      MapReader r(*calibrate, "calibrate", problems);
      s.calibrate.algorithm = r.choice("algorithm", {"bobyqa", "nelder_mead"}, false).value_or("bobyqa");
      s.calibrate.startSamples = static_cast<int>(r.integer("start_samples", 0, 10000, false).value_or(4));
      s.calibrate.maxEvaluations = static_cast<int>(r.integer("max_evaluations", 1, 100000, false).value_or(40));
      s.calibrate.tolerance = r.quantity("tolerance", dim::kDimensionless, kPositive, 1e-3);
      s.calibrate.seed = static_cast<uint64_t>(r.integer("seed", 0, 1LL << 53, false).value_or(1));
      r.finish();
    }
  }
  if (!problems.list.empty()) {
    // In file order, as for scenarios.
    auto lineOf = [](const std::string& m) {
      const size_t colon = m.find(':');
      return colon == std::string::npos ? 0 : std::atoi(m.c_str() + colon + 1);
    };
    std::stable_sort(problems.list.begin(), problems.list.end(),
                     [&](const std::string& a, const std::string& b) { return lineOf(a) < lineOf(b); });
    throw ScenarioError(problems.list);
  }
  return s;
}

std::vector<std::vector<double>> latinHypercube(int samples, int dims, uint64_t seed) {
  // splitmix64: the same points on every platform and library (std:: distributions are not).
  uint64_t state = seed;
  auto next = [&state]() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  };
  auto uniform = [&next]() { return static_cast<double>(next() >> 11) * 0x1.0p-53; };
  std::vector<std::vector<double>> points(static_cast<size_t>(samples), std::vector<double>(static_cast<size_t>(dims)));
  for (int d = 0; d < dims; ++d) {
    std::vector<int> strata(static_cast<size_t>(samples));
    for (int i = 0; i < samples; ++i) strata[static_cast<size_t>(i)] = i;
    for (int i = samples - 1; i > 0; --i)
      std::swap(strata[static_cast<size_t>(i)], strata[next() % static_cast<uint64_t>(i + 1)]);
    for (int i = 0; i < samples; ++i)
      points[static_cast<size_t>(i)][static_cast<size_t>(d)] = (strata[static_cast<size_t>(i)] + uniform()) / samples;
  }
  return points;
}

double rangeValue(const VaryKey& key, double u) {
  if (key.logScale) return key.from * std::pow(key.to / key.from, u);
  return key.from + u * (key.to - key.from);
}

double rangeCoordinate(const VaryKey& key, double value) {
  if (key.logScale) return std::log(value / key.from) / std::log(key.to / key.from);
  return (value - key.from) / (key.to - key.from);
}

CaseValue rangeCaseValue(const VaryKey& key, double value) {
  const std::string unit = key.hadUnit ? siUnitText(key.dimension) : "";
  return {formatNumber(value) + (unit.empty() ? "" : " " + unit), value};
}

std::vector<CaseValues> designCases(const StudyDef& study) {
  const size_t nk = study.vary.size();
  auto listValue = [](const VaryKey& k, size_t i) {
    CaseValue v{k.values[i], std::nullopt};
    if (k.numeric) {
      const QuantityParse q = parseQuantity(k.values[i]);
      if (q.quantity) v.si = q.quantity->value;
    }
    return v;
  };
  std::vector<CaseValues> cases;
  if (study.design.kind == DesignSpec::Kind::LatinHypercube) {
    for (const std::vector<double>& u : latinHypercube(study.design.samples, static_cast<int>(nk), study.design.seed)) {
      CaseValues c;
      for (size_t k = 0; k < nk; ++k) {
        const VaryKey& key = study.vary[k];
        if (key.isRange) c.push_back(rangeCaseValue(key, rangeValue(key, u[k])));
        else c.push_back(listValue(key, std::min(key.values.size() - 1, static_cast<size_t>(u[k] * static_cast<double>(key.values.size())))));
      }
      cases.push_back(c);
    }
    return cases;
  }
  // Grid: every combination, the first key slowest.
  std::vector<std::vector<CaseValue>> axes(nk);
  for (size_t k = 0; k < nk; ++k) {
    const VaryKey& key = study.vary[k];
    if (key.isRange) {
      const int n = study.design.points;
      for (int i = 0; i < n; ++i)
        axes[k].push_back(rangeCaseValue(key, i == n - 1 ? key.to : rangeValue(key, static_cast<double>(i) / (n - 1))));
    } else {
      for (size_t i = 0; i < key.values.size(); ++i) axes[k].push_back(listValue(key, i));
    }
  }
  std::vector<size_t> index(nk, 0);
  while (true) {
    CaseValues c;
    for (size_t k = 0; k < nk; ++k) c.push_back(axes[k][index[k]]);
    cases.push_back(c);
    size_t k = nk;
    while (k > 0) {
      --k;
      if (++index[k] < axes[k].size()) break;
      index[k] = 0;
      if (k == 0) return cases;
    }
    if (nk == 0) return cases;
  }
}

std::vector<KeyOverride> caseOverrides(const StudyDef& study, const CaseValues& values) {
  std::vector<KeyOverride> out;
  for (size_t k = 0; k < study.vary.size() && k < values.size(); ++k)
    out.push_back({study.vary[k].path, values[k].text, study.vary[k].file, study.vary[k].line});
  return out;
}

void validateCases(const StudyDef& study, const std::vector<CaseValues>& cases, int firstNumber) {
  std::vector<std::string> all;
  std::set<std::string> seen;
  for (size_t c = 0; c < cases.size(); ++c) {
    LoadOptions options;
    options.overrides = caseOverrides(study, cases[c]);
    try {
      loadScenario(study.scenarioPath, options);
    } catch (const ScenarioError& e) {
      for (const std::string& p : e.problems()) {
        if (!seen.insert(p).second) continue;
        all.push_back("case " + std::to_string(firstNumber + static_cast<int>(c)) + ": " + p);
      }
    }
  }
  if (!all.empty()) throw ScenarioError(all);
}

std::string caseFragmentText(const StudyDef& study, const CaseValues& values) {
  YamlNode tree = study.baseTree;
  YamlNode fragment;
  fragment.kind = YamlNode::Kind::Map;
  for (const KeyOverride& o : caseOverrides(study, values)) {
    std::string error;
    applyOverride(tree, o, error);  // validated before
    std::vector<KeyPathSegment> segments;
    splitKeyPath(o.path, segments, error);
    // The map keys up to the first list: merging replaces a list whole, so it is written whole.
    YamlNode* into = &fragment;
    const YamlNode* from = &tree;
    for (const KeyPathSegment& seg : segments) {
      if (seg.index >= 0) break;
      from = from->find(seg.key);
      if (from == nullptr) break;
      if (into->kind != YamlNode::Kind::Map) {
        into->kind = YamlNode::Kind::Map;
        into->entries.clear();
      }
      YamlNode* child = nullptr;
      for (auto& [k, v] : into->entries)
        if (k == seg.key) child = &v;
      if (child == nullptr) {
        into->entries.emplace_back(seg.key, YamlNode{});
        child = &into->entries.back().second;
      }
      into = child;
    }
    if (from != nullptr) *into = *from;
  }
  return toYamlText(fragment);
}

std::string caseScenarioText(const StudyDef& study, const CaseValues& values, const std::string& caseDir) {
  // Relative to the case folder when both lie in one top folder (the study's folder and its
  // results can move together); else the absolute path.
  const fs::path base = fs::absolute(study.scenarioPath).lexically_normal();
  const fs::path dir = fs::absolute(caseDir).lexically_normal();
  const bool sameTop = std::distance(base.begin(), base.end()) > 1 && std::distance(dir.begin(), dir.end()) > 1 &&
                       *std::next(base.begin()) == *std::next(dir.begin());
  const fs::path rel = sameTop ? base.lexically_relative(dir) : fs::path();
  std::string out = "# A case of the study " + study.file + ": the base scenario and the varied keys over it.\n";
  YamlNode include;
  include.kind = YamlNode::Kind::Map;
  YamlNode name;
  name.kind = YamlNode::Kind::Scalar;
  name.scalar = rel.empty() ? base.string() : rel.string();
  include.entries.emplace_back("include", name);
  out += toYamlText(include);
  return out + caseFragmentText(study, values);
}

void readCaseSummary(const StudyDef& study, const std::string& caseDir, CaseResult& r) {
  r.outputs.assign(study.outputs.size(), std::nullopt);
  const fs::path file = fs::path(caseDir) / "summary.json";
  if (!fs::is_regular_file(file)) return;
  std::vector<std::string> errors;
  const YamlDocument doc = loadYamlDocument(file.string(), errors);
  if (!errors.empty()) return;
  if (const YamlNode* status = doc.root.find("status"); status && status->kind == Kind::Scalar)
    r.status = status->scalar;
  for (size_t i = 0; i < study.outputs.size(); ++i) {
    const YamlNode* v = doc.root.find(study.outputs[i]);
    if (v == nullptr || v->kind != Kind::Scalar) continue;
    char* end = nullptr;
    const double x = std::strtod(v->scalar.c_str(), &end);
    if (end != v->scalar.c_str() && *end == '\0') r.outputs[i] = x;
  }
}

std::vector<std::string> resultColumns(const StudyDef& study, bool withObjective) {
  std::vector<std::string> cols = {"case"};
  for (const VaryKey& k : study.vary) {
    const std::string unit = k.numeric && k.hadUnit ? siUnitText(k.dimension) : "";
    cols.push_back(unit.empty() ? k.path : k.path + " [" + unit + "]");
  }
  for (const std::string& o : study.outputs) cols.push_back(o);
  cols.insert(cols.end(), {"status", "exit_code", "wall_time_s"});
  if (withObjective) cols.push_back("objective");
  return cols;
}

namespace {

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// The row's fields as text, in the order of resultColumns.
std::vector<std::string> rowFields(const CaseResult& r, bool withObjective) {
  std::vector<std::string> f = {std::to_string(r.number)};
  for (const CaseValue& v : r.values) f.push_back(v.si ? formatNumber(*v.si) : v.text);
  for (const std::optional<double>& o : r.outputs) f.push_back(o ? formatNumber(*o) : "");
  f.push_back(r.status);
  f.push_back(std::to_string(r.exitCode));
  std::ostringstream w;
  w << std::fixed << std::setprecision(3) << r.wallTime;
  f.push_back(w.str());
  if (withObjective) f.push_back(r.objective ? formatNumber(*r.objective) : "");
  return f;
}

}  // namespace

void writeResults(const StudyDef& study, const std::string& dir, const std::vector<CaseResult>& rows,
                  bool withObjective) {
  std::vector<CaseResult> sorted = rows;
  std::sort(sorted.begin(), sorted.end(), [](const CaseResult& a, const CaseResult& b) { return a.number < b.number; });
  const std::vector<std::string> cols = resultColumns(study, withObjective);
  std::ostringstream csv;
  for (size_t i = 0; i < cols.size(); ++i) csv << (i ? "," : "") << csvField(cols[i]);
  csv << "\n";
  for (const CaseResult& r : sorted) {
    const std::vector<std::string> f = rowFields(r, withObjective);
    for (size_t i = 0; i < f.size(); ++i) csv << (i ? "," : "") << csvField(f[i]);
    csv << "\n";
  }
  const fs::path path = fs::path(dir) / "results.csv";
  const fs::path tmp = fs::path(dir) / "results.csv.tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << csv.str();
    if (!out) throw OutputError(tmp.string() + ": cannot write the results table");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw OutputError(path.string() + ": cannot write the results table: " + ec.message());

  // The same table as columns of HDF5: numbers as float64 (NaN where there is none), text as
  // strings.
  std::vector<StudyColumn> columns;
  for (size_t c = 0; c < cols.size(); ++c) {
    StudyColumn col;
    col.name = cols[c];
    const bool textColumn = cols[c] == "status" ||
                            (c >= 1 && c <= study.vary.size() && !study.vary[c - 1].numeric);
    col.isText = textColumn;
    for (const CaseResult& r : sorted) {
      const std::vector<std::string> f = rowFields(r, withObjective);
      if (textColumn) {
        col.text.push_back(f[c]);
      } else {
        char* end = nullptr;
        const double x = std::strtod(f[c].c_str(), &end);
        col.numbers.push_back(f[c].empty() || *end != '\0' ? std::nan("") : x);
      }
    }
    columns.push_back(std::move(col));
  }
  writeStudyH5((fs::path(dir) / "results.h5").string(), study.file, columns);
}

std::string formatResults(const StudyDef& study, const std::vector<CaseResult>& rows, bool withObjective) {
  std::vector<CaseResult> sorted = rows;
  std::sort(sorted.begin(), sorted.end(), [](const CaseResult& a, const CaseResult& b) { return a.number < b.number; });
  const std::vector<std::string> cols = resultColumns(study, withObjective);
  std::vector<std::vector<std::string>> table = {cols};
  for (const CaseResult& r : sorted) {
    std::vector<std::string> f = rowFields(r, withObjective);
    // Shorter numbers on the terminal; the files keep every digit.
    for (size_t i = 1; i < f.size(); ++i) {
      char* end = nullptr;
      const double x = std::strtod(f[i].c_str(), &end);
      if (!f[i].empty() && *end == '\0' && cols[i] != "exit_code") {
        std::ostringstream s;
        s << std::setprecision(6) << x;
        f[i] = s.str();
      }
    }
    table.push_back(f);
  }
  std::vector<size_t> width(cols.size(), 0);
  for (const auto& row : table)
    for (size_t i = 0; i < row.size(); ++i) width[i] = std::max(width[i], row[i].size());
  std::ostringstream out;
  for (const auto& row : table) {
    for (size_t i = 0; i < row.size(); ++i)
      out << (i ? "  " : "") << std::setw(static_cast<int>(width[i])) << row[i];
    out << "\n";
  }
  return out.str();
}

}  // namespace app
