// place_shape_in_shape_sorter: the expert's cube goes in through the square hole; the same cube
// dropped over the prism's triangular hole stays on the top and does not solve.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr int kCube = 0;
// The holes' centres in the sorter's frame (the task's file: the cube's square, the prism's triangle).
const sim::Vec3 kCubeHole(-0.0499, 0.0501, 0.0), kPrismHole(0.05003, 0.05807, 0.0);
constexpr double kTopTop = 0.1425;

TEST(PlaceShapeInShapeSorterTest, CubeGoesInItsOwnHoleOnly) {
  TaskWorld world(MakeTask("place_shape_in_shape_sorter"));
  const uint64_t seed = EpisodeSeed("place_shape_in_shape_sorter", Split::kTest, 0);

  world.Reset(kCube, seed);
  EXPECT_TRUE(RunKeys(world, world.task().Expert(world.episode())));

  world.Reset(kCube, seed);
  Episode& e = world.episode();
  const sim::Pose sorter = e.BodyPose("shape_sorter");
  const sim::Vec3 shift = sorter.orientation * (kPrismHole - kCubeHole);
  std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  ASSERT_EQ(keys.size(), 7u);
  // Carried over the triangle instead and let go there, 2 cm above the top (no push into it).
  keys[3].position += shift;
  planner::KeyframeAction release = keys[3];
  release.gripper_open = true;
  planner::KeyframeAction up = keys[6];
  up.position += shift;
  keys = {keys[0], keys[1], keys[2], keys[3], release, up};
  EXPECT_FALSE(RunKeys(world, keys));
  // The cube lies on the top, over the triangle.
  const sim::Vec3 cube = e.BodyPose("cube").position;
  EXPECT_GT(cube.z(), sorter.position.z() + kTopTop);
  EXPECT_LT(Horizontal(cube, sorter.position + sorter.orientation * kPrismHole), 0.04);
}

}  // namespace
}  // namespace mjbench::tasks
