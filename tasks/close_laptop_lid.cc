// close_laptop_lid: close the lid of the laptop that stands open on its holder. COLOSSEUM's
// close_laptop_lid (colosseum/rlbench/tasks/close_laptop_lid.py in COLOSSEUM's repository), the
// same as RLBench's but for the reset below.
//
// Success: the lid's hinge turned by more than 1.79 rad from where the episode set it (COLOSSEUM
// and RLBench: JointCondition(joint, 1.79)). The lid lies flat on the base at 1.793 rad and rests
// on it at 1.798 (its underside 1.3 mm above the base's top at the hinge), so only a lid that has
// come down onto the keyboard counts: one held 2 mm above it at its front edge does not.
//
// Laid out as RLBench's scene file has it, in the task base's frame (any base yaw in [-3.14, 3.14],
// RLBench's default): the holder, a 0.4 x 0.3 x 0.1 m block, stands at (-0.014, -0.074); the
// laptop's base, a 0.347 x 0.253 x 0.0154 m slab, lies on it at (-0.029, -0.093); the 0.34 x 0.245
// x 0.001 m lid (83 g, the file's) hangs on a hinge about the base's +x at (-0.03, 0.033), level
// with the base's top, along the laptop's back edge. At joint 0, its lower stop, the lid stands
// open, leaning 12.75 degrees back (towards +y); turning the joint up folds it forwards over the
// top onto the base (the range is the file's [0, 1.8326] rad). The screen faces -y, the keyboard
// lies on the base's top; both are decoration (RLBench's visuals are meshes of 2 and 409 parts).
//
// The expert follows the file's waypoints with the gripper open, as RLBench's does: waypoint0
// puts the fingers astride the lid's top edge (the tool point 4 mm below the edge and 2.4 mm
// behind the lid, the fingers opening across it, pointing down), then waypoint1, a path of 11
// points on a circle of 0.2435 m about the hinge with the tool pointing at the hinge, carries the
// lid over the top: the rear finger pushes it past upright, where it tips onto the front finger
// and rides down on it. The expert stops at the path's points 3, 6 and 8 (each a keyframe: the
// arm moves in straight lines between them, at most 8 mm inside the circle) and then backs the
// hand 5 cm straight out along the tool's axis (RLBench's waypoint3 backs out 5 cm from
// waypoint2): the fingers slide off the lid's edge and the lid falls the last 13 degrees onto the
// base by its own weight.
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - COLOSSEUM's init_episode sets the lid's joint back to its saved position every episode;
//   RLBench's does not (its scene is reloaded instead). Here every reset sets it to 0, which is
//   both.
// - The holder and the laptop's base are static. In RLBench both are dynamic (12 kg and 1.35 kg)
//   but nothing in the task moves them: the expert only touches the 83 g lid. A free slab resting
//   on a free block would invite MuJoCo 2.2's deep box-box contacts (tasks/README.md). The base
//   lies on the holder's top (1.7 mm higher than in the file, where it overlaps the holder by
//   0.7 mm), and the lid's hinge with it.
// - The expert's path stops at the file's point 8 rather than running on to waypoint2 (point 10,
//   the lid flat, the tool pointing along the base at the lid's edge): there the front finger,
//   4 cm below the tool's axis, would be inside the laptop's base and the holder, which in
//   RLBench the arm pushes through or shoves aside. From point 8 the lid, on the front finger,
//   is 13 degrees above the base and falls the rest of the way.
// - The hand may be turned half a turn about the tool's axis from the file's (the gripper is
//   symmetric): of the two, the expert takes the one whose wrist is nearer the middle of its
//   range, so that the base can turn either way.
// - RLBench drops the task base anywhere on its workspace and retries placements whose waypoints
//   the arm cannot reach; here the base is drawn where the laptop stands in front of the robot on
//   the table, and a placement whose waypoints are out of comfortable reach, or where a corner of
//   the laptop comes within 0.25 m of the robot's base (there the lid came down on the robot's
//   base), is drawn again.
// - The lid's contacts are stiff (the charger's, parts/charger_socket.h): with MuJoCo's defaults
//   its edge sank 7.5 mm into the base as it landed.
// - COLOSSEUM's MO_Size scales the holder and the laptop's base by one draw, each about its own
//   centre, and both fall onto what is below them; here the holder is scaled about the middle of
//   its underside with the laptop on it (perturbations/task_factors.cc), so the laptop's offset from the
//   holder's centre scales too (at most 6 mm at scale 0.75).
#include <array>
#include <cmath>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;

