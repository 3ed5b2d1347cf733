// place_wine_at_rack_location: the bottle laid into another slot than the named one, or held over
// the named slot, is not a success; letting go of it there is.
#include <cmath>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr char kTask[] = "place_wine_at_rack_location";

// The slots' sensors as the scene file has them (x of success_middle, success_left,
// success_right in the task base's frame; axis along the base's y).
constexpr double kSensorX[] = {0.05119, 0.17019, -0.06481};

bool InSlot(TaskWorld& world, int slot) {
  ConditionPtr in =
      Detected("wine_bottle", Cylinder("task_base", sim::Vec3(kSensorX[slot], 0.275, 0.11312), 0.02, 0.1,
                                       Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, sim::Vec3::UnitX()))));
  in->Reset(world.sim());
  return in->Met(world.sim());
}

TEST(PlaceWineAtRackLocationTest, BottleInAnotherSlotDoesNotSolve) {
  TaskWorld world(MakeTask(kTask));
  int tried = 0;
  for (uint64_t k = 0; tried < 1 && k < 10; ++k) {
    // Named: the middle slot; the bottle goes into the right or the left one, whichever lies
    // nearer the middle of the arm's reach.
    world.Reset(0, EpisodeSeed(kTask, Split::kTest, k));
    const Episode& e = world.episode();
    std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
    ASSERT_EQ(keys.size(), 5u);
    const int other =
        Horizontal(e.ToWorld(sim::Vec3(kSensorX[1], 0, 0)), world.scene().options().robot_base) < 0.6 ? 1 : 2;
    const sim::Vec3 shift = e.base().orientation * sim::Vec3(kSensorX[other] - kSensorX[0], 0, 0);
    keys[3].position += shift;
    keys[4].position += shift;
    bool ran = true, solved = false;
    for (const planner::KeyframeAction& a : keys) {
      const StepOutcome s = world.Step(a);
      if (!s.action.ok()) {
        ran = false;
        break;
      }
      solved = solved || s.success;
    }
    if (!ran) continue;
    ++tried;
    for (int tick = 0; tick < 10; ++tick) world.sim().Step(world.options().action.tracking.control_interval_steps);
    EXPECT_FALSE(solved);
    EXPECT_FALSE(world.Success());
    // It did land in the other slot.
    EXPECT_TRUE(InSlot(world, other));
    EXPECT_FALSE(InSlot(world, 0));
  }
  EXPECT_EQ(tried, 1);
}

TEST(PlaceWineAtRackLocationTest, BottleHeldOverTheSlotDoesNotSolve) {
  TaskWorld world(MakeTask(kTask));
  world.Reset(1, EpisodeSeed(kTask, Split::kTest, 3));
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 5u);
  // Carried over the left slot, but kept in hand.
  keys[4].gripper_open = false;
  EXPECT_FALSE(RunKeys(world, keys));
  EXPECT_FALSE(InSlot(world, 1));
  // Letting go there finishes the task: the bottle drops onto the slot's rods.
  planner::KeyframeAction release = keys[4];
  release.gripper_open = true;
  EXPECT_TRUE(RunKeys(world, {release}));
  EXPECT_TRUE(InSlot(world, 1));
}

}  // namespace
}  // namespace mjbench::tasks
