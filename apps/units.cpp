// Quantity parser: number, then a unit expression made of the table below.
#include "apps/units.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <numbers>
#include <string>
#include <vector>

namespace app {
namespace {

// One unit of the table: its factor to SI and its dimension.
struct UnitEntry {
  std::string_view name;
  double toSi;
  Dimension dimension;
};

constexpr double kPi = std::numbers::pi;

// The unit table (docs/scenarios.md, "Units"). Composite units (m/s, kg/m^3, mm/min, kg m^2,
// m/s^2, rad/s, g/cm^3) are products of these.
constexpr UnitEntry kUnits[] = {
    {"m", 1.0, dim::kLength},
    {"mm", 1e-3, dim::kLength},
    {"cm", 1e-2, dim::kLength},
    {"um", 1e-6, dim::kLength},
    {"km", 1e3, dim::kLength},
    // The inch, exactly 25.4 mm (CAD files in inches). Names are matched whole, so "min" is
    // still the minute and "in" never a prefix of it; there is no other "in" in the table.
    {"in", 0.0254, dim::kLength},
    {"s", 1.0, dim::kTime},
    {"ms", 1e-3, dim::kTime},
    {"us", 1e-6, dim::kTime},
    {"min", 60.0, dim::kTime},
    {"h", 3600.0, dim::kTime},
    {"kg", 1.0, dim::kMass},
    {"g", 1e-3, dim::kMass},
    {"N", 1.0, dim::kForce},
    {"kN", 1e3, dim::kForce},
    {"Pa", 1.0, dim::kPressure},
    {"kPa", 1e3, dim::kPressure},
    {"MPa", 1e6, dim::kPressure},
    {"GPa", 1e9, dim::kPressure},
    {"J", 1.0, dim::kEnergy},
    {"W", 1.0, Dimension{1, 2, -3, 0}},
    {"rad", 1.0, dim::kAngle},
    {"deg", kPi / 180.0, dim::kAngle},
    {"rpm", 2.0 * kPi / 60.0, dim::kAngularSpeed},
    {"%", 0.01, dim::kDimensionless},
};

// Powers of one unit (`m^-3`) and exponents of a dimension that a unit expression may reach.
constexpr int kMaxPower = 99;
constexpr int kMaxExponent = 999;

Dimension scaled(const Dimension& d, int power) {
  return Dimension{d.mass * power, d.length * power, d.time * power, d.angle * power};
}

Dimension added(const Dimension& a, const Dimension& b) {
  return Dimension{a.mass + b.mass, a.length + b.length, a.time + b.time, a.angle + b.angle};
}

// Concatenation through append: GCC 12 warns (-Wrestrict, a false positive) on
// `"literal" + std::string` chains at -O3.
std::string cat(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (std::string_view p : parts) out.append(p);
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Parses a unit expression into factor and dimension; returns false with `error` set.
bool parseUnitExpression(std::string_view expr, double& factor, Dimension& dimension,
                         std::string& error) {
  factor = 1.0;
  dimension = Dimension{};
  int sign = 1;  // +1 before the '/', -1 after it
  size_t i = 0;
  bool sawFactor = false;
  while (i < expr.size()) {
    const char c = expr[i];
    if (std::isspace(static_cast<unsigned char>(c)) || c == '*') {
      ++i;
      continue;
    }
    if (c == '/') {
      if (sign < 0) {
        error = cat({"unit \"", expr, "\" has more than one '/'"});
        return false;
      }
      if (!sawFactor) {
        error = cat({"unit \"", expr, "\" starts with '/'"});
        return false;
      }
      sign = -1;
      ++i;
      continue;
    }
    // A unit name runs until a separator or '^'.
    size_t j = i;
    while (j < expr.size() && expr[j] != '^' && expr[j] != '/' && expr[j] != '*' &&
           !std::isspace(static_cast<unsigned char>(expr[j])))
      ++j;
    const std::string_view name = expr.substr(i, j - i);
    int power = 1;
    if (j < expr.size() && expr[j] == '^') {
      size_t k = j + 1;
      if (k < expr.size() && (expr[k] == '-' || expr[k] == '+')) ++k;
      while (k < expr.size() && std::isdigit(static_cast<unsigned char>(expr[k]))) ++k;
      const std::string_view powerText = expr.substr(j + 1, k - j - 1);
      const char* first = powerText.data();
      if (!powerText.empty() && powerText.front() == '+') ++first;
      const auto res = std::from_chars(first, powerText.data() + powerText.size(), power);
      if (powerText.empty() || res.ec != std::errc() || res.ptr != powerText.data() + powerText.size()) {
        error = cat({"bad power in unit \"", expr, "\""});
        return false;
      }
      // Far beyond any unit's power, and the dimension's exponents below stay far from int's
      // range (a power of 2147483647 times a unit's 2 would overflow).
      if (power < -kMaxPower || power > kMaxPower) {
        error = cat({"bad power in unit \"", expr, "\": must be a whole number from -99 to 99"});
        return false;
      }
      j = k;
    }
    const UnitEntry* entry = nullptr;
    for (const UnitEntry& u : kUnits)
      if (u.name == name) entry = &u;
    if (entry == nullptr) {
      error = cat({"unknown unit \"", name, "\""});
      return false;
    }
    factor *= std::pow(entry->toSi, sign * power);
    dimension = added(dimension, scaled(entry->dimension, sign * power));
    // Each term adds at most 3 * kMaxPower to an exponent: checked after each, none overflows.
    for (const int e : {dimension.mass, dimension.length, dimension.time, dimension.angle})
      if (e < -kMaxExponent || e > kMaxExponent) {
        error = cat({"unit \"", expr, "\": powers too large (a dimension's exponent beyond 999)"});
        return false;
      }
    sawFactor = true;
    i = j;
  }
  if (sign < 0 && expr.back() == '/') {
    error = cat({"unit \"", expr, "\" ends with '/'"});
    return false;
  }
  return true;
}

}  // namespace

std::string describeDimension(const Dimension& d) {
  struct Named {
    Dimension d;
    const char* text;
  };
  static const Named kNamed[] = {
      {dim::kDimensionless, "dimensionless"},
      {dim::kLength, "length (m, mm)"},
      {dim::kTime, "time (s, ms, min)"},
      {dim::kSpeed, "speed (m/s, mm/min)"},
      {dim::kAcceleration, "acceleration (m/s^2)"},
      {dim::kMass, "mass (kg, g)"},
      {dim::kForce, "force (N, kN)"},
      {dim::kPressure, "pressure (Pa, MPa)"},
      {dim::kDensity, "density (kg/m^3, g/cm^3)"},
      {dim::kEnergy, "energy (J)"},
      {dim::kMomentOfInertia, "moment of inertia (kg m^2)"},
      {dim::kAngle, "angle (deg, rad)"},
      {dim::kAngularSpeed, "angular speed (rad/s, rpm)"},
      {dim::kStiffnessPerArea, "stiffness per area (N/m^3, Pa/m)"},
  };
  for (const Named& n : kNamed)
    if (n.d == d) return n.text;
  // Unnamed: write the SI product.
  std::string out;
  auto term = [&out](const char* unit, int power) {
    if (power == 0) return;
    if (!out.empty()) out += ' ';
    out += unit;
    if (power != 1) {
      out += '^';
      out += std::to_string(power);
    }
  };
  term("kg", d.mass);
  term("m", d.length);
  term("s", d.time);
  term("rad", d.angle);
  return out;
}

QuantityParse parseQuantity(std::string_view text) {
  QuantityParse result;
  const std::string_view s = trim(text);
  if (s.empty()) {
    result.error = "empty value";
    return result;
  }
  // The number: std::from_chars accepts "1e-3", "-2.5", "inf" and "nan"; the last two are refused.
  double number = 0.0;
  const char* begin = s.data();
  if (*begin == '+') ++begin;
  const auto res = std::from_chars(begin, s.data() + s.size(), number);
  if (res.ec != std::errc()) {
    result.error = "not a number";
    return result;
  }
  if (!std::isfinite(number)) {
    result.error = "must be finite";
    return result;
  }
  const std::string_view unitText = trim(std::string_view(res.ptr, s.data() + s.size() - res.ptr));
  Quantity q;
  q.value = number;
  if (!unitText.empty()) {
    // "2.5mm" is accepted; "2.5e" is caught by the unit table.
    double factor = 1.0;
    Dimension d;
    if (!parseUnitExpression(unitText, factor, d, result.error)) return result;
    q.value = number * factor;
    q.dimension = d;
    q.hadUnit = true;
    // "1e308 GPa" is finite as written but not in SI.
    if (!std::isfinite(q.value)) {
      result.error = "too large (beyond the range of a number in SI units)";
      return result;
    }
  }
  result.quantity = q;
  return result;
}

std::optional<double> parseQuantityAs(std::string_view text, const Dimension& expected,
                                      std::string& error) {
  const QuantityParse p = parseQuantity(text);
  if (!p.quantity) {
    error = p.error;
    return std::nullopt;
  }
  const Quantity& q = *p.quantity;
  if (q.hadUnit && !(q.dimension == expected)) {
    error = cat({"wrong dimension: expected ", describeDimension(expected), ", got ", describeDimension(q.dimension)});
    return std::nullopt;
  }
  return q.value;
}

std::optional<double> parsePositiveQuantityAs(std::string_view text, const Dimension& expected,
                                              std::string& error) {
  const std::optional<double> v = parseQuantityAs(text, expected, error);
  if (v && *v <= 0.0) {
    error = "must be > 0";
    return std::nullopt;
  }
  return v;
}

std::optional<double> parseLengthUnit(std::string_view text, std::string& error) {
  const std::string_view s = trim(text);
  // A unit name alone starts with a letter (or '%'/'_', which the unit table then refuses);
  // a number starts with a digit, a sign or a point.
  const bool nameAlone = !s.empty() && !std::isdigit(static_cast<unsigned char>(s.front())) &&
                         s.front() != '.' && s.front() != '-' && s.front() != '+';
  if (nameAlone) return parsePositiveQuantityAs(cat({"1 ", s}), dim::kLength, error);
  return parsePositiveQuantityAs(s, dim::kLength, error);
}

}  // namespace app
