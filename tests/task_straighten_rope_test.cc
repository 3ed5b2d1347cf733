// straighten_rope: the head pulled onto its area alone does not count, both ends do (the expert);
// the rope is the same bit for bit for the same seed, lies as the scene file's curve at rest, and
// holds together and comes to rest after the expert's strokes.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr int kSegments = 18;

std::string SegmentName(int i) {  // from the tail (0) to the head (17), as the task names them
  if (i == 0) return "rope_tail";
  if (i == kSegments - 1) return "rope_head";
  return "rope_segment" + std::to_string(kSegments - 1 - i);
}

// A segment's capsule centre in the task base's frame.
sim::Vec3 InBase(TaskWorld& world, int i) {
  const sim::Simulation& sim = world.sim();
  const int g = world.scene().GeomId(SegmentName(i) + "_geom");
  const sim::Vec3 p(sim.data()->geom_xpos[3 * g], sim.data()->geom_xpos[3 * g + 1], sim.data()->geom_xpos[3 * g + 2]);
  const sim::Pose& base = world.episode().base();
  return base.orientation.inverse() * (p - base.position);
}

// Whether an end's centre lies over its area's sensor (0.1 x 0.06 m, the file's), in base x, y.
bool OverArea(const sim::Vec3& p, double area_x, double area_y) {
  return std::abs(p.x() - area_x) < 0.05 && std::abs(p.y() - area_y) < 0.03;
}
constexpr double kHeadAreaX = -0.127, kHeadAreaY = -0.293, kTailAreaX = -0.127, kTailAreaY = 0.095;

// The largest speed of any of the rope's degrees of freedom.
double RopeSpeed(TaskWorld& world) {
  const mjModel* m = world.sim().model();
  const int root = m->body_jntadr[world.scene().BodyId("rope_tail")];
  const int first = m->jnt_dofadr[root];
  double top = 0.0;
  for (int k = first; k < first + 6 + 3 * (kSegments - 1); ++k)
    top = std::max(top, std::abs(world.sim().data()->qvel[k]));
  return top;
}

TEST(StraightenRopeTest, TheHeadAloneInPlaceIsNoSuccessBothEndsAre) {
  TaskWorld world(MakeTask("straighten_rope"));
  const uint64_t seed = EpisodeSeed("straighten_rope", Split::kTest, 0);
  world.Reset(0, seed);
  const std::vector<planner::KeyframeAction> expert = world.task().Expert(world.episode());
  ASSERT_EQ(expert.size(), 8u);
  // Only the head's part (over it, grip, drag it onto its area): the tail stays off its area.
  const std::vector<planner::KeyframeAction> head_only(expert.begin() + 5, expert.end());
  EXPECT_FALSE(RunKeys(world, head_only));
  EXPECT_TRUE(OverArea(InBase(world, kSegments - 1), kHeadAreaX, kHeadAreaY));
  EXPECT_FALSE(OverArea(InBase(world, 0), kTailAreaX, kTailAreaY));
  // The expert: solved during the head's stroke, as soon as both ends reach into their sensors (the
  // stroke stops there); the tail, dragged back from beyond its area, is then over it.
  world.Reset(0, seed);
  EXPECT_TRUE(RunKeys(world, expert));
  EXPECT_TRUE(OverArea(InBase(world, 0), kTailAreaX, kTailAreaY));
}

TEST(StraightenRopeTest, TheRopeIsTheSameForTheSameSeedAndLiesAsTheFilesCurve) {
  TaskWorld world(MakeTask("straighten_rope"));
  const uint64_t seed = EpisodeSeed("straighten_rope", Split::kTrain, 3);
  auto rope_state = [&world] {
    std::vector<double> s;
    for (int i = 0; i < kSegments; ++i) {
      const int b = world.scene().BodyId(SegmentName(i));
      for (int k = 0; k < 3; ++k) s.push_back(world.sim().data()->xpos[3 * b + k]);
      for (int k = 0; k < 4; ++k) s.push_back(world.sim().data()->xquat[4 * b + k]);
    }
    return s;
  };
  world.Reset(0, seed);
  const std::vector<double> first = rope_state();
  world.Reset(0, EpisodeSeed("straighten_rope", Split::kTrain, 4));
  EXPECT_NE(rope_state(), first);  // another base pose
  world.Reset(0, seed);
  EXPECT_EQ(rope_state(), first);  // bit for bit

  // At rest on the table in the file's curve (after the set-up's 10 ticks): the head, the tail and
  // Cylinder11, the S's bend, where the file has them; every segment on the table.
  EXPECT_LT(RopeSpeed(world), 0.01);
  EXPECT_LT((InBase(world, kSegments - 1) - sim::Vec3(-0.1467, -0.1661, 0.005)).norm(), 0.002);
  EXPECT_LT((InBase(world, 0) - sim::Vec3(-0.0474, 0.0826, 0.005)).norm(), 0.002);
  EXPECT_LT((InBase(world, 6) - sim::Vec3(-0.1303, -0.0029, 0.005)).norm(), 0.002);
  for (int i = 0; i < kSegments; ++i) EXPECT_NEAR(InBase(world, i).z(), 0.005, 0.001) << SegmentName(i);
}

TEST(StraightenRopeTest, TheRopeHoldsTogetherAndComesToRestAfterTheExpert) {
  TaskWorld world(MakeTask("straighten_rope"));
  world.Reset(0, EpisodeSeed("straighten_rope", Split::kTest, 1));
  ASSERT_TRUE(RunKeys(world, world.task().Expert(world.episode())));
  // Let go and wait a second: the rope rests, straight (its ends' centres 0.36-0.39 m apart; 0.388
  // m along the chain), every segment lying on the table (none thrown up or pushed into it).
  world.Step(Keyframe(world.sim().ToolPose().position, world.sim().ToolPose().orientation, true, true));
  world.sim().Step(20 * world.options().action.tracking.control_interval_steps);
  EXPECT_LT(RopeSpeed(world), 0.01);
  const double ends = (InBase(world, kSegments - 1) - InBase(world, 0)).norm();
  EXPECT_GT(ends, 0.36);
  EXPECT_LT(ends, 0.39);
  for (int i = 0; i < kSegments; ++i) EXPECT_NEAR(InBase(world, i).z(), 0.005, 0.002) << SegmentName(i);
}

TEST(StraightenRopeTest, InstructionsAreRLBenchs) {
  const auto task = MakeTask("straighten_rope");
  ASSERT_EQ(task->variation_count(), 1);
  const std::vector<std::string> i = task->Instructions(0);
  ASSERT_EQ(i.size(), 6u);
  EXPECT_EQ(i[0], "straighten rope");
  EXPECT_EQ(i[2], "grasping each end of the rope in turn, leave the rope straight on the table");
  EXPECT_EQ(i[3], "pull each end of the rope until is is straight");
  EXPECT_EQ(i[5], "pull the rope tight");
}

}  // namespace
}  // namespace mjbench::tasks
