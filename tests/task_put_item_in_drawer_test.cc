// put_item_in_drawer: the block in another drawer, or on the table, does not count; the success
// volume moves with its drawer.
#include <gtest/gtest.h>

#include "tasks/parts/drawer_unit.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

TEST(PutItemInDrawerTest, TheBlockInAnotherDrawerIsNoSuccess) {
  TaskWorld world(MakeTask("put_item_in_drawer"));
  const uint64_t seed = EpisodeSeed("put_item_in_drawer", Split::kTest, 0);
  // The expert of the top drawer, with the middle drawer asked for.
  world.Reset(2, seed);
  Episode middle(world.task(), world.sim(), 1, seed);
  middle.set_base(world.episode().base());
  const ConditionPtr asked = world.task().Success(middle);
  asked->Reset(world.sim());
  EXPECT_FALSE(asked->Met(world.sim()));
  const TaskWorld::ExpertRun run = world.RunExpert();
  ASSERT_TRUE(run.success) << run.failure;  // the block is in the top drawer
  EXPECT_FALSE(asked->Met(world.sim()));
}

TEST(PutItemInDrawerTest, TheBlockOnTheTableIsNoSuccessAndTheVolumeFollowsTheDrawer) {
  TaskWorld world(MakeTask("put_item_in_drawer"));
  const uint64_t seed = EpisodeSeed("put_item_in_drawer", Split::kTest, 1);
  Episode& e = world.Reset(0, seed);
  EXPECT_FALSE(world.Success());
  // Put the block where the closed bottom drawer's tray is: inside the volume.
  const sim::Pose tray = e.BodyPose(drawer::DrawerBody(0));
  const sim::Vec3 inside = tray.position + tray.orientation * (drawer::TrayPoint(0, 0.15) + sim::Vec3(0, 0, 0.021));
  e.PlaceFree("item", inside, tray.orientation);
  world.sim().Forward();
  EXPECT_TRUE(world.Success());
  // Open the drawer by 0.2 m without the block: the volume moves away from it.
  e.SetJoint(drawer::DrawerJoint(0), 0.2);
  world.sim().Forward();
  EXPECT_FALSE(world.Success());
}

}  // namespace
}  // namespace mjbench::tasks
