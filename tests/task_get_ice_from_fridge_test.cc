// get_ice_from_fridge: the cup stopped short of the tongue does not count and gets no ice; the
// tongue pushed with the bare fingers drops ice but does not count (the cup is not in the
// sensor); the expert's push counts, and the ice that follows falls into the cup.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr int kIceCount = 6;
constexpr double kCupRadius = 0.031, kCupHeight = 0.098;
constexpr double kDegree = M_PI / 180;

// The world ticked on after the actions, the task's per-tick hook (the dispenser) included.
void TickOn(TaskWorld& world, int ticks) {
  for (int t = 0; t < ticks; ++t) {
    world.sim().Step(world.options().action.tracking.control_interval_steps);
    world.task().Tick(world.episode());
  }
}

// Cubes no longer parked behind the room's front wall.
int IceOut(TaskWorld& world) {
  int out = 0;
  for (int k = 0; k < kIceCount; ++k) out += world.episode().BodyPose("ice" + std::to_string(k)).position.x() < 3.0;
  return out;
}

// Cubes inside the cup: within its wall, above its floor and under its rim.
int IceInCup(TaskWorld& world) {
  const sim::Pose cup = world.episode().BodyPose("cup");
  int in = 0;
  for (int k = 0; k < kIceCount; ++k) {
    const sim::Vec3 p =
        cup.orientation.inverse() * (world.episode().BodyPose("ice" + std::to_string(k)).position - cup.position);
    in += std::hypot(p.x(), p.y()) < kCupRadius && p.z() > 0.0 && p.z() < kCupHeight;
  }
  return in;
}

TEST(GetIceFromFridgeTest, AtTheStartTheTongueRestsTheCupStandsAndNoIceIsOut) {
  TaskWorld world(MakeTask("get_ice_from_fridge"));
  world.Reset(0, EpisodeSeed("get_ice_from_fridge", Split::kTest, 0));
  TickOn(world, 40);  // 2 s
  EXPECT_LT(std::abs(world.episode().Joint("fridge_tongue_joint")), 0.1 * kDegree);
  const sim::Pose cup = world.episode().BodyPose("cup");
  EXPECT_GT((cup.orientation * sim::Vec3::UnitZ()).z(), 0.9999);
  EXPECT_NEAR(cup.position.z(), sim::TableGeometry::kTopZ, 0.001);
  EXPECT_EQ(IceOut(world), 0);
  EXPECT_FALSE(world.Success());
}

TEST(GetIceFromFridgeTest, ShortOfTheTongueOrWithoutTheCupIsNoSuccess) {
  TaskWorld world(MakeTask("get_ice_from_fridge"));
  const uint64_t seed = EpisodeSeed("get_ice_from_fridge", Split::kTest, 1);
  const auto forward = [&] { return world.episode().base().orientation * sim::Vec3::UnitX(); };

  // The cup carried to 1.5 cm short of the push: its front stays 1.1 cm off the tongue, which
  // does not move, and no ice comes.
  world.Reset(0, seed);
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  keys.back().position -= 0.015 * forward();
  EXPECT_FALSE(RunKeys(world, keys));
  TickOn(world, 20);
  EXPECT_LT(world.episode().Joint("fridge_tongue_joint"), 0.5 * kDegree);
  EXPECT_EQ(IceOut(world), 0);

  // The tongue pushed by the closed fingers, the cup left on the table: the tongue turns past
  // 1 degree and ice falls, but the cup is not in the sensor.
  world.Reset(0, seed);
  keys = world.task().Expert(world.episode());
  const planner::KeyframeAction push = keys.back();
  std::vector<planner::KeyframeAction> bare = {keys[3], push};
  bare[0].gripper_open = false;
  bare[1].position += 0.03 * forward();
  EXPECT_FALSE(RunKeys(world, bare));
  EXPECT_GT(world.episode().Joint("fridge_tongue_joint"), 2 * kDegree);
  TickOn(world, 20);
  EXPECT_GE(IceOut(world), 1);
  EXPECT_EQ(IceInCup(world), 0);
  EXPECT_NEAR(world.episode().BodyPose("cup").position.z(), sim::TableGeometry::kTopZ, 0.002);
}

TEST(GetIceFromFridgeTest, TheExpertsPushCountsAndTheIceFallsIntoTheCup) {
  TaskWorld world(MakeTask("get_ice_from_fridge"));
  world.Reset(0, EpisodeSeed("get_ice_from_fridge", Split::kTest, 2));
  ASSERT_TRUE(RunKeys(world, world.task().Expert(world.episode())));
  EXPECT_GT(world.episode().Joint("fridge_tongue_joint"), 1 * kDegree);
  TickOn(world, 30);  // 1.5 s: six cubes, one every other tick, and their fall
  EXPECT_EQ(IceOut(world), kIceCount);
  EXPECT_GE(IceInCup(world), kIceCount - 1);
  EXPECT_TRUE(world.Success());
}

TEST(GetIceFromFridgeTest, InstructionsAreRLBenchs) {
  const auto task = MakeTask("get_ice_from_fridge");
  ASSERT_EQ(task->variation_count(), 1);
  const std::vector<std::string> i = task->Instructions(0);
  ASSERT_EQ(i.size(), 4u);
  EXPECT_EQ(i[0], "get ice from fridge");
  EXPECT_EQ(i[1], "use the cup to get ice from the fridge");
  EXPECT_EQ(i[2], "pick up the cup and fill it with ice from the fridge");
  EXPECT_EQ(i[3], "push the cup up against the tongue of the ice dispenser to retrieve ice from the fridge");
}

}  // namespace
}  // namespace mjbench::tasks
