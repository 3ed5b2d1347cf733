// sweep_to_dustpan_of_size: sweeping the dirt into the other dustpan does not solve the task.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

TEST(SweepToDustpanOfSizeTest, OtherDustpanDoesNotSolve) {
  TaskWorld world(MakeTask("sweep_to_dustpan_of_size"));
  for (int variation = 0; variation < 2; ++variation) {
    SCOPED_TRACE("variation " + std::to_string(variation));
    const uint64_t seed = EpisodeSeed("sweep_to_dustpan_of_size", Split::kTest, 7 + variation);
    world.Reset(variation, seed);
    // The expert of the other variation, in this very scene, sweeps into the other pan.
    Episode other(world.task(), world.sim(), 1 - variation, seed);
    other.set_base(world.episode().base());
    const auto keys = world.task().Expert(other);
    bool solved = false;
    for (const auto& key : keys) {
      const StepOutcome s = world.Step(key);
      ASSERT_TRUE(s.action.ok()) << s.action.message;
      solved |= s.success;
    }
    EXPECT_FALSE(solved);
    EXPECT_FALSE(world.Success());
    // The dirt did end in the other pan: its own condition holds.
    const ConditionPtr wrong = world.task().Success(other);
    wrong->Reset(world.sim());
    EXPECT_TRUE(wrong->Met(world.sim()));
  }
}

}  // namespace
}  // namespace mjbench::tasks
