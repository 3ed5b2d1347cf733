// stack_blocks: stack n blocks of the named colour on the green platform. RLBench's stack_blocks
// (rlbench/tasks/stack_blocks.py in RLBench's repository): 60 variations = 20 colours x {2, 3, 4}
// blocks (colour i / 3, n = 2 + i % 3), four blocks of the target colour and four distractors,
// success DetectedSeveralCondition(targets, stack_blocks_success, n) + NothingGrasped.
//
// RLBench draws two distractor colours but indexes its colour list with the block's index / 4,
// so all four distractors get the same colour; we do the same (one colour, never the target's).
//
// Laid out as RLBench's scene file has it: 5 cm blocks of 0.125 kg; the green platform, a static
// 0.075 m square 0.05 m tall, at the task base; the eight blocks dropped (targets first, each with
// any yaw, centres 0.1 m apart) into the file's four boundaries around the platform: 0.6 x 0.36 m
// on either side (y = +-0.225) and 0.25 x 0.1 m in front of and behind it (x = +-0.175), with
// RLBench's SpawnBoundary (parts/spawn_boundary.h). The expert stacks n of the four target blocks
// that lie where the arm grasps from above comfortably (success counts any n of them; a placement
// with fewer in reach is drawn again), and the task base is kept nearer the middle of the table
// than RLBench's whole workspace so that enough of them do.
#include <algorithm>
#include <cmath>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/grasp.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr int kPerColour = 4;
constexpr double kHalf = 0.025;  // blocks are 5 cm cubes
constexpr double kBlockMass = 0.125;
constexpr double kPlatformHalf = 0.0375;
constexpr double kPlatformHalfZ = 0.025;
constexpr double kPlatformTop = 2 * kPlatformHalfZ;
constexpr double kMinDistance = 0.1;  // RLBench's spawn min_distance
// Where a top-down grasp on the table is comfortable for the arm: from its base, in metres.
constexpr double kMinReach = 0.32;
constexpr double kMaxReach = 0.7;
// stack_blocks_boundary0-3, in the task base's frame.
const std::vector<parts::SpawnBoundary::Rectangle> kBoundaries = {{{0.0, 0.225}, {0.3, 0.18}},
                                                                  {{0.0, -0.225}, {0.3, 0.18}},
                                                                  {{0.175, 0.0}, {0.125, 0.05}},
                                                                  {{-0.175, 0.0}, {0.125, 0.05}}};
// MuJoCo 2.2's box-box test can report a metre-deep contact for a box that exactly touches the
// table (some yaws), which launches it: blocks start this far above the table instead.
constexpr double kSpawnLift = 0.0005;
constexpr double kApproach = 0.10;
constexpr double kAboveStack = 0.06;   // carried block's clearance over the stack
constexpr double kDropGap = 0.004;     // a block is let go this far above the one below
constexpr double kStackRadius = 0.04;  // a stack's footprint, with room for its blocks' offsets

std::string Block(bool target, int k) { return (target ? "target_block" : "distractor_block") + std::to_string(k); }
// A block's half edge as scaled.
double Half(const Episode& e, const std::string& block) { return e.scene().BodyScale(e.scene().BodyId(block)) * kHalf; }

