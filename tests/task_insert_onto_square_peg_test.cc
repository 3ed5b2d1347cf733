// insert_onto_square_peg: the success condition holds with the ring around the chosen pillar's foot
// inside the four detectors and not just outside them; the ring put onto another pillar does not
// solve.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

std::string Pillar(const TaskWorld& world, int k) {
  (void)world;
  return "pillar" + std::to_string(k);
}

// The ring placed square to the chosen pillar, its centre `offset` from the pillar's foot (in the
// pillar's frame; z from the plate's top to the ring's centre), without stepping the physics.
bool SolvedAt(TaskWorld& world, const sim::Vec3& offset) {
  Episode& e = world.episode();
  const sim::Pose p = e.BodyPose(Pillar(world, e.choice.at("pillar")));
  e.PlaceFree("square_ring", p.position + p.orientation * offset, p.orientation);
  world.sim().Forward();
  ConditionPtr c = world.task().Success(e);
  c->Reset(world.sim());
  return c->Met(world.sim());
}

TEST(InsertOntoSquarePegTest, DetectedInsideTheFourSensorsAndNotJustOutside) {
  TaskWorld world(MakeTask("insert_onto_square_peg"));
  world.Reset(4, EpisodeSeed("insert_onto_square_peg", Split::kTest, 2));
  const double plate = -0.02;  // the detectors start at the table, 2 cm under the plate's top
  const double eps = 0.0005;
  EXPECT_TRUE(SolvedAt(world, {0, 0, 0.0055}));
  // Anywhere the 2.5 mm clearance lets the ring sit.
  for (double dx : {-0.0025, 0.0025})
    for (double dy : {-0.0025, 0.0025}) EXPECT_TRUE(SolvedAt(world, {dx, dy, 0.0055}));
  // Along x the side detectors cover the walls for offsets within +-1 cm.
  EXPECT_TRUE(SolvedAt(world, {0.01 - eps, 0, 0.0055}));
  EXPECT_FALSE(SolvedAt(world, {0.01 + eps, 0, 0.0055}));
  EXPECT_TRUE(SolvedAt(world, {-0.01 + eps, 0, 0.0055}));
  EXPECT_FALSE(SolvedAt(world, {-0.01 - eps, 0, 0.0055}));
  // Along y, -1 cm and +0.7 cm (success_detector1 sits 2.3 cm out on -y).
  EXPECT_TRUE(SolvedAt(world, {0, -0.01 + eps, 0.0055}));
  EXPECT_FALSE(SolvedAt(world, {0, -0.01 - eps, 0.0055}));
  EXPECT_TRUE(SolvedAt(world, {0, 0.007 - eps, 0.0055}));
  EXPECT_FALSE(SolvedAt(world, {0, 0.007 + eps, 0.0055}));
  // Up the pillar: detected while the ring's bottom is below the detectors' top, 5 cm above the table.
  EXPECT_TRUE(SolvedAt(world, {0, 0, plate + 0.055 - eps}));
  EXPECT_FALSE(SolvedAt(world, {0, 0, plate + 0.055 + eps}));
}

TEST(InsertOntoSquarePegTest, RingOnAnotherPillarDoesNotSolve) {
  TaskWorld world(MakeTask("insert_onto_square_peg"));
  world.Reset(7, EpisodeSeed("insert_onto_square_peg", Split::kTest, 3));
  Episode& e = world.episode();
  const int chosen = e.choice.at("pillar");
  const int other = chosen == 1 ? 0 : 1;
  const sim::Vec3 from = e.BodyPose(Pillar(world, chosen)).position;
  const sim::Vec3 to = e.BodyPose(Pillar(world, other)).position;
  std::vector<planner::KeyframeAction> keys = world.task().Expert(e);
  for (planner::KeyframeAction& a : keys) {
    if (Horizontal(a.position, from) < 1e-6) a.position += sim::Vec3(to.x() - from.x(), to.y() - from.y(), 0.0);
  }
  EXPECT_FALSE(RunKeys(world, keys));
  // The ring did go onto the other pillar.
  EXPECT_LT(Horizontal(e.BodyPose("square_ring").position, to), 0.003);
}

}  // namespace
}  // namespace mjbench::tasks
