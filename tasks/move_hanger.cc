// move_hanger: take the clothes hanger off one rack's rail and hang it on the other rack's.
// COLOSSEUM's move_hanger (colosseum/rlbench/tasks/move_hanger.py in COLOSSEUM's repository),
// RLBench's without its per-episode shift of the hanger: the scene is the same in every episode
// but for COLOSSEUM's factors.
//
// Success (COLOSSEUM and RLBench): the hanger detected by success_detector, a cylinder of 15 mm
// radius around the whole length (1.254 m) of the target rack's rail, and nothing grasped. The
// hanger's hook resting on the rail is inside it; a hanger still held, or hung back on its own
// rack, is not.
//
// Laid out as RLBench's scene file has it, in the task base's frame. A static workspace (RLBench's
// is_static_workspace): the base stays where the file saves it, at (0.25, 0) on the table, with
// no yaw. Two floor-standing clothes racks, 1.45 m tall, stand through the table (their feet on
// the floor under it, as in the file): clothes_rack, the target, centred at (0.349, 0.424) and
// turned 65 degrees, and clothes_rack0, the source, its mirror image across the base's x axis at
// (0.344, -0.412), turned 115 degrees. Each has two posts (0.1 x 0.022 m) 1.254 m apart, a top
// bar 0.713 m above the table and, 0.533 m above it, the rail, a 1 cm rod; the two rails run from
// beside the robot (1.37 m apart) away from it and converge (0.31 m apart at their far ends).
// Their feet and legs (clothes_rack_sub0-3) are seen-only boxes under the table. The hanger, 0.47
// m across and 0.27 m tall, hangs by its hook on clothes_rack0's rail 0.097 m from the rail's
// middle towards the robot, its plane across the rail. Nothing is drawn per episode: COLOSSEUM
// removed RLBench's shift of the hanger along x by U(-0.1, 0.3) m.
//
// The hanger is built from boxes and capsules (RLBench's collision shape is a compound of seven
// convex pieces under a 10k-vertex visual): two wooden shoulders, 5 cm thick, sloping 30 degrees
// from the neck to the tips, the bottom bar, and a wire hook whose top is an inverted V (it
// centres the hanger on the rail) between the stem on the rack's inner side and a 1.8 cm lip on
// the outer side, 6 mm clear of the rail on either side.
//
// The expert follows the file's waypoints where they fit: the fingers across the inner shoulder
// from above it, 0.135 m out from the neck, the tool tilted 40 degrees towards the neck
// (waypoint0, 8.1 cm back along the tool's axis, and waypoint1, closing); the hanger lifted off
// the rail; carried to 11 cm inside the target rail and 5.5 cm above it (waypoint3, the hand
// turned to face the other rack); the hook over the rail, lowered onto it (waypoint4's path) and
// let go 0.214 m from the rail's middle towards the robot, where waypoint4 ends.
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - The racks are static and pass through the table (MuJoCo has no contact between static
//   bodies), as RLBench's static racks do. Their posts, rails and top bars are cut into pieces: a
//   distractor keeps clear of each of a task's geoms by the geom's bounding radius, and one 1.25 m
//   piece would keep distractors off most of the table.
// - The hanger weighs 0.4 kg, not the file's 1.126 kg: welded to the hand, the file's mass sagged
//   the arm's servos 3.5-4.4 mrad off every carried keyframe, past the planner's 2 mrad settle
//   tolerance, so that each waited out the 1.5 s settle timeout.
// - The expert lifts the hanger 7 cm straight up before carrying it (waypoint2 is waypoint0,
//   which goes up and towards the rack's inner side at once: this hook's lip would travel
//   through the rail), and lets go with the hook 3 mm above the rail rather than 1 cm below its
//   rest, where waypoint4's last point presses it (a held hanger is welded to the hand: pressed
//   into the rail, the arm would not settle).
// - The hanger hangs plumb on its rail at the start; in the file it leans 7 degrees, where
//   RLBench's physics lets it settle.
#include <array>
#include <cmath>
#include <string>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::AxisAngle;
using parts::Box;
using parts::Capsule;
using sim::Vec3;

constexpr sim::Rgba kFrameGrey = {0.6, 0.6, 0.6, 1.0};  // the file's posts and top bar
constexpr sim::Rgba kRailGrey = {0.86, 0.86, 0.86, 1.0};
constexpr sim::Rgba kFootGrey = {0.3, 0.3, 0.3, 1.0};
constexpr sim::Rgba kWood = {0.54, 0.36, 0.36, 1.0};  // the hanger visual's shoulders
constexpr sim::Rgba kWire = {0.451, 0.451, 0.451, 1.0};

// The racks, in the task base's frame: the rack's middle (2 mm below the table's top, as the
// file has it) and its yaw. A rack's frame has y along its rail (posts at y = +-kPostY) and x
// across it.
struct RackPlace {
  const char* name;
  Vec3 at;
  double yaw;
  // The rail, posts and top bar sit this far along the rack's x (the file's).
  double axis_x;
  std::array<const char*, 2> legs;  // under the posts at -y and +y
  // The hanger's yaw in the rack's frame when it hangs there: its lip (+y) on the rack's outer
  // side, away from the other rack.
  double hanger_yaw;
};
const RackPlace kTarget = {.name = "clothes_rack",
                           .at = Vec3(0.34905, 0.42426, -0.00203),
                           .yaw = 1.1344,
                           .axis_x = 0.0016,
                           .legs = {"clothes_rack_sub0", "clothes_rack_sub1"},
                           .hanger_yaw = -M_PI / 2};
const RackPlace kSource = {.name = "clothes_rack0",
                           .at = Vec3(0.3435, -0.41236, -0.00207),
                           .yaw = 2.0072,
                           .axis_x = -0.0016,
                           .legs = {"clothes_rack_sub2", "clothes_rack_sub3"},
                           .hanger_yaw = M_PI / 2};

constexpr double kPostY = 0.627;
const Vec3 kPostHalf(0.05, 0.011, 0.625);  // centred kPostZ above the rack's middle
constexpr double kPostZ = 0.08;
constexpr int kPostPieces = 5;
constexpr double kRailZ = 0.535, kRailRadius = 0.005, kRailHalf = 0.627;
constexpr int kRailPieces = 6;
const Vec3 kTopHalf(0.05, 0.66, 0.01);
constexpr double kTopZ = 0.715;
constexpr int kTopPieces = 6;
// success_detector: from y = -0.616 along the rail for 1.254 m, radius 15 mm.
constexpr double kSensorRadius = 0.015, kSensorHalf = 0.627, kSensorY = 0.011;

// The hanger's frame: x across its plane (along the rail it hangs on), y in its plane towards the
// hook's lip (the rack's outer side when hung), z up; the origin is the file's, 0.266 m below the
// rail it hangs on.
constexpr double kRailInHanger = 0.266;  // the rail's axis, when the hook rests on it
// The file's place on the source rail, from the rail's middle towards the robot, and the
// target's, where waypoint4 ends.
constexpr double kSourceAlong = 0.0967, kTargetAlong = 0.214;
constexpr double kHangerMass = 0.4;
constexpr double kWireRadius = 0.003;
constexpr double kHookHalfGap = 0.014;  // stem and lip, either side of the rail
const Vec3 kNeck(0, 0.0, 0.155);        // where the shoulders meet
constexpr double kTipY = 0.235, kTipZ = 0.02;
const Vec3 kShoulderHalfSection(0.025, 0.0, 0.015);  // x: thickness; z: height across the shoulder

// The grasp: the tool point on the inner shoulder (-y), the fingers closing across its thickness
// (tool y along the hanger's -x), the tool's axis tilted 40 degrees from straight down towards
// the neck (the file's waypoint1 in the hanger's frame).
const Vec3 kGraspInHanger(0.0, -0.095, 0.095);
const Vec3 kToolZInHanger(0.0, 0.643, -0.766);
constexpr double kApproach = 0.081;  // waypoint0 from waypoint1, back along the tool's axis
constexpr double kLift = 0.07;
// The hook's rest point (on the rail's axis), relative to the target rail, at each keyframe of
// the hang: y towards the rack's outer side, z up.
const Vec3 kBeside(0, -0.11, 0.055);  // waypoint3
const Vec3 kOver(0, 0, 0.045);
const Vec3 kLetGo(0, 0, 0.003);

// A capsule from a to b (in its body's frame).
sim::Geom Wire(const std::string& name, const Vec3& a, const Vec3& b, double radius, double mass) {
  const Vec3 d = b - a;
  const sim::Quat q = sim::Quat::FromTwoVectors(Vec3::UnitZ(), d.normalized());
  return Capsule({.name = name,
                  .radius = radius,
                  .half_length = d.norm() / 2,
                  .pos = (a + b) / 2,
                  .quat = q,
                  .rgba = kWire,
                  .mass = mass});
}

sim::Body Rack(const RackPlace& r) {
  sim::Body rack;
  rack.name = r.name;
  rack.pos = r.at;
  rack.quat = parts::Yaw(r.yaw);
  const std::string n = r.name;
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? -kPostY : kPostY;
    const double piece = kPostHalf.z() / kPostPieces;
    for (int k = 0; k < kPostPieces; ++k) {
      const double z = kPostZ - kPostHalf.z() + (2 * k + 1) * piece;
      rack.geoms.push_back(Box({.name = n + "_post" + std::to_string(side) + "_" + std::to_string(k),
                                .half = {kPostHalf.x(), kPostHalf.y(), piece},
                                .pos = {r.axis_x, y, z},
                                .rgba = kFrameGrey}));
    }
    // The feet on the floor, under the table.
    for (const double x : {-0.2, 0.2}) {
      rack.geoms.push_back(parts::VisualOnly(Box({.name = n + "_foot" + std::to_string(side) + (x < 0 ? "a" : "b"),
                                                  .half = {0.025, 0.033, 0.03},
                                                  .pos = {x, y, -0.695},
                                                  .rgba = kFootGrey})));
    }
    // The leg across the feet (the file's clothes_rack_sub shapes), a body of its own for
    // COLOSSEUM's receiver colour.
    sim::Body leg;
    leg.name = r.legs[side];
    leg.pos = Vec3(0, y, -0.594);
    leg.geoms.push_back(
        parts::VisualOnly(Box({.name = leg.name + "_bar", .half = {0.214, 0.023, 0.064}, .rgba = kRailGrey})));
    rack.children.push_back(leg);
  }
  const double rail_piece = kRailHalf / kRailPieces;
  for (int k = 0; k < kRailPieces; ++k) {
    rack.geoms.push_back(Capsule({.name = n + "_rail" + std::to_string(k),
                                  .radius = kRailRadius,
                                  .half_length = rail_piece,
                                  .pos = {r.axis_x, -kRailHalf + (2 * k + 1) * rail_piece, kRailZ},
                                  .quat = AxisAngle(Vec3::UnitX(), -M_PI / 2),
                                  .rgba = kRailGrey}));
  }
  const double top_piece = kTopHalf.y() / kTopPieces;
  for (int k = 0; k < kTopPieces; ++k) {
    rack.geoms.push_back(Box({.name = n + "_top" + std::to_string(k),
                              .half = {kTopHalf.x(), top_piece, kTopHalf.z()},
                              .pos = {r.axis_x, -kTopHalf.y() + (2 * k + 1) * top_piece, kTopZ},
                              .rgba = kFrameGrey}));
  }
  return rack;
}

