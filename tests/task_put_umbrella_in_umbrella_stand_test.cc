// put_umbrella_in_umbrella_stand: the success box counts the umbrella once some part of it is
// inside the stand below 0.1175 m and not 0.5 mm higher or 3 mm higher, nor 0.5 mm beside the
// box; the umbrella lying on the stand's top is not in it; held in the stand it does not solve,
// let go it does, and it stays standing in the stand.
#include <gtest/gtest.h>

#include <cmath>

#include "tasks/parts/geometry.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

// The umbrella upright, tip down, in the task base's frame: its axis through (x, y), its lowest
// point (the tip's end, 0.12556 m from its origin) at `lowest`; its canopy reaches 15.3 mm to +x
// of the axis. Placed without stepping the physics.
bool SolvedAt(TaskWorld& world, double x, double y, double lowest) {
  Episode& e = world.episode();
  const sim::Quat upright = parts::FromAxes({1, 0, 0}, {0, -1, 0}, {0, 0, -1});
  e.PlaceFree("umbrella", e.ToWorld(sim::Vec3(x, y, lowest + 0.12556)), e.ToWorld(upright));
  world.sim().Forward();
  ConditionPtr c = world.task().Success(e);
  c->Reset(world.sim());
  return c->Met(world.sim());
}

// The success box: x 0.011-0.091, y -0.1386 to -0.0586, z 0.0175-0.1175 in the base's frame.
constexpr double kBoxMinX = 0.01099, kBoxTopZ = 0.11752;
constexpr double kAxisX = 0.0526, kAxisY = -0.0986;  // the opening's middle
constexpr double kCanopyHalfX = 0.0153;

TEST(PutUmbrellaInUmbrellaStandTest, DetectedInsideTheStandAndNotJustAboveOrBeside) {
  TaskWorld world(MakeTask("put_umbrella_in_umbrella_stand"));
  world.Reset(0, EpisodeSeed("put_umbrella_in_umbrella_stand", Split::kTest, 3));
  EXPECT_FALSE(world.Success());  // lying across the stand's top
  const double eps = 0.0005;
  // Down the stand: counted once the tip is below the box's top, and on the floor.
  EXPECT_TRUE(SolvedAt(world, kAxisX, kAxisY, kBoxTopZ - eps));
  EXPECT_FALSE(SolvedAt(world, kAxisX, kAxisY, kBoxTopZ + eps));
  EXPECT_FALSE(SolvedAt(world, kAxisX, kAxisY, kBoxTopZ + 0.003));
  EXPECT_TRUE(SolvedAt(world, kAxisX, kAxisY, 0.0175));
  // Beside the box (the canopy's +x side at the box's -x face), the tip 6 cm above the table.
  EXPECT_TRUE(SolvedAt(world, kBoxMinX - kCanopyHalfX + eps, kAxisY, 0.06));
  EXPECT_FALSE(SolvedAt(world, kBoxMinX - kCanopyHalfX - eps, kAxisY, 0.06));
}

TEST(PutUmbrellaInUmbrellaStandTest, HeldInTheStandDoesNotSolveLetGoItDoesAndStands) {
  TaskWorld world(MakeTask("put_umbrella_in_umbrella_stand"));
  world.Reset(0, EpisodeSeed("put_umbrella_in_umbrella_stand", Split::kTest, 1));
  Episode& e = world.episode();
  std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  ASSERT_EQ(keys.size(), 5u);
  // Lowered into the stand but still held: the umbrella is in the box, but grasped.
  planner::KeyframeAction held = keys.back();
  held.gripper_open = false;
  std::vector<planner::KeyframeAction> to_stand(keys.begin(), keys.end() - 1);
  to_stand.push_back(held);
  EXPECT_FALSE(RunKeys(world, to_stand));
  // Let go, it solves, and 3 s later it still stands in the stand.
  EXPECT_TRUE(RunKeys(world, {keys.back()}));
  world.sim().Step(60 * world.options().action.tracking.control_interval_steps);
  EXPECT_TRUE(world.Success());
  const sim::Vec3 axis = e.BodyPose("umbrella").orientation * sim::Vec3::UnitZ();
  EXPECT_LT(std::acos(-axis.z()), 15 * M_PI / 180);  // tip down, leaning on a wall
}

}  // namespace
}  // namespace mjbench::tasks
