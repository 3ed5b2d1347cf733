// slide_block_to_color_target: push the block onto the target square of the named colour
// (FORK rlbench/tasks/slide_block_to_color_target.py, new in the PerAct fork).
//
// A block sits between four flat coloured squares, one on each side of it. The four variations
// name the target colour in the fork's code order green, blue, pink, yellow (the paper text says
// red instead of green; the code is what PerAct's data used). Success: the block's origin is
// inside the chosen square's detection volume.
//
// The expert closes the gripper, lowers it behind the block and pushes it through in one
// straight stroke.
#include <cmath>

#include "tasks/parts/geometry.h"
#include "tasks/parts/hand.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

struct TargetColor {
  const char* name;
  sim::Rgba rgba;
};
// Pink is not one of RLBench's named colours; the squares are coloured in the scene file there.
const TargetColor kTargets[] = {{"green", {0.0, 0.5, 0.0, 1}},
                                {"blue", {0.0, 0.0, 1.0, 1}},
                                {"pink", {1.0, 0.55, 0.75, 1}},
                                {"yellow", {1.0, 1.0, 0.0, 1}}};
constexpr int kTargetCount = 4;

const sim::Vec3 kBlockHalf(0.03, 0.03, 0.02);  // wide and low, so a push does not tip it
constexpr double kTargetHalf = 0.045;          // the squares' half side
constexpr double kTargetDistance = 0.16;       // block to square centre
constexpr double kToolHeight = 0.02;           // tool point above the table while pushing
constexpr double kClearance = 0.025;           // gap behind the block before the push

std::string Target(int k) { return "target" + std::to_string(k); }

// The square's direction from the block, in the task base frame.
sim::Vec3 TargetDirection(int k) {
  const double a = k * M_PI / 2;
  return sim::Vec3(std::cos(a), std::sin(a), 0);
}

class SlideBlockToColorTarget : public Task {
 public:
  std::string name() const override { return "slide_block_to_color_target"; }
  int variation_count() const override { return kTargetCount; }
  ColosseumObjects colosseum_objects() const override {
    return {{"block"}, {"target0", "target1", "target2", "target3"}};
  }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string c = kTargets[variation].name;
    return {"slide the block to " + c + " target", "slide the block onto the " + c + " square",
            "push the block until it is sitting on top of the " + c + " target",
            "slide the block towards the " + c + " plane",
            "cover the " + c + " target with the block by pushing the block in its direction"};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    for (int k = 0; k < kTargetCount; ++k) {
      sim::Body t;
      t.name = Target(k);
      t.pos = kTargetDistance * TargetDirection(k);
      t.geoms.push_back(parts::VisualOnly(parts::Box({.name = Target(k) + "_geom",
                                                      .half = {kTargetHalf, kTargetHalf, 0.0005},
                                                      .pos = {0, 0, 0.0006},
                                                      .rgba = kTargets[k].rgba})));
      base.children.push_back(t);
    }
    sim::Body block;
    block.name = "block";
    block.joints.push_back(sim::FreeJoint("block_joint"));
    block.geoms.push_back(
        parts::Box({.name = "block_geom", .half = kBlockHalf, .rgba = {0.75, 0.12, 0.1, 1}, .mass = 0.1}));
    builder.AddBody(block);
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    const sim::Vec3 half = BlockHalf(e);  // as scaled (COLOSSEUM's size factor)
    const sim::Vec3 local(rng.Uniform(-0.02, 0.02), rng.Uniform(-0.02, 0.02), half.z() + parts::kRestGap);
    const double yaw = rng.Uniform(-0.15, 0.15);
    e.PlaceFree("block", e.ToWorld(local), e.ToWorld(sim::Quat(parts::Yaw(yaw))));
    const Push p = PlanPush(e.ToWorld(local), e.ToWorld(kTargetDistance * TargetDirection(e.variation())), half);
    parts::RequireReach(e, p.start);
    parts::RequireReach(e, p.end);
  }

  ConditionPtr Success(const Episode& e) const override {
    const Volume v{Target(e.variation()), sim::Vec3(0, 0, 0.03), sim::Vec3(kTargetHalf, kTargetHalf, 0.03)};
    return Detected("block", v);
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const Push p = PlanPush(e.BodyPose("block").position, e.BodyPose(Target(e.variation())).position, BlockHalf(e));
    return {Keyframe(p.start + sim::Vec3(0, 0, 0.1), p.orientation, false),
            Keyframe(p.start, p.orientation, false, true), Keyframe(p.end, p.orientation, false, true)};
  }

 private:
  struct Push {
    sim::Vec3 start, end;
    sim::Quat orientation;
  };
  // One straight push that carries the block's centre onto the target's.
  static sim::Vec3 BlockHalf(const Episode& e) { return e.scene().BodyScale(e.scene().BodyId("block")) * kBlockHalf; }
  static Push PlanPush(const sim::Vec3& block, const sim::Vec3& target, const sim::Vec3& block_half) {
    sim::Vec3 dir = target - block;
    dir.z() = 0;
    dir.normalize();
    Push p;
    // Tool x along the push, so the closed fingers meet the block with their wide side.
    p.orientation = TopDownGrasp(parts::SymmetricYaw(std::atan2(dir.y(), dir.x())));
    const double behind = block_half.x() + parts::kClosedFingerHalfDepth;
    p.start = block - (behind + kClearance) * dir;
    p.end = target - behind * dir;
    p.start.z() = p.end.z() = sim::TableGeometry::kTopZ + kToolHeight;
    return p;
  }
};

}  // namespace

std::unique_ptr<Task> Make_slide_block_to_color_target() { return std::make_unique<SlideBlockToColorTarget>(); }

}  // namespace mjbench::tasks
