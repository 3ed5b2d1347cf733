// scoop_with_spatula: the spatula rests flat with its bevelled edge under the table's top; grasped
// and lifted without the stroke it leaves the cube on the table; the expert's stroke carries the
// cube up the edge onto the blade and lifts it into the sensor, clear of the table; a blade
// grippier than the table pushes the cube along instead; the cube in the sensor without the spatula
// in the hand does not count.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr char kTask[] = "scoop_with_spatula";

sim::Vec3 InBase(const Episode& e, const sim::Vec3& p) {
  return e.base().orientation.conjugate() * (p - e.base().position);
}

// The cube's bottom above the table (m).
double CubeLift(TaskWorld& world) {
  const Episode& e = world.episode();
  return InBase(e, e.BodyPose("cube").position).z() - 0.01;
}

bool CubeTouchesTable(TaskWorld& world) {
  const mjModel* m = world.scene().model();
  const mjData* d = world.sim().data();
  const int cube = world.scene().GeomId("cube_geom"), table = world.scene().GeomId("table_top");
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    if ((c.geom1 == cube && c.geom2 == table) || (c.geom1 == table && c.geom2 == cube)) return true;
  }
  (void)m;
  return false;
}

TEST(ScoopWithSpatulaTest, TheSpatulaRestsFlatWithItsEdgeUnderTheTablesTop) {
  TaskWorld world(MakeTask(kTask));
  world.Reset(0, EpisodeSeed(kTask, Split::kTest, 0));
  const Episode& e = world.episode();
  const sim::Quat q = e.base().orientation.conjugate() * e.BodyPose("spatula").orientation;
  // Level (the edge does not touch the table, whose top it reaches under) and on the table.
  EXPECT_LT(std::abs((q * sim::Vec3::UnitY()).z()), 0.002);
  EXPECT_LT(std::abs(InBase(e, e.BodyPose("spatula").position).z()), 0.0005);
  // The cube on the table where the file has it, sunk into it far less than the edge reaches under.
  const sim::Vec3 cube = InBase(e, e.BodyPose("cube").position);
  EXPECT_NEAR(cube.x(), 0.125, 1e-3);
  EXPECT_NEAR(cube.y(), -0.075, 1e-3);
  EXPECT_GT(cube.z(), 0.0095);
  EXPECT_TRUE(CubeTouchesTable(world));
}

TEST(ScoopWithSpatulaTest, LiftedWithoutTheStrokeTheCubeStaysTheExpertScoopsIt) {
  TaskWorld world(MakeTask(kTask));
  const uint64_t seed = EpisodeSeed(kTask, Split::kTest, 1);
  world.Reset(0, seed);
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 4u);
  // Grasped and lifted where it lies: the blade comes up behind the cube.
  std::vector<planner::KeyframeAction> no_stroke = {keys[0], keys[1], keys[3]};
  no_stroke.back().position = keys[1].position + (keys[3].position - keys[2].position);
  EXPECT_FALSE(RunKeys(world, no_stroke));
  EXPECT_LT(CubeLift(world), 0.002);
  // The expert: the cube rides up the edge onto the blade and is lifted into the sensor, clear of
  // the table, with the spatula in the hand.
  world.Reset(0, seed);
  EXPECT_TRUE(RunKeys(world, world.task().Expert(world.episode())));
  EXPECT_GT(CubeLift(world), 0.1);
  EXPECT_FALSE(CubeTouchesTable(world));
  EXPECT_TRUE(world.Success());
}

TEST(ScoopWithSpatulaTest, ABladeGrippierThanTheTablePushesTheCubeAlong) {
  TaskWorld world(MakeTask(kTask));
  world.Reset(0, EpisodeSeed(kTask, Split::kTest, 2));
  sim::Scene& scene = world.scene();
  for (const char* g : {"spatula_blade", "spatula_edge"}) scene.SetGeomFriction(scene.GeomId(g), {2.0, 0.005, 0.0001});
  const std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  const sim::Vec3 before = InBase(world.episode(), world.episode().BodyPose("cube").position);
  EXPECT_FALSE(RunKeys(world, keys));
  // Pushed ahead of the edge along the table rather than carried up.
  const sim::Vec3 after = InBase(world.episode(), world.episode().BodyPose("cube").position);
  EXPECT_LT(after.y(), before.y() - 0.02);
  EXPECT_LT(CubeLift(world), 0.002);
  EXPECT_TRUE(CubeTouchesTable(world));
}

TEST(ScoopWithSpatulaTest, TheCubeInTheSensorCountsOnlyWithTheSpatulaInTheHand) {
  TaskWorld world(MakeTask(kTask));
  world.Reset(0, EpisodeSeed(kTask, Split::kTest, 3));
  Episode& e = world.episode();
  // In the sensor's box (12.3-17.3 cm above the table), but the spatula still on the table.
  e.PlaceFree("cube", e.ToWorld(sim::Vec3(0.125, -0.1, 0.148)), e.base().orientation);
  world.sim().Forward();
  EXPECT_FALSE(world.Success());
  // Just under the box: not detected.
  e.PlaceFree("cube", e.ToWorld(sim::Vec3(0.125, -0.1, 0.112)), e.base().orientation);
  world.sim().Forward();
  EXPECT_FALSE(world.Success());
}

TEST(ScoopWithSpatulaTest, InstructionsAreColosseums) {
  const auto task = MakeTask(kTask);
  ASSERT_EQ(task->variation_count(), 1);
  const std::vector<std::string> i = task->Instructions(0);
  ASSERT_EQ(i.size(), 6u);
  EXPECT_EQ(i[0], "scoop up the cube and lift it with the spatula");
  EXPECT_EQ(i[3], "use the spatula to scoop the block and lift it");
  EXPECT_EQ(i[5], "pick up the block using the spatula");
}

}  // namespace
}  // namespace mjbench::tasks
