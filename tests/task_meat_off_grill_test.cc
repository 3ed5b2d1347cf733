// meat_off_grill: setting the other meat down beside the grill, or holding the named one there,
// is not a success.
#include <cmath>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

TEST(MeatOffGrillTest, TheOtherMeatDoesNotSolve) {
  TaskWorld world(MakeTask("meat_off_grill"));
  world.Reset(0, EpisodeSeed("meat_off_grill", Split::kTest, 2));  // the chicken is asked for
  Episode& e = world.episode();
  // Move the steak instead, the way the expert would: across its width, to the same place.
  const sim::Pose steak = e.BodyPose("steak");
  const sim::Vec3 y = steak.orientation * sim::Vec3::UnitY();
  const sim::Quat down = TopDownGrasp(std::remainder(std::atan2(y.y(), y.x()) - M_PI / 2, M_PI));
  const sim::Vec3 grasp = steak.position + sim::Vec3(0, 0, 0.022);
  sim::Vec3 place = e.BodyPose("meat_place").position;
  place.z() = sim::TableGeometry::kTopZ + 0.027;
  const sim::Vec3 up(0, 0, 0.1);
  EXPECT_FALSE(RunKeys(world, {Keyframe(grasp + up, down, true), Keyframe(grasp, down, false, true),
                               Keyframe(grasp + up, down, false, true), Keyframe(place + up, down, false),
                               Keyframe(place, down, true, true)}));
  // The steak is on the table beside the grill; the chicken is still on the grill.
  EXPECT_LT(Horizontal(e.BodyPose("steak").position, place), 0.03);
  EXPECT_LT(e.BodyPose("steak").position.z(), sim::TableGeometry::kTopZ + 0.01);
  EXPECT_GT(e.BodyPose("chicken").position.z(), sim::TableGeometry::kTopZ + 0.1);
}

TEST(MeatOffGrillTest, MeatStillHeldDoesNotSolve) {
  TaskWorld world(MakeTask("meat_off_grill"));
  world.Reset(1, EpisodeSeed("meat_off_grill", Split::kTest, 1));
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 5u);
  keys.back().gripper_open = false;  // down beside the grill, but not let go
  EXPECT_FALSE(RunKeys(world, keys));
  planner::KeyframeAction release = keys.back();
  release.gripper_open = true;
  EXPECT_TRUE(RunKeys(world, {release}));
}

}  // namespace
}  // namespace mjbench::tasks
