// empty_dishwasher: a plate lifted only a little is still in the rack and does not count, the
// expert's lift does; the door stays where it is left; the instructions are RLBench's.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

TEST(EmptyDishwasherTest, AShortLiftIsNoSuccessTheExpertsIs) {
  TaskWorld world(MakeTask("empty_dishwasher"));
  const uint64_t seed = EpisodeSeed("empty_dishwasher", Split::kTest, 0);
  world.Reset(0, seed);
  EXPECT_FALSE(world.Success());  // the plate starts in the rack
  const std::vector<planner::KeyframeAction> expert = world.task().Expert(world.episode());
  // Everything but the lift, which raises the plate 2 cm: its foot stays inside the sensor.
  std::vector<planner::KeyframeAction> keys = expert;
  keys.back().position = keys[keys.size() - 2].position + sim::Vec3(0, 0, 0.02);
  EXPECT_FALSE(RunKeys(world, keys));
  EXPECT_LT(world.episode().Joint("dishwasher_door_joint"), 0.05);  // the door laid flat
  EXPECT_GT(world.episode().Joint("dishwasher_tray_joint"), 0.3);   // the rack out
  // The expert's lift: solved.
  world.Reset(0, seed);
  EXPECT_TRUE(RunKeys(world, expert));
  EXPECT_GT(world.episode().Joint("dishwasher_tray_joint"), 0.3);
}

TEST(EmptyDishwasherTest, TheDoorStaysWhereItIsLeft) {
  TaskWorld world(MakeTask("empty_dishwasher"));
  world.Reset(0, EpisodeSeed("empty_dishwasher", Split::kTest, 1));
  EXPECT_NEAR(world.episode().Joint("dishwasher_door_joint"), 1.5708, 1e-3);  // closed at the start
  // Half open (its weight pulls it further open), then a second of ticks: MuJoCo's joint friction
  // lets it creep about 1.2 degrees.
  world.episode().SetJoint("dishwasher_door_joint", 0.8);
  world.sim().Step(20 * world.options().action.tracking.control_interval_steps);
  EXPECT_NEAR(world.episode().Joint("dishwasher_door_joint"), 0.8, 0.03);
}

TEST(EmptyDishwasherTest, InstructionsAreRLBenchs) {
  const auto task = MakeTask("empty_dishwasher");
  ASSERT_EQ(task->variation_count(), 1);
  const std::vector<std::string> i = task->Instructions(0);
  ASSERT_EQ(i.size(), 3u);
  EXPECT_EQ(i[0], "empty the dishwasher");
  EXPECT_EQ(i[1], "take dishes out of dishwasher");
  EXPECT_EQ(i[2], "open the  dishwasher door, slide the rack out and remove the dishes");
}

}  // namespace
}  // namespace mjbench::tasks
