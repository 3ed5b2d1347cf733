// light_bulb_in: the other holder's bulb put into the lamp, or the target bulb held in the socket,
// is not a success; letting go of the target bulb there is. The glass never lights (RLBench's
// step() never does).
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

const char* Bulb(int k) { return k == 0 ? "bulb_phys0" : "bulb_phys1"; }

// RLBench's `success` sensor in the lamp's socket, as the task declares it.
bool InSocket(TaskWorld& world, const std::string& bulb) {
  ConditionPtr in = Detected(bulb, Volume{"lamp_screw", sim::Vec3(0, 0, 0.2963), sim::Vec3(0.01, 0.01, 0.0175)});
  in->Reset(world.sim());
  return in->Met(world.sim());
}

// The glass's blue: white unlit (a yellow, lit glass would have none).
double GlassBlue(TaskWorld& world, int k) {
  return world.sim().model()->geom_rgba[4 * world.scene().GeomId(k == 0 ? "bulb0" : "bulb1") + 2];
}

TEST(LightBulbInTest, TheOtherHoldersBulbInTheLampDoesNotSolve) {
  TaskWorld world(MakeTask("light_bulb_in"));
  int tried = 0;
  for (uint64_t k = 0; tried < 2 && k < 20; ++k) {
    world.Reset(static_cast<int>(k) * 7 % 20, EpisodeSeed("light_bulb_in", Split::kTest, k));
    const int target = world.episode().choice.at("target");
    const sim::Vec3 from = world.episode().BodyPose(Bulb(target)).position;
    const sim::Vec3 to = world.episode().BodyPose(Bulb(1 - target)).position;
    // The expert's keyframes, with every one over the target bulb moved over the other bulb.
    std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
    int moved = 0;
    for (planner::KeyframeAction& a : keys) {
      if (Horizontal(a.position, from) < 1e-6) {
        a.position += sim::Vec3(to.x() - from.x(), to.y() - from.y(), 0.0);
        ++moved;
      }
    }
    ASSERT_EQ(moved, 3);
    // Only scenes where the arm grasps the other bulb as the expert grasps the target one (the
    // lamp can stand in the arm's way there).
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
    EXPECT_FALSE(solved);
    EXPECT_FALSE(world.Success());
    // The other bulb did go into the lamp, and stays unlit.
    EXPECT_TRUE(InSocket(world, Bulb(1 - target)));
    EXPECT_GT(GlassBlue(world, 1 - target), 0.5);
  }
  EXPECT_EQ(tried, 2);
}

TEST(LightBulbInTest, BulbHeldInTheSocketDoesNotSolve) {
  TaskWorld world(MakeTask("light_bulb_in"));
  world.Reset(3, EpisodeSeed("light_bulb_in", Split::kTest, 5));
  const int target = world.episode().choice.at("target");
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_GE(keys.size(), 6u);
  // Go down into the socket but keep hold of the bulb.
  keys.resize(6);
  keys[5].gripper_open = false;
  EXPECT_GT(GlassBlue(world, target), 0.5);
  EXPECT_FALSE(RunKeys(world, keys));
  EXPECT_TRUE(InSocket(world, Bulb(target)));
  // Letting go there finishes the task; the bulb stays unlit, as in RLBench.
  planner::KeyframeAction release = keys[5];
  release.gripper_open = true;
  EXPECT_TRUE(RunKeys(world, {release}));
  EXPECT_GT(GlassBlue(world, target), 0.5);
  EXPECT_GT(GlassBlue(world, 1 - target), 0.5);
}

TEST(LightBulbInTest, BulbDroppedOffTheSocketsAxisIsNotDetected) {
  TaskWorld world(MakeTask("light_bulb_in"));
  world.Reset(0, EpisodeSeed("light_bulb_in", Split::kTest, 0));
  const int target = world.episode().choice.at("target");
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_GE(keys.size(), 4u);
  // Carried over the lamp and let go 2 cm off the socket's axis: the bulb lands on the socket's
  // walls or beside it, not in it.
  keys.resize(4);
  keys[3].position += sim::Vec3(0.02, 0.0, 0.0);
  keys[3].gripper_open = true;
  EXPECT_FALSE(RunKeys(world, keys));
  EXPECT_FALSE(InSocket(world, Bulb(target)));
}

}  // namespace
}  // namespace mjbench::tasks
