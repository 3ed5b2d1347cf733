// reach_and_drag: pick up the stick and use it to drag the cube onto the target square of the
// named colour (RLBench's reach_and_drag, "drag stick"; the PerAct fork adds three distractor
// squares).
//
// Laid out as the fork's scene file has it, in the task base's frame (turned by any yaw, RLBench's
// default bounds): an 8 cm cube of 0.512 kg at (0.1065, -0.1505), turned by -1.396 rad; a stick
// 0.36 m long, 1.28 cm square, leaning from the table onto the cube's top edge (its foot towards
// +y, 17 degrees up); four 0.13 m squares at fixed places, the target 0.243 m from the cube towards
// the robot, (-0.137, -0.154), and the distractors at (0.088, 0.121), (0.088, -0.379) and
// (0.253, -0.153). The target is coloured colors[i], the distractors three other distinct colours
// drawn per episode (the fork's np.random.choice without replacement). Success: the cube detected
// in success0, a 0.1 m square 1 cm thick on the target.
//
// The expert grasps the stick top-down near its upper end (over the cube, as RLBench's waypoint1),
// lifts it, turns it across the way the cube must go, lowers it behind the cube so that the part
// still sloping down from the hand meets the cube's far side, and drags the cube onto the target,
// in two straight strokes (a long one sometimes has no straight joint path). Set-up and expert read
// the stick's and the cube's scale from the scene (COLOSSEUM's size factor scales both): the stick
// leans on the scaled cube's edge.
#include <algorithm>
#include <cmath>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

