// stack_cups: only cup1 in the stack, or cup3 still held in it, is not a success; letting go of
// cup3 there is. A nested cup rests on its bottom's edge, never wall in wall.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

// RLBench's `success` sensor in cup2, as the task declares it.
bool InBaseCup(TaskWorld& world, const std::string& cup) {
  ConditionPtr in = Detected(cup, Cylinder("cup2", sim::Vec3(0, 0, 0.0604), 0.02, 0.05));
  in->Reset(world.sim());
  return in->Met(world.sim());
}

TEST(StackCupsTest, OneCupStackedOrTheSecondHeldDoesNotSolve) {
  TaskWorld world(MakeTask("stack_cups"));
  world.Reset(4, EpisodeSeed("stack_cups", Split::kTest, 0));
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 10u);
  // cup1 into cup2 only.
  EXPECT_FALSE(RunKeys(world, {keys.begin(), keys.begin() + 5}));
  EXPECT_TRUE(InBaseCup(world, "cup1"));
  EXPECT_FALSE(InBaseCup(world, "cup3"));
  // cup1 rests on its bottom's edge 2.4 cm up in cup2, upright and concentric.
  const sim::Pose base = world.episode().BodyPose("cup2");
  const sim::Pose first = world.episode().BodyPose("cup1");
  EXPECT_NEAR(first.position.z() - base.position.z(), 0.0237, 0.004);
  EXPECT_LT(Horizontal(first.position, base.position), 0.003);
  EXPECT_GT((first.orientation * sim::Vec3::UnitZ()).z(), std::cos(3.0 * M_PI / 180.0));
  // cup3 lowered into the stack but still held.
  planner::KeyframeAction held = keys[9];
  held.gripper_open = false;
  EXPECT_FALSE(RunKeys(world, {keys[5], keys[6], keys[7], keys[8], held}));
  EXPECT_TRUE(InBaseCup(world, "cup3"));
  // Letting go there finishes the task.
  EXPECT_TRUE(RunKeys(world, {keys[9]}));
}

TEST(StackCupsTest, CupsStackedIntoAnotherCupDoNotSolve) {
  TaskWorld world(MakeTask("stack_cups"));
  world.Reset(0, EpisodeSeed("stack_cups", Split::kTest, 1));
  // The expert's keyframes with cup3 as the base: cup1 and cup2 over cup3 instead. Only the sensor
  // in cup2 counts, so the stack on cup3 does not.
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 10u);
  const sim::Vec3 base = world.episode().BodyPose("cup2").position;
  const sim::Vec3 other = world.episode().BodyPose("cup3").position;
  const sim::Vec3 shift(other.x() - base.x(), other.y() - base.y(), 0.0);
  for (int k : {3, 4}) keys[k].position += shift;
  std::vector<planner::KeyframeAction> wrong(keys.begin(), keys.begin() + 5);
  bool solved = false;
  for (const planner::KeyframeAction& a : wrong) solved = world.Step(a).success || solved;
  EXPECT_FALSE(solved);
  EXPECT_FALSE(world.Success());
  EXPECT_FALSE(InBaseCup(world, "cup1"));
}

}  // namespace
}  // namespace mjbench::tasks