sim::Body Hanger() {
  sim::Body hanger;
  hanger.name = "clothes_hanger";
  hanger.joints.push_back(sim::FreeJoint("clothes_hanger_free"));
  const double wire_mass = 0.012;  // each of the hook's five pieces
  const double bar_mass = 0.1;
  const double shoulder_mass = (kHangerMass - 5 * wire_mass - bar_mass) / 2;
  for (const double side : {-1.0, 1.0}) {
    const Vec3 tip(0, side * kTipY, kTipZ);
    const Vec3 d = tip - kNeck;
    hanger.geoms.push_back(Box({.name = side < 0 ? "clothes_hanger_shoulder_inner" : "clothes_hanger_shoulder_outer",
                                .half = {kShoulderHalfSection.x(), d.norm() / 2, kShoulderHalfSection.z()},
                                .pos = (kNeck + tip) / 2,
                                .quat = sim::Quat::FromTwoVectors(Vec3::UnitY(), d.normalized()),
                                .rgba = kWood,
                                .mass = shoulder_mass}));
  }
  hanger.geoms.push_back(
      Wire("clothes_hanger_bar", {0, -kTipY + 0.008, 0.01}, {0, kTipY - 0.008, 0.01}, 0.004, bar_mass));
  // The hook: neck, stem (inner side), the inverted V resting on the rail, the lip (outer side).
  const double g = kHookHalfGap;
  const double corner = 0.268, apex = 0.275;  // the rail's axis rests at kRailInHanger below the V
  hanger.geoms.push_back(Wire("clothes_hanger_neck", kNeck + Vec3(0, 0, 0.01), {0, -g, 0.2}, kWireRadius, wire_mass));
  hanger.geoms.push_back(Wire("clothes_hanger_stem", {0, -g, 0.2}, {0, -g, corner}, kWireRadius, wire_mass));
  hanger.geoms.push_back(Wire("clothes_hanger_hook_in", {0, -g, corner}, {0, 0, apex}, kWireRadius, wire_mass));
  hanger.geoms.push_back(Wire("clothes_hanger_hook_out", {0, 0, apex}, {0, g, corner}, kWireRadius, wire_mass));
  hanger.geoms.push_back(Wire("clothes_hanger_lip", {0, g, corner}, {0, g, 0.25}, kWireRadius, wire_mass));
  return hanger;
}

