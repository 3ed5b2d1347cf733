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
// Where MuJoCo forces a difference: the block's contacts have a friction of 0.7 (the block's geom
// takes priority). With MuJoCo's default of 1 the cube, pushed by the fingers' 5 cm tall faces,
// tips forward onto its front edge (measured: 14 degrees) and is carried rather than slid; at 0.5
// it slides on by a centimetre after the push, and the second stroke of an L misses it.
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

const sim::Vec3 kBlockHalf = sim::Vec3::Constant(0.05625 / 2);
constexpr double kBlockMass = 0.356;
const sim::Vec3 kBlockAt(0.025, -0.025, 0.0);  // in the task base's frame
constexpr double kTargetHalf = 0.05;
const sim::Vec3 kTargetAt[kTargetCount] = {{0.025, 0.15, 0}, {0.225, 0.075, 0}, {0.025, -0.30, 0}, {-0.219, -0.129, 0}};
constexpr double kToolHeight = 0.02;  // tool point above the table while pushing
constexpr double kClearance = 0.045;  // from the block's face to the fingers before a push (point1a: 4.9 cm)
constexpr double kLift = 0.1;         // above a push's start, and after the first push of an L
constexpr double kBlockFriction = 0.7;

std::string Target(int k) { return "target" + std::to_string(k); }

// One push of the scene file's paths, in the task base's frame: its direction (an axis) and where
// along that axis the tool point stops.
struct Stroke {
  sim::Vec3 direction;
  double stop;
};
std::vector<Stroke> Strokes(int variation) {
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
    for (int k = 0; k < kTargetCount; ++k) {
      sim::Body t;
      t.name = Target(k);
      t.pos = kTargetAt[k];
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
        parts::Box({.name = "block_geom", .half = kBlockHalf, .rgba = {0.75, 0.12, 0.1, 1}, .mass = kBlockMass}));
    builder.AddBody(block);
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    const sim::Vec3 half = BlockHalf(e);  // as scaled (COLOSSEUM's size factor)
    const sim::Vec3 at = e.ToWorld(kBlockAt + sim::Vec3(0, 0, half.z() + parts::kRestGap));
    e.PlaceFree("block", at, e.ToWorld(sim::Quat::Identity()));
    const int geom = e.scene().GeomId("block_geom");
    const mjModel* m = e.scene().model();
    e.scene().SetGeomFriction(
        geom, sim::Vec3(kBlockFriction, m->geom_friction[3 * geom + 1], m->geom_friction[3 * geom + 2]));
    e.scene().SetGeomPriority(geom, 1);
    for (const planner::KeyframeAction& k : Pushes(e, at, half)) parts::RequireReach(e, k.position);
  }

  ConditionPtr Success(const Episode& e) const override {
    // RLBench's success%d sensors: a 0.1 m cube standing on each target square.
    const Volume v{Target(e.variation()), sim::Vec3(0, 0, 0.05), sim::Vec3(0.05, 0.05, 0.05)};
    return Detected("block", v);
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    return Pushes(e, e.BodyPose("block").position, BlockHalf(e));
  }

 private:
  static sim::Vec3 BlockHalf(const Episode& e) { return e.scene().BodyScale(e.scene().BodyId("block")) * kBlockHalf; }

  // The keyframes of the variation's strokes for a block at `block` (world): per stroke, above its
  // start, its start and its stop (these two ignoring collisions: the fingers touch the block),
  // with a lift between two strokes. Worked out in the task base's frame.
  static std::vector<planner::KeyframeAction> Pushes(const Episode& e, const sim::Vec3& block, const sim::Vec3& half) {
    const sim::Vec3 to_base = e.base().orientation.conjugate() * (block - e.base().position);
    sim::Vec3 at(to_base.x(), to_base.y(), kToolHeight);  // the block's centre at tool height
    const double behind = half.x() + parts::kClosedFingerHalfDepth;
    std::vector<planner::KeyframeAction> out;
    const std::vector<Stroke> strokes = Strokes(e.variation());
    for (size_t i = 0; i < strokes.size(); ++i) {
      const sim::Vec3& d = strokes[i].direction;
      // The fingers' opening direction (tool y) along the push: turned the other way, the closed
      // fingers drove the block sideways by up to 5 cm over a 15 cm push (measured; 1.5 cm so).
      const sim::Vec3 d_world = e.base().orientation * d;
      const sim::Quat down = TopDownGrasp(parts::SymmetricYaw(std::atan2(d_world.y(), d_world.x()) + M_PI / 2));
      const sim::Vec3 start = at - (behind + kClearance) * d;
      // The stop along d; across d, the line through the block's centre.
      const sim::Vec3 stop = at + (strokes[i].stop - d.dot(at)) * d;
      const sim::Vec3 lift(0, 0, kLift);
      out.push_back(Keyframe(e.ToWorld(start + lift), down, false));
      out.push_back(Keyframe(e.ToWorld(start), down, false, true));
      out.push_back(Keyframe(e.ToWorld(stop), down, false, true));
      if (i + 1 < strokes.size()) out.push_back(Keyframe(e.ToWorld(stop + lift), down, false, true));
      at = stop + behind * d;  // where the block is left
    }
    return out;
  }
};

}  // namespace

std::unique_ptr<Task> Make_slide_block_to_color_target() { return std::make_unique<SlideBlockToColorTarget>(); }

}  // namespace mjbench::tasks
