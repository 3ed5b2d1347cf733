// close_box: a lid carried over but still held on the fingers does not count, nor one left a
// degree and a half short of shut; let go, the expert's lid falls shut and does.
#include <cmath>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr double kOpen = 2.364921, kShut = -0.253073;  // the file's joint limits

TEST(CloseBoxTest, HeldOverTheBoxIsNoSuccessLetGoItFallsShut) {
  TaskWorld world(MakeTask("close_box"));
  for (int k = 0; k < 2; ++k) {
    SCOPED_TRACE("episode " + std::to_string(k));
    world.Reset(0, EpisodeSeed("close_box", Split::kTest, static_cast<uint64_t>(k)));
    EXPECT_NEAR(world.episode().Joint("box_joint"), kOpen, 0.01);  // open, on its upper stop
    std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
    const planner::KeyframeAction back_out = keys.back();
    keys.pop_back();
    // Over the top and down to the path's end: the lid rests on a finger, past upright.
    EXPECT_FALSE(RunKeys(world, keys));
    const double held = world.episode().Joint("box_joint");
    EXPECT_GT(held, 0.4);
    EXPECT_LT(held, 1.3);
    // The hand backs out, the lid falls onto its stop and stays there.
    EXPECT_TRUE(RunKeys(world, {back_out}));
    for (int tick = 0; tick < 20; ++tick) world.sim().Step(world.options().action.tracking.control_interval_steps);
    EXPECT_TRUE(world.Success());
    EXPECT_LT(world.episode().Joint("box_joint"), kShut + 0.018);
    EXPECT_GT(world.episode().Joint("box_joint"), kShut - 0.03);
  }
}

// COLOSSEUM's 2.6 rad of the 2.618 between the stops, counted from where the episode left the
// lid: 1.5 degrees short of shut (the lid's front edge 7 mm up) is not closed, 0.5 degrees is.
TEST(CloseBoxTest, ALidADegreeAndAHalfShortOfShutIsNotClosed) {
  TaskWorld world(MakeTask("close_box"));
  world.Reset(0, EpisodeSeed("close_box", Split::kTest, 3));
  EXPECT_FALSE(world.Success());
  world.episode().SetJoint("box_joint", kShut + 0.026);
  EXPECT_FALSE(world.Success());
  world.episode().SetJoint("box_joint", kShut + 0.009);
  EXPECT_TRUE(world.Success());
}

TEST(CloseBoxTest, InstructionsAreRLBenchs) {
  const auto task = MakeTask("close_box");
  ASSERT_EQ(task->variation_count(), 1);
  EXPECT_EQ(task->Instructions(0),
            (std::vector<std::string>{"close box", "close the lid on the box", "shut the box", "shut the box lid"}));
  EXPECT_NEAR(task->base_rotation_bounds().first, -M_PI / 8, 1e-12);
  EXPECT_NEAR(task->base_rotation_bounds().second, M_PI / 8, 1e-12);
}

}  // namespace
}  // namespace mjbench::tasks
