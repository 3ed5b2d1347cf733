// close_laptop_lid: a lid carried down but still held on the fingers above the keyboard does not
// count; let go, it falls shut and does.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

TEST(CloseLaptopLidTest, HeldAboveTheBaseIsNoSuccessLetGoItIs) {
  TaskWorld world(MakeTask("close_laptop_lid"));
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE("episode " + std::to_string(k));
    world.Reset(0, EpisodeSeed("close_laptop_lid", Split::kTest, static_cast<uint64_t>(k)));
    EXPECT_NEAR(world.episode().Joint("laptop_lid_joint"), 0.0, 0.005);  // open, on its stop
    std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
    const planner::KeyframeAction back_out = keys.back();
    keys.pop_back();
    // Over the top and down to the path's point 8: the lid rests on the front finger.
    EXPECT_FALSE(RunKeys(world, keys));
    const double held = world.episode().Joint("laptop_lid_joint");
    EXPECT_GT(held, 1.3);
    EXPECT_LT(held, 1.7);
    // The hand backs out, the lid falls onto the base and stays there.
    EXPECT_TRUE(RunKeys(world, {back_out}));
    for (int tick = 0; tick < 20; ++tick) world.sim().Step(world.options().action.tracking.control_interval_steps);
    EXPECT_TRUE(world.Success());
    EXPECT_GT(world.episode().Joint("laptop_lid_joint"), 1.79);
    EXPECT_LT(world.episode().Joint("laptop_lid_joint"), 1.81);
  }
}

TEST(CloseLaptopLidTest, InstructionsAreRLBenchs) {
  const auto task = MakeTask("close_laptop_lid");
  ASSERT_EQ(task->variation_count(), 1);
  EXPECT_EQ(task->Instructions(0),
            (std::vector<std::string>{"close laptop lid", "close the laptop", "shut the laptop lid"}));
}

}  // namespace
}  // namespace mjbench::tasks
