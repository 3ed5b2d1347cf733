// close_box: close the lid of the box that stands open on the table. COLOSSEUM's close_box
// (colosseum/rlbench/tasks/close_box.py in COLOSSEUM's repository), the same as RLBench's but for
// the reset below.
//
// Success: the lid's hinge turned by more than 2.6 rad from where the episode set it (COLOSSEUM and
// RLBench: JointCondition(box_joint, 2.6)). The lid starts on its upper stop, 2.3649 rad, and its
// lower stop, where it lies shut, is 2.6180 rad away: only a lid within 0.018 rad (1 degree, 5 mm
// at its front edge) of shut counts.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw within +-pi/8, the
// task's bounds): the box, 0.36 x 0.26 x 0.15 m outside, stands centred at (-0.025, 0.1), its four
// 1 cm walls 0.15 m tall on a 1 mm bottom (the file's compound of five boxes, its underside 2.5 mm
// below the table's top as in the file). The 0.268 x 0.35 x 0.01 m lid (0.938 kg, the file's)
// hangs on box_joint, a hinge about +x at (-0.025, -0.023, 0.149) along the top of the box's -y
// wall, range [-0.2531, 2.3649] rad. At joint 0 the lid leans 15 degrees up from the box's top;
// at the lower stop it lies shut, 0.3-2.4 mm above the walls; at the upper stop (the file's saved
// position) it stands open, leaning out over the -y side (the robot's right) 29.5 degrees above
// the horizontal, held there by its weight.
//
// The expert follows the file's waypoints with the gripper open, as RLBench's does: waypoint0, 9.8
// cm back along the tool from waypoint1, which puts the fingers astride the open lid's front edge
// (the tool point 1.6 cm in from the edge, the tool pointing along the lid at the hinge, the
// fingers opening across the lid); then waypoint2, a path of 10 points on a circle of about 0.25
// m about the hinge with the tool pointing at the hinge, carries the lid over: the finger under
// the lid lifts it past upright, where it tips onto the other finger and rides down on it. The
// expert stops at the path's points 3, 6 and 9 (each a keyframe: the arm moves in straight lines
// between them, at most 9 mm inside the circle; point 9 is waypoint3) and then backs the hand
// out to waypoint4, 7.6 cm straight back along the tool: the fingers slide off the lid's edge and
// it falls shut from 54 degrees above the horizontal by its own weight onto its lower stop (the
// joint is free, as RLBench's, whose motor is off: MuJoCo's soft limit stops it without a bounce).
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - COLOSSEUM's init_episode sets the lid's joint back to its saved position every episode;
//   RLBench's does not (its scene is reloaded instead). Here every reset sets it to the upper
//   stop, which is both.
// - The lid does not touch the box, as in RLBench: their collision masks share no bit within the
//   model (the box's 0xff0f, the lid's 0xfff0), so the lid passes through the box's wall at the
//   hinge (where it overlaps the wall by up to 8 mm when open) and closes onto its joint's stop.
//   Here the pair is excluded from contact (parts::ExcludeStaticParentContact).
// - The hand may be turned half a turn about the tool's axis from the file's (the gripper is
//   symmetric): of the two, the expert takes the one whose wrist is nearer the middle of its
//   range at waypoint0.
// - RLBench drops the task base anywhere on its workspace and retries placements whose waypoints
//   the arm cannot reach; here the base is drawn in front of the robot, and a placement whose
//   waypoints are out of comfortable reach is drawn again.
// - COLOSSEUM's MO_Size scales box_base, a model base, with the lid, the joint and the waypoints,
//   about the box's centre; the box is static, so at scale 0.75 it floats 1.7 cm above the table
//   and at 1.15 sinks 1.3 cm into it. Here the box is scaled about the middle of its footprint on
//   the table (perturbations/task_factors.cc), so it stands on the table at every scale.
#include <array>
#include <cmath>

#include "tasks/parts/articulation.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;

