// close_jar: a lid put on the other jar, or held over the target jar's mouth, is not a success.
#include <cmath>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

TEST(CloseJarTest, LidOnTheDistractorJarDoesNotSolve) {
  TaskWorld world(MakeTask("close_jar"));
  int tried = 0;
  for (uint64_t k = 0; tried < 2 && k < 20; ++k) {
    world.Reset(static_cast<int>(k) * 7 % 20, EpisodeSeed("close_jar", Split::kTest, k));
    const int target = world.episode().choice.at("target");
    const sim::Vec3 to = world.episode().BodyPose(target == 0 ? "jar1" : "jar0").position;
    const sim::Vec3 from = world.episode().BodyPose(target == 0 ? "jar0" : "jar1").position;
    // Only scenes where the arm reaches over the other jar as easily as over the target one.
    const double reach = Horizontal(to, world.scene().options().robot_base);
    if (reach < 0.35 || reach > 0.7) continue;
    ++tried;
    // The expert's keyframes, with every one over the target jar moved over the other jar.
    std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
    int moved = 0;
    for (planner::KeyframeAction& a : keys) {
      if (Horizontal(a.position, from) < 1e-6) {
        a.position += sim::Vec3(to.x() - from.x(), to.y() - from.y(), 0.0);
        ++moved;
      }
    }
    ASSERT_GT(moved, 0);
    EXPECT_FALSE(RunKeys(world, keys));
    // The wrong jar did get the lid.
    EXPECT_LT(Horizontal(world.episode().BodyPose("lid").position, to), 0.015);
  }
  EXPECT_EQ(tried, 2);
}

TEST(CloseJarTest, LidHeldOverTheMouthDoesNotSolve) {
  TaskWorld world(MakeTask("close_jar"));
  world.Reset(3, EpisodeSeed("close_jar", Split::kTest, 5));
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_GE(keys.size(), 5u);
  // Go down onto the jar but keep hold of the lid.
  keys.resize(5);
  keys[4].gripper_open = false;
  EXPECT_FALSE(RunKeys(world, keys));
  const sim::Vec3 jar = world.episode().BodyPose(world.episode().choice.at("target") == 0 ? "jar0" : "jar1").position;
  EXPECT_LT(Horizontal(world.episode().BodyPose("lid").position, jar), 0.015);
  // Letting go there finishes the task.
  planner::KeyframeAction release = keys[4];
  release.gripper_open = true;
  EXPECT_TRUE(RunKeys(world, {release}));
}

}  // namespace
}  // namespace mjbench::tasks
