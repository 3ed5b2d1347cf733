// setup_chess: a piece counts on its square while any part of its box is inside the square's
// detector (its centre up to its half width plus 10 mm off along the board's rows and columns)
// and not beyond; a piece put on the wrong square or still held does not solve; the stand-in
// takes the moved piece's shape and look; the expert's pieces land upright on their squares.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

constexpr double kBoardTop = 0.00878 + 0.02165 / 2;
constexpr double kDetectorHalf = 0.01;

// The moved piece of a variation 0 episode (its name) and where it starts, in the task base's
// frame (as tasks/setup_chess.cc has it: its underside on the board at the file's x and y).
struct MovedPiece {
  std::string name;
  sim::Vec3 home;
  double half_x, half_y, height;
};

// Test seeds until the variation 0 episode moves a piece named with `prefix`.
uint64_t SeedMoving(TaskWorld& world, const std::string& prefix) {
  for (uint64_t k = 0; k < 400; ++k) {
    const uint64_t seed = EpisodeSeed("setup_chess", Split::kTest, k);
    world.Reset(0, seed);
    if (world.episode().choice.begin()->first.rfind(prefix, 0) == 0) return seed;
  }
  ADD_FAILURE() << "no test episode of the first 400 moves a " << prefix;
  return 0;
}

// The moved piece's home and the stand-in's box.
MovedPiece Moved(TaskWorld& world) {
  const Episode& e = world.episode();
  const std::string name = e.choice.begin()->first;
  const mjModel* m = e.scene().model();
  const int box = e.scene().GeomId("displaced_piece0_box");
  // The static body, a child of the task base at its home, went 0.3 m down when taken off.
  const sim::Vec3 now = e.base().orientation.inverse() * (e.BodyPose(name).position - e.base().position);
  return {name, now + sim::Vec3(0, 0, 0.3), m->geom_size[3 * box], m->geom_size[3 * box + 1],
          2 * m->geom_size[3 * box + 2]};
}

bool SolvedAt(TaskWorld& world, const MovedPiece& p, const sim::Vec3& offset) {
  Episode& e = world.episode();
  e.PlaceFree("displaced_piece0", e.ToWorld(p.home + offset), e.ToWorld(sim::Quat::Identity()));
  world.sim().Forward();
  ConditionPtr c = world.task().Success(e);
  c->Reset(world.sim());
  return c->Met(world.sim());
}

TEST(SetupChessTest, DetectedOnItsSquareAndNotJustOff) {
  TaskWorld world(MakeTask("setup_chess"));
  SeedMoving(world, "white_pawn");
  EXPECT_FALSE(world.Success());  // it starts in the middle rows
  const MovedPiece p = Moved(world);
  EXPECT_NEAR(p.home.z(), kBoardTop, 1e-9);
  EXPECT_NEAR(p.height, 0.06182, 1e-6);
  const double eps = 0.0005;
  EXPECT_TRUE(SolvedAt(world, p, sim::Vec3::Zero()));
  for (const sim::Vec3& axis : {sim::Vec3(1, 0, 0), sim::Vec3(0, 1, 0), sim::Vec3(-1, 0, 0), sim::Vec3(0, -1, 0)}) {
    const double reach = (axis.x() != 0 ? p.half_x : p.half_y) + kDetectorHalf;
    EXPECT_TRUE(SolvedAt(world, p, (reach - eps) * axis)) << axis.transpose();
    EXPECT_FALSE(SolvedAt(world, p, (reach + eps) * axis)) << axis.transpose();
  }
  // Lifted above the detector's top (z 0.02362: the underside 4 mm above the board).
  EXPECT_TRUE(SolvedAt(world, p, sim::Vec3(0, 0, 0.004 - eps)));
  EXPECT_FALSE(SolvedAt(world, p, sim::Vec3(0, 0, 0.004 + eps)));
}

TEST(SetupChessTest, TheStandInTakesThePiecesShapeAndLook) {
  TaskWorld world(MakeTask("setup_chess"));
  SeedMoving(world, "black_k");
  const Episode& e = world.episode();
  const std::string name = e.choice.begin()->first;
  const mjModel* m = e.scene().model();
  const int from = e.scene().GeomId(name + "_box");
  const int to = e.scene().GeomId("displaced_piece0_box");
  for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(m->geom_size[3 * to + k], m->geom_size[3 * from + k]) << name;
  const int head_from = e.scene().GeomId(name + "_head"), head_to = e.scene().GeomId("displaced_piece0_head");
  for (int k = 0; k < 4; ++k) EXPECT_EQ(m->geom_rgba[4 * head_to + k], m->geom_rgba[4 * head_from + k]);
  EXPECT_LT(m->geom_rgba[4 * head_to], 0.5);  // black
  // The piece's own body went under the table; the stand-in stands on the board.
  EXPECT_LT(e.BodyPose(name).position.z(), sim::TableGeometry::kTopZ - 0.2);
  EXPECT_NEAR(e.BodyPose("displaced_piece0").position.z(), e.ToWorld(sim::Vec3(0, 0, kBoardTop)).z(), 0.002);
}

TEST(SetupChessTest, TheWrongSquareOrAHeldPieceDoesNotSolve) {
  TaskWorld world(MakeTask("setup_chess"));
  const uint64_t seed = SeedMoving(world, "white");
  const MovedPiece p = Moved(world);
  std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 6u);

  // Let go on the same file in white's empty third rank: not solved.
  std::vector<planner::KeyframeAction> wrong = keys;
  const sim::Vec3 step = world.episode().base().orientation * sim::Vec3(0, -0.0718 - p.home.y(), 0);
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

TEST(SetupChessTest, TheExpertsPiecesLandUprightOnTheirSquares) {
  TaskWorld world(MakeTask("setup_chess"));
  for (uint64_t k = 0; k < 3; ++k) {
    world.Reset(2, EpisodeSeed("setup_chess", Split::kTest, k));
    Episode& e = world.episode();
    std::vector<std::pair<std::string, sim::Vec3>> homes;
    for (const auto& [name, slot] : e.choice) {
      const sim::Vec3 home = e.BodyPose(name).position + e.base().orientation * sim::Vec3(0, 0, 0.3);
      homes.push_back({"displaced_piece" + std::to_string(slot), home});
    }
    ASSERT_EQ(homes.size(), 3u);
    EXPECT_TRUE(RunKeys(world, world.task().Expert(e)));
    for (const auto& [body, home] : homes) {
      const sim::Pose pose = e.BodyPose(body);
      EXPECT_LT(Horizontal(pose.position, home), 0.006) << body << " episode " << k;
      EXPECT_NEAR(pose.position.z(), home.z(), 0.002) << body << " episode " << k;
      EXPECT_GT((pose.orientation * sim::Vec3::UnitZ()).z(), std::cos(0.05)) << body << " episode " << k;
    }
  }
}

}  // namespace
}  // namespace mjbench::tasks