// The scene file's parts, in the task base's frame (metres; z up from the table's top).
const sim::Vec3 kBoxAt(-0.025, 0.1, 0.0);  // the box's centre, on the table
constexpr double kWallBottom = -0.00203;   // the walls' underside (the file's, 2 mm into the table)
constexpr double kWallTop = 0.14797;
const sim::Vec3 kHingeAt(-0.02502, -0.023, 0.14896);           // box_joint, about +x
constexpr double kJointMin = -0.253073, kJointMax = 2.364921;  // the file's limits; saved at the max
// The lid: 0.268 (across the box) x 0.35 (along the hinge) x 0.01 m, 0.938 kg. Its frame has its
// origin on the hinge axis and is turned by kLidTilt about x from the box's axes at joint 0, so
// that its y runs along the lid away from the hinge and its z is the lid's outward normal (up
// when shut).
const sim::Vec3 kLidHalf(0.175, 0.134, 0.005);
const sim::Vec3 kLidCentre(-0.00007, 0.13162, 0.00434);
constexpr double kLidTilt = 0.261799;  // 15 degrees
constexpr double kLidMass = 0.938;

constexpr sim::Rgba kBoxColor = {0.85, 0.85, 1.0, 1.0};  // the file's, box and lid

// The file's tool points, in the task base's frame but relative to the hinge (y, z; x is the
// hinge's too, within 0.04 mm), and where the tool's z axis points (in the base's y-z plane; its x
// axis is the base's +x, so that the fingers open across the lid).
struct PathPoint {
  double y, z;    // tool point
  double zy, zz;  // tool z
};
constexpr PathPoint kWaypoint0 = {-0.29945, 0.17587, 0.8351, -0.5501};
constexpr std::array<PathPoint, 4> kPath = {{
    {-0.21669, 0.12406, 0.8351, -0.5501},  // point 0, waypoint1
    {-0.12915, 0.21673, 0.5244, -0.8515},  // point 3
    {-0.00699, 0.25321, 0.0284, -0.9996},  // point 6
    {0.11703, 0.22372, -0.3967, -0.9179},  // point 9, waypoint3
}};
constexpr PathPoint kWaypoint4 = {0.17304, 0.27572, -0.3967, -0.9179};

std::string BoxBase() { return "box_base"; }

double Scale(const Episode& e) { return e.scene().BodyScale(e.scene().BodyId(BoxBase())); }

// A box between two corners, in its body's frame.
sim::Geom BoxBetween(const std::string& name, const sim::Vec3& lo, const sim::Vec3& hi) {
  return Box({.name = name, .half = (hi - lo) / 2, .pos = (hi + lo) / 2, .rgba = kBoxColor});
}

class CloseBox : public Task {
 public:
  std::string name() const override { return "close_box"; }
  int variation_count() const override { return 1; }

