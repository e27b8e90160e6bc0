// The mutants the fuzzer found bugs with (docs/fuzzing.md, "What it found"), kept as fixed
// cases: each edit of a shipped scenario, as the mutant made it, is now refused at once with a
// located message. Before the fixes: undefined behaviour (a unit's power overflowing an int),
// and set-up checks that ran for minutes (a hang to the watchdog).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "apps/runner.h"
#include "apps/scenario_yaml.h"
#include "apps/units.h"
#include "machine/mesh_import.h"
#include "tests/apps/scratch_dir.h"

namespace agridem_fuzz {
namespace {

namespace fs = std::filesystem;

// A scratch copy of scenarios/ and meshes/ with one edit of one file (`from` -> `to`, once).
class EditedCopy {
 public:
  EditedCopy(const std::string& name, const std::string& file, const std::string& from, const std::string& to)
      : m_scratch(name) {
    for (const char* folder : {"scenarios", "meshes"})
      fs::copy(fs::path(AGRIDEM_SOURCE_DIR) / folder, m_scratch.path() / folder, fs::copy_options::recursive);
    const fs::path target = m_scratch.path() / file;
    std::string text = agridem_test::readText(target);
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from << " not in " << file;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    agridem_test::writeFile(target, text);
  }
  fs::path path(const std::string& file) const { return m_scratch.path() / file; }
  // "FILE:LINE" of the first line of `file` holding `text` (the scenarios grow: no fixed lines).
  std::string at(const std::string& file, const std::string& text) const {
    const std::string content = agridem_test::readText(path(file));
    const std::size_t found = content.find(text);
    EXPECT_NE(found, std::string::npos) << text << " not in " << file;
    const long line = 1 + std::count(content.begin(), content.begin() + static_cast<long>(std::min(found, content.size())), '\n');
    return path(file).string() + ":" + std::to_string(line);
  }

  // The problems of reading and checking `scenario` as `agridem check` does; empty when valid.
  std::vector<std::string> problems(const std::string& scenario) const {
    try {
      (void)app::checkScenario(app::loadScenario(path(scenario).string()));
    } catch (const app::ScenarioError& e) {
      return e.problems();
    }
    return {};
  }

