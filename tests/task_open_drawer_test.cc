// open_drawer: pulling a drawer other than the named one does not count.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

TEST(OpenDrawerTest, OpeningAnotherDrawerIsNoSuccess) {
  TaskWorld world(MakeTask("open_drawer"));
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE("episode " + std::to_string(k));
    const uint64_t seed = EpisodeSeed("open_drawer", Split::kTest, static_cast<uint64_t>(k));
    // The expert of the middle drawer, with the bottom drawer asked for.
    world.Reset(1, seed);
    Episode bottom(world.task(), world.sim(), 0, seed);
    bottom.set_base(world.episode().base());
    const ConditionPtr asked = world.task().Success(bottom);
    asked->Reset(world.sim());
    const TaskWorld::ExpertRun run = world.RunExpert();
    ASSERT_TRUE(run.success) << run.failure;  // the middle drawer did open
    EXPECT_GT(world.episode().Joint("drawer_joint_middle"), 0.15);
    EXPECT_FALSE(asked->Met(world.sim()));
    EXPECT_LT(world.episode().Joint("drawer_joint_bottom"), 0.01);
  }
}

TEST(OpenDrawerTest, InstructionsNameTheDrawer) {
  const auto task = MakeTask("open_drawer");
  ASSERT_EQ(task->variation_count(), 3);
  EXPECT_EQ(task->Instructions(2).front(), "open the top drawer");
  EXPECT_EQ(task->Instructions(0)[1], "grip the bottom handle and pull the bottom drawer open");
  EXPECT_EQ(task->Instructions(1).size(), 3u);
}

}  // namespace
}  // namespace mjbench::tasks
