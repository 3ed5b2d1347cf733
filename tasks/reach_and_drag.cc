// reach_and_drag: pick up the stick and use it to drag the cube onto the target square of the
// named colour (RLBench's reach_and_drag, "drag stick"; the PerAct fork adds three distractor
// squares).
//
// A stick lies on the table next to a cube; four flat squares lie around the cube, the target of
// colour colors[i] and three distractors of colours colors[(i + 5 .. 7) % 20]. Success: the cube's
// origin is inside the target's detection volume.
//
// The expert grasps the stick near one end, turns it across the way the cube must go, lowers it
// behind the cube and drags the cube onto the target with the stick's far part, in two
// straight strokes (a long one sometimes has no straight joint path). Set-up and expert read the
// stick's and the cube's scale from the scene (COLOSSEUM's size factor scales both).
#include <algorithm>
#include <cmath>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

const sim::Vec3 kStickHalf(0.15, 0.01, 0.014);  // length along x
constexpr double kCubeHalf = 0.025;
constexpr double kSquareHalf = 0.05;
constexpr double kSquareDistance = 0.2;     // cube to square centre
constexpr double kGraspFromEnd = 0.04;      // grasp point inside the stick's end
constexpr double kContactFromGrasp = 0.16;  // where along the stick it meets the cube
constexpr double kBehindGap = 0.015;        // between the cube and the stick, besides their half widths
constexpr double kToolHeight = 0.02;        // tool point above the table when grasping
constexpr double kLift = 0.004;             // the held stick clears the table by this much
const char* kSquares[] = {"target", "distractor0", "distractor1", "distractor2"};
// Square directions from the cube in the base frame (the stick lies on the free +x side).
constexpr double kSlotAngles[] = {0.5 * M_PI, 0.75 * M_PI, M_PI, 1.25 * M_PI, 1.5 * M_PI};

class ReachAndDrag : public Task {
 public:
  std::string name() const override { return "reach_and_drag"; }
  ColosseumObjects colosseum_objects() const override { return {{"stick", "cube"}, {"target"}}; }
  int variation_count() const override { return static_cast<int>(kColors.size()); }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string c = kColors[variation].name;
    return {"use the stick to drag the cube onto the " + c + " target",
            "pick up the stick and use it to push or pull the cube onto the " + c + " target",
            "drag the block towards the " + c + " square on the table top",
            "grasping the stick by one end, pick it up and use the its other end to move the block onto the " + c +
                " target"};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    for (const char* name : kSquares) {
      sim::Body s;
      s.name = name;
      s.geoms.push_back(parts::VisualOnly(parts::Box({.name = std::string(name) + "_geom",
                                                      .half = {kSquareHalf, kSquareHalf, 0.0005},
                                                      .pos = {0, 0, 0.0006},
                                                      .rgba = {1, 1, 1, 1}})));
      base.children.push_back(s);
    }
    sim::Body stick;
    stick.name = "stick";
    stick.joints.push_back(sim::FreeJoint("stick_joint"));
    stick.geoms.push_back(
        parts::Box({.name = "stick_geom", .half = kStickHalf, .rgba = {0.55, 0.35, 0.17, 1}, .mass = 0.1}));
    builder.AddBody(stick);
    builder.AddGraspable("stick");

