// stack_blocks: stack n blocks of the named colour on the green platform. RLBench's stack_blocks
// (rlbench/tasks/stack_blocks.py in RLBench's repository): 60 variations = 20 colours x {2, 3, 4}
// blocks (colour i / 3, n = 2 + i % 3), four blocks of the target colour and four distractors,
// success DetectedSeveralCondition(targets, stack_blocks_success, n) + NothingGrasped.
//
// RLBench draws two distractor colours but indexes its colour list with the block's index / 4,
// so all four distractors get the same colour; we do the same (one colour, never the target's).
//
// Simplified: RLBench samples the blocks in four spawn boundaries around the platform; we sample
// them anywhere in a square of the task base around the platform, 0.1 m apart (RLBench's
// min_distance), inside the spawn region and where the arm grasps from above comfortably. The
// platform is a static plate of the task base, and the task base is kept nearer the middle of
// the table than RLBench's whole workspace so that eight blocks fit around it within reach.
#include <algorithm>
#include <cmath>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/grasp.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr int kPerColour = 4;
constexpr double kHalf = 0.0225;  // blocks are 4.5 cm cubes
constexpr double kBlockMass = 0.1;
constexpr double kPlatformHalf = 0.05;
constexpr double kPlatformHalfZ = 0.002;
constexpr double kPlatformTop = 2 * kPlatformHalfZ;
constexpr double kSpawnHalf = 0.26;      // blocks within this square of the base frame...
constexpr double kPlatformClear = 0.12;  // ...but away from the platform
constexpr double kMinDistance = 0.1;     // RLBench's spawn min_distance
// Where a top-down grasp on the table is comfortable for the arm: from its base, in metres.
constexpr double kMinReach = 0.32;
constexpr double kMaxReach = 0.7;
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

    // Eight blocks on the table around the platform, 0.1 m apart, inside the spawn region.
    const sim::Bounds region = sim::SpawnRegion();
    std::vector<sim::Vec3> placed;
    for (bool target : {true, false}) {
      for (int k = 0; k < kPerColour; ++k) {
        sim::Vec3 p;
        for (int tries = 0;; ++tries) {
          if (tries > 200) throw PlacementError("the blocks do not fit around the platform");
          const sim::Vec3 local(rng.Uniform(-kSpawnHalf, kSpawnHalf), rng.Uniform(-kSpawnHalf, kSpawnHalf), 0.0);
          p = e.ToWorld(local);
          p.z() = sim::TableGeometry::kTopZ + Half(e, Block(target, k)) + kSpawnLift;
          const sim::Vec3 from_robot = p - e.scene().options().robot_base;
          const double reach = std::hypot(from_robot.x(), from_robot.y());
          bool ok = local.norm() > kPlatformClear && p.x() >= region.min.x() && p.x() <= region.max.x() &&
                    p.y() >= region.min.y() && p.y() <= region.max.y() && reach > kMinReach && reach < kMaxReach;
          for (const sim::Vec3& q : placed) ok &= (p - q).norm() > kMinDistance;
          if (ok) break;
        }
        placed.push_back(p);
        e.PlaceFree(Block(target, k), p, parts::Yaw(rng.Uniform(-M_PI, M_PI)));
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
    for (int k = 0; k < Count(e.variation()); ++k) {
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
