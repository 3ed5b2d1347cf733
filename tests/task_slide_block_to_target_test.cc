// slide_block_to_target: the block counts only over the target's centre (RLBench's 1 cm sensor),
// and a push that stops short of it does not solve.
#include <gtest/gtest.h>

#include "tasks/parts/push_block.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

const sim::Vec3 kTargetCentre(0.025, 0.15, 0);  // the scene file's, in the task base's frame

// Whether the block, stood on the table `offset` (base frame) from the target's centre, counts.
bool DetectedAt(TaskWorld& world, const sim::Vec3& offset) {
  Episode& e = world.episode();
  const double z = parts::kPushBlockHalfSize + 0.0005;
  e.PlaceFree("block", e.ToWorld(kTargetCentre + offset + sim::Vec3(0, 0, z)), e.ToWorld(sim::Quat::Identity()));
  world.sim().Forward();
  ConditionPtr c = world.task().Success(e);
  c->Reset(world.sim());
  return c->Met(world.sim());
}

TEST(SlideBlockToTargetTest, OnlyTheTargetsCentreCounts) {
  TaskWorld world(MakeTask("slide_block_to_target"));
  world.Reset(0, EpisodeSeed("slide_block_to_target", Split::kTest, 3));
  EXPECT_TRUE(DetectedAt(world, {0, 0, 0}));
  // The block's face must reach the sensor, 5 mm from the centre: its centre within 3.31 cm.
  EXPECT_TRUE(DetectedAt(world, {0.0325, 0, 0}));
  EXPECT_TRUE(DetectedAt(world, {0, -0.0325, 0}));
  EXPECT_FALSE(DetectedAt(world, {0.034, 0, 0}));
  EXPECT_FALSE(DetectedAt(world, {0, -0.034, 0}));
  // Still on the 0.1 m green square, but off its centre.
  EXPECT_FALSE(DetectedAt(world, {0.03, 0.04, 0}));
}

TEST(SlideBlockToTargetTest, ShortPushDoesNotSolve) {
  TaskWorld world(MakeTask("slide_block_to_target"));
  world.Reset(0, EpisodeSeed("slide_block_to_target", Split::kTest, 1));
  Episode& e = world.episode();
  const sim::Vec3 start = e.BodyPose("block").position;
  std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  ASSERT_EQ(keys.size(), 3u);
  const planner::KeyframeAction full = keys.back();
  // The same push, stopped 5 cm short: the block's front face ends 1.7 cm before the sensor.
  keys.back().position -= e.ToWorld(sim::Quat::Identity()) * sim::Vec3(0, 0.05, 0);
  EXPECT_FALSE(RunKeys(world, keys));
  const sim::Vec3 moved = e.base().orientation.conjugate() * (e.BodyPose("block").position - start);
  EXPECT_GT(moved.y(), 0.1);  // it was pushed towards the target
  EXPECT_LT(moved.y(), 0.13);
  // Pushed on to the expert's stop, it is.
  EXPECT_TRUE(RunKeys(world, {full}));
}

}  // namespace
}  // namespace mjbench::tasks
