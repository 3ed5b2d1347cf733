// push_buttons: the buttons must be pushed in the named order; a distractor does not count.
#include <algorithm>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

// The expert presses button k with keyframes 3k .. 3k + 2 (hover, press, back up).
void PressButton(TaskWorld& world, const std::vector<planner::KeyframeAction>& keys, int k, bool* solved) {
  for (int i = 3 * k; i < 3 * k + 3; ++i) {
    const StepOutcome s = world.Step(keys[i]);
    ASSERT_TRUE(s.action.ok()) << s.action.message;
    *solved = *solved || s.success;
  }
}

TEST(PushButtonsTest, WrongOrderDoesNotSolve) {
  TaskWorld world(MakeTask("push_buttons"));
  const uint64_t seed = EpisodeSeed("push_buttons", Split::kTest, 3);
  world.Reset(1, seed);  // variation 1: push the first two buttons, in order
  const auto keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 6u);
  bool solved = false;
  PressButton(world, keys, 1, &solved);
  PressButton(world, keys, 0, &solved);
  EXPECT_GT(world.steps_taken(), 0);
  EXPECT_FALSE(solved);
  EXPECT_FALSE(world.Success());
  // Both buttons did move: the order is what failed.
  world.Reset(1, seed);
  EXPECT_FALSE(world.Success());
  solved = false;
  PressButton(world, keys, 0, &solved);
  EXPECT_FALSE(solved);
  PressButton(world, keys, 1, &solved);
  EXPECT_TRUE(solved);
}

TEST(PushButtonsTest, DistractorButtonDoesNotSolve) {
  TaskWorld world(MakeTask("push_buttons"));
  int checked = 0;
  for (uint64_t episode = 4; episode < 12 && checked < 2; ++episode) {
    world.Reset(0, EpisodeSeed("push_buttons", Split::kTest, episode));  // variation 0: the first button only
    const std::vector<planner::KeyframeAction> one = world.task().Expert(world.episode());
    ASSERT_EQ(one.size(), 3u);
    // The expert's press moved onto the third button, which is not asked for.
    const double before = world.episode().Joint("button2_joint");
    std::vector<planner::KeyframeAction> press_third;
    const sim::Vec3 shift =
        world.episode().BodyPose("button2_plate").position - world.episode().BodyPose("button0_plate").position;
    for (planner::KeyframeAction k : one) {
      k.position += shift;
      press_third.push_back(k);
    }
    bool solved = false, ran = true;
    double lowest = before;
    for (const auto& k : press_third) {
      const StepOutcome s = world.Step(k);
      ran &= s.action.ran();
      if (!ran) break;  // a distractor is not checked for reach at reset: it may be out of reach
      solved = solved || s.success;
      lowest = std::min(lowest, world.episode().Joint("button2_joint"));
    }
    if (!ran) continue;
    ++checked;
    EXPECT_FALSE(solved);
    EXPECT_FALSE(world.Success());
    EXPECT_LT(lowest, before - 0.001);  // the distractor was pressed
  }
  EXPECT_EQ(checked, 2);
}

// The plate's colour as the renderer sees it (the model's geom rgba, which the scene's edits write).
sim::Rgba PlateColor(TaskWorld& world, int k) {
  const mjModel* m = world.scene().model();
  const int g = mj_name2id(m, mjOBJ_GEOM, ("button" + std::to_string(k) + "_top").c_str());
  return {m->geom_rgba[4 * g], m->geom_rgba[4 * g + 1], m->geom_rgba[4 * g + 2], m->geom_rgba[4 * g + 3]};
}

TEST(PushButtonsTest, APushedPlateStaysRedAsInRLBench) {
  // RLBench's step() never lights a plate (see push_buttons.cc): its demos show red plates only.
  const sim::Rgba red = {1, 0, 0, 1};
  TaskWorld world(MakeTask("push_buttons"));
  world.Reset(2, EpisodeSeed("push_buttons", Split::kTest, 5));  // variation 2: all three, in order
  const auto keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 9u);
  double lowest = 0.0;
  world.set_tick_observer(
      [&](const sim::Simulation&) { lowest = std::min(lowest, world.episode().Joint("button1_joint")); });
  bool solved = false;
  PressButton(world, keys, 1, &solved);
  EXPECT_LT(lowest, -0.001);  // pushed past RLBench's threshold
  for (int k = 0; k < 3; ++k) EXPECT_EQ(PlateColor(world, k), red) << k;
}

TEST(PushButtonsTest, ButtonsNotAskedForTakeOtherColoursThanTheAskedOnes) {
  TaskWorld world(MakeTask("push_buttons"));
  const mjModel* m = world.scene().model();
  auto base_color = [&](int k) {
    const int g = mj_name2id(m, mjOBJ_GEOM, ("button" + std::to_string(k) + "_base").c_str());
    return sim::Rgba{m->geom_rgba[4 * g], m->geom_rgba[4 * g + 1], m->geom_rgba[4 * g + 2], 1.0};
  };
  std::set<std::vector<double>> second_colours;
  for (uint64_t i = 0; i < 6; ++i) {
    world.Reset(0, EpisodeSeed("push_buttons", Split::kTest, i));  // variation 0: one button asked for
    const sim::Rgba asked = base_color(0);
    EXPECT_NE(base_color(1), asked);
    EXPECT_NE(base_color(2), asked);
    EXPECT_NE(base_color(1), base_color(2));
    second_colours.insert({base_color(1)[0], base_color(1)[1], base_color(1)[2]});
  }
  EXPECT_GT(second_colours.size(), 1u);  // drawn per episode, not fixed by the variation
}

}  // namespace
}  // namespace mjbench::tasks
