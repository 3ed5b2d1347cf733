// wipe_desk: the sponge's sensor takes the spots under it and no others (RLBench's pyramid); a
// wipe that leaves out the last two lanes leaves their dirt and does not solve, a wipe 1 cm above
// the table takes nothing; the next reset brings every spot back where it was; the expert's wipe
// takes them all.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr int kSpots = 50;

std::string Spot(int k) { return "dirt_spot" + std::to_string(k); }

bool OnDesk(TaskWorld& world, int k) {
  return world.episode().BodyPose(Spot(k)).position.z() > sim::TableGeometry::kTopZ - 0.01;
}

// The spots on the desk, in the task base's frame (those wiped away are left out).
std::vector<sim::Vec3> SpotsOnDesk(TaskWorld& world) {
  const Episode& e = world.episode();
  std::vector<sim::Vec3> out;
  for (int k = 0; k < kSpots; ++k) {
    if (OnDesk(world, k))
      out.push_back(e.base().orientation.conjugate() * (e.BodyPose(Spot(k)).position - e.base().position));
  }
  return out;
}

TEST(WipeDeskTest, TheSensorTakesTheSpotsUnderTheSpongeAndNoOthers) {
  TaskWorld world(MakeTask("wipe_desk"));
  world.Reset(0, EpisodeSeed("wipe_desk", Split::kTest, 0));
  Episode& e = world.episode();
  ASSERT_EQ(SpotsOnDesk(world).size(), static_cast<size_t>(kSpots));
  // The sponge resting in the middle of the dirt, its long side along the base's x; the file's
  // sensor is centred 0.86 mm behind the sponge's centre along x.
  const sim::Vec3 middle(0.05, -0.025, 0.0);
  e.PlaceFree("sponge", e.ToWorld(middle + sim::Vec3(0, 0, 0.016385)), e.ToWorld(sim::Quat::Identity()));
  const sim::Vec3 sensor = middle - sim::Vec3(0.00086, 0, 0);
  // At the spots' height the pyramid is 8.25 x 3.9 cm: a spot 3.5 cm along x or 1.5 cm along y
  // from its centre is inside it (its near corners are), one 4.5 cm or 2.5 cm away is not.
  const std::vector<sim::Vec3> offsets = {{0, 0, 0}, {0.035, 0, 0}, {0.045, 0, 0}, {0, 0.015, 0}, {0, -0.025, 0}};
  for (size_t k = 0; k < offsets.size(); ++k)
    e.PlaceStatic(Spot(static_cast<int>(k)), sensor + offsets[k] + sim::Vec3(0, 0, 0.001), sim::Quat::Identity());
  // Everything else off the desk, so that only these five count.
  for (int k = static_cast<int>(offsets.size()); k < kSpots; ++k)
    e.PlaceStatic(Spot(k), sim::Vec3(0, 0, -1.0), sim::Quat::Identity());
  world.sim().Forward();
  // One tick takes the three inside; the two outside stay however long it waits.
  world.task().Tick(e);
  EXPECT_FALSE(OnDesk(world, 0));
  EXPECT_FALSE(OnDesk(world, 1));
  EXPECT_FALSE(OnDesk(world, 3));
  for (int tick = 0; tick < 5; ++tick) world.task().Tick(e);
  EXPECT_TRUE(OnDesk(world, 2));
  EXPECT_TRUE(OnDesk(world, 4));
  EXPECT_FALSE(world.Success());
  // Gone from the desk, not from the model: parked 1 m below the table.
  EXPECT_LT(e.BodyPose(Spot(0)).position.z(), sim::TableGeometry::kTopZ - 0.9);
  // Lifted 1 cm, the sponge's sensor (1.5 mm below its underside, 8 mm deep) is clear of the dirt.
  world.Reset(0, EpisodeSeed("wipe_desk", Split::kTest, 0));
  Episode& lifted = world.episode();  // a reset makes a new episode
  lifted.PlaceFree("sponge", lifted.ToWorld(middle + sim::Vec3(0, 0, 0.026385)), lifted.ToWorld(sim::Quat::Identity()));
  lifted.PlaceStatic(Spot(0), sensor + sim::Vec3(0, 0, 0.001), sim::Quat::Identity());
  world.sim().Forward();
  for (int tick = 0; tick < 3; ++tick) world.task().Tick(world.episode());
  EXPECT_TRUE(OnDesk(world, 0));
}

TEST(WipeDeskTest, AWipeThatMissesLanesLeavesDirtTheResetRestoresItTheExpertTakesAll) {
  TaskWorld world(MakeTask("wipe_desk"));
  const uint64_t seed = EpisodeSeed("wipe_desk", Split::kTest, 1);
  world.Reset(0, seed);
  const std::vector<sim::Vec3> at_start = SpotsOnDesk(world);
  ASSERT_EQ(at_start.size(), static_cast<size_t>(kSpots));
  for (const sim::Vec3& p : at_start) {  // in the file's boundary, 1 mm above the table
    EXPECT_LT(std::abs(p.x() - 0.05), 0.1493);
    EXPECT_LT(std::abs(p.y() + 0.025), 0.1493);
    EXPECT_NEAR(p.z(), 0.001, 1e-9);
  }
  // The expert's wipe without its last two lanes (x -0.025 and -0.075): it stops at the start of
  // the fifth, having wiped the lanes down to x 0.025.
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 15u);
  keys.resize(keys.size() - 3);
  EXPECT_FALSE(RunKeys(world, keys));
  const std::vector<sim::Vec3> left = SpotsOnDesk(world);
  EXPECT_GT(left.size(), 0u);
  EXPECT_LT(left.size(), at_start.size());
  for (const sim::Vec3& p : left) EXPECT_LT(p.x(), 0.0) << "a spot under the wiped lanes is left";

  // The next reset brings them all back, where they were.
  world.Reset(0, seed);
  EXPECT_FALSE(world.Success());
  const std::vector<sim::Vec3> again = SpotsOnDesk(world);
  ASSERT_EQ(again.size(), at_start.size());
  for (size_t k = 0; k < again.size(); ++k) EXPECT_NEAR((again[k] - at_start[k]).norm(), 0.0, 1e-12);

  // The whole wipe 1 cm higher takes nothing.
  keys = world.task().Expert(world.episode());
  for (size_t k = 3; k < keys.size(); ++k) keys[k].position.z() += 0.01;
  EXPECT_FALSE(RunKeys(world, keys));
  EXPECT_EQ(SpotsOnDesk(world).size(), static_cast<size_t>(kSpots));

  // The expert's wipe takes every spot.
  world.Reset(0, seed);
  EXPECT_TRUE(RunKeys(world, world.task().Expert(world.episode())));
  EXPECT_TRUE(SpotsOnDesk(world).empty());
}

TEST(WipeDeskTest, InstructionsAreRLBenchs) {
  const auto task = MakeTask("wipe_desk");
  ASSERT_EQ(task->variation_count(), 1);
  const std::vector<std::string> i = task->Instructions(0);
  ASSERT_EQ(i.size(), 6u);
  EXPECT_EQ(i[0], "wipe dirt off the desk");
  EXPECT_EQ(i[3], "grip the sponge and wipe it back and forth over any dirt you see");
  EXPECT_EQ(i[5], "wipe the dirt up");
}

}  // namespace
}  // namespace mjbench::tasks
