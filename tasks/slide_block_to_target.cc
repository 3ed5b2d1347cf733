// slide_block_to_target: push the block onto the green target square (COLOSSEUM's task file,
// which is RLBench's rlbench/tasks/slide_block_to_target.py with its dense reward and low-dim state
// dropped; neither exists here, so nothing differs from RLBench).
//
// Laid out as RLBench's scene file has it, in the task base's frame (which the episode places and
// turns by any yaw, RLBench's default bounds): the block, a 5.63 cm cube of 0.356 kg, stands at
// (0.025, -0.025) and the green 0.1 m target square lies at (0.025, 0.15), 0.175 m to its +y.
// Nothing is sampled. One variation; RLBench's five templates. Success: the block is detected by
// the file's `success` sensor, a 1 cm cube standing on the target's centre (z 0.001-0.011): the
// block's centre must end within 3.3 cm of the target's along both axes.
//
// The expert follows the file's two waypoints: closed fingers lowered behind the block
// (waypoint0, 7.4 cm from its face) and a straight push along +y (waypoint1). Three keyframes, not
// two: the hand is lowered from above waypoint0 (as slide_block_to_color_target's pushes, which
// share tasks/parts/push_block.h). Where it differs:
// - The push ends where the block's centre lands on the sensor (tool point at y 0.112), 3.3 cm
//   before the file's waypoint1 (y 0.145): with the closed fingers' 2 cm depth that stop leaves the
//   block's back face on the sensor's far edge (block from y 0.155, sensor to 0.155), so success
//   would hang on faces that only touch.
// - The push runs with the tool point 2 cm above the table throughout; the file's waypoint1 is
//   8 mm above it, which puts the fingertips 5 mm into the table.
// - The fingers open along the push, a quarter turn from the file's waypoints (push_block.h says
//   why), and the block's contacts have a friction of 0.7 (MuJoCo 2.2: push_block.h).
#include "tasks/parts/push_block.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

const sim::Vec3 kTargetAt(0.025, 0.15, 0);           // in the task base's frame
const sim::Rgba kTargetGreen = {0.0, 0.68, 0.0, 1};  // the scene file's colour
const sim::Rgba kBlockRed = {1.0, 0.0, 0.0, 1};      // the scene file's colour
constexpr double kClearance = 0.074;                 // from the block's face to the fingers before the push (waypoint0)
// RLBench's `success` sensor: a 1 cm cube on the target, from 1 mm to 11 mm above the table.
const sim::Vec3 kSensorCentre(0, 0, 0.006);  // in the target's frame
const sim::Vec3 kSensorHalf = sim::Vec3::Constant(0.005);

class SlideBlockToTarget : public Task {
 public:
  std::string name() const override { return "slide_block_to_target"; }
  int variation_count() const override { return 1; }
  ColosseumObjects colosseum_objects() const override { return {{"block"}, {}}; }

  std::vector<std::string> Instructions(int) const override {
    return {"slide the block to target", "slide the block onto the target",
            "push the block until it is sitting on top of the target", "slide the block towards the green target",
            "cover the target with the block by pushing the block in its direction"};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    base.children.push_back(parts::TargetSquare("target", kTargetAt, kTargetGreen));
    builder.AddBody(parts::PushBlockBody(kBlockRed));
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    const sim::Vec3 at = parts::PlacePushBlock(e);
    for (const planner::KeyframeAction& k : Push(e, at)) parts::RequireReach(e, k.position);
  }

  ConditionPtr Success(const Episode&) const override {
    return Detected("block", Volume{"target", kSensorCentre, kSensorHalf});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    return Push(e, e.BodyPose("block").position);
  }

 private:
  // One stroke along +y that leaves the block's centre on the target's.
  static std::vector<planner::KeyframeAction> Push(const Episode& e, const sim::Vec3& block) {
    const sim::Vec3 half = parts::PushBlockHalf(e);
    const parts::PushStroke stroke{sim::Vec3::UnitY(), parts::PushStopForBlockCentre(kTargetAt.y(), half)};
    return parts::PushKeyframes(e, block, half, {stroke}, kClearance);
  }
};

}  // namespace

std::unique_ptr<Task> Make_slide_block_to_target() { return std::make_unique<SlideBlockToTarget>(); }

}  // namespace mjbench::tasks
