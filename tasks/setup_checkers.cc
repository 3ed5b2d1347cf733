// setup_checkers: put the checkers moved off the board back on their squares. RLBench's
// setup_checkers (rlbench/tasks/setup_checkers.py in RLBench's repository).
//
// Variations: 3; variation i moves 1 + i % 3 of the 24 checkers off the board, which ones drawn at
// random (the episode's rng; RLBench: np.random.choice without replacement). Success: nothing
// grasped and every checker i detected by detector i on its square (RLBench: NothingGrasped + the
// 24 DetectedCondition(checker_i, detector_i)).
//
// Laid out as RLBench's scene file has it, in the task base's frame: the board (`chess_board_base`,
// static, 0.4188 m square, 21.7 mm thick, its top at z 0.0196) at the base; its 8 x 8 squares
// 47.89 mm apart; the 24 checkers (cylinders 35.9 mm across and 7.2 mm tall), 12 white at y > 0
// and 12 red at y < 0, on the dark squares of the three rows nearest each side, at the file's
// positions; the 24 detectors (`detector%d`, 0.02 x 0.02 m squares 1 cm tall, from 6 mm below the
// board's top) on their squares. A checker counts when any part of it is inside its detector: its
// centre up to 27.9 mm off the square's centre along the board's rows or columns (the 18 mm
// radius plus the detector's 10 mm half width). init_episode moves the chosen checkers, in index
// order, to a row on the table beside the board: the first at (-0.0949, 0.3187) of the base, the
// next 0.045 m further along +x (RLBench's start_pos_list and pos_delta, given in the board's
// frame).
//
// The expert follows the file's waypoints for each moved checker in index order (RLBench moves
// waypoint1 onto the checker and waypoint4 1 mm above its square, and repeats them): 9.3 cm above
// the checker (waypoint0), straight down to it and close (waypoint1), back up (waypoint2), 8.1 cm
// above its square (waypoint3), straight down to 1 mm above its resting height and let go
// (waypoint4), back up (waypoint5): 6 keyframes a checker. The hand keeps the waypoints'
// orientation (its opening along the base's y, across the row of moved checkers, whose 9 mm
// gaps leave no room for an open finger), or the same turned half a turn where that suits the
// wrist better. The fingertips close 2 mm above what the checker stands on.
//
// Where this differs from RLBench, and why:
// - Only the moved checkers are free bodies. The checkers left on the board are static (part of
//   the task base): they stop the hand and a carried checker, but nothing can knock them off
//   their squares, where RLBench's are dynamic. Twenty-four free bodies make 153 degrees of
//   freedom, and MuJoCo 2.2's solver works on dense matrices of that size: that scene ran at 1,050
//   steps/s (4,100 with every contact disabled) where unplug_charger's ran at 3,700 on the same
//   loaded machine; with three free checkers it runs at two thirds of unplug_charger's speed,
//   side by side (see docs/tasks/fidelity.md). The compiled scene holds three free
//   checkers (`moved_checker0-2`, the most a variation moves); each episode takes the chosen
//   checkers' static bodies from the board (under the table, out of sight and reach), puts free
//   checkers of their colours in the row beside it, and leaves the free checkers it does not use
//   on a hidden shelf under the table. Checker i's success is its body's: the free one it became, or
//   the static one.
// - A free checker stands on three hidden 1 mm spheres at the rim of its underside (MuJoCo 2.2
//   gives a cylinder on a box a single contact point, and it rocks: tasks/README.md); its
//   cylinder, which the fingers grip, touches the robot, objects and the other checkers but not
//   the board or the table (a contact class of its own). The board and the static checkers are
//   fixtures like the table: the hand, the fingers and objects touch them, the arm's links not.
// - The checkers weigh 9.4 g (a plastic checker's weight; the file's weigh 5 kg, more than the
//   Panda's 3 kg payload: held in the grasp's weld, they sagged the arm's servos 7.5 mrad, 4 of
//   each checker's 6 moves ended unsettled, and the expert ran at half the speed).
// - The free checkers' contacts are stiff and rule every pair they are in (solref 0.004 1, solimp
//   0.99 0.99 0.001, priority 1, as parts/charger_socket.h's charger): with MuJoCo's defaults the
//   pads sank 3.6-4.1 mm into a checker and the feet 1 mm into the board as a checker was let
//   go; with these the pads sink about 1 mm (the squeeze of the fingers' servo) and nothing else
//   goes 0.3 mm deep.
// - RLBench's start_pos_list puts the moved checkers' centres 1.7 mm above the table, their
//   undersides 1.9 mm inside it, and lets the physics push them out; here they rest on the table.
// - The checkers on the board rest on its top; the file's stand 0.2 mm into it.
// - The board is seen as a light wooden board with 8 x 8 light and dark squares (a checker
//   texture on one thin box: 32 square geoms cost the physics a fifth of its speed in the
//   collision pass's loops); the file's look is a textured mesh, its collision box the size of
//   ours.
// - RLBench drops the task base anywhere in its workspace with any yaw and retries what the arm
//   cannot reach; here the base is drawn 0.12-0.32 m along the table and within 0.12 m of its
//   middle, and a placement is drawn again when the board comes within 0.2 m of the arm's base or
//   a checker to move, or its square, lies outside the arm's comfortable reach from above
//   (0.32-0.72 m from the arm's base).
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr int kCheckers = 24;
constexpr int kMaxToSetUp = 3;  // RLBench's MAX_CHECKERS_TO_SETUP

