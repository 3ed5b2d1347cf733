// move_hanger: the hanger hangs still on its own rack at the start; held on the other rack's rail,
// or hung back on its own rack, it does not count; let go on the other rack's rail, it hangs
// there and does.
#include <cmath>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

void Tick(TaskWorld& world, int ticks) {
  for (int t = 0; t < ticks; ++t) world.sim().Step(world.options().action.tracking.control_interval_steps);
}

sim::Vec3 HangerAt(TaskWorld& world) { return world.episode().BodyPose("clothes_hanger").position; }

TEST(MoveHangerTest, HangsStillOnItsRackAtTheStart) {
  TaskWorld world(MakeTask("move_hanger"));
  world.Reset(0, EpisodeSeed("move_hanger", Split::kTest, 0));
  const sim::Vec3 start = HangerAt(world);
  // On the robot's right, its origin 0.266 m below the source rail (0.533 m above the table).
  EXPECT_LT(start.y(), -0.4);
  EXPECT_NEAR(start.z(), sim::TableGeometry::kTopZ + 0.533 - 0.266, 0.002);
  Tick(world, 40);
  EXPECT_LT((HangerAt(world) - start).norm(), 0.002);
  EXPECT_FALSE(world.Success());
}

TEST(MoveHangerTest, HeldOnTheRailOrHungBackIsNoSuccessLetGoItIs) {
  TaskWorld world(MakeTask("move_hanger"));
  const uint64_t seed = EpisodeSeed("move_hanger", Split::kTest, 1);
  world.Reset(0, seed);
  const sim::Vec3 start = HangerAt(world);
  const std::vector<planner::KeyframeAction> expert = world.task().Expert(world.episode());
  ASSERT_EQ(expert.size(), 7u);

  // Lifted off its rail and hung back there: not the other rack.
  std::vector<planner::KeyframeAction> back(expert.begin(), expert.begin() + 3);
  planner::KeyframeAction down = expert[1];
  back.push_back(down);
  down.gripper_open = true;
  back.push_back(down);
  EXPECT_FALSE(RunKeys(world, back));
  Tick(world, 20);
  EXPECT_LT((HangerAt(world) - start).norm(), 0.01);

  // Carried over and lowered onto the other rail, but still held: its hook is in the sensor, yet
  // something is grasped.
  world.Reset(0, seed);
  const std::vector<planner::KeyframeAction> held(expert.begin(), expert.end() - 1);
  EXPECT_FALSE(RunKeys(world, held));
  EXPECT_GT(HangerAt(world).y(), 0.4);

  // The expert lets go: it hangs on the other rail, at the height it hung at on its own, and
  // stays there.
  world.Reset(0, seed);
  EXPECT_TRUE(RunKeys(world, expert));
  Tick(world, 40);
  EXPECT_TRUE(world.Success());
  const sim::Vec3 end = HangerAt(world);
  EXPECT_GT(end.y(), 0.4);
  EXPECT_NEAR(end.z(), start.z(), 0.003);
}

TEST(MoveHangerTest, InstructionsAreRLBenchs) {
  const auto task = MakeTask("move_hanger");
  ASSERT_EQ(task->variation_count(), 1);
  // The comma missing in RLBench's (and COLOSSEUM's) list fuses its first two templates.
  EXPECT_EQ(task->Instructions(0),
            (std::vector<std::string>{"move hanger onto the other rackmove the hanger from one rack to the other",
                                      "put the hanger on the other rack",
                                      "pick up the hanger and place it on the other rack"}));
}

}  // namespace
}  // namespace mjbench::tasks
