// The Charpy rigs of scenarios/ never let the swinging arm pass through a fixed part.
//
// Rigid machine parts do not collide with each other (only particles see them), so a rig whose
// blade sweeps through the fixing unit or the gripper runs without complaint and squeezes the
// particles caught there between two bodies that do not see each other: work that is not cutting
// (docs/validation.md, "The rig"). The set-up check (apps/setup_check.h, run by `agridem check`
// and before every `agridem run`) sweeps the arm through every hinge angle of its free swing over
// the scenario's duration and measures the exact triangle-to-triangle clearance to every other
// part; this test runs it on each Charpy scenario and requires solver.min_clearance (0.5 mm) to
// every fixed part, and shows that the check sees an arm that sweeps into a fixed part.
//
// The angle range: from the initial angle, at the impact speed, swinging freely under gravity
// for the whole duration. The cut only slows the arm, so the range is an upper bound.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "apps/runner.h"
#include "apps/scenario_yaml.h"

namespace app {
namespace {

namespace fs = std::filesystem;
const fs::path kScenarios = fs::path(AGRIDEM_SOURCE_DIR) / "scenarios";
constexpr double kMinClearance = 0.5e-3;  // m, solver.min_clearance's default

const PartClearance* clearanceOf(const SetupFindings& f, const std::string& moving, const std::string& other) {
  for (const PartClearance& c : f.clearances)
    if (c.moving == moving && c.other == other) return &c;
  return nullptr;
}

// `lift`: the fixing unit raised by this from the scenario's position (unit: m).
void checkRig(const std::string& file, double lift = 0.0) {
  SCOPED_TRACE(file + (lift != 0.0 ? ", fixing unit raised by " + std::to_string(lift * 1e3) + " mm" : ""));
  ScenarioDef def = loadScenario((kScenarios / file).string());
  if (lift != 0.0) def.parts[static_cast<size_t>(def.partIndex("fixing_unit"))].position.z() += lift;
  EXPECT_DOUBLE_EQ(def.solver.minClearance, kMinClearance);
  const SetupFindings f = checkScenarioSetup(def);
  for (const std::string& e : f.errors) ADD_FAILURE() << e;
  for (const char* fixed : {"gripper", "fixing_unit"}) {
    const PartClearance* c = clearanceOf(f, "arm", fixed);
    ASSERT_NE(c, nullptr) << fixed;
    EXPECT_FALSE(c->overlapping) << fixed;
    EXPECT_GE(c->distance, kMinClearance) << fixed;
    testing::Test::RecordProperty(std::string("min_clearance_mm_") + fixed, std::to_string(c->distance * 1e3));
    std::printf("%s: smallest clearance arm - %s %.3f mm at t = %.3f ms\n", file.c_str(), fixed, c->distance * 1e3,
                c->time * 1e3);
  }
}

TEST(RigClearance, CharpyWedgeBladeClearsTheGripperAndTheFixingUnit) { checkRig("charpy_cutting.yaml"); }

TEST(RigClearance, CharpySerratedPlateClearsTheGripperAndTheFixingUnit) { checkRig("charpy_cutting_serrated.yaml"); }

// The 20 degree wedge: as thick as the study's (z = +-5 mm), so its gaps to the fixed parts are
// the study's wedge's where both are at full thickness; its flanks reach it further behind the edge.
TEST(RigClearance, CharpyWedge20ClearsTheGripperAndTheFixingUnit) { checkRig("charpy_cutting_wedge20.yaml"); }

// The example blade of docs/new-cutter.md: an OBJ in inches, turned and placed with `meshes:`.
TEST(RigClearance, CharpyInchObjBladeClearsTheGripperAndTheFixingUnit) { checkRig("charpy_cutting_obj_blade.yaml"); }

// The study's test as a full pass of the blade: the longest swing of the shipped cuts (16 ms).
TEST(RigClearance, CharpyFullPassClearsTheGripperAndTheFixingUnit) { checkRig("charpy_cutting_full_pass.yaml"); }

// The fixing unit's gap, the rig's one knob, over the range docs/validation.md calls minimal
// ("The rig's unknowns": 0.5 .. 3 mm, parts.fixing_unit.position[2] -0.5 .. 2 mm), on the
// full pass's swing.
TEST(RigClearance, TheFixingUnitsMinimalGapRangeClearsTheFullPass) {
  for (double lift : {-0.5e-3, 2e-3}) checkRig("charpy_cutting_full_pass.yaml", lift);
}

// The check itself: a sweep that could not see an overlap would pass any rig. Two rigs that
// overlap: the study's wedge swung on to an edge 43 .. 53 mm past the stalk axis (3.0 .. 3.7 deg:
// its back end dips into the gripper on the arc), and the fixing unit lowered by 3.5 mm (its
// lower face at z = 2.5 mm, where the wedge's upper flank passes while the edge crosses the stalk).
TEST(RigClearance, DetectsAnArmThatSweepsIntoAFixedPart) {
  const ScenarioDef def = loadScenario((kScenarios / "charpy_cutting.yaml").string());
  const int arm = def.partIndex("arm"), fixingUnit = def.partIndex("fixing_unit");
  ASSERT_GE(arm, 0);
  ASSERT_GE(fixingUnit, 0);
  {
    ScenarioDef swungOn = def;
    swungOn.parts[static_cast<size_t>(arm)].initialAngle = 3.0 * M_PI / 180.0;
    // 0.7 deg at the impact speed's 4.26 rad/s: 2.9 ms.
    swungOn.solver.duration = 3e-3;
    const SetupFindings f = checkScenarioSetup(swungOn);
    const PartClearance* c = clearanceOf(f, "arm", "gripper");
    ASSERT_NE(c, nullptr);
    EXPECT_TRUE(c->overlapping) << c->distance;
    bool refused = false;
    for (const std::string& e : f.errors) refused = refused || e.find("parts 'arm' and 'gripper' overlap") != std::string::npos;
    EXPECT_TRUE(refused);
  }
  {
    ScenarioDef lowered = def;
    lowered.parts[static_cast<size_t>(fixingUnit)].position.z() -= 3.5e-3;
    const SetupFindings f = checkScenarioSetup(lowered);
    const PartClearance* c = clearanceOf(f, "arm", "fixing_unit");
    ASSERT_NE(c, nullptr);
    EXPECT_TRUE(c->overlapping) << c->distance;
  }
}

}  // namespace
}  // namespace app
