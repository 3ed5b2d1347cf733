// basketball_in_hoop: the ball stays in its cradle until grasped; dropped 0.3 m onto the table it
// sinks in under 5 mm for an instant, rests on it and bounces under 2 cm; let go beside the hoop it does not solve,
// over the hoop it falls through the funnel onto the table under it and does.
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr double kBallRadius = 0.03;

TEST(BasketballInHoopTest, TheBallStaysInItsCradle) {
  TaskWorld world(MakeTask("basketball_in_hoop"));
  Episode& e = world.Reset(0, EpisodeSeed("basketball_in_hoop", Split::kTest, 0));
  EXPECT_FALSE(world.Success());
  // The file's place: on the table inside the cradle's four bars, which stop it rolling (they
  // stand 1 cm tall, their inner edges 2.2-2.3 cm from its centre).
  const sim::Vec3 place = e.ToWorld(sim::Vec3(-0.15, 0.035, 0));
  const int tick = world.options().action.tracking.control_interval_steps;
  double farthest = 0, highest = 0, lowest = 1;
  for (int k = 0; k < 40; ++k) {  // 20 s
    world.sim().Step(10 * tick);
    const sim::Vec3 ball = e.BodyPose("ball").position;
    farthest = std::max(farthest, Horizontal(ball, place));
    highest = std::max(highest, ball.z() - sim::TableGeometry::kTopZ);
    lowest = std::min(lowest, ball.z() - sim::TableGeometry::kTopZ);
  }
  std::printf("ball in its cradle over 20 s: at most %.2f mm from its place, centre %.2f-%.2f mm up\n", 1e3 * farthest,
              1e3 * lowest, 1e3 * highest);
  EXPECT_LT(farthest, 0.0015);
  EXPECT_NEAR(lowest, kBallRadius, 0.0005);
  EXPECT_NEAR(highest, kBallRadius, 0.001);
}

TEST(BasketballInHoopTest, DroppedOnTheTableItNeitherSinksInNorBounces) {
  TaskWorld world(MakeTask("basketball_in_hoop"));
  world.Reset(0, EpisodeSeed("basketball_in_hoop", Split::kTest, 0));
  Episode& e = world.episode();
  // 0.3 m above the table, clear of the hoop and the cradle (2.4 m/s on landing).
  const double top = sim::TableGeometry::kTopZ;
  e.PlaceFree("ball", e.ToWorld(sim::Vec3(-0.15, -0.2, kBallRadius + 0.3)), e.base().orientation);
  double lowest = 1e9, rebound = 0;
  bool landed = false;
  for (int step = 0; step < 1000; ++step) {  // 2 s
    world.sim().Step(1);
    const double z = e.BodyPose("ball").position.z() - top;
    lowest = std::min(lowest, z);
    if (z < kBallRadius + 0.002) landed = true;
    if (landed) rebound = std::max(rebound, z - kBallRadius);
  }
  const double sink = kBallRadius - lowest;
  const double rest = kBallRadius - (e.BodyPose("ball").position.z() - top);
  std::printf("ball dropped 0.3 m: sank %.2f mm on landing, %.2f mm at rest, rebound %.2f mm\n", 1e3 * sink, 1e3 * rest,
              1e3 * rebound);
  EXPECT_TRUE(landed);
  EXPECT_LT(sink, 0.005);  // for an instant, at 2.4 m/s
  EXPECT_LT(rest, 0.0005);
  EXPECT_LT(rebound, 0.02);
}

TEST(BasketballInHoopTest, LetGoBesideTheHoopNoSuccessOverItThroughAndSolved) {
  TaskWorld world(MakeTask("basketball_in_hoop"));
  const uint64_t seed = EpisodeSeed("basketball_in_hoop", Split::kTest, 1);
  Episode& e = world.Reset(0, seed);
  std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  ASSERT_EQ(keys.size(), 5u);
  // Let go 15 cm to the hoop's side (base -y): the ball lands on the table beside it.
  std::vector<planner::KeyframeAction> beside = keys;
  const sim::Vec3 aside = e.base().orientation * sim::Vec3(0, -0.15, 0);
  beside[3].position += aside;
  beside[4].position += aside;
  EXPECT_FALSE(RunKeys(world, beside));
  world.sim().Step(20 * world.options().action.tracking.control_interval_steps);
  EXPECT_FALSE(world.Success());
  const sim::Vec3 hoop = e.BodyPose("basket_ball_hoop").position;
  EXPECT_GT(Horizontal(e.BodyPose("ball").position, hoop), 0.1);
  EXPECT_LT(e.BodyPose("ball").position.z() - sim::TableGeometry::kTopZ, kBallRadius + 0.002);

  // The expert's: through the funnel onto the table under it, where it stays.
  Episode& again = world.Reset(0, seed);
  EXPECT_TRUE(RunKeys(world, world.task().Expert(again)));
  world.sim().Step(40 * world.options().action.tracking.control_interval_steps);
  EXPECT_TRUE(world.Success());
  const sim::Vec3 ball = again.BodyPose("ball").position;
  EXPECT_LT(Horizontal(ball, again.BodyPose("basket_ball_hoop").position), 0.012);
  EXPECT_LT(ball.z() - sim::TableGeometry::kTopZ, kBallRadius + 0.002);
}

TEST(BasketballInHoopTest, InstructionsAreCOLOSSEUMs) {
  const auto task = MakeTask("basketball_in_hoop");
  ASSERT_EQ(task->variation_count(), 1);
  const std::vector<std::string> i = task->Instructions(0);
  ASSERT_EQ(i.size(), 6u);
  EXPECT_EQ(i[0], "put the ball in the hoop");
  EXPECT_EQ(i[2], "shoot the ball through the net");
  EXPECT_EQ(i[5], "place the basket ball through the hoop");
}

}  // namespace
}  // namespace mjbench::tasks