// The board (chess_board_base's cuboid) in the task base's frame.
constexpr double kBoardHalf = 0.41876 / 2;
constexpr double kBoardHalfZ = 0.02165 / 2;
constexpr double kBoardCentreZ = 0.00878;
constexpr double kBoardTop = kBoardCentreZ + kBoardHalfZ;  // 0.01961
// The squares: column k's centre at x kColumn0 + k kSquare, row j's at y kRow0 - j kSquare (the
// detectors' positions); checkers stand on the dark squares, where j + k is odd.
constexpr double kSquare = 0.04789;
constexpr double kColumn0 = -0.16783;
constexpr double kRow0 = 0.16872;

// The checkers (cylinders along z), as the file has them.
constexpr double kCheckerRadius = 0.03589 / 2;
constexpr double kCheckerHalf = 0.00718 / 2;
// A plastic checker's weight (the file's checkers weigh 5 kg: see the top comment).
constexpr double kCheckerMass = 0.0094;
// The moved checkers' contacts: stiff, and ruling every pair they are in (the stiffest time
// constant the 2 ms step allows; see the top comment for the measurements).
constexpr char kCheckerSolref[] = "0.004 1";
constexpr char kCheckerSolimp[] = "0.99 0.99 0.001";
// The three spheres each checker stands on: their undersides flush with the checker's.
constexpr double kFootRadius = 0.001;
constexpr double kFootFromAxis = kCheckerRadius - 0.0025;
// The checkers' centres in the file (x, y in the task base's frame): checker0 stands 0.74 mm off
// its square's centre along x, the others within 0.05 mm of theirs.
constexpr std::array<std::array<double, 2>, kCheckers> kCheckerAt = {{
    {-0.11920, 0.16868},  {-0.02414, 0.16868},  {0.07164, 0.16868},   {0.16742, 0.16868},   {-0.16781, 0.12079},
    {-0.07203, 0.12079},  {0.02375, 0.12079},   {0.11953, 0.12079},   {-0.11992, 0.07290},  {-0.02414, 0.07290},
    {0.07164, 0.07290},   {0.16742, 0.07290},   {-0.16781, -0.07077}, {-0.07203, -0.07077}, {0.02375, -0.07077},
    {0.11953, -0.07077},  {-0.11992, -0.11866}, {-0.02414, -0.11866}, {0.07164, -0.11866},  {0.16742, -0.11866},
    {-0.16781, -0.16655}, {-0.07203, -0.16655}, {0.02375, -0.16655},  {0.11953, -0.16655},
}};
// detector%d: a 0.02 m square 1 cm tall (a pyramid whose near and far faces are the same size),
// from z 0.01362 in the task base's frame, on checker i's square (row, column).
constexpr double kDetectorHalf = 0.01;
constexpr double kDetectorBottom = 0.01362;
constexpr double kDetectorHalfZ = 0.005;
// Where RLBench's init_episode puts the first moved checker (start_pos_list in the board's frame,
// whose x is the base's -z and z the base's x), and the step to the next.
constexpr double kSideRowX = -0.094908;
constexpr double kSideRowY = 0.31868;
constexpr double kSideRowStep = 0.045;  // pos_delta