// The hanger's pose when its hook rests on the rack's rail at `along` (from the rail's middle
// towards the robot), raised by `offset` in the hanger's frame: plumb, its plane across the rail,
// the lip on the rack's outer side.
sim::Pose HungOn(const Episode& e, const RackPlace& r, double along, const Vec3& offset) {
  // From the task base (its children's poses in the simulation are stale until the next forward
  // pass; InitEpisode runs before one).
  const sim::Pose rack = {e.ToWorld(r.at), e.ToWorld(parts::Yaw(r.yaw))};
  sim::Pose p;
  p.orientation = (rack.orientation * parts::Yaw(r.hanger_yaw)).normalized();
  const Vec3 on_rail = rack.position + rack.orientation * Vec3(r.axis_x, along, kRailZ);
  p.position = on_rail + p.orientation * (offset - Vec3(0, 0, kRailInHanger));
  return p;
}

sim::Quat GraspInHanger() {
  const Vec3 z = kToolZInHanger.normalized();
  const Vec3 y = -Vec3::UnitX();
  return parts::FromAxes(y.cross(z), y, z);
}

// The tool's pose holding the hanger at `hanger`.
sim::Pose ToolFor(const sim::Pose& hanger) {
  return {hanger.position + hanger.orientation * kGraspInHanger, (hanger.orientation * GraspInHanger()).normalized()};
}

