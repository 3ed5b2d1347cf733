// turn_oven_on: the knob turned clockwise (against its stop) or only half way does not count;
// turned anti-clockwise a quarter turn it does.
#include <cmath>

#include <gtest/gtest.h>

#include "tasks/parts/geometry.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

// The expert's keyframes with its last one (the turn) replaced by a turn of the hand by `turn`
// (rad, anti-clockwise from the front positive) from the grasp.
std::vector<planner::KeyframeAction> TurnedBy(TaskWorld& world, double turn) {
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  const sim::Quat grasp = keys[1].orientation;
  keys.back().orientation = (grasp * tasks::parts::AxisAngle(sim::Vec3::UnitZ(), -turn)).normalized();
  return keys;
}

TEST(TurnOvenOnTest, ClockwiseOrHalfWayIsNoSuccessAQuarterTurnIs) {
  TaskWorld world(MakeTask("turn_oven_on"));
  const uint64_t seed = EpisodeSeed("turn_oven_on", Split::kTest, 0);
  // Clockwise (45 degrees; the wrist has no room for more that way): the knob stays on its stop.
  world.Reset(0, seed);
  EXPECT_FALSE(RunKeys(world, TurnedBy(world, -0.8)));
  EXPECT_LT(world.episode().Joint("oven_knob_joint"), 0.05);
  // Half way: the knob turns but stays short of 1.5 rad.
  world.Reset(0, seed);
  EXPECT_FALSE(RunKeys(world, TurnedBy(world, 1.0)));
  EXPECT_GT(world.episode().Joint("oven_knob_joint"), 0.4);
  EXPECT_LT(world.episode().Joint("oven_knob_joint"), 1.4);
  // The expert's turn: solved, and the knob stays turned.
  world.Reset(0, seed);
  EXPECT_TRUE(RunKeys(world, world.task().Expert(world.episode())));
  EXPECT_GT(world.episode().Joint("oven_knob_joint"), 1.5);
}

TEST(TurnOvenOnTest, InstructionsAreRLBenchs) {
  const auto task = MakeTask("turn_oven_on");
  ASSERT_EQ(task->variation_count(), 1);
  const std::vector<std::string> i = task->Instructions(0);
  ASSERT_EQ(i.size(), 7u);
  EXPECT_EQ(i[0], "turn on the oven");
  EXPECT_EQ(i[1], "grip the left most knob on the oven and rotate it anti-clockwise to turn the oven on");
  EXPECT_EQ(i[6], "get the oven heat going");
}

}  // namespace
}  // namespace mjbench::tasks
