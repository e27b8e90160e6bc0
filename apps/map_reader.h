// The reader of scenario maps: typed getters that check units, ranges and types and record
// every key they are asked for, so that the rest is reported as unknown (with the nearest
// known key). Internal to apps/scenario_yaml.cpp; no yaml-cpp type (it reads YamlNode).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "apps/scenario_yaml.h"
#include "apps/units.h"
#include "apps/yaml_tree.h"
#include "dem/math.h"

namespace app::yaml_detail {

using Kind = YamlNode::Kind;

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// An interval rule, written as in the messages: "must be > 0", "must be in (-1, 0.5)".
struct Range {
  double lo = -kInf;
  double hi = kInf;
  bool loOpen = true;
  bool hiOpen = true;
  bool contains(double v) const {
    const bool okLo = loOpen ? v > lo : v >= lo;
    const bool okHi = hiOpen ? v < hi : v <= hi;
    return (lo == -kInf || okLo) && (hi == kInf || okHi);
  }
  std::string text() const {
    auto num = [](double v) {
      std::ostringstream s;
      s << v;
      return s.str();
    };
    if (lo != -kInf && hi != kInf)
      return "must be in " + std::string(loOpen ? "(" : "[") + num(lo) + ", " + num(hi) + (hiOpen ? ")" : "]");
    if (lo != -kInf) return std::string("must be ") + (loOpen ? "> " : ">= ") + num(lo);
    if (hi != kInf) return std::string("must be ") + (hiOpen ? "< " : "<= ") + num(hi);
    return "";
  }
};
inline const Range kAny{};
inline const Range kPositive{0.0, kInf, true, true};
inline const Range kNonNegative{0.0, kInf, false, true};

inline std::string location(const YamlNode& n) { return sourceLocation(n.file, n.line); }

// Collects problems, in order; and where each key found was written, and the bare numbers
// given for lengths, speeds and forces (ScenarioDef::keyRefs, bareNumbers).
struct Problems {
  std::vector<std::string> list;
  std::vector<SourceRef> keys;
  std::vector<std::string> bareNumbers;
  void add(const YamlNode& at, const std::string& path, const std::string& rule) {
    list.push_back(location(at) + ": " + path + ": " + rule);
  }
  void addValue(const YamlNode& at, const std::string& path, const std::string& rule) {
    list.push_back(location(at) + ": " + path + " = " + at.brief() + ": " + rule);
  }
  // A required key (or one of `alternatives`) missing from `map`: at the line of the `~` that
  // removed it when one did (an include gave it, this file took it away), else at the map.
  void addMissing(const YamlNode& map, const std::vector<std::string>& alternatives, const std::string& path,
                  const std::string& rule) {
    for (const std::string& key : alternatives)
      if (const YamlNode::Removed* r = map.findRemoved(key)) {
        list.push_back(sourceLocation(r->file, r->line) + ": " + path + ": " + rule + " (removed by ~ here)");
        return;
      }
    add(map, path, rule);
  }
};

// Reads the keys of one map; finish() reports keys that were never asked for.
class MapReader {
 public:
  MapReader(const YamlNode& node, std::string path, Problems& problems)
      : m_node(node), m_path(std::move(path)), m_problems(problems) {}

  const YamlNode& node() const { return m_node; }
  std::string keyPath(const std::string& key) const { return m_path.empty() ? key : m_path + "." + key; }

  // The child of `key`, or nullptr; marks the key as known.
  const YamlNode* get(const std::string& key) {
    m_known.push_back(key);
    const YamlNode* n = m_node.find(key);
    if (n != nullptr) m_problems.keys.push_back(SourceRef{n->file, n->line, keyPath(key)});
    return n;
  }
  // The child of `key`; a missing key is a problem.
  const YamlNode* require(const std::string& key) {
    const YamlNode* n = get(key);
    if (n == nullptr) m_problems.addMissing(m_node, {key}, keyPath(key), "missing required key");
    return n;
  }

