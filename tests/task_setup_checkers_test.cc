// setup_checkers: a checker counts on its square while any part of it is inside the square's
// detector (its centre up to 27.9 mm off along the board's rows and columns) and not beyond; a
// checker left beside the board, put on the wrong square, or still held does not solve; the
// expert's moves do.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

// checker0's square (row 0, column 1) and the height a checker stands at on the board, in the
// task base's frame (as tasks/setup_checkers.cc has them).
const sim::Vec3 kSquare0(-0.16783 + 0.04789, 0.16872, 0.0);
constexpr double kOnBoardZ = 0.02165 / 2 + 0.00878 + 0.00718 / 2;
// A checker's radius plus the detector's half width.
constexpr double kReach = 0.03589 / 2 + 0.01;

// A variation 0 episode whose moved checker is checker0's: test seeds until one is.
uint64_t SeedMovingChecker0(TaskWorld& world) {
  for (uint64_t k = 0; k < 200; ++k) {
    const uint64_t seed = EpisodeSeed("setup_checkers", Split::kTest, k);
    world.Reset(0, seed);
    if (world.episode().choice.count("checker0") != 0) return seed;
  }
  ADD_FAILURE() << "no test episode of the first 200 moves checker0";
  return 0;
}

// The moved checker placed (flat, without stepping the physics) at `offset` from its square.
bool SolvedAt(TaskWorld& world, const sim::Vec3& offset) {
  Episode& e = world.episode();
  e.PlaceFree("moved_checker0", e.ToWorld(kSquare0 + sim::Vec3(0, 0, kOnBoardZ) + offset),
              e.ToWorld(sim::Quat::Identity()));
  world.sim().Forward();
  ConditionPtr c = world.task().Success(e);
  c->Reset(world.sim());
  return c->Met(world.sim());
}

TEST(SetupCheckersTest, DetectedOnItsSquareAndNotJustOff) {
  TaskWorld world(MakeTask("setup_checkers"));
  SeedMovingChecker0(world);
  EXPECT_FALSE(world.Success());  // it starts beside the board
  const double eps = 0.0005;
  EXPECT_TRUE(SolvedAt(world, sim::Vec3::Zero()));
  for (const sim::Vec3& axis : {sim::Vec3(1, 0, 0), sim::Vec3(0, 1, 0), sim::Vec3(-1, 0, 0), sim::Vec3(0, -1, 0)}) {
    EXPECT_TRUE(SolvedAt(world, (kReach - eps) * axis)) << axis.transpose();
    EXPECT_FALSE(SolvedAt(world, (kReach + eps) * axis)) << axis.transpose();
  }
  // 3 mm off past the reach, diagonally (its rim misses the square's corner), and lifted above
  // the detector's top (z 0.02362: the checker's underside 4 mm above the board).
  EXPECT_FALSE(SolvedAt(world, (kReach + 0.003) * sim::Vec3::UnitX()));
  EXPECT_FALSE(SolvedAt(world, sim::Vec3(0.024, 0.024, 0)));
  EXPECT_TRUE(SolvedAt(world, sim::Vec3(0, 0, 0.004 - eps)));
  EXPECT_FALSE(SolvedAt(world, sim::Vec3(0, 0, 0.004 + eps)));
}

TEST(SetupCheckersTest, TheWrongSquareOrAHeldCheckerDoesNotSolve) {
  TaskWorld world(MakeTask("setup_checkers"));
  const uint64_t seed = SeedMovingChecker0(world);
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 6u);

  // Put down on the empty dark square two rows nearer the middle of the board (row 2's checker
  // stands between; row 3, column 0 is empty): not solved.
  std::vector<planner::KeyframeAction> wrong = keys;
  const sim::Vec3 step = world.episode().base().orientation * sim::Vec3(-0.04789, -3 * 0.04789, 0);
  for (size_t k = 3; k < 6; ++k) wrong[k].position += step;
  EXPECT_FALSE(RunKeys(world, wrong));
  EXPECT_TRUE(world.gripper().NothingGrasped());

  // Carried to its square but still held there: not solved; let go, it is.
  world.Reset(0, seed);
  keys = world.task().Expert(world.episode());
  planner::KeyframeAction held = keys[4];
  held.gripper_open = false;
  EXPECT_FALSE(RunKeys(world, {keys[0], keys[1], keys[2], keys[3], held}));
  EXPECT_FALSE(world.gripper().NothingGrasped());
  EXPECT_TRUE(RunKeys(world, {keys[4], keys[5]}));
}

}  // namespace
}  // namespace mjbench::tasks