const sim::Vec3 kStickHalf(0.18, 0.0064, 0.0064);  // length along x
constexpr double kStickMass = 0.059;
constexpr double kCubeHalf = 0.04;
constexpr double kCubeMass = 0.512;
const sim::Vec3 kCubeAt(0.1065, -0.1505, 0.0);
constexpr double kCubeYaw = -1.396;
constexpr double kSquareHalf = 0.065;
constexpr double kSensorHalf = 0.05;  // success0
const char* kSquares[] = {"target", "distractor0", "distractor1", "distractor2"};
const sim::Vec3 kSquareAt[] = {{-0.1366, -0.1538, 0}, {0.0884, 0.1212, 0}, {0.0884, -0.3788, 0}, {0.2534, -0.1528, 0}};
// The leaning stick, from the scene file: its horizontal direction from the foot up to the cube,
// where it crosses the cube's top edge (in the cube's frame, in cube half sizes: on the face at
// local -x) and how much of it lies beyond that edge.
const sim::Vec3 kStickUp(-0.342, -0.940, 0.0);
constexpr double kEdgeAlong = 0.343;  // along the cube's local y, in half sizes
constexpr double kBeyondEdge = 0.082;
constexpr double kGraspFromEnd = 0.03;  // grasp point inside the upper end (waypoint1)
constexpr double kBehindGap = 0.015;    // between the cube and the stick, besides their half widths
constexpr double kFarEndClear = 0.006;  // the held stick's far end above the table while dragging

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
        parts::Box({.name = "stick_geom", .half = kStickHalf, .rgba = {0.55, 0.35, 0.17, 1}, .mass = kStickMass}));
    builder.AddBody(stick);
    builder.AddGraspable("stick");

    sim::Body cube;
    cube.name = "cube";
    cube.joints.push_back(sim::FreeJoint("cube_joint"));
    cube.geoms.push_back(parts::Box(
        {.name = "cube_geom", .half = sim::Vec3::Constant(kCubeHalf), .rgba = {0.2, 0.25, 0.3, 1}, .mass = kCubeMass}));
    builder.AddBody(cube);
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    const int v = e.variation();
    e.SetBodyColor("target", kColors[v].rgba());
    std::vector<int> others;
    for (int i = 0; i < static_cast<int>(kColors.size()); ++i) {
      if (i != v) others.push_back(i);
    }
    for (int k = 0; k < 3; ++k) {
      const auto pick = others.begin() + static_cast<long>(rng.Below(others.size()));
      e.SetBodyColor(kSquares[1 + k], kColors[*pick].rgba());
      others.erase(pick);
    }
    for (int k = 0; k < 4; ++k) e.PlaceStatic(kSquares[k], kSquareAt[k], sim::Quat::Identity());  // base frame

    const double a = Scale(e, "cube") * kCubeHalf, stick_scale = Scale(e, "stick");
    const sim::Quat cube_turn = parts::Yaw(kCubeYaw);
    e.PlaceFree("cube", e.ToWorld(kCubeAt + sim::Vec3(0, 0, a + parts::kRestGap)), e.ToWorld(cube_turn));
    // The stick from its foot on the table up over the cube's top edge: its centre line rises by
    // the cube's height over the part below the edge.
    const double r = stick_scale * kStickHalf.z(), length = stick_scale * 2 * kStickHalf.x();
    const double below = length - stick_scale * kBeyondEdge;
    const double pitch = std::asin(std::min(0.9, 2 * a / below));
    const sim::Vec3 up = kStickUp.normalized();
    const sim::Vec3 axis(up.x() * std::cos(pitch), up.y() * std::cos(pitch), std::sin(pitch));
    const sim::Vec3 edge = kCubeAt + cube_turn * sim::Vec3(-a, kEdgeAlong * a, 0) + sim::Vec3(0, 0, 2 * a + r + 0.001);
    const sim::Vec3 centre = edge - below * axis + 0.5 * length * axis;
    const sim::Quat along = parts::Yaw(std::atan2(up.y(), up.x())) * parts::AxisAngle(sim::Vec3::UnitY(), -pitch);
    e.PlaceFree("stick", e.ToWorld(centre), e.ToWorld(along));
    // A foot against the robot's base link would push the stick off the cube.
    parts::RequireReach(e, e.ToWorld(centre - 0.5 * length * axis), 0.25, 2.0);
    e.sim().Forward();
    for (const planner::KeyframeAction& k : Expert(e)) parts::RequireReach(e, k.position);
    // Keep the cube's way clear of the robot's base link.
    parts::RequireReach(e, e.BodyPose("target").position, 0.32);
  }

  ConditionPtr Success(const Episode&) const override {
    // RLBench's success0 sensor: the target square's 0.1 m side, 0.01 m thick about the table top.
    return Detected("cube", Volume{"target", sim::Vec3::Zero(), sim::Vec3(kSensorHalf, kSensorHalf, 0.005)});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const double a = Scale(e, "cube") * kCubeHalf, stick_scale = Scale(e, "stick");
    const double r = stick_scale * kStickHalf.z(), length = stick_scale * 2 * kStickHalf.x();
    const sim::Pose stick = e.BodyPose("stick");
    sim::Vec3 axis = stick.orientation * sim::Vec3::UnitX();
    if (axis.z() < 0) axis = -axis;  // from the foot up
    // Top-down near the upper end, fingers across the stick (tool x along it).
    const double from_centre = 0.5 * length - stick_scale * kGraspFromEnd;
    const sim::Vec3 grasp = stick.position + from_centre * axis;
    const sim::Vec3 h = sim::Vec3(axis.x(), axis.y(), 0).normalized();
    const double grasp_yaw = parts::SymmetricYaw(std::atan2(h.y(), h.x()));
    // Held, the stick slopes down from the hand towards its foot, by its pitch at the grasp.
    const double slope = std::atan2(axis.z(), std::hypot(axis.x(), axis.y()));
    const sim::Vec3 reach = -h;  // from the grasp towards the far end, horizontally
    const double far = (from_centre + 0.5 * length) * std::cos(slope);  // the far end, horizontally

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
    // The hand high enough that the far end clears the table; the stick meets the cube's far side
    // where it passes the cube's mid-height.
    const double table = sim::TableGeometry::kTopZ;
    const double hand = r + kFarEndClear + far * std::tan(slope);
    const double contact = std::clamp((hand - a) / std::max(std::tan(slope), 0.05), 0.05, std::max(0.05, far - 0.01));
    const double behind = a + r + kBehindGap;  // cube centre to the stick's line
    sim::Vec3 start = cube - behind * dir - contact * held;
    sim::Vec3 end = target - behind * dir - contact * held;
    start.z() = end.z() = table + hand;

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

 private:
  static double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }
};

}  // namespace

std::unique_ptr<Task> Make_reach_and_drag() { return std::make_unique<ReachAndDrag>(); }

}  // namespace mjbench::tasks
