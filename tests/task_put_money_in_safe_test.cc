// put_money_in_safe: the stack on another shelf does not count, nor the stack still held on the
// right shelf; let go there, it does.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

TEST(PutMoneyInSafeTest, TheStackOnAnotherShelfIsNoSuccess) {
  TaskWorld world(MakeTask("put_money_in_safe"));
  const uint64_t seed = EpisodeSeed("put_money_in_safe", Split::kTest, 0);
  // The expert of the top shelf, with the middle shelf asked for.
  world.Reset(2, seed);
  Episode middle(world.task(), world.sim(), 1, seed);
  middle.set_base(world.episode().base());
  const ConditionPtr asked = world.task().Success(middle);
  asked->Reset(world.sim());
  EXPECT_FALSE(asked->Met(world.sim()));
  const TaskWorld::ExpertRun run = world.RunExpert();
  ASSERT_TRUE(run.success) << run.failure;  // the stack is on the top shelf
  EXPECT_FALSE(asked->Met(world.sim()));
}

TEST(PutMoneyInSafeTest, TheStackHeldOnTheShelfIsNoSuccessUntilLetGo) {
  TaskWorld world(MakeTask("put_money_in_safe"));
  Episode& e = world.Reset(0, EpisodeSeed("put_money_in_safe", Split::kTest, 1));
  EXPECT_FALSE(world.Success());
  const std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  ASSERT_TRUE(keys.back().gripper_open);
  for (size_t k = 0; k + 1 < keys.size(); ++k) {
    const StepOutcome out = world.Step(keys[k]);
    ASSERT_TRUE(out.action.ok()) << "keyframe " << k << ": " << out.action.message;
    EXPECT_FALSE(out.success) << "keyframe " << k;
  }
  // On the bottom shelf, still in the hand.
  EXPECT_FALSE(world.Success());
  EXPECT_TRUE(world.Step(keys.back()).success);
}

}  // namespace
}  // namespace mjbench::tasks
