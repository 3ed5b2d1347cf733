// turn_tap: turning the other handle does not count.
#include <cmath>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

TEST(TurnTapTest, TurningTheOtherHandleIsNoSuccess) {
  TaskWorld world(MakeTask("turn_tap"));
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE("episode " + std::to_string(k));
    const uint64_t seed = EpisodeSeed("turn_tap", Split::kTest, static_cast<uint64_t>(k));
    // The expert of the right handle, with the left one asked for.
    world.Reset(1, seed);
    Episode left(world.task(), world.sim(), 0, seed);
    left.set_base(world.episode().base());
    const ConditionPtr asked = world.task().Success(left);
    asked->Reset(world.sim());
    const TaskWorld::ExpertRun run = world.RunExpert();
    ASSERT_TRUE(run.success) << run.failure;  // the right handle turned
    EXPECT_GT(std::abs(world.episode().Joint("right_joint")), 1.57);
    EXPECT_FALSE(asked->Met(world.sim()));
    EXPECT_LT(std::abs(world.episode().Joint("left_joint")), 0.05);
  }
}

TEST(TurnTapTest, InstructionsNameTheSide) {
  const auto task = MakeTask("turn_tap");
  ASSERT_EQ(task->variation_count(), 2);
  EXPECT_EQ(task->Instructions(0).front(), "turn left tap");
  EXPECT_EQ(task->Instructions(1).back(), "grasp the right tap and turn it");
}

}  // namespace
}  // namespace mjbench::tasks
