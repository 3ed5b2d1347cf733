// slide_block_to_color_target: push the block onto the target square of the named colour
// (FORK rlbench/tasks/slide_block_to_color_target.py, new in the PerAct fork).
//
// Laid out as the fork's scene file has it, in the task base's frame (which the episode places and
// turns by any yaw, RLBench's default bounds): the block, a 5.63 cm cube of 0.356 kg, stands at
// (0.025, -0.025); four 0.1 m target squares lie at fixed places around it, green (0.025, 0.15),
// blue (0.225, 0.075), pink (0.025, -0.30) and yellow (-0.219, -0.129). Nothing else is sampled.
// Green and pink are straight pushes; blue and yellow are L-shaped (along x, then along y). The
// four variations name the target colour in the fork's code order green, blue, pink, yellow (the
// paper text says red instead of green; the code is what PerAct's data used). Success: the block
// is detected in the chosen square's sensor, a 0.1 m cube standing on it (success1-4).
//
// The expert follows the scene file's push paths (point1a-4e): closed fingers lowered behind the
// block, a push along one axis, and for the L-shaped ones a lift, a move round to the block's other
// side and a second push. Where each push ends along its axis is the file's; across it, the push
// goes through the block's centre. RLBench moves round low (point2c to point2d); here the hand,
// 0.2 m across, would sweep over the block, so it lifts first: 7 keyframes for an L, not 6.
//
// Where MuJoCo forces a difference: the block's contacts have a friction of 0.7 (tasks/parts/
// push_block.h, shared with slide_block_to_target, says why).
#include "tasks/parts/push_block.h"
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

const sim::Vec3 kTargetAt[kTargetCount] = {{0.025, 0.15, 0}, {0.225, 0.075, 0}, {0.025, -0.30, 0}, {-0.219, -0.129, 0}};
constexpr double kClearance = 0.045;  // from the block's face to the fingers before a push (point1a: 4.9 cm)

std::string Target(int k) { return "target" + std::to_string(k); }

// The pushes of the scene file's paths, in the task base's frame.
std::vector<parts::PushStroke> Strokes(int variation) {
  const sim::Vec3 x = sim::Vec3::UnitX(), y = sim::Vec3::UnitY();
  switch (variation) {
    case 0:
      return {{y, 0.145}};  // point1a -> point1b
    case 1:
      return {{x, 0.1785}, {y, 0.07}};  // point2a -> 2b, back to 2c, round to 2d -> 2e
    case 2:
      return {{-y, 0.295}};  // point3a -> 3b (stop along -y: y = -0.295)
    default:
      return {{-x, 0.1725}, {-y, 0.124}};  // point4a -> 4b, back to 4c, round to 4d -> 4e
  }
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
    for (int k = 0; k < kTargetCount; ++k)
      base.children.push_back(parts::TargetSquare(Target(k), kTargetAt[k], kTargets[k].rgba));
    builder.AddBody(parts::PushBlockBody({0.75, 0.12, 0.1, 1}));
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    const sim::Vec3 at = parts::PlacePushBlock(e);
    for (const planner::KeyframeAction& k : Pushes(e, at, parts::PushBlockHalf(e))) parts::RequireReach(e, k.position);
  }

  ConditionPtr Success(const Episode& e) const override {
    // RLBench's success%d sensors: a 0.1 m cube standing on each target square.
    const Volume v{Target(e.variation()), sim::Vec3(0, 0, 0.05), sim::Vec3(0.05, 0.05, 0.05)};
    return Detected("block", v);
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    return Pushes(e, e.BodyPose("block").position, parts::PushBlockHalf(e));
  }

 private:
  static std::vector<planner::KeyframeAction> Pushes(const Episode& e, const sim::Vec3& block, const sim::Vec3& half) {
    return parts::PushKeyframes(e, block, half, Strokes(e.variation()), kClearance);
  }
};

}  // namespace

std::unique_ptr<Task> Make_slide_block_to_color_target() { return std::make_unique<SlideBlockToColorTarget>(); }

}  // namespace mjbench::tasks