// The scene file's parts, in the task base's frame (metres; z up from the table).
const sim::Vec3 kHolderAt(-0.014, -0.074, 0.0);  // the middle of the holder's underside
const sim::Vec3 kHolderHalf(0.2, 0.15, 0.05);
const sim::Vec3 kBaseAt(-0.029, -0.093, 0.0);  // the laptop's base: its centre, over the table
const sim::Vec3 kBaseHalf(0.173625, 0.1265, 0.00769);
const sim::Vec3 kHingeAt(-0.03, 0.033, 0.0);  // the lid's hinge, along x
// The hinge above the base's top: 1.31 mm (the file's 0.115 - 0.11369).
constexpr double kHingeAboveBase = 0.00131;
// The lid: 0.34 x 0.245 x 0.001 m, 83.3 g, leaning back from upright by kLean at joint 0.
const sim::Vec3 kLidHalf(0.17, 0.0005, 0.1225);
// Its centre in the lid's frame (origin on the hinge axis, z up the lid, y out of its back).
const sim::Vec3 kLidCentre(0.003, 0.00045, 0.1246);
constexpr double kLidMass = 0.0833;
constexpr double kLean = 0.2225;        // rad, the file's lid at joint 0
constexpr double kJointMax = 1.832596;  // the file's joint_max

constexpr sim::Rgba kHolderColor = {0.31, 0.19, 0.15, 1.0};  // the file's laptop_holder
constexpr sim::Rgba kShellColor = {0.6, 0.6, 0.6, 1.0};      // the visuals' untextured parts
constexpr sim::Rgba kScreenColor = {0.08, 0.09, 0.11, 1.0};
constexpr sim::Rgba kKeyboardColor = {0.2, 0.2, 0.22, 1.0};

// The file's tool points on waypoint1, in the task base's frame but relative to the hinge (y, z),
// and where the tool's z axis points (in the base's y-z plane; its x axis is the base's -x).
constexpr double kToolX = -0.039;  // every point of the path, across the laptop
struct PathPoint {
  double y, z;    // tool point
  double zy, zz;  // tool z
};
constexpr PathPoint kWaypoint0 = {0.056, 0.237, -0.1443, -0.9895};  // point 0
constexpr std::array<PathPoint, 3> kArc = {{
    {-0.070, 0.23325, 0.2875, -0.9578},   // point 3
    {-0.17725, 0.167, 0.7278, -0.6858},   // point 6
    {-0.22367, 0.0963, 0.9185, -0.3955},  // point 8
}};
constexpr double kBackOut = 0.05;  // RLBench's waypoint3, from waypoint2
// Horizontal distance every corner of the laptop's base keeps from the robot's base.
constexpr double kClearOfRobot = 0.25;

std::string Holder() { return "laptop_holder"; }

double Scale(const Episode& e) { return e.scene().BodyScale(e.scene().BodyId(Holder())); }

class CloseLaptopLid : public Task {
 public:
  std::string name() const override { return "close_laptop_lid"; }
  int variation_count() const override { return 1; }