class MoveHanger : public Task {
 public:
  std::string name() const override { return "move_hanger"; }
  int variation_count() const override { return 1; }

  // RLBench's and COLOSSEUM's, the first two fused by the comma missing in both.
  std::vector<std::string> Instructions(int) const override {
    return {"move hanger onto the other rackmove the hanger from one rack to the other",
            "put the hanger on the other rack", "pick up the hanger and place it on the other rack"};
  }

  // A static workspace: the base where the file has it.
  std::pair<double, double> base_rotation_bounds() const override { return {0.0, 0.0}; }
  sim::Bounds base_region() const override {
    const Vec3 at(0.25, 0.0, sim::TableGeometry::kTopZ);
    return {at, at};
  }
  ColosseumObjects colosseum_objects() const override {
    return {{"clothes_hanger"},
            {kTarget.name, kSource.name, kTarget.legs[0], kTarget.legs[1], kSource.legs[0], kSource.legs[1]}};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    base.children.push_back(Rack(kTarget));
    base.children.push_back(Rack(kSource));
    builder.AddBody(Hanger());
    builder.AddGraspable("clothes_hanger");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    const sim::Pose start = HungOn(e, kSource, kSourceAlong, Vec3(0, 0, parts::kRestGap));
    e.PlaceFree("clothes_hanger", start.position, start.orientation);
  }

  ConditionPtr Success(const Episode&) const override {
    const Volume sensor = Cylinder(kTarget.name, Vec3(kTarget.axis_x, kSensorY, kRailZ), kSensorRadius, kSensorHalf,
                                   AxisAngle(Vec3::UnitX(), -M_PI / 2));
    return AllOf({Detected("clothes_hanger", sensor), NothingGrasped()});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose grasp = ToolFor(e.BodyPose("clothes_hanger"));
    const Vec3 axis = grasp.orientation * Vec3::UnitZ();
    auto hang = [&](const Vec3& offset) { return ToolFor(HungOn(e, kTarget, kTargetAlong, offset)); };
    const sim::Pose beside = hang(kBeside), over = hang(kOver), let_go = hang(kLetGo);
    return {
        Keyframe(grasp.position - kApproach * axis, grasp.orientation, true),          // waypoint0
        Keyframe(grasp.position, grasp.orientation, false, true),                      // waypoint1
        Keyframe(grasp.position + Vec3(0, 0, kLift), grasp.orientation, false, true),  // off the rail
        Keyframe(beside.position, beside.orientation, false),                          // waypoint3
        Keyframe(over.position, over.orientation, false, true),                        // the hook over the rail
        Keyframe(let_go.position, let_go.orientation, false, true),                    // onto it
        Keyframe(let_go.position, let_go.orientation, true, true),                     // let go
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_move_hanger() { return std::make_unique<MoveHanger>(); }

}  // namespace mjbench::tasks
