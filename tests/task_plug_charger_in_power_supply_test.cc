// plug_charger_in_power_supply: each prong's sphere counts inside its hole's sensor and not just
// outside it (along the holes and across them); the charger turned over, or stopped on the tubes'
// mouths 3 mm off the holes, does not count; held in the socket it does not solve, let go there
// it does.
#include <gtest/gtest.h>

#include "tasks/parts/charger_socket.h"
#include "tasks/parts/geometry.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

// The charger placed in the task base's frame at `at`, turned by `turn` in its own frame, without
// stepping the physics.
bool SolvedAt(TaskWorld& world, const sim::Vec3& at, const sim::Quat& turn = sim::Quat::Identity()) {
  Episode& e = world.episode();
  e.PlaceFree("charger", e.ToWorld(at), e.ToWorld(parts::PluggedChargerOrientation() * turn));
  world.sim().Forward();
  ConditionPtr c = world.task().Success(e);
  c->Reset(world.sim());
  return c->Met(world.sim());
}

// How far the prongs' tips are past the holes' mouths (m).
double TipsPastMouths(const Episode& e) {
  const sim::Pose c = e.BodyPose("charger");
  const sim::Vec3 tip = c.position + c.orientation * sim::Vec3(0, parts::kProngY[0], parts::kProngTipZ);
  return (e.base().orientation.conjugate() * (tip - e.base().position)).x() - parts::kHoleMouthX;
}

TEST(PlugChargerInPowerSupplyTest, ProngsDetectedInTheirSensorsAndNotJustOutside) {
  TaskWorld world(MakeTask("plug_charger_in_power_supply"));
  world.Reset(0, EpisodeSeed("plug_charger_in_power_supply", Split::kTest, 2));
  const double eps = 0.0005;
  const sim::Vec3 plugged = parts::kPluggedChargerAt;
  EXPECT_TRUE(SolvedAt(world, plugged));
  // Along the holes: the spheres (13.7 mm back from the tips) reach into the cubes once the tips
  // are 6.7 mm past the mouths (the charger's origin at x 0.0827), and until 26.7 mm (0.1027),
  // beyond the neck's stop.
  EXPECT_FALSE(SolvedAt(world, {0.0827 - eps, plugged.y(), plugged.z()}));
  EXPECT_TRUE(SolvedAt(world, {0.0827 + eps, plugged.y(), plugged.z()}));
  EXPECT_TRUE(SolvedAt(world, {0.1027 - eps, plugged.y(), plugged.z()}));
  EXPECT_FALSE(SolvedAt(world, {0.1027 + eps, plugged.y(), plugged.z()}));
  // Across them, with the spheres' centres in the cubes' depth: a 1 cm sphere and a 1 cm cube
  // overlap while their centres are less than 1 cm apart.
  const double x = 0.09;
  for (const sim::Vec3& across : {sim::Vec3(0, 1, 0), sim::Vec3(0, -1, 0), sim::Vec3(0, 0, 1), sim::Vec3(0, 0, -1)}) {
    EXPECT_TRUE(SolvedAt(world, sim::Vec3(x, plugged.y(), plugged.z()) + (0.01 - eps) * across));
    EXPECT_FALSE(SolvedAt(world, sim::Vec3(x, plugged.y(), plugged.z()) + (0.01 + eps) * across));
  }
  // A charger 3 mm off its holes stops with its tips on the tubes' mouths: not detected.
  const double on_mouths = parts::kHoleMouthX + parts::kProngTipZ;
  EXPECT_FALSE(SolvedAt(world, {on_mouths, plugged.y() + 0.003, plugged.z()}));
  EXPECT_FALSE(SolvedAt(world, {on_mouths, plugged.y(), plugged.z() + 0.003}));
  // Turned over about its prongs, each prong centred in the other hole: not its own sensor.
  const sim::Quat over = parts::AxisAngle(sim::Vec3::UnitZ(), M_PI);
  const double swapped_y = (parts::kHoleY[0] + parts::kHoleY[1]) / 2 + (parts::kProngY[0] + parts::kProngY[1]) / 2;
  EXPECT_FALSE(SolvedAt(world, {plugged.x(), swapped_y, plugged.z()}, over));
}

TEST(PlugChargerInPowerSupplyTest, HeldInTheSocketDoesNotSolveLetGoItDoes) {
  TaskWorld world(MakeTask("plug_charger_in_power_supply"));
  world.Reset(0, EpisodeSeed("plug_charger_in_power_supply", Split::kTest, 4));
  Episode& e = world.episode();
  std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  ASSERT_EQ(keys.size(), 6u);
  keys[5].gripper_open = false;
  EXPECT_FALSE(RunKeys(world, keys));
  // The prongs are in, 2.5 cm past the mouths.
  EXPECT_GT(TipsPastMouths(e), 0.024);
  keys[5].gripper_open = true;
  EXPECT_TRUE(RunKeys(world, {keys[5]}));
}

}  // namespace
}  // namespace mjbench::tasks
