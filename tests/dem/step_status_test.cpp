// The message of a flagged step (dem/step_status.cpp): written from the figures of the step
// that was flagged when World::statusMessage asks for it, empty after a step without trouble,
// and carried by a checkpoint as the text the step would have written.
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "dem/dem.h"
#include "dem/world_checkpoint.h"
#include "dem/world_state.h"
#include "tests/dem/test_worlds.h"

namespace dem {
namespace {

using test::addSphereTemplate;
using test::singleMaterialDef;

constexpr double kRadius = 0.0025;  // (m)

/// Two spheres of radius 2.5 mm whose centres are 4 mm apart (an overlap of 1 mm, 40 % of a
/// radius: flagged as a large overlap), flying apart at `speed` each (m/s).
WorldDef overlappingPair(double speed) {
  WorldDef def = singleMaterialDef(2650.0, 1e6, 0.25, 0.5, 0.3);
  addSphereTemplate(def, kRadius);
  def.gravity = Vec3::Zero();
  def.timeStep = 1e-6;
  def.particles.push_back(ParticleDef{0, Vec3(-0.002, 0, 0), Quat::Identity(), Vec3(-speed, 0, 0), Vec3::Zero()});
  def.particles.push_back(ParticleDef{0, Vec3(0.002, 0, 0), Quat::Identity(), Vec3(speed, 0, 0), Vec3::Zero()});
  return def;
}

/// The overlap message for a step as World::step wrote it before the text was deferred.
std::string overlapMessage(int64_t step, double time, double overlapRatio) {
  std::ostringstream s;
  s << "step " << step << " (t = " << time << " s): overlap of " << 100.0 * overlapRatio
    << " % of a sphere radius (limit 20 %): particles pass through each other or a wall; ";
  return s.str();
}

TEST(StepStatus, MessageIsWrittenFromTheFlaggedStepsFigures) {
  World world(overlappingPair(0.0));
  const WorldState& s = world.stateUnchecked();
  for (int step = 1; step <= 3; ++step) {
    ASSERT_EQ(world.step(), kStepLargeOverlap);
    // The overlap after the first half step: 1 mm less what the spheres moved apart (about
    // 4e-5 mm in three steps under the contact's 0.8 N), against the radius.
    EXPECT_NEAR(s.maxOverlapRatio, 0.001 / kRadius, 1e-4);
    EXPECT_EQ(world.statusMessage(), overlapMessage(step, world.time(), s.maxOverlapRatio));
  }
  const std::string head = "step 3 (t = 3e-06 s): overlap of ";
  const std::string message = world.statusMessage();
  ASSERT_EQ(message.substr(0, head.size()), head) << message;
  EXPECT_NEAR(std::stod(message.substr(head.size())), 40.0, 0.01) << message;
}

TEST(StepStatus, StepWithoutTroubleLeavesNoMessage) {
  // Apart at 5 m/s each, the 1 mm overlap is gone within 100 steps of 1 us.
  World world(overlappingPair(5.0));
  ASSERT_EQ(world.step(), kStepLargeOverlap);
  EXPECT_FALSE(world.statusMessage().empty());
  int flagged = 1;
  for (int step = 0; step < 200; ++step) flagged += world.step() == kStepLargeOverlap ? 1 : 0;
  EXPECT_GT(flagged, 1);
  EXPECT_LT(flagged, 100);
  EXPECT_EQ(world.step(), kStepOk);
  EXPECT_EQ(world.statusMessage(), "");
}

TEST(StepStatus, CheckpointHoldsTheMessageText) {
  World world(overlappingPair(0.0));
  ASSERT_EQ(world.step(), kStepLargeOverlap);
  ASSERT_EQ(world.step(), kStepLargeOverlap);
  const std::string message = world.statusMessage();
  ASSERT_FALSE(message.empty());
  // Saved while the text is still to be written: the checkpoint holds the text itself.
  const std::vector<uint8_t> blob = saveWorldState(world);
  const std::string bytes(blob.begin(), blob.end());
  EXPECT_NE(bytes.find(message), std::string::npos);
  // Restored into a world that has a message of its own pending: the checkpoint's wins.
  World restored(overlappingPair(0.0));
  ASSERT_EQ(restored.step(), kStepLargeOverlap);
  ASSERT_NE(restored.statusMessage(), message);
  restoreWorldState(restored, blob);
  EXPECT_EQ(restored.statusMessage(), message);
  EXPECT_EQ(restored.stateUnchecked().lastStatus, kStepLargeOverlap);
  // And it goes on as the original: the next step's message names step 3.
  ASSERT_EQ(world.step(), kStepLargeOverlap);
  ASSERT_EQ(restored.step(), kStepLargeOverlap);
  EXPECT_EQ(restored.statusMessage(), world.statusMessage());
  EXPECT_NE(restored.statusMessage().find("step 3 "), std::string::npos) << restored.statusMessage();
}

}  // namespace
}  // namespace dem
