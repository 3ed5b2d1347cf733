// put_groceries_in_cupboard: another grocery put in the cupboard does not count, nor the named one
// still held on the bottom shelf; let go there, it does. One grocery taken from above (the soup),
// one from the side (the crackers).
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

constexpr int kCrackers = 0, kSoup = 3, kSpam = 5;

TEST(PutGroceriesInCupboardTest, AnotherGroceryInTheCupboardIsNoSuccess) {
  TaskWorld world(MakeTask("put_groceries_in_cupboard"));
  // Test episode 1: on episode 0 the soup's expert itself fails in the clang build (the arm jams
  // on every keyframe; it succeeds with GCC), which is the expert's figure, not this test's.
  const uint64_t seed = EpisodeSeed("put_groceries_in_cupboard", Split::kTest, 1);
  // The expert of the soup, with the spam asked for.
  world.Reset(kSoup, seed);
  Episode spam(world.task(), world.sim(), kSpam, seed);
  spam.set_base(world.episode().base());
  const ConditionPtr asked = world.task().Success(spam);
  asked->Reset(world.sim());
  EXPECT_FALSE(asked->Met(world.sim()));
  const TaskWorld::ExpertRun run = world.RunExpert();
  ASSERT_TRUE(run.success) << run.failure;  // the soup is on the bottom shelf
  EXPECT_FALSE(asked->Met(world.sim()));
}

TEST(PutGroceriesInCupboardTest, TheGroceryHeldOnTheShelfIsNoSuccessUntilLetGo) {
  TaskWorld world(MakeTask("put_groceries_in_cupboard"));
  Episode& e = world.Reset(kCrackers, EpisodeSeed("put_groceries_in_cupboard", Split::kTest, 1));
  EXPECT_FALSE(world.Success());
  const std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  ASSERT_EQ(keys.size(), 6u);
  // Up to before the cupboard, then onto the bottom shelf still holding the crackers.
  for (size_t k = 0; k < 4; ++k) {
    const StepOutcome out = world.Step(keys[k]);
    ASSERT_TRUE(out.action.ran()) << "keyframe " << k << ": " << out.action.message;
    EXPECT_FALSE(out.success) << "keyframe " << k;
  }
  planner::KeyframeAction held = keys[4];
  ASSERT_TRUE(held.gripper_open);
  held.gripper_open = false;
  const StepOutcome on_shelf = world.Step(held);
  ASSERT_TRUE(on_shelf.action.ran()) << on_shelf.action.message;
  EXPECT_FALSE(on_shelf.success);
  EXPECT_FALSE(world.Success());
  // Let go there.
  EXPECT_TRUE(world.Step(keys[4]).success);
}

}  // namespace
}  // namespace mjbench::tasks