  std::optional<double> quantity(const std::string& key, const Dimension& d, const Range& range,
                                 bool required) {
    const YamlNode* n = required ? require(key) : get(key);
    if (n == nullptr) return std::nullopt;
    return readQuantity(*n, keyPath(key), d, range);
  }
  double quantity(const std::string& key, const Dimension& d, const Range& range, double def) {
    return quantity(key, d, range, false).value_or(def);
  }

  std::optional<double> readQuantity(const YamlNode& n, const std::string& path, const Dimension& d,
                                     const Range& range) {
    if (n.kind != Kind::Scalar) {
      m_problems.addValue(n, path, "must be a value with a unit of " + describeDimension(d));
      return std::nullopt;
    }
    std::string error;
    const std::optional<double> v = parseQuantityAs(n.scalar, d, error);
    if (!v) {
      m_problems.addValue(n, path, error);
      return std::nullopt;
    }
    if (!range.contains(*v)) {
      m_problems.addValue(n, path, range.text());
      return std::nullopt;
    }
    noteBareNumber(n, path, d, *v);
    return v;
  }

  // A bare number (no unit) for a length, speed or force: recorded with how it was read (SI).
  void noteBareNumber(const YamlNode& n, const std::string& path, const Dimension& d, double value) {
    const char* unit = d == dim::kLength ? "m" : d == dim::kSpeed ? "m/s" : d == dim::kForce ? "N" : nullptr;
    if (unit == nullptr || value == 0.0) return;
    const QuantityParse q = parseQuantity(n.scalar);
    if (!q.quantity || q.quantity->hadUnit) return;
    std::ostringstream s;
    s << location(n) << ": " << path << " = " << n.scalar << ": no unit: read as " << value << " " << unit;
    m_problems.bareNumbers.push_back(s.str());
  }

  std::optional<dem::Vec3> vec3(const std::string& key, const Dimension& d, bool required) {
    const YamlNode* n = required ? require(key) : get(key);
    if (n == nullptr) return std::nullopt;
    return readVec3(*n, keyPath(key), d);
  }
  std::optional<dem::Vec3> readVec3(const YamlNode& n, const std::string& path, const Dimension& d) {
    if (n.kind != Kind::Sequence || n.items.size() != 3) {
      m_problems.addValue(n, path, "must be a list of 3 values of " + describeDimension(d) + ", e.g. [0, 0, 10 mm]");
      return std::nullopt;
    }
    dem::Vec3 v;
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
      const std::optional<double> c = readQuantity(n.items[static_cast<size_t>(i)], path + "[" + std::to_string(i) + "]", d, kAny);
      if (c) v[i] = *c;
      else ok = false;
    }
    if (!ok) return std::nullopt;
    // Each component finite, the length too: [0, 0, 1e300] has none (it overflows), and every
    // use of the vector (a speed, a distance, a direction) would turn into inf or nan.
    if (!std::isfinite(v.norm())) {
      m_problems.addValue(n, path, "too large (its length is beyond the range of a number)");
      return std::nullopt;
    }
    return v;
  }

  std::optional<std::string> string(const std::string& key, bool required) {
    const YamlNode* n = required ? require(key) : get(key);
    if (n == nullptr) return std::nullopt;
    if (n->kind != Kind::Scalar || n->scalar.empty()) {
      m_problems.addValue(*n, keyPath(key), "must be a text");
      return std::nullopt;
    }
    return n->scalar;
  }

  std::optional<std::string> choice(const std::string& key, const std::vector<std::string>& options,
                                    bool required) {
    const std::optional<std::string> s = string(key, required);
    if (!s) return std::nullopt;
    if (std::find(options.begin(), options.end(), *s) == options.end()) {
      std::string list;
      for (const std::string& o : options) list += (list.empty() ? "" : ", ") + o;
      m_problems.addValue(*m_node.find(key), keyPath(key), "must be one of: " + list);
      return std::nullopt;
    }
    return s;
  }

  bool boolean(const std::string& key, bool def) {
    const YamlNode* n = get(key);
    if (n == nullptr) return def;
    if (n->kind == Kind::Scalar) {
      if (n->scalar == "true" || n->scalar == "yes" || n->scalar == "on") return true;
      if (n->scalar == "false" || n->scalar == "no" || n->scalar == "off") return false;
    }
    m_problems.addValue(*n, keyPath(key), "must be true or false");
    return def;
  }

