// screw_nail: the joint condition counts a turn past 1.4 rad and not less, only with the
// screwdriver grasped; the nail stays put until turned; the screwdriver turned the wrong way, or
// turned with its tip above the nail rather than in its groove, does not screw it in; the expert's
// turn in the groove does.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

// The task's condition, fresh from the episode's start, after the nail was set to `turned` and
// the screwdriver grasped or not (without stepping the physics).
bool SolvedAt(TaskWorld& world, double turned, bool grasped) {
  Episode& e = world.episode();
  ConditionPtr c = world.task().Success(e);
  c->Reset(world.sim());
  world.gripper().ReleaseAll();
  if (grasped) world.gripper().Attach(world.scene().BodyId("screw_driver"));
  e.SetJoint("screw_joint", turned);
  world.sim().Forward();
  const bool met = c->Met(world.sim());
  world.gripper().ReleaseAll();
  e.SetJoint("screw_joint", 0.0);
  world.sim().Forward();
  return met;
}

TEST(ScrewNailTest, TurnedPastTheThresholdWithTheScrewdriverGraspedAndNotLess) {
  TaskWorld world(MakeTask("screw_nail"));
  world.Reset(0, EpisodeSeed("screw_nail", Split::kTest, 3));
  EXPECT_FALSE(SolvedAt(world, 0.0, true));
  EXPECT_FALSE(SolvedAt(world, 1.4 - 0.005, true));
  EXPECT_TRUE(SolvedAt(world, 1.4 + 0.005, true));
  EXPECT_TRUE(SolvedAt(world, 1.745, true));
  // Turned all the way without the screwdriver in the hand is not solved.
  EXPECT_FALSE(SolvedAt(world, 1.6, false));
}

TEST(ScrewNailTest, TheNailAndTheScrewdriverStayPutUntilMoved) {
  TaskWorld world(MakeTask("screw_nail"));
  world.Reset(0, EpisodeSeed("screw_nail", Split::kTest, 6));
  Episode& e = world.episode();
  const sim::Pose lying = e.BodyPose("screw_driver");
  world.sim().Step(60 * world.options().action.tracking.control_interval_steps);  // 3 s
  EXPECT_LT((e.BodyPose("screw_driver").position - lying.position).norm(), 1e-4);
  EXPECT_LT(e.BodyPose("screw_driver").orientation.angularDistance(lying.orientation), 1e-3);
  EXPECT_LT(std::abs(e.Joint("screw_joint")), 1e-6);
  EXPECT_FALSE(world.Success());
}

// The expert's keyframes: 0 before the grasp, 1 grasp, 2 lift, 3 over the nail, 4 the tip in the
// groove, 5 the turn.
TEST(ScrewNailTest, TurnedTheWrongWayOrAboveTheNailItStaysOut) {
  TaskWorld world(MakeTask("screw_nail"));
  world.Reset(0, EpisodeSeed("screw_nail", Split::kTest, 1));
  Episode& e = world.episode();
  const std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  ASSERT_EQ(keys.size(), 6u);
  // The tip 5 mm above the ridges' tops, out of the groove, turned as the expert turns it, and back.
  planner::KeyframeAction above = keys[4], turn_above = keys[5];
  above.position.z() += 0.007;
  turn_above.position.z() += 0.007;
  EXPECT_FALSE(RunKeys(world, {keys[0], keys[1], keys[2], keys[3], above, turn_above, above}));
  EXPECT_LT(std::abs(e.Joint("screw_joint")), 0.01);
  // Down into the groove and turned clockwise: the nail is at the end of its travel that way.
  planner::KeyframeAction clockwise = keys[4];
  clockwise.orientation = sim::Quat(Eigen::AngleAxisd(-0.6, sim::Vec3::UnitZ())) * keys[4].orientation;
  EXPECT_FALSE(RunKeys(world, {keys[4], clockwise}));
  EXPECT_LT(std::abs(e.Joint("screw_joint")), 0.05);  // pressed 1-2 degrees into its stop
  // Back, and turned the expert's way: screwed in.
  EXPECT_TRUE(RunKeys(world, {keys[4], keys[5]}));
  EXPECT_GT(e.Joint("screw_joint"), 1.4);
}

}  // namespace
}  // namespace mjbench::tasks
