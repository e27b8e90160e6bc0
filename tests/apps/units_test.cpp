// Quantity parser: every unit of the table, composite units, dimension checks, bad input.
#include "apps/units.h"

#include "apps/scenario_yaml.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace app {
namespace {

double si(const char* text, const Dimension& d) {
  std::string error;
  const std::optional<double> v = parseQuantityAs(text, d, error);
  EXPECT_TRUE(v.has_value()) << text << ": " << error;
  return v.value_or(std::nan(""));
}

std::string failure(const char* text, const Dimension& d) {
  std::string error;
  const std::optional<double> v = parseQuantityAs(text, d, error);
  EXPECT_FALSE(v.has_value()) << text;
  return error;
}

// Relative tolerance for values that go through one or two multiplications by table factors.
constexpr double kRel = 1e-14;

TEST(Units, LengthTimeMass) {
  EXPECT_NEAR(si("24.8 mm", dim::kLength), 0.0248, 0.0248 * kRel);
  EXPECT_NEAR(si("2 cm", dim::kLength), 0.02, 0.02 * kRel);
  EXPECT_NEAR(si("150 um", dim::kLength), 150e-6, 150e-6 * kRel);
  EXPECT_DOUBLE_EQ(si("1.5 m", dim::kLength), 1.5);
  EXPECT_NEAR(si("3 ms", dim::kTime), 3e-3, 3e-3 * kRel);
  EXPECT_NEAR(si("7 us", dim::kTime), 7e-6, 7e-6 * kRel);
  EXPECT_DOUBLE_EQ(si("2 min", dim::kTime), 120.0);
  EXPECT_DOUBLE_EQ(si("1 h", dim::kTime), 3600.0);
  EXPECT_NEAR(si("42.52 g", dim::kMass), 0.04252, 0.04252 * kRel);
  EXPECT_DOUBLE_EQ(si("56.49 kg", dim::kMass), 56.49);
}

TEST(Units, InchIsALengthAndNotConfusedWithTheMinute) {
  EXPECT_NEAR(si("1 in", dim::kLength), 0.0254, 0.0254 * kRel);
  EXPECT_NEAR(si("12 in", dim::kLength), 0.3048, 0.3048 * kRel);
  EXPECT_NEAR(si("2.5in", dim::kLength), 0.0635, 0.0635 * kRel);
  EXPECT_NEAR(si("1 in^2", Dimension{0, 2, 0, 0}), 0.0254 * 0.0254, 0.0254 * 0.0254 * kRel);
  EXPECT_NEAR(si("10 in/min", dim::kSpeed), 0.254 / 60.0, 0.254 / 60.0 * kRel);
  EXPECT_DOUBLE_EQ(si("1 min", dim::kTime), 60.0);  // the minute stays a time
  EXPECT_EQ(failure("1 in", dim::kTime), "wrong dimension: expected time (s, ms, min), got length (m, mm)");
  EXPECT_EQ(failure("1 inch", dim::kLength), "unknown unit \"inch\"");
  EXPECT_EQ(failure("1 In", dim::kLength), "unknown unit \"In\"");
  EXPECT_EQ(failure("inf in", dim::kLength), "must be finite");
}

TEST(Units, LengthUnitOfAMeshFile) {
  std::string error;
  // A unit name alone is one of it; a length is that length; a bare number is metres.
  EXPECT_NEAR(parseLengthUnit("mm", error).value_or(0.0), 1e-3, 1e-3 * kRel) << error;
  EXPECT_NEAR(parseLengthUnit("in", error).value_or(0.0), 0.0254, 0.0254 * kRel) << error;
  EXPECT_NEAR(parseLengthUnit(" in ", error).value_or(0.0), 0.0254, 0.0254 * kRel) << error;
  EXPECT_NEAR(parseLengthUnit("25.4 mm", error).value_or(0.0), 0.0254, 0.0254 * kRel) << error;
  EXPECT_NEAR(parseLengthUnit("1 in", error).value_or(0.0), 0.0254, 0.0254 * kRel) << error;
  EXPECT_DOUBLE_EQ(parseLengthUnit("0.001", error).value_or(0.0), 0.001) << error;
  EXPECT_DOUBLE_EQ(parseLengthUnit(".5", error).value_or(0.0), 0.5) << error;
  EXPECT_DOUBLE_EQ(parseLengthUnit("m", error).value_or(0.0), 1.0) << error;
  EXPECT_FALSE(parseLengthUnit("furlong", error));
  EXPECT_EQ(error, "unknown unit \"furlong\"");
  EXPECT_FALSE(parseLengthUnit("kg", error));
  EXPECT_EQ(error, "wrong dimension: expected length (m, mm), got mass (kg, g)");
  EXPECT_FALSE(parseLengthUnit("0 mm", error));
  EXPECT_EQ(error, "must be > 0");
  EXPECT_FALSE(parseLengthUnit("-1", error));
  EXPECT_EQ(error, "must be > 0");
  EXPECT_FALSE(parseLengthUnit("", error));
  EXPECT_EQ(error, "empty value");
}

// The inch reaches a scenario's mesh unit: `unit: in`, `unit: 1 in` and `unit: 25.4 mm` are the
// same 0.0254 m per file unit.
TEST(Units, ScenarioMeshUnitTakesTheInch) {
  for (const char* unit : {"in", "1 in", "25.4 mm", "0.0254"}) {
    const std::string text = std::string(R"(
materials:
  grain: {density: 1000 kg/m^3, shear_modulus: 10 MPa, poisson: 0.25}
  steel: {density: 7850 kg/m^3, youngs_modulus: 210 GPa, poisson: 0.3}
templates:
  ball: {type: sphere, radius: 2.5 mm, material: grain}
specimen: {type: lattice, template: ball, origin: [0, 0, 10 mm], count: [2, 2, 2], spacing: 6 mm}
parts:
  plate: {mesh: ../meshes/press_jaw.stl, material: steel, unit: )") + unit + R"(}
solver: {time_step: 2 us, duration: 1 ms}
)";
    LoadOptions options;
    options.checkMeshes = false;  // the part's size against the specimen is not the point here
    const ScenarioDef def = loadScenarioText(text, "inch.yaml", std::string(AGRIDEM_SOURCE_DIR) + "/scenarios", options);
    ASSERT_EQ(def.parts.size(), 1u) << unit;
    EXPECT_NEAR(def.parts[0].unitToMetre, 0.0254, 0.0254 * kRel) << unit;
  }
}

TEST(Units, PositiveQuantity) {
  std::string error;
  EXPECT_NEAR(parsePositiveQuantityAs("7.85 g/cm^3", dim::kDensity, error).value_or(0.0), 7850.0, 7850.0 * kRel);
  EXPECT_DOUBLE_EQ(parsePositiveQuantityAs("7850", dim::kDensity, error).value_or(0.0), 7850.0);
  EXPECT_FALSE(parsePositiveQuantityAs("0 kg/m^3", dim::kDensity, error));
  EXPECT_EQ(error, "must be > 0");
  EXPECT_FALSE(parsePositiveQuantityAs("-2 g/cm^3", dim::kDensity, error));
  EXPECT_EQ(error, "must be > 0");
  EXPECT_FALSE(parsePositiveQuantityAs("2 g/cm^2", dim::kDensity, error));
  EXPECT_EQ(error, "wrong dimension: expected density (kg/m^3, g/cm^3), got kg m^-2");
}

TEST(Units, SpeedsAndRates) {
  EXPECT_DOUBLE_EQ(si("3.47 m/s", dim::kSpeed), 3.47);
  EXPECT_NEAR(si("200 mm/min", dim::kSpeed), 0.2 / 60.0, 0.2 / 60.0 * kRel);
  EXPECT_NEAR(si("100 mm/min", dim::kSpeed), 0.1 / 60.0, 0.1 / 60.0 * kRel);
  EXPECT_NEAR(si("5 mm/s", dim::kSpeed), 5e-3, 5e-3 * kRel);
  EXPECT_DOUBLE_EQ(si("9.81 m/s^2", dim::kAcceleration), 9.81);
  EXPECT_DOUBLE_EQ(si("-9.81 m s^-2", dim::kAcceleration), -9.81);
  EXPECT_NEAR(si("60 rpm", dim::kAngularSpeed), 2.0 * std::numbers::pi, 1e-14);
  EXPECT_DOUBLE_EQ(si("4.2 rad/s", dim::kAngularSpeed), 4.2);
}

TEST(Units, StressDensityEnergyInertiaAngle) {
  EXPECT_DOUBLE_EQ(si("7.5 MPa", dim::kPressure), 7.5e6);
  EXPECT_DOUBLE_EQ(si("210 GPa", dim::kPressure), 210e9);
  EXPECT_DOUBLE_EQ(si("10 kPa", dim::kPressure), 1e4);
  EXPECT_DOUBLE_EQ(si("1e8 Pa", dim::kPressure), 1e8);
  EXPECT_DOUBLE_EQ(si("2650 kg/m^3", dim::kDensity), 2650.0);
  EXPECT_NEAR(si("2.65 g/cm^3", dim::kDensity), 2650.0, 2650.0 * kRel);
  EXPECT_DOUBLE_EQ(si("19.15 J", dim::kEnergy), 19.15);
  EXPECT_DOUBLE_EQ(si("24.49 kg m^2", dim::kMomentOfInertia), 24.49);
  EXPECT_DOUBLE_EQ(si("24.49 kg*m^2", dim::kMomentOfInertia), 24.49);
  EXPECT_NEAR(si("90 deg", dim::kAngle), std::numbers::pi / 2.0, 1e-15);
  EXPECT_DOUBLE_EQ(si("0.5 rad", dim::kAngle), 0.5);
  EXPECT_DOUBLE_EQ(si("2 kN", dim::kForce), 2000.0);
  EXPECT_DOUBLE_EQ(si("75 %", dim::kDimensionless), 0.75);
}

TEST(Units, BareNumberIsSiOfTheExpectedDimension) {
  EXPECT_DOUBLE_EQ(si("0.0248", dim::kLength), 0.0248);
  EXPECT_DOUBLE_EQ(si("0.25", dim::kDimensionless), 0.25);
  EXPECT_DOUBLE_EQ(si("1e-6", dim::kTime), 1e-6);
  EXPECT_DOUBLE_EQ(si("2.5mm", dim::kLength), 2.5e-3);  // no space needed
}

TEST(Units, WrongDimensionIsAnError) {
  EXPECT_EQ(failure("24.8 kg", dim::kLength), "wrong dimension: expected length (m, mm), got mass (kg, g)");
  EXPECT_EQ(failure("200 mm/min", dim::kTime), "wrong dimension: expected time (s, ms, min), got speed (m/s, mm/min)");
  EXPECT_EQ(failure("7.5 MPa", dim::kDensity),
            "wrong dimension: expected density (kg/m^3, g/cm^3), got pressure (Pa, MPa)");
  EXPECT_EQ(failure("3 rad", dim::kLength), "wrong dimension: expected length (m, mm), got angle (deg, rad)");
  EXPECT_EQ(failure("90 deg", dim::kDimensionless), "wrong dimension: expected dimensionless, got angle (deg, rad)");
  EXPECT_EQ(failure("3 kg/m", dim::kLength), "wrong dimension: expected length (m, mm), got kg m^-1");
}

TEST(Units, MalformedInput) {
  EXPECT_EQ(failure("", dim::kLength), "empty value");
  EXPECT_EQ(failure("mm", dim::kLength), "not a number");
  EXPECT_EQ(failure("abc mm", dim::kLength), "not a number");
  EXPECT_EQ(failure("24.8 mmm", dim::kLength), "unknown unit \"mmm\"");
  EXPECT_EQ(failure("1 m/s/s", dim::kAcceleration), "unit \"m/s/s\" has more than one '/'");
  EXPECT_EQ(failure("1 m^x", dim::kLength), "bad power in unit \"m^x\"");
  EXPECT_EQ(failure("inf m", dim::kLength), "must be finite");
  EXPECT_EQ(failure("nan", dim::kLength), "must be finite");
}

TEST(Units, ParseQuantityReportsDimension) {
  const QuantityParse p = parseQuantity("7.5 MPa");
  ASSERT_TRUE(p.quantity.has_value());
  EXPECT_TRUE(p.quantity->hadUnit);
  EXPECT_EQ(p.quantity->dimension, dim::kPressure);
  const QuantityParse bare = parseQuantity("3");
  ASSERT_TRUE(bare.quantity.has_value());
  EXPECT_FALSE(bare.quantity->hadUnit);
  EXPECT_EQ(bare.quantity->dimension, dim::kDimensionless);
}

}  // namespace
}  // namespace app