 private:
  agridem_test::ScratchDir m_scratch;
};

std::string unitError(const std::string& text) {
  std::string error;
  EXPECT_FALSE(app::parseQuantityAs(text, app::dim::kLength, error).has_value()) << text;
  return error;
}

// A power of 1.5e9 times the joule's m^2 overflowed the dimension's int (UBSan: signed overflow).
TEST(FuzzRegressions, UnitPowersOutOfRangeAreRefused) {
  EXPECT_EQ(unitError("5 J^1500000000"), "bad power in unit \"J^1500000000\": must be a whole number from -99 to 99");
  EXPECT_EQ(unitError("5 m/m^-2147483648"), "bad power in unit \"m/m^-2147483648\": must be a whole number from -99 to 99");
  EXPECT_EQ(unitError("5 m^2147483647 m"), "bad power in unit \"m^2147483647 m\": must be a whole number from -99 to 99");
  // Powers within the range whose sum is not: refused before it can overflow.
  std::string many = "5";
  for (int k = 0; k < 11; ++k) many += " m^99";
  EXPECT_EQ(unitError(many), "unit \"" + many.substr(2) + "\": powers too large (a dimension's exponent beyond 999)");
  // The bounds themselves read as before.
  std::string error;
  EXPECT_TRUE(app::parseQuantityAs("1 m^99 m^-98", app::dim::kLength, error).has_value()) << error;
  // In a scenario: at the key, with the file and the line.
  const EditedCopy copy("agridem_fuzz_reg_units", "scenarios/demo_settle.yaml", "radius: 2.5 mm", "radius: 2.5 J^1500000000");
  EXPECT_EQ(copy.problems("scenarios/demo_settle.yaml"),
            std::vector<std::string>{copy.path("scenarios/demo_settle.yaml").string() +
                                     ":17: templates.sphere.radius = 2.5 J^1500000000: bad power in unit "
                                     "\"J^1500000000\": must be a whole number from -99 to 99"});
}

// Seed 701 of the first campaign: the inch blade's position without its unit (read as metres),
// 820 m from the arm. Each mesh was of a fine size, the two together 820 m across: the set-up
// check swept that arm for minutes.
TEST(FuzzRegressions, PiecesOfAPartPlacedFarApartAreRefused) {
  const EditedCopy copy("agridem_fuzz_reg_pieces", "scenarios/charpy_cutting_obj_blade.yaml",
                        "position: [-88.9 mm, 31.75 mm, -819.7625 mm]", "position: [-88.9 mm, 31.75 mm, -819.7625]");
  const std::vector<std::string> problems = copy.problems("scenarios/charpy_cutting_obj_blade.yaml");
  ASSERT_EQ(problems.size(), 1u);
  const std::string at = copy.path("scenarios/charpy_cutting_obj_blade.yaml").string() +
                         ":21: parts.arm.meshes[1].mesh = ../meshes/example_blade_inch.obj: placed, the part's 2 meshes are ";
  EXPECT_EQ(problems[0].rfind(at, 0), 0u) << problems[0];
  EXPECT_NE(problems[0].find(" m across together against a specimen of 0.12063 m: must be within 100 times the "
                             "specimen size (check parts.arm.meshes[1].position and its unit)"),
            std::string::npos)
      << problems[0];
}

// A vector of finite components whose length is not ([0, 0, 1e300]: the squares overflow): the
// tool's speed was infinite, the run's end 0 s, and the search for the moment the tool meets the
// specimen never moved on (100 000 rounds of distances).
TEST(FuzzRegressions, VectorWhoseLengthOverflowsIsRefused) {
  const EditedCopy copy("agridem_fuzz_reg_vector", "scenarios/three_point_bending.yaml", "velocity: [0, 0, -200 mm/min]",
                        "velocity: [0, 0, 1e300]");
  EXPECT_EQ(copy.problems("scenarios/three_point_bending.yaml"),
            std::vector<std::string>{copy.path("scenarios/three_point_bending.yaml").string() +
                                     ":35: parts.tool.velocity = [0, 0, 1e300]: too large (its length is beyond the "
                                     "range of a number)"});
}

// Seed 516 of the first campaign: the internode's bond gap tolerance 2147483648 r bonded every
// sphere to every other (a check of minutes).
TEST(FuzzRegressions, BondGapToleranceAboveOneRadiusIsRefused) {
  const EditedCopy copy("agridem_fuzz_reg_gap", "scenarios/maize_internode.yaml", "gap_tolerance: 0.2 ",
                        "gap_tolerance: 2147483648 ");
  EXPECT_EQ(copy.problems("scenarios/charpy_cutting.yaml"),
            std::vector<std::string>{copy.path("scenarios/maize_internode.yaml").string() +
                                     ":29: specimen.gap_tolerance = 2147483648: must be in [0, 1]"});
}

// Found by probing: an impact speed of 1e308 m/s gave the arm an infinite angular speed, refused
// only by the set-up check with a message of "hinge angle -nan deg"; an initial angular velocity
// of 1e300 rad/s was accepted and failed at the first step.
TEST(FuzzRegressions, HingeFasterThanAnyMachineIsRefused) {
  const EditedCopy fast("agridem_fuzz_reg_impact", "scenarios/charpy_cutting.yaml", "impact_speed: 3.47 m/s",
                        "impact_speed: 1e308 m/s");
  EXPECT_EQ(fast.problems("scenarios/charpy_cutting.yaml"),
            std::vector<std::string>{fast.at("scenarios/charpy_cutting.yaml", "impact_speed: 1e308") +
                                     ": parts.arm.hinge.impact_speed = 1e308 m/s: must be in (0, 1000]"});
  const EditedCopy spin("agridem_fuzz_reg_spin", "scenarios/charpy_cutting.yaml",
                        "initial_angle: -1.2 deg", "initial_angle: -1.2 deg\n      initial_angular_velocity: -1e300 rad/s");
  const std::vector<std::string> problems = spin.problems("scenarios/charpy_cutting.yaml");
  ASSERT_FALSE(problems.empty());
  EXPECT_EQ(problems[0], spin.at("scenarios/charpy_cutting.yaml", "initial_angular_velocity: -1e300") +
                             ": parts.arm.hinge.initial_angular_velocity = -1e300 rad/s: must be in [-100000, 100000]");
  // The study's arm and a chopper's rim speed stay well inside.
  const EditedCopy usual("agridem_fuzz_reg_usual", "scenarios/charpy_cutting.yaml", "impact_speed: 3.47 m/s",
                         "impact_speed: 60 m/s");
  for (const std::string& p : usual.problems("scenarios/charpy_cutting.yaml"))
    EXPECT_EQ(p.find("impact_speed"), std::string::npos) << p;
}

// Found by probing: a hinge pivot at 1e150 m swung the arm on an arm that long, and the set-up
// check searched seconds for the moment it meets the specimen before refusing it.
TEST(FuzzRegressions, PivotFarFromItsPartIsRefused) {
  const EditedCopy copy("agridem_fuzz_reg_pivot", "scenarios/charpy_cutting.yaml", "pivot: [0, 0, 815 mm]",
                        "pivot: [0, 0, 1e150 m]");
  EXPECT_EQ(copy.problems("scenarios/charpy_cutting.yaml"),
            std::vector<std::string>{copy.at("scenarios/charpy_cutting.yaml", "pivot: [0, 0, 1e150 m]") +
                                     ": parts.arm.hinge.pivot = [0, 0, 1e150 m]: is 1e+150 m from the part's "
                                     "position against a specimen of 0.12063 m: must be within 100 times the "
                                     "specimen size (check its unit)"});
}

// Found under UBSan by the mesh mutations with a huge unit: a coordinate finite in the file
// (the largest float) but not once scaled to metres went on into the welder, whose cell index
// (floor of inf, cast to int64) then overflowed when its neighbours were looked up.
TEST(FuzzRegressions, MeshCoordinateBeyondRangeOnceScaledIsRefused) {
  const agridem_test::ScratchDir scratch("agridem_fuzz_reg_mesh");
  const fs::path file = scratch.path() / "huge.stl";
  // A binary STL of one triangle: 80-byte header, the count, normal, three corners, attribute.
  std::string bytes(84 + 50, '\0');
  const std::uint32_t count = 1;
  std::memcpy(bytes.data() + 80, &count, sizeof count);
  const float big = std::numeric_limits<float>::max();
  const float corners[9] = {0.0f, 0.0f, 0.0f, big, 0.0f, 0.0f, 0.0f, big, 0.0f};
  std::memcpy(bytes.data() + 96, corners, sizeof corners);
  agridem_test::writeFile(file, bytes);
  machine::MeshImportOptions options;
  options.unitToMetre = 1e300;
  try {
    (void)machine::importMesh(file.string(), options);
    ADD_FAILURE() << "imported";
  } catch (const machine::MeshImportError& e) {
    EXPECT_NE(std::string(e.what()).find(": vertex 1 of mesh "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("is beyond the range of a number once placed and scaled to metres (unit "
                                         "1e+300 m)"),
              std::string::npos)
        << e.what();
  }
  // In metres the same file reads (a triangle with legs of 3.4e38 m).
  EXPECT_NO_THROW((void)machine::importMesh(file.string()));
}

}  // namespace
}  // namespace agridem_fuzz