class StackBlocks : public Task {
 public:
  std::string name() const override { return "stack_blocks"; }
  int variation_count() const override { return 3 * static_cast<int>(kColors.size()); }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.05, -0.12, sim::TableGeometry::kTopZ), sim::Vec3(0.3, 0.12, sim::TableGeometry::kTopZ)};
  }

  static int Count(int variation) { return 2 + variation % 3; }
  static int ColourIndex(int variation) { return variation / 3; }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string n = std::to_string(Count(variation));
    const std::string c = kColors[ColourIndex(variation)].name;
    return {"stack " + n + " " + c + " blocks",
            "place " + n + " of the " + c + " cubes on top of each other",
            "pick up and set down " + n + " " + c + " blocks on top of each other",
            "build a tall tower out of " + n + " " + c + " cubes",
            "arrange " + n + " " + c + " blocks in a vertical stack on the table top",
            "set " + n + " " + c + " cubes on top of each other"};
  }

  ColosseumObjects colosseum_objects() const override {
    ColosseumObjects o;
    for (int k = 0; k < kPerColour; ++k) o.manipulated.push_back(Block(true, k));
    o.receivers.push_back("stack_platform");
    return o;
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body platform;
    platform.name = "stack_platform";
    platform.geoms.push_back(parts::Box({.name = "stack_platform_plate",
                                         .half = {kPlatformHalf, kPlatformHalf, kPlatformHalfZ},
                                         .pos = {0, 0, kPlatformHalfZ},
                                         .rgba = {0.1, 0.65, 0.15, 1}}));
    base.children.push_back(platform);

    for (bool target : {true, false}) {
      for (int k = 0; k < kPerColour; ++k) {
        sim::Body b;
        b.name = Block(target, k);
        // Compiled apart, in the air above the table: every episode places all eight, but the
        // reset's first forward pass sees them where they were compiled, and eight cubes at one
        // spot overflow MuJoCo's contact buffer (a warning, and a wasted collision pass).
        b.pos = sim::Vec3(0.1 * k - 0.15, target ? -0.1 : 0.1, 1.6);
        b.joints.push_back(sim::FreeJoint(b.name + "_free"));
        b.geoms.push_back(
            parts::Box({.name = b.name + "_geom", .half = sim::Vec3::Constant(kHalf), .mass = kBlockMass}));
        builder.AddBody(b);
        builder.AddGraspable(b.name);
      }
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    const int colour = ColourIndex(e.variation());
    int other = static_cast<int>(rng.Below(kColors.size() - 1));
    if (other >= colour) ++other;
    for (int k = 0; k < kPerColour; ++k) {
      e.SetBodyColor(Block(true, k), kColors[colour].rgba());
      e.SetBodyColor(Block(false, k), kColors[other].rgba());
    }

    // The eight blocks into the four boundaries, targets first.
    parts::SpawnBoundary boundary(kBoundaries);
    // The platform, as scaled: the side rectangles start 7.5 mm beyond its unscaled side.
    const double platform_half = e.scene().BodyScale(e.scene().BodyId("stack_platform")) * kPlatformHalf;
    boundary.Reserve(Eigen::Vector2d::Zero(), 0.0, Eigen::Vector2d(platform_half, platform_half));
    for (bool target : {true, false}) {
      for (int k = 0; k < kPerColour; ++k) {
        const double half = Half(e, Block(target, k));
        const parts::SpawnBoundary::Placement at = boundary.Place(rng, Eigen::Vector2d(half, half), kMinDistance);
        sim::Vec3 p = e.ToWorld(sim::Vec3(at.position.x(), at.position.y(), 0.0));
        p.z() = sim::TableGeometry::kTopZ + half + kSpawnLift;
        e.PlaceFree(Block(target, k), p, e.ToWorld(parts::Yaw(at.yaw)));
      }
    }
    e.sim().Forward();  // the poses just written, for the check
    RequireStackClear(e);
  }

  // Where a top-down grasp is comfortable: horizontally kMinReach .. kMaxReach from the robot.
  static bool InReach(const Episode& e, const sim::Vec3& p) {
    const double r = (p - e.scene().options().robot_base).head<2>().norm();
    return r >= kMinReach && r <= kMaxReach;
  }

  // The blocks the expert stacks and the order it fetches them in: n of the target blocks within
  // comfortable reach (success counts any n), nearest to the platform first, while the stack is
  // still lower than the hand and the arm. Fewer than n when fewer are in reach.
  static std::vector<int> StackOrder(const Episode& e) {
    const sim::Vec3 platform = e.BodyPose("stack_platform").position;
    std::vector<std::pair<double, int>> by_distance;
    for (int k = 0; k < kPerColour; ++k) {
      const sim::Vec3 p = e.BodyPose(Block(true, k)).position;
      if (InReach(e, p)) by_distance.push_back({(p - platform).head<2>().norm(), k});
    }
    std::sort(by_distance.begin(), by_distance.end());
    std::vector<int> order;
    for (const auto& [distance, k] : by_distance) {
      if (static_cast<int>(order.size()) < Count(e.variation())) order.push_back(k);
    }
    return order;
  }

  // A placement is drawn again unless n target blocks lie in reach and the hand can fetch every
  // one but the first beside a stack taller than its underside, turned either way square to the
  // block (RLBench's demo would fail there and be drawn again too).
  static void RequireStackClear(const Episode& e) {
    const sim::Vec3 platform = e.BodyPose("stack_platform").position;
    const std::vector<int> order = StackOrder(e);
    if (static_cast<int>(order.size()) < Count(e.variation())) {
      throw PlacementError("fewer target blocks than the stack needs lie within comfortable reach");
    }
    for (size_t i = 1; i < order.size(); ++i) {
      const sim::Pose block = e.BodyPose(Block(true, order[i]));
      const sim::Vec3 x = block.orientation * sim::Vec3::UnitX();
      const double square = std::atan2(x.y(), x.x());
      const std::vector<parts::Column> stack = {{platform, kStackRadius}};
      if (std::max(parts::GraspClearance(block.position, square, stack),
                   parts::GraspClearance(block.position, square + M_PI / 2, stack)) < 0) {
        throw PlacementError("a block to stack lies where the hand would hit the stack");
      }
    }
  }

  ConditionPtr Success(const Episode& e) const override {
    // RLBench's stack_blocks_success sensor: a 0.01 m square column 0.2 m tall on the platform's
    // centre; n target blocks touching it are a stack.
    const Volume column{"stack_platform", sim::Vec3(0, 0, kPlatformTop + 0.1), sim::Vec3(0.005, 0.005, 0.1)};
    std::vector<std::string> targets;
    for (int k = 0; k < kPerColour; ++k) targets.push_back(Block(true, k));
    return AllOf({DetectedSeveral(targets, column, Count(e.variation())), NothingGrasped()});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    // Per block: above it, grasp, lift, above the stack, let go on top of the stack (5 keyframes,
    // RLBench's demos average 14.6 for 2-4 blocks). The move to the next block plans around
    // the stack from where the last one was let go.
    std::vector<planner::KeyframeAction> keys;
    const sim::Vec3 platform = e.BodyPose("stack_platform").position;
    const double table = sim::TableGeometry::kTopZ;
    // Sizes as scaled (COLOSSEUM's size factors): the platform's top, and each block's half edge.
    double stack_top = platform.z() + e.scene().BodyScale(e.scene().BodyId("stack_platform")) * kPlatformTop;
    for (int k : StackOrder(e)) {
      const double half = Half(e, Block(true, k));
      const sim::Pose block = e.BodyPose(Block(true, k));
      // Fingers square to the block; of its two such turns, the one whose hand misses the
      // stack once it stands higher than the hand's underside.
      const sim::Vec3 x = block.orientation * sim::Vec3::UnitX();
      const double square = parts::NearestTurn(std::atan2(x.y(), x.x()), M_PI / 2, 0.0);
      const double other = std::remainder(square + M_PI / 2, M_PI);
      const double grasp_yaw = parts::ClearestGraspYaw(block.position, {square, other}, {{platform, kStackRadius}});
      const double place_yaw = parts::NearestTurn(e.base_yaw(), M_PI / 2, grasp_yaw);
      const sim::Vec3 grasp(block.position.x(), block.position.y(), std::max(block.position.z(), table + 0.02));
      const double hold = grasp.z() - block.position.z();  // tool above the block's centre while carrying it
      const double place_z = stack_top + half + kDropGap + hold;
      stack_top += 2 * half;
      const double carry_z = std::max(grasp.z() + kApproach, place_z + kAboveStack);
      keys.push_back(Keyframe(grasp + sim::Vec3(0, 0, kApproach), TopDownGrasp(grasp_yaw), true));
      keys.push_back(Keyframe(grasp, TopDownGrasp(grasp_yaw), false, true));
      keys.push_back(Keyframe({grasp.x(), grasp.y(), carry_z}, TopDownGrasp(grasp_yaw), false, true));
      keys.push_back(Keyframe({platform.x(), platform.y(), place_z + kAboveStack}, TopDownGrasp(place_yaw), false));
      keys.push_back(Keyframe({platform.x(), platform.y(), place_z}, TopDownGrasp(place_yaw), true, true));
    }
    return keys;
  }
};

}  // namespace

std::unique_ptr<Task> Make_stack_blocks() { return std::make_unique<StackBlocks>(); }

}  // namespace mjbench::tasks
