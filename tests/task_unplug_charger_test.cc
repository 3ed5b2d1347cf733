// unplug_charger: the success box counts the charger pulled 6 cm out and not less (nor more than
// 0.204 m); the plugged charger stays plugged until pulled; pulled only part way, it does not
// solve, pulled the expert's 0.117 m, it does.
#include <gtest/gtest.h>

#include "tasks/parts/charger_socket.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

// The charger placed as plugged in, then `out` metres out along the holes' axis and `up` metres
// up, without stepping the physics.
bool SolvedAt(TaskWorld& world, double out, double up = 0.0) {
  Episode& e = world.episode();
  const sim::Vec3 at = parts::kPluggedChargerAt + sim::Vec3(-out, 0, up);
  e.PlaceFree("charger", e.ToWorld(at), e.ToWorld(parts::PluggedChargerOrientation()));
  world.sim().Forward();
  ConditionPtr c = world.task().Success(e);
  c->Reset(world.sim());
  return c->Met(world.sim());
}

TEST(UnplugChargerTest, DetectedInTheBoxInFrontOfTheSocketAndNotJustOutside) {
  TaskWorld world(MakeTask("unplug_charger"));
  world.Reset(0, EpisodeSeed("unplug_charger", Split::kTest, 3));
  const double eps = 0.0005;
  EXPECT_FALSE(SolvedAt(world, 0.0));
  // The charger's back (4.7 cm behind its origin) enters the box at x -0.0056: 6.0 cm out.
  EXPECT_FALSE(SolvedAt(world, 0.060 - eps));
  EXPECT_TRUE(SolvedAt(world, 0.060 + eps));
  // Its prongs' tips (4.7 cm before its origin) leave the box's far side at x -0.0556.
  EXPECT_TRUE(SolvedAt(world, 0.204 - eps));
  EXPECT_FALSE(SolvedAt(world, 0.204 + eps));
  // Up and down (the charger 2.5 cm tall, the box from z 0.195 to 0.245).
  EXPECT_TRUE(SolvedAt(world, 0.1, 0.0385 - eps));
  EXPECT_FALSE(SolvedAt(world, 0.1, 0.0385 + eps));
  EXPECT_TRUE(SolvedAt(world, 0.1, -0.0365 + eps));
  EXPECT_FALSE(SolvedAt(world, 0.1, -0.0365 - eps));
}

TEST(UnplugChargerTest, StaysPluggedUntilPulledAllTheWay) {
  TaskWorld world(MakeTask("unplug_charger"));
  world.Reset(0, EpisodeSeed("unplug_charger", Split::kTest, 6));
  Episode& e = world.episode();
  const sim::Vec3 settled = e.BodyPose("charger").position;
  // Left alone for 3 s, it stays where it settled.
  world.sim().Step(60 * world.options().action.tracking.control_interval_steps);
  EXPECT_LT((e.BodyPose("charger").position - settled).norm(), 1e-4);
  EXPECT_FALSE(world.Success());

  // Grasped and pulled 4 cm: its prongs are out of the holes, but it is not in the box.
  std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  ASSERT_EQ(keys.size(), 2u);
  planner::KeyframeAction part_way = keys[1];
  part_way.position = keys[0].position + (keys[1].position - keys[0].position) * (0.04 / 0.117);
  EXPECT_FALSE(RunKeys(world, {keys[0], part_way}));
  const sim::Vec3 out = e.base().orientation * sim::Vec3(-1, 0, 0);
  EXPECT_GT((e.BodyPose("charger").position - settled).dot(out), 0.035);
  // The rest of the expert's pull solves it.
  EXPECT_TRUE(RunKeys(world, {keys[1]}));
}

}  // namespace
}  // namespace mjbench::tasks
