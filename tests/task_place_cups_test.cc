// place_cups: fewer mugs hung than the variation asks for, or a mug put down on the table beside
// the tree, is not a success; hanging them all by their handles is.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr size_t kKeysPerMug = 8;  // the expert's keyframes for one mug

TEST(PlaceCupsTest, OneMugHungWhenTwoAreAskedDoesNotSolve) {
  TaskWorld world(MakeTask("place_cups"));
  world.Reset(1, EpisodeSeed("place_cups", Split::kTest, 1));
  const std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 2 * kKeysPerMug);
  const std::vector<planner::KeyframeAction> first(keys.begin(), keys.begin() + kKeysPerMug);
  EXPECT_FALSE(RunKeys(world, first));
  // The first mug hangs off the table (the tree's lowest spoke is 0.15 m up).
  EXPECT_GT(world.episode().BodyPose("mug0").position.z() - sim::TableGeometry::kTopZ, 0.08);
  // The second one finishes the task.
  const std::vector<planner::KeyframeAction> second(keys.begin() + kKeysPerMug, keys.end());
  EXPECT_TRUE(RunKeys(world, second));
}

TEST(PlaceCupsTest, MugPutDownBesideTheTreeDoesNotSolve) {
  TaskWorld world(MakeTask("place_cups"));
  world.Reset(0, EpisodeSeed("place_cups", Split::kTest, 0));
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), kKeysPerMug);
  // Grasp and lift the mug as the expert does, then set it down on the table halfway to the tree
  // and let go.
  const sim::Vec3 tree = world.episode().ToWorld(sim::Vec3(0.03, -0.149, 0.0));
  const planner::KeyframeAction grasp = keys[1];
  std::vector<planner::KeyframeAction> put(keys.begin(), keys.begin() + 3);
  const sim::Vec3 shift(0.5 * (tree.x() - grasp.position.x()), 0.5 * (tree.y() - grasp.position.y()), 0.0);
  planner::KeyframeAction over = keys[2], down = grasp, up = keys[2];
  over.position += shift;
  down.position += shift + sim::Vec3(0, 0, 0.003);
  down.gripper_open = true;
  up.position += shift;
  up.gripper_open = true;
  put.insert(put.end(), {over, down, up});
  EXPECT_FALSE(RunKeys(world, put));
  EXPECT_FALSE(world.Success());
  EXPECT_LT(world.episode().BodyPose("mug0").position.z() - sim::TableGeometry::kTopZ, 0.06);
}

}  // namespace
}  // namespace mjbench::tasks