    sim::Body cube;
    cube.name = "cube";
    cube.joints.push_back(sim::FreeJoint("cube_joint"));
    cube.geoms.push_back(parts::Box(
        {.name = "cube_geom", .half = sim::Vec3::Constant(kCubeHalf), .rgba = {0.2, 0.25, 0.3, 1}, .mass = 0.1}));
    builder.AddBody(cube);
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    const int v = e.variation();
    e.SetBodyColor("target", kColors[v].rgba());
    for (int k = 0; k < 3; ++k) e.SetBodyColor(kSquares[1 + k], kColors[(v + 5 + k) % kColors.size()].rgba());
    // The cube near the base origin, the squares on four of the five slots around it.
    const sim::Vec3 cube(rng.Uniform(-0.02, 0.02), rng.Uniform(-0.02, 0.02), 0.0);
    std::vector<int> slots = {0, 1, 2, 3, 4};
    for (int k = 0; k < 4; ++k) {
      const int pick = k + static_cast<int>(rng.Below(slots.size() - k));
      std::swap(slots[k], slots[pick]);
      const double a = kSlotAngles[slots[k]] + rng.Uniform(-0.1, 0.1);
      const sim::Vec3 p = cube + kSquareDistance * sim::Vec3(std::cos(a), std::sin(a), 0);
      e.PlaceStatic(kSquares[k], p, sim::Quat::Identity());  // in the task base's frame
    }
    const double cube_scale = e.scene().BodyScale(e.scene().BodyId("cube"));
    const double stick_scale = e.scene().BodyScale(e.scene().BodyId("stick"));
    e.PlaceFree("cube", e.ToWorld(sim::Vec3(cube.x(), cube.y(), cube_scale * kCubeHalf + parts::kRestGap)),
                e.ToWorld(parts::Yaw(rng.Uniform(-0.2, 0.2))));
    // The stick on the free side, roughly across the base's x axis.
    const sim::Vec3 stick(rng.Uniform(0.13, 0.17), rng.Uniform(-0.04, 0.04),
                          stick_scale * kStickHalf.z() + parts::kRestGap);
    e.PlaceFree("stick", e.ToWorld(stick), e.ToWorld(parts::Yaw(M_PI / 2 + rng.Uniform(-0.3, 0.3))));
    e.sim().Forward();
    for (const planner::KeyframeAction& k : Expert(e)) parts::RequireReach(e, k.position);
    // Keep the cube's way clear of the robot's base link.
    parts::RequireReach(e, e.BodyPose("target").position, 0.32);
  }

  ConditionPtr Success(const Episode&) const override {
    // RLBench's success0 sensor: the target square's 0.1 m side, 0.01 m thick about the table top.
    return Detected("cube", Volume{"target", sim::Vec3::Zero(), sim::Vec3(kSquareHalf, kSquareHalf, 0.005)});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const double cube_scale = e.scene().BodyScale(e.scene().BodyId("cube"));
    const double stick_scale = e.scene().BodyScale(e.scene().BodyId("stick"));
    const sim::Vec3 stick_half = stick_scale * kStickHalf;
    const sim::Pose stick = e.BodyPose("stick");
    const sim::Vec3 axis = stick.orientation * sim::Vec3::UnitX();
    // Grasp the end nearer the robot, fingers across the stick.
    const sim::Vec3 robot = e.scene().options().robot_base;
    const sim::Vec3 end_a = stick.position + (stick_half.x() - kGraspFromEnd) * axis;
    const sim::Vec3 end_b = stick.position - (stick_half.x() - kGraspFromEnd) * axis;
    sim::Vec3 grasp = (end_a - robot).head<2>().norm() < (end_b - robot).head<2>().norm() ? end_a : end_b;
    const double tool_height = std::min(kToolHeight, 2 * stick_half.z() - 0.004);  // below the stick's top
    grasp.z() = sim::TableGeometry::kTopZ + tool_height;
    sim::Vec3 reach = stick.position - grasp;  // from the grasp towards the far end
    reach.z() = 0;
    reach.normalize();
    const double grasp_yaw = parts::SymmetricYaw(std::atan2(axis.y(), axis.x()));

    // Drag direction, and the stick held across it: the hand turns so that `reach` ends up
    // along +-perp, whichever turn is smaller.
    const sim::Vec3 cube = e.BodyPose("cube").position;
    const sim::Vec3 target = e.BodyPose("target").position;
    sim::Vec3 dir = target - cube;
    dir.z() = 0;
    dir.normalize();
    const sim::Vec3 perp(-dir.y(), dir.x(), 0);
    const double reach_angle = std::atan2(reach.y(), reach.x());
    double best_turn = 0.0, best_yaw = 1e9;
    for (double s : {1.0, -1.0}) {
      const double turn = parts::WrapAngle(std::atan2(s * perp.y(), s * perp.x()) - reach_angle);
      const double yaw = parts::WrapAngle(grasp_yaw + turn);
      if (std::abs(yaw) < std::abs(best_yaw)) {
        best_yaw = yaw;
        best_turn = turn;
      }
    }
    const sim::Vec3 held = parts::Yaw(best_turn) * reach;  // the stick's direction while dragging
    const double z = sim::TableGeometry::kTopZ + tool_height + kLift;
    const double behind = cube_scale * kCubeHalf + stick_half.y() + kBehindGap;  // cube centre to the stick's line
    const double contact = stick_scale * kContactFromGrasp;
    sim::Vec3 start = cube - behind * dir - contact * held;
    sim::Vec3 end = target - behind * dir - contact * held;
    start.z() = end.z() = z;

    const sim::Quat g = TopDownGrasp(grasp_yaw), d = TopDownGrasp(best_yaw);
    const sim::Vec3 up(0, 0, 0.1);
    return {Keyframe(grasp + up, g, true),
            Keyframe(grasp, g, true, true),
            Keyframe(grasp, g, false, true),
            Keyframe(grasp + up, g, false, true),
            Keyframe(start + up, d, false),
            Keyframe(start, d, false, true),
            Keyframe(0.5 * (start + end), d, false, true),
            Keyframe(end, d, false, true)};
  }
};

}  // namespace

std::unique_ptr<Task> Make_reach_and_drag() { return std::make_unique<ReachAndDrag>(); }

}  // namespace mjbench::tasks