  std::optional<long long> integer(const std::string& key, long long lo, long long hi, bool required) {
    const YamlNode* n = required ? require(key) : get(key);
    if (n == nullptr) return std::nullopt;
    return readInteger(*n, keyPath(key), lo, hi);
  }
  std::optional<long long> readInteger(const YamlNode& n, const std::string& path, long long lo, long long hi) {
    long long v = 0;
    size_t used = 0;
    bool ok = n.kind == Kind::Scalar && !n.scalar.empty();
    if (ok) {
      try {
        v = std::stoll(n.scalar, &used);
      } catch (const std::exception&) {
        ok = false;
      }
      ok = ok && used == n.scalar.size();
    }
    if (!ok) {
      m_problems.addValue(n, path, "must be a whole number");
      return std::nullopt;
    }
    if (v < lo || v > hi) {
      m_problems.addValue(n, path, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return std::nullopt;
    }
    return v;
  }

  // A child that must be a map; nullptr (and a problem) if it is something else.
  const YamlNode* map(const std::string& key, bool required) {
    const YamlNode* n = required ? require(key) : get(key);
    if (n == nullptr) return nullptr;
    if (n->kind != Kind::Map) {
      m_problems.addValue(*n, keyPath(key), "must be a map of keys");
      return nullptr;
    }
    return n;
  }

  // Reports the keys nobody asked for.
  void finish() {
    for (const auto& [key, value] : m_node.entries) {
      if (std::find(m_known.begin(), m_known.end(), key) != m_known.end()) continue;
      std::string best;
      int bestDistance = 1 << 30;
      for (const std::string& k : m_known) {
        const int d = editDistance(key, k);
        if (d < bestDistance) {
          bestDistance = d;
          best = k;
        }
      }
      std::string rule = "unknown key";
      if (!best.empty() && bestDistance <= std::max<int>(2, static_cast<int>(key.size()) / 3))
        rule += " (did you mean \"" + best + "\"?)";
      else if (!m_known.empty()) {
        std::string list;
        for (const std::string& k : m_known) list += (list.empty() ? "" : ", ") + k;
        rule += " (known keys: " + list + ")";
      }
      m_problems.list.push_back(location(value) + ": " + keyPath(key) + ": " + rule);
    }
  }

 private:
  const YamlNode& m_node;
  std::string m_path;
  Problems& m_problems;
  std::vector<std::string> m_known;
};

// Orientation: {axis: [x, y, z], angle: 30 deg}.
inline std::optional<dem::Quat> readOrientation(const YamlNode& n, const std::string& path, Problems& problems) {
  if (n.kind != Kind::Map) {
    problems.addValue(n, path, "must be a map {axis: [x, y, z], angle: A deg}");
    return std::nullopt;
  }
  MapReader r(n, path, problems);
  const std::optional<dem::Vec3> axis = r.vec3("axis", dim::kDimensionless, true);
  const std::optional<double> angle = r.quantity("angle", dim::kAngle, kAny, true);
  r.finish();
  if (!axis || !angle) return std::nullopt;
  if (axis->norm() < 1e-12) {
    problems.addValue(*n.find("axis"), path + ".axis", "must have a non-zero length");
    return std::nullopt;
  }
  return dem::Quat(Eigen::AngleAxisd(*angle, axis->normalized()));
}

// Iterates a map whose keys are names (materials, templates, parts, bond_types).
inline void forEachNamed(const YamlNode* n, const std::string& path, Problems& problems,
                  const std::function<void(const std::string&, const YamlNode&, const std::string&)>& fn) {
  if (n == nullptr) return;
  if (n->kind != Kind::Map) {
    problems.addValue(*n, path, "must be a map of named entries (name: {...})");
    return;
  }
  for (const auto& [name, value] : n->entries) {
    const std::string p = path + "." + name;
    if (value.kind != Kind::Map) {
      problems.addValue(value, p, "must be a map of keys");
      continue;
    }
    fn(name, value, p);
  }
}

}  // namespace app::yaml_detail