  std::vector<std::string> Instructions(int) const override {
    return {"close laptop lid", "close the laptop", "shut the laptop lid"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-3.14, 3.14}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.10, -0.15, sim::TableGeometry::kTopZ), sim::Vec3(0.32, 0.15, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override { return {{"laptop_base", "laptop_lid", Holder()}, {}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    (void)builder;
    sim::Body holder;
    holder.name = Holder();
    holder.pos = kHolderAt;
    holder.geoms.push_back(Box(
        {.name = "laptop_holder_block", .half = kHolderHalf, .pos = {0, 0, kHolderHalf.z()}, .rgba = kHolderColor}));

    // The laptop's base, on the holder's top; its frame at the slab's centre.
    sim::Body laptop;
    laptop.name = "laptop_base";
    laptop.pos = kBaseAt - kHolderAt + sim::Vec3(0, 0, 2 * kHolderHalf.z() + kBaseHalf.z());
    laptop.geoms.push_back(Box({.name = "laptop_base_slab", .half = kBaseHalf, .rgba = kShellColor}));
    // The keyboard, a 0.5 mm plate on the base's top towards the hinge (the lid closes 1.3 mm above).
    laptop.geoms.push_back(parts::VisualOnly(Box({.name = "laptop_keyboard",
                                                  .half = {0.1575, 0.06, 0.00025},
                                                  .pos = {0, 0.04, kBaseHalf.z() + 0.00025},
                                                  .rgba = kKeyboardColor})));

    // The lid: its frame on the hinge axis, turned back by kLean about x, so that its z runs up
    // the lid and its y out of the lid's back at joint 0.
    sim::Body lid;
    lid.name = "laptop_lid";
    lid.pos = kHingeAt - kBaseAt + sim::Vec3(0, 0, kBaseHalf.z() + kHingeAboveBase);
    lid.quat = parts::AxisAngle(sim::Vec3::UnitX(), -kLean);
    // Positive folds the lid forwards (towards -y) onto the base. A little damping: the lid swings
    // freely (RLBench's motor holds it with at most 1e-5 N m) but does not ring on landing.
    lid.joints.push_back(sim::Joint{.name = "laptop_lid_joint",
                                    .type = sim::JointType::kHinge,
                                    .axis = sim::Vec3::UnitX(),
                                    .range = std::array<double, 2>{0.0, kJointMax},
                                    .damping = 0.002,
                                    .armature = 0.0005});
    sim::Geom panel =
        Box({.name = "laptop_lid_panel", .half = kLidHalf, .pos = kLidCentre, .rgba = kShellColor, .mass = kLidMass});
    // Stiff contacts (those of the charger, parts/charger_socket.h): with MuJoCo's defaults the
    // falling lid's edge sank 7.5 mm into the base as it landed.
    panel.solref = "0.004 1";
    panel.solimp = "0.99 0.99 0.001";
    panel.priority = 1;
    lid.geoms.push_back(panel);
    // The screen, on the lid's front (-y) face.
    lid.geoms.push_back(parts::VisualOnly(Box({.name = "laptop_screen",
                                               .half = {0.14, 0.0002, 0.09},
                                               .pos = kLidCentre + sim::Vec3(0, -kLidHalf.y() - 0.0002, 0.006),
                                               .rgba = kScreenColor})));
    laptop.children.push_back(lid);
    holder.children.push_back(laptop);
    base.children.push_back(holder);
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    // COLOSSEUM's init_episode: the lid back to its saved position, standing open.
    e.SetJoint("laptop_lid_joint", 0.0);
    for (const sim::Vec3& p : ToolPoints(e)) parts::RequireReach(e, p, 0.3, 0.75);
    // The lid folds down over the laptop's base: none of it may come near the robot's own base
    // (where the laptop's corner came within 0.2 m of it, the lid landed on the robot's base).
    const double s = Scale(e);
    for (const double x : {-1.0, 1.0}) {
      for (const double y : {-1.0, 1.0}) {
        const sim::Vec3 corner =
            e.ToWorld(s * (kBaseAt - kHolderAt + sim::Vec3(x * kBaseHalf.x(), y * kBaseHalf.y(), 0)) + kHolderAt);
        sim::Vec3 d = corner - e.scene().options().robot_base;
        d.z() = 0;
        if (d.norm() < kClearOfRobot) throw PlacementError("the laptop is too close to the robot's base");
      }
    }
  }

  ConditionPtr Success(const Episode&) const override { return JointMoved("laptop_lid_joint", 1.79); }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const std::vector<sim::Vec3> points = ToolPoints(e);
    const double turn = HalfTurn(e, points.front()) ? M_PI : 0.0;
    std::vector<planner::KeyframeAction> keys;
    keys.push_back(Keyframe(points[0], Orientation(e, kWaypoint0, turn), true));
    for (size_t i = 0; i < kArc.size(); ++i)
      keys.push_back(Keyframe(points[i + 1], Orientation(e, kArc[i], turn), true, true));
    // Straight out along the tool's axis, off the lid's edge.
    const sim::Quat last = Orientation(e, kArc.back(), turn);
    keys.push_back(Keyframe(points.back() - kBackOut * Scale(e) * (last * sim::Vec3::UnitZ()), last, true, true));
    return keys;
  }

 private:
  // The hinge's world position (the lid's frame origin).
  static sim::Vec3 Hinge(const Episode& e) { return e.BodyPose("laptop_lid").position; }

  static sim::Vec3 ToolPoint(const Episode& e, const PathPoint& p) {
    return Hinge(e) + e.base().orientation * (Scale(e) * sim::Vec3(kToolX - kHingeAt.x(), p.y, p.z));
  }

  // waypoint0 and the arc's points, in world coordinates.
  static std::vector<sim::Vec3> ToolPoints(const Episode& e) {
    std::vector<sim::Vec3> out = {ToolPoint(e, kWaypoint0)};
    for (const PathPoint& p : kArc) out.push_back(ToolPoint(e, p));
    return out;
  }

  // The file's tool orientation at a path point (x along the base's -x), turned by `turn` about
  // the tool's z.
  static sim::Quat Orientation(const Episode& e, const PathPoint& p, double turn) {
    const sim::Vec3 z(0, p.zy, p.zz);
    const sim::Vec3 x(-1, 0, 0);
    const sim::Quat file = parts::FromAxes(x, z.cross(x), z);
    return (e.base().orientation * file * parts::AxisAngle(sim::Vec3::UnitZ(), turn)).normalized();
  }

  // Whether the hand turned half a turn keeps the wrist nearer the middle of its range at
  // waypoint0 (a top-down pose: the file's tool yaw there is the base's).
  static bool HalfTurn(const Episode& e, const sim::Vec3& at) {
    const double yaw = e.base_yaw();
    return std::abs(parts::WristEstimate(e, at, parts::WrapAngle(yaw + M_PI))) <
           std::abs(parts::WristEstimate(e, at, yaw));
  }
};

}  // namespace

std::unique_ptr<Task> Make_close_laptop_lid() { return std::make_unique<CloseLaptopLid>(); }

}  // namespace mjbench::tasks
