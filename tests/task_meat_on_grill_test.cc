// meat_on_grill: the other meat on the grill, or the named one held over it, is not a success.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr double kOnGrillAbove = 0.12;  // a meat's origin above the table top: on the grate (0.136 m)

double Height(Episode& e, const std::string& body) { return e.BodyPose(body).position.z() - sim::TableGeometry::kTopZ; }

TEST(MeatOnGrillTest, TheOtherMeatDoesNotSolve) {
  TaskWorld world(MakeTask("meat_on_grill"));
  const uint64_t seed = EpisodeSeed("meat_on_grill", Split::kTest, 2);
  world.Reset(0, seed);  // the chicken is asked for
  // The steak's expert, in this very scene, puts the steak on the grill.
  Episode steak(world.task(), world.sim(), 1, seed);
  steak.set_base(world.episode().base());
  EXPECT_FALSE(RunKeys(world, world.task().Expert(steak)));
  EXPECT_GT(Height(world.episode(), "steak"), kOnGrillAbove);
  EXPECT_LT(Height(world.episode(), "chicken"), 0.01);  // still on the table
}

TEST(MeatOnGrillTest, MeatStillHeldDoesNotSolve) {
  TaskWorld world(MakeTask("meat_on_grill"));
  world.Reset(1, EpisodeSeed("meat_on_grill", Split::kTest, 1));
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 5u);
  keys.back().gripper_open = false;  // down on the grill, but not let go
  EXPECT_FALSE(RunKeys(world, keys));
  EXPECT_GT(Height(world.episode(), "steak"), kOnGrillAbove);
  planner::KeyframeAction release = keys.back();
  release.gripper_open = true;
  EXPECT_TRUE(RunKeys(world, {release}));
}

}  // namespace
}  // namespace mjbench::tasks