  std::vector<std::string> Instructions(int) const override {
    return {"close box", "close the lid on the box", "shut the box", "shut the box lid"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-M_PI / 8, M_PI / 8}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.12, -0.12, sim::TableGeometry::kTopZ), sim::Vec3(0.34, 0.16, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override { return {{BoxBase(), "box_lid"}, {}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    using sim::Vec3;
    // The box's frame: the middle of its footprint on the table, so that a scaled box still
    // stands on it.
    sim::Body box;
    box.name = BoxBase();
    box.pos = kBoxAt;
    // The file's five boxes: the 1 mm bottom, 0.35 x 0.25 m, the side walls (along x, 0.35 m
    // long) and the end walls between their ends.
    box.geoms.push_back(BoxBetween("box_bottom", Vec3(-0.175, -0.125, -0.00253), Vec3(0.175, 0.125, -0.00153)));
    box.geoms.push_back(BoxBetween("box_wall_front", Vec3(-0.175, -0.13, kWallBottom), Vec3(0.175, -0.12, kWallTop)));
    box.geoms.push_back(BoxBetween("box_wall_back", Vec3(-0.175, 0.12, kWallBottom), Vec3(0.175, 0.13, kWallTop)));
    box.geoms.push_back(BoxBetween("box_wall_near", Vec3(-0.18, -0.125, kWallBottom), Vec3(-0.17, 0.125, kWallTop)));
    box.geoms.push_back(BoxBetween("box_wall_far", Vec3(0.17, -0.125, kWallBottom), Vec3(0.18, 0.125, kWallTop)));

    sim::Body lid;
    lid.name = "box_lid";
    lid.pos = kHingeAt - kBoxAt;
    lid.quat = parts::AxisAngle(Vec3::UnitX(), kLidTilt);
    // Positive opens the lid (from the box's top towards -y); the file's zero and limits. Free, as
    // in RLBench (its motor is off).
    lid.joints.push_back(sim::Joint{.name = "box_joint",
                                    .type = sim::JointType::kHinge,
                                    .axis = Vec3::UnitX(),
                                    .range = std::array<double, 2>{kJointMin, kJointMax}});
    lid.geoms.push_back(
        Box({.name = "box_lid_panel", .half = kLidHalf, .pos = kLidCentre, .rgba = kBoxColor, .mass = kLidMass}));
    box.children.push_back(lid);
    base.children.push_back(box);
    parts::ExcludeStaticParentContact(builder, BoxBase(), "box_lid");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    // COLOSSEUM's init_episode: the lid back to its saved position, open on its upper stop.
    e.SetJoint("box_joint", kJointMax);
    for (const sim::Vec3& p : ToolPoints(e)) parts::RequireReach(e, p, 0.3, 0.75);
  }

  ConditionPtr Success(const Episode&) const override { return JointMoved("box_joint", 2.6); }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const std::vector<sim::Vec3> points = ToolPoints(e);
    const double turn = HalfTurn(e, points.front()) ? M_PI : 0.0;
    std::vector<planner::KeyframeAction> keys;
    keys.push_back(Keyframe(points[0], Orientation(e, kWaypoint0, turn), true));
    for (size_t i = 0; i < kPath.size(); ++i)
      keys.push_back(Keyframe(points[i + 1], Orientation(e, kPath[i], turn), true, true));
    keys.push_back(Keyframe(points.back(), Orientation(e, kWaypoint4, turn), true, true));
    return keys;
  }

 private:
  // The hinge's world position (the lid's frame origin).
  static sim::Vec3 Hinge(const Episode& e) { return e.BodyPose("box_lid").position; }

  static sim::Vec3 ToolPoint(const Episode& e, const PathPoint& p) {
    return Hinge(e) + e.base().orientation * (Scale(e) * sim::Vec3(0, p.y, p.z));
  }

  // waypoint0, the path's points and waypoint4, in world coordinates.
  static std::vector<sim::Vec3> ToolPoints(const Episode& e) {
    std::vector<sim::Vec3> out = {ToolPoint(e, kWaypoint0)};
    for (const PathPoint& p : kPath) out.push_back(ToolPoint(e, p));
    out.push_back(ToolPoint(e, kWaypoint4));
    return out;
  }

  // The file's tool orientation at a path point (x along the base's +x), turned by `turn` about
  // the tool's z.
  static sim::Quat Orientation(const Episode& e, const PathPoint& p, double turn) {
    const sim::Vec3 z = sim::Vec3(0, p.zy, p.zz).normalized();
    const sim::Vec3 x(1, 0, 0);
    const sim::Quat file = parts::FromAxes(x, z.cross(x), z);
    return (e.base().orientation * file * parts::AxisAngle(sim::Vec3::UnitZ(), turn)).normalized();
  }

  // Whether the hand turned half a turn keeps the wrist nearer the middle of its range at
  // waypoint0 (read as a top-down pose: the file's opening there points along the base's -y, a
  // top-down yaw of the base's plus pi).
  static bool HalfTurn(const Episode& e, const sim::Vec3& at) {
    const double yaw = e.base_yaw();
    return std::abs(parts::WristEstimate(e, at, yaw)) <
           std::abs(parts::WristEstimate(e, at, parts::WrapAngle(yaw + M_PI)));
  }
};

}  // namespace

std::unique_ptr<Task> Make_close_box() { return std::make_unique<CloseBox>(); }

}  // namespace mjbench::tasks