// The expert: the file's waypoints above the grasp and the square.
constexpr double kAboveGrasp = 0.0934;       // waypoint0 above waypoint1
constexpr double kAboveSquare = 0.081;       // waypoint3 above waypoint4
constexpr double kPlaceAbove = 0.001;        // waypoint4: 1 mm above the checker's place
constexpr double kToolAboveSupport = 0.015;  // the fingertips 2 mm above what the checker stands on

// Placement: the task base's region, the board's distance from the arm's base, the reach from above.
constexpr double kBoardFromRobot = 0.2;
constexpr double kMinReach = 0.32, kMaxReach = 0.72;

// Contact class of the checkers' cylinders: they touch the robot, objects and each other, but not
// the board or the table (their feet do).
constexpr int kCheckerSide = 16;

const sim::Rgba kWhite = {1.0, 1.0, 1.0, 1.0};
const sim::Rgba kRed = {1.0, 0.0, 0.0, 1.0};
const sim::Rgba kBoardWood = {0.80, 0.66, 0.46, 1.0};
const sim::Rgba kLightSquare = {0.93, 0.87, 0.74, 1.0};
const sim::Rgba kDarkSquare = {0.30, 0.20, 0.13, 1.0};

// Where a static checker taken off the board goes: this far below its place, under the table top.
constexpr double kUnderTable = 0.3;

std::string Checker(int i) { return "checker" + std::to_string(i); }
std::string MovedChecker(int k) { return "moved_checker" + std::to_string(k); }
int ToSetUp(int variation) { return 1 + variation % kMaxToSetUp; }
const sim::Rgba& Colour(int i) { return i < 12 ? kWhite : kRed; }
// Checker i standing on the board, its centre in the task base's frame.
sim::Vec3 OnBoard(int i) { return {kCheckerAt[i][0], kCheckerAt[i][1], kBoardTop + kCheckerHalf}; }
// The hidden shelf under the table where the free checkers a variation does not use wait (world):
// on the floor, MuJoCo 2.2 counted each of their feet's contacts with the floor plane twice.
constexpr double kShelfTop = 0.3;
sim::Vec3 ParkedAt(int k) {
  return {sim::TableGeometry::kCenterX, -0.1 + 0.1 * k, kShelfTop + kCheckerHalf + parts::kRestGap};
}

// Checker i's square (row j, column k).
int Row(int i) { return i < 12 ? i / 4 : 5 + (i - 12) / 4; }
int Column(int i) { return 2 * (i % 4) + (Row(i) % 2 == 0 ? 1 : 0); }
sim::Vec3 SquareCentre(int i) { return {kColumn0 + Column(i) * kSquare, kRow0 - Row(i) * kSquare, 0.0}; }

