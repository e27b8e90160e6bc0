// Physical quantities in scenario files: "24.8 mm", "200 mm/min", "7.5 MPa", "2650 kg/m^3".
// A value is parsed into SI together with its dimension, and checked against the dimension the
// key expects. No YAML type here: the loader hands over the scalar text.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace app {

/// Exponents of the base dimensions of a quantity: mass, length, time, plane angle. Angle is
/// kept apart from "dimensionless" so that `3 rad` given for a length, or `90 deg` for a ratio,
/// is caught.
struct Dimension {
  int mass = 0;
  int length = 0;
  int time = 0;
  int angle = 0;
  bool operator==(const Dimension&) const = default;
};

/// Named dimensions used by the scenario schema.
namespace dim {
inline constexpr Dimension kDimensionless{};
inline constexpr Dimension kLength{0, 1, 0, 0};
inline constexpr Dimension kTime{0, 0, 1, 0};
inline constexpr Dimension kSpeed{0, 1, -1, 0};
inline constexpr Dimension kAcceleration{0, 1, -2, 0};
inline constexpr Dimension kMass{1, 0, 0, 0};
inline constexpr Dimension kForce{1, 1, -2, 0};
inline constexpr Dimension kPressure{1, -1, -2, 0};
inline constexpr Dimension kDensity{1, -3, 0, 0};
inline constexpr Dimension kEnergy{1, 2, -2, 0};
inline constexpr Dimension kMomentOfInertia{1, 2, 0, 0};
inline constexpr Dimension kAngle{0, 0, 0, 1};
inline constexpr Dimension kAngularSpeed{0, 0, -1, 1};
inline constexpr Dimension kStiffnessPerArea{1, -2, -2, 0};  ///< a bond's k_n, k_s: Pa/m = N/m^3
}  // namespace dim

/// Human name of a dimension with an example unit, for messages: "length (m, mm)",
/// "pressure (Pa, MPa)"; a dimension without a name is written as its SI unit ("kg m^-1").
std::string describeDimension(const Dimension& d);

/// A parsed quantity in SI units (m, s, kg, rad and their products).
struct Quantity {
  double value = 0.0;       ///< the value in SI (unit: as `dimension` says)
  Dimension dimension;      ///< of the value, from its unit; dimensionless for a bare number
  bool hadUnit = false;     ///< the text carried a unit
};

/// Result of parseQuantity: either a quantity or an error text (the rule broken).
struct QuantityParse {
  std::optional<Quantity> quantity;
  std::string error;        ///< e.g. `unknown unit "mmm"`; empty on success
};

/// Parses "<number> [unit expression]". The unit expression is a product of units, each with an
/// optional integer power (`m^2`, `s^-1`), separated by spaces or `*`, with at most one `/`
/// (everything after it divides): `kg/m^3`, `kg m^2`, `kg*m^2`, `mm/min`, `m/s^2`, `N m`.
/// Units: m mm cm um km in (inch, 25.4 mm), s ms us min h, kg g, N kN, Pa kPa MPa GPa, J, W, deg rad, rpm, %.
QuantityParse parseQuantity(std::string_view text);

/// Parses `text` and checks it against `expected`. A bare number is taken as SI in the expected
/// dimension. Returns the SI value, or nullopt with `error` set to the rule, e.g.
/// `wrong dimension: expected length (m, mm), got mass (kg, g)`.
std::optional<double> parseQuantityAs(std::string_view text, const Dimension& expected,
                                      std::string& error);

/// Parses the length unit of a mesh file (unit: m per file unit), as a scenario's `parts.*.unit`
/// and `agridem mesh --unit` take it: a unit name alone ("mm", "in") means one of it; a length
/// ("25.4 mm", "1 in") is that length; a bare number is metres ("0.001"). Must be > 0. Returns
/// nullopt with `error` set to the rule broken.
std::optional<double> parseLengthUnit(std::string_view text, std::string& error);

/// Parses `text` as parseQuantityAs does and requires the value to be > 0 (a density, a unit).
std::optional<double> parsePositiveQuantityAs(std::string_view text, const Dimension& expected,
                                              std::string& error);

}  // namespace app