class SetupCheckers : public Task {
 public:
  std::string name() const override { return "setup_checkers"; }
  int variation_count() const override { return kMaxToSetUp; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.12, -0.12, sim::TableGeometry::kTopZ), sim::Vec3(0.32, 0.12, sim::TableGeometry::kTopZ)};
  }

  std::vector<std::string> Instructions(int variation) const override {
    const int n = ToSetUp(variation);
    const std::string first =
        n == 1 ? std::string("place the remaining checker in its initial position on the board")
               : "place the " + std::to_string(n) + " remaining checkers in their initial positions on the board";
    return {first,
            "prepare the checkers board",
            "get the chess board ready for a game of checkers",
            "setup the checkers board",
            "setup checkers",
            "arrange the checkers ready for a game",
            "get checkers ready"};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body board;
    board.name = "chess_board_base";
    sim::Geom slab = parts::Box({.name = "chess_board_base_geom",
                                 .half = {kBoardHalf, kBoardHalf, kBoardHalfZ},
                                 .pos = {0, 0, kBoardCentreZ},
                                 .rgba = kBoardWood});
    // A fixture, like the table: the hand, the fingers and objects touch it, the arm's links not.
    slab.contype = sim::contact::kFixture;
    slab.conaffinity = sim::contact::kObject;
    board.geoms.push_back(slab);
    // The squares: one geom seen only, a hair above the board's top, showing an 8 x 8 checker
    // texture (four repeats of MuJoCo's 2 x 2 builtin).
    builder.document().textures.push_back({"chess_board_squares_tex",
                                           "2d",
                                           "checker",
                                           {kLightSquare[0], kLightSquare[1], kLightSquare[2]},
                                           {kDarkSquare[0], kDarkSquare[1], kDarkSquare[2]},
                                           256,
                                           256});
    builder.AddMaterial({"chess_board_squares_mat", {1, 1, 1, 1}, 0.1, 0.1, 0.0, "chess_board_squares_tex", {4, 4}});
    sim::Geom squares =
        parts::VisualOnly(parts::Box({.name = "chess_board_squares",
                                      .half = {4 * kSquare, 4 * kSquare, 0.0001},
                                      .pos = {kColumn0 + 3.5 * kSquare, kRow0 - 3.5 * kSquare, kBoardTop + 0.0001}}));
    squares.material = "chess_board_squares_mat";
    board.geoms.push_back(squares);
    base.children.push_back(board);

    // The checkers on the board: static, standing on it where the file has them (each episode moves
    // the ones it takes off the board out of the way, under the table).
    for (int i = 0; i < kCheckers; ++i) {
      sim::Body c;
      c.name = Checker(i);
      c.pos = OnBoard(i);
      sim::Geom g = parts::Cylinder(
          {.name = c.name + "_geom", .radius = kCheckerRadius, .half_length = kCheckerHalf, .rgba = Colour(i)});
      // Touched by the hand, the fingers and the moved checkers; nothing static (board, table)
      // and not the arm's links, like a fixture.
      g.contype = sim::contact::kFixture | kCheckerSide;
      g.conaffinity = sim::contact::kObject;
      c.geoms.push_back(g);
      base.children.push_back(c);
    }

    // The shelf under the table, hidden, where the free checkers a variation does not use wait.
    sim::Body shelf;
    shelf.name = "checker_shelf";
    sim::Geom plank = parts::CollisionOnly(
        parts::Box({.name = "checker_shelf_geom", .half = {0.05, 0.2, 0.01}, .pos = {0, 0, -0.01}}));
    plank.contype = sim::contact::kFixture;
    plank.conaffinity = sim::contact::kObject;
    shelf.geoms.push_back(plank);
    shelf.pos = sim::Vec3(sim::TableGeometry::kCenterX, 0, kShelfTop);
    builder.AddBody(shelf);

    // The checkers moved off the board: free, each standing on three spheres.
    for (int s = 0; s < kMaxToSetUp; ++s) {
      sim::Body c;
      c.name = MovedChecker(s);
      // Compiled apart on the shelf under the table, where the unused ones wait.
      c.pos = ParkedAt(s);
      c.joints.push_back(sim::FreeJoint(c.name + "_free"));
      sim::Geom side = parts::Cylinder(
          {.name = c.name + "_geom", .radius = kCheckerRadius, .half_length = kCheckerHalf, .mass = kCheckerMass});
      side.contype = kCheckerSide;
      side.conaffinity = sim::contact::kObject | sim::contact::kRobot | kCheckerSide;
      c.geoms.push_back(side);
      for (int f = 0; f < 3; ++f) {
        const double a = 2 * M_PI * f / 3;
        c.geoms.push_back(parts::CollisionOnly(parts::Sphere(
            {.name = c.name + "_foot" + std::to_string(f),
             .radius = kFootRadius,
             .pos = {kFootFromAxis * std::cos(a), kFootFromAxis * std::sin(a), -kCheckerHalf + kFootRadius},
             .mass = 1e-6})));
      }
      for (sim::Geom& g : c.geoms) {
        g.solref = kCheckerSolref;
        g.solimp = kCheckerSolimp;
        g.priority = 1;
      }
      builder.AddBody(c);
      builder.AddGraspable(c.name);
    }
  }

  // The checkers moved off the board this episode, in index order (the k-th is moved_checker k).
  static std::vector<int> Moved(const Episode& e) {
    std::vector<int> moved;
    for (int i = 0; i < kCheckers; ++i) {
      if (e.choice.count(Checker(i)) != 0) moved.push_back(i);
    }
    return moved;
  }
  // The body that is checker i this episode: the free one it was moved to, or the one on the board.
  static std::string CheckerBody(const Episode& e, int i) {
    const auto it = e.choice.find(Checker(i));
    return it == e.choice.end() ? Checker(i) : MovedChecker(it->second);
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    // Which checkers: n of the 24, drawn without replacement, then taken in index order.
    std::vector<int> all(kCheckers);
    for (int i = 0; i < kCheckers; ++i) all[i] = i;
    const int n = ToSetUp(e.variation());
    for (int k = 0; k < n; ++k) {
      const int pick = k + static_cast<int>(rng.Below(static_cast<uint64_t>(kCheckers - k)));
      std::swap(all[k], all[pick]);
    }
    std::sort(all.begin(), all.begin() + n);
    for (int k = 0; k < n; ++k) e.choice[Checker(all[k])] = k;

    // The board's corners keep clear of the arm's base.
    const sim::Vec3 robot = e.scene().options().robot_base;
    for (double sx : {-1.0, 1.0}) {
      for (double sy : {-1.0, 1.0}) {
        const sim::Vec3 corner = e.ToWorld(sim::Vec3(sx * kBoardHalf, sy * kBoardHalf, 0));
        if ((corner - robot).head<2>().norm() < kBoardFromRobot) {
          throw PlacementError("the board reaches the arm's base");
        }
      }
    }

    // The moved checkers leave the board (their static bodies go under the table) and stand in
    // the row beside it, in index order; the free checkers this variation does not use wait on
    // the shelf under the table.
    const sim::Quat flat = e.ToWorld(sim::Quat::Identity());
    for (int k = 0; k < kMaxToSetUp; ++k) {
      if (k >= n) {
        e.PlaceFree(MovedChecker(k), ParkedAt(k), sim::Quat::Identity());
        continue;
      }
      const int i = all[k];
      e.PlaceStatic(Checker(i), OnBoard(i) - sim::Vec3(0, 0, kUnderTable), sim::Quat::Identity());
      const sim::Vec3 side(kSideRowX + kSideRowStep * k, kSideRowY, kCheckerHalf + parts::kRestGap);
      e.PlaceFree(MovedChecker(k), e.ToWorld(side), flat);
      e.SetBodyColor(MovedChecker(k), Colour(i));
      parts::RequireReach(e, e.ToWorld(side), kMinReach, kMaxReach);
      parts::RequireReach(e, e.ToWorld(SquareCentre(i)), kMinReach, kMaxReach);
    }
  }

  ConditionPtr Success(const Episode& e) const override {
    std::vector<ConditionPtr> all = {NothingGrasped()};
    for (int i = 0; i < kCheckers; ++i) {
      const sim::Vec3 c = SquareCentre(i);
      all.push_back(
          Detected(CheckerBody(e, i), Volume{.body = "task_base",
                                             .centre = {c.x(), c.y(), kDetectorBottom + kDetectorHalfZ},
                                             .half_extents = {kDetectorHalf, kDetectorHalf, kDetectorHalfZ}}));
    }
    return AllOf(std::move(all));
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    std::vector<planner::KeyframeAction> keys;
    for (int i : Moved(e)) {
      const sim::Vec3 checker = e.BodyPose(CheckerBody(e, i)).position;
      const sim::Vec3 square = e.ToWorld(OnBoard(i) - sim::Vec3(0, 0, kCheckerHalf));
      // The waypoints' orientation (the opening along the base's y), or half a turn from it,
      // whichever keeps the wrist nearer the middle of its range at the grasp.
      double yaw = e.base_yaw();
      if (std::abs(parts::WristEstimate(e, checker, yaw + M_PI)) < std::abs(parts::WristEstimate(e, checker, yaw))) {
        yaw += M_PI;
      }
      const sim::Quat down = TopDownGrasp(parts::WrapAngle(yaw));
      // The tool keeps its height above the checker's underside from the grasp to the place.
      const sim::Vec3 grasp(checker.x(), checker.y(), checker.z() - kCheckerHalf + kToolAboveSupport);
      const sim::Vec3 place(square.x(), square.y(), square.z() + kPlaceAbove + kToolAboveSupport);
      keys.push_back(Keyframe(grasp + sim::Vec3(0, 0, kAboveGrasp), down, true));
      keys.push_back(Keyframe(grasp, down, false, true));
      keys.push_back(Keyframe(grasp + sim::Vec3(0, 0, kAboveGrasp), down, false, true));
      keys.push_back(Keyframe(place + sim::Vec3(0, 0, kAboveSquare), down, false));
      keys.push_back(Keyframe(place, down, true, true));
      keys.push_back(Keyframe(place + sim::Vec3(0, 0, kAboveSquare), down, true, true));
    }
    return keys;
  }
};

}  // namespace

std::unique_ptr<Task> Make_setup_checkers() { return std::make_unique<SetupCheckers>(); }

}  // namespace mjbench::tasks
