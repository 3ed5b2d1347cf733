// turn_oven_on: turn the oven's left-most knob a quarter turn to switch the oven on. COLOSSEUM's
// turn_oven_on (colosseum/rlbench/tasks/turn_oven_on.py in COLOSSEUM's repository), identical to
// RLBench's.
//
// Success: the knob's hinge turned by more than 1.5 rad (COLOSSEUM and RLBench:
// JointCondition(oven_knob_joint, 1.5)); its range is [0, pi/2], so the knob must be turned to
// within 4 degrees of its stop.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw within +-0.785 rad,
// the task's bounds): the oven, 0.43 x 0.57 x 0.60 m without its back panel, stands centred at
// (0.25, -0.026) with its front facing -x, the robot. Its carcass is the file's six collision
// boxes (oven_base_resp: the sides, back, top and bottom, and the control panel along the top of
// the front, its face at x 0.040); the door (closed, its 1.2 cm slab and the handle bar on two
// posts) below the panel and the tray inside are the file's boxes too. Seven knobs stand on the
// panel at z 0.47-0.49; the left-most (+y, the robot's left) at (0.0265, 0.1999, 0.4912) turns on
// oven_knob_joint, a hinge about -x, 0 at its lower stop; the others are decoration. The knob's
// grip is the file's 22 x 11 x 22 mm block of 0.1 kg, standing 2.6 mm proud of the panel.
//
// The expert follows the file's waypoints: 2.5 cm in front of the knob with the tool pointing
// into the oven, the fingers opening across the grip (waypoint0), onto the knob's axis and close
// (waypoint1), then the hand turned a quarter turn about the tool's axis, anti-clockwise as seen
// from the front (waypoint2); the pads push the grip round.
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - The oven's frame, door and tray are static and made of the file's collision boxes (its
//   visuals are meshes; the door's glass, the burners and the kick plate are seen-only plates).
//   RLBench's door hangs on a joint whose motor holds it shut with up to 1 N m and its tray on a
//   prismatic joint inside the closed oven: nothing in the task moves either.
// - The knob shows its grip block, which is what the fingers touch (RLBench's collision shape),
//   on a seen-only flange; RLBench's visual is a round 28 mm knob around the block.
// - RLBench's knob joint is in force mode with its motor holding velocity 0 with at most 0.1 N m;
//   here a friction of 0.1 N m on the joint does the same: a knob stays where it was turned.
// - The knob is not graspable (a weld to a body that can only turn fights the arm's servos, as
//   turn_tap's handles): the pads turn it by pushing on the grip's faces.
// - The expert turns the hand by 110 degrees rather than the file's 90: the grip (22 mm tall)
//   turns a little inside the pads (20 mm wide), pushing them apart against the knob's friction;
//   with the hand turned 95 degrees the knob reached 1.38-1.44 rad.
// - The hand is turned half a turn about the tool's axis from the file's (the gripper is
//   symmetric): with the file's, in 1 of 25 test episodes the arm's IK put it on a branch from
//   which the straight 2.5 cm move onto the knob swung the hand into the panel.
// - Under COLOSSEUM's MO_Size (the knob scaled in [0.5, 1.5]) a knob scaled below about 0.9 turns
//   inside the pads and stays short of 1.5 rad: the expert solves 12 of 25 such test episodes
//   (docs/tasks/fidelity.md).
// - RLBench drops the task base anywhere on its workspace (turn_oven_on_boundary_root, a 0.1 x
//   0.55 m plane under the oven's front); here the base is drawn where the oven stands in front
//   of the robot, and a placement whose knob is out of comfortable reach is drawn again.
#include <array>
#include <cmath>
#include <string>

#include "tasks/parts/articulation.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr sim::Rgba kWhite = {1.0, 1.0, 1.0, 1.0};  // the file's frame colours
constexpr sim::Rgba kDark = {0.0471, 0.0471, 0.0471, 1.0};
constexpr sim::Rgba kKnobGrey = {0.6667, 0.6667, 0.6667, 1.0};
constexpr sim::Rgba kBurner = {0.2275, 0.2275, 0.2275, 1.0};
constexpr sim::Rgba kGlass = {0.1, 0.1, 0.12, 1.0};
constexpr sim::Rgba kTrayGrey = {0.4118, 0.4118, 0.4118, 1.0};

// The knob's axis and the decorative knobs' centres on the panel (the file's oven_knob_8 ...
// oven_knob_14), in the task base's frame.
const sim::Vec3 kKnobAt(0.02652, 0.19989, 0.49118);
const std::array<sim::Vec3, 6> kOtherKnobs = {{{0.02773, 0.02744, 0.4887},
                                               {0.02773, -0.12283, 0.47082},
                                               {0.02735, -0.05205, 0.48955},
                                               {0.02773, 0.10955, 0.49009},
                                               {0.02927, -0.25687, 0.48908},
                                               {0.02472, -0.18563, 0.48977}}};
const sim::Vec3 kGripHalf(0.011, 0.0055, 0.011);  // the knob's block
constexpr double kFlangeRadius = 0.0216, kFlangeHalf = 0.0031;
constexpr double kFlangeX = 0.0091;  // the flange's centre, behind the knob's axis point
constexpr double kKnobMass = 0.1;
constexpr double kApproach = 0.025;           // waypoint0, in front of the knob
constexpr double kTurn = 110.0 * M_PI / 180;  // the expert's turn of the hand

sim::Geom Flange(const std::string& name, const sim::Vec3& centre) {
  return parts::VisualOnly(parts::Cylinder({.name = name,
                                            .radius = kFlangeRadius,
                                            .half_length = kFlangeHalf,
                                            .pos = centre,
                                            .quat = parts::AxisAngle(sim::Vec3::UnitY(), M_PI / 2),
                                            .rgba = kKnobGrey}));
}

class TurnOvenOn : public Task {
 public:
  std::string name() const override { return "turn_oven_on"; }
  int variation_count() const override { return 1; }

  std::vector<std::string> Instructions(int) const override {
    return {"turn on the oven",
            "grip the left most knob on the oven and rotate it anti-clockwise to turn the oven on",
            "turn the left most knob on the oven to switch the oven on",
            "heat up the oven",
            "get the oven hot",
            "preheat the oven",
            "get the oven heat going"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-3.14 / 4, 3.14 / 4}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.28, -0.12, sim::TableGeometry::kTopZ), sim::Vec3(0.38, 0.08, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override {
    return {{"oven_frame", "oven_door", "oven_tray", "oven_knob"}, {}};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    using sim::Vec3;
    // The carcass: oven_base_resp's six boxes, and the frame's back panel above the top.
    sim::Body frame;
    frame.name = "oven_frame";
    frame.geoms = {
        parts::BoxBetween("oven_side_left", {0.0831, 0.2459, 0.0801}, {0.4671, 0.2580, 0.4522}, kDark),
        parts::BoxBetween("oven_side_right", {0.0831, -0.3101, 0.0801}, {0.4671, -0.2980, 0.4521}, kDark),
        parts::BoxBetween("oven_back", {0.4491, -0.3069, 0.0741}, {0.4611, 0.2432, 0.4582}, kWhite),
        parts::BoxBetween("oven_panel", {0.0401, -0.3079, 0.4469}, {0.0901, 0.2422, 0.5770}, kWhite),
        parts::BoxBetween("oven_top", {0.0831, -0.3069, 0.4659}, {0.4671, 0.2432, 0.5960}, kWhite),
        parts::BoxBetween("oven_bottom", {0.0831, -0.3069, 0.0}, {0.4671, 0.2432, 0.0910}, kWhite),
        parts::BoxBetween("oven_backsplash", {0.4459, -0.3131, 0.5960}, {0.4676, 0.2639, 0.6726}, kWhite),
        // The kick plate below the door.
        parts::VisualOnly(
            parts::BoxBetween("oven_kick_plate", {0.0820, -0.3069, 0.0}, {0.0831, 0.2432, 0.0880}, kDark)),
    };
    // Four burners on the top (the file's oven_stove_top0 grates, as flat discs).
    for (int b = 0; b < 4; ++b) {
      const double x = b % 2 ? 0.366 : 0.183, y = b / 2 ? -0.194 : 0.145;
      frame.geoms.push_back(parts::VisualOnly(parts::Cylinder({.name = "oven_burner" + std::to_string(b),
                                                               .radius = 0.06,
                                                               .half_length = 0.002,
                                                               .pos = {x, y, 0.598},
                                                               .rgba = kBurner})));
    }
    for (size_t k = 0; k < kOtherKnobs.size(); ++k) {
      const std::string n = "oven_knob_deco" + std::to_string(k);
      frame.geoms.push_back(parts::VisualOnly(
          parts::Box({.name = n + "_grip", .half = kGripHalf, .pos = kOtherKnobs[k], .rgba = kKnobGrey})));
      frame.geoms.push_back(Flange(n + "_flange", kOtherKnobs[k] + Vec3(kFlangeX, 0, 0)));
    }

    // The knob: its frame on its axis, at the grip's centre.
    sim::Body knob;
    knob.name = "oven_knob";
    knob.pos = kKnobAt;
    knob.joints.push_back(sim::Joint{.name = "oven_knob_joint",
                                     .type = sim::JointType::kHinge,
                                     .axis = -Vec3::UnitX(),  // positive: anti-clockwise from the front
                                     .range = std::array<double, 2>{0.0, M_PI / 2},
                                     .damping = 0.01,
                                     .armature = 0.001,
                                     .frictionloss = 0.1});  // RLBench's motor: at most 0.1 N m at rest
    sim::Geom grip = parts::Box({.name = "oven_knob_grip", .half = kGripHalf, .rgba = kKnobGrey, .mass = kKnobMass});
    // Stiff contacts (the charger's, parts/charger_socket.h): with MuJoCo's defaults the pads
    // sank 2 mm into the 11 mm grip and slid round it.
    grip.solref = "0.004 1";
    grip.solimp = "0.99 0.99 0.001";
    grip.priority = 1;
    knob.geoms = {grip, Flange("oven_knob_flange", Vec3(kFlangeX, 0, 0))};
    frame.children.push_back(knob);

    // The door, closed: the slab with its window, and the handle bar on two posts.
    sim::Body door;
    door.name = "oven_door";
    door.geoms = {
        parts::BoxBetween("oven_door_slab", {0.0593, -0.3069, 0.0944}, {0.0713, 0.2432, 0.4425}, kDark),
        parts::BoxBetween("oven_door_handle", {0.0063, -0.2968, 0.3868}, {0.0334, 0.2432, 0.4139}, kKnobGrey),
        parts::BoxBetween("oven_door_post_left", {0.0090, 0.2297, 0.3869}, {0.0630, 0.2567, 0.4139}, kKnobGrey),
        parts::BoxBetween("oven_door_post_right", {0.0091, -0.3103, 0.3869}, {0.0631, -0.2833, 0.4139}, kKnobGrey),
        parts::VisualOnly(
            parts::BoxBetween("oven_door_glass", {0.0583, -0.2458, 0.1816}, {0.0593, 0.1867, 0.3654}, kGlass)),
    };
    frame.children.push_back(door);

    // The tray inside.
    sim::Body tray;
    tray.name = "oven_tray";
    tray.geoms = {parts::BoxBetween("oven_tray_plate", {0.1334, -0.2634, 0.2830}, {0.4234, 0.2066, 0.2930}, kTrayGrey)};
    frame.children.push_back(tray);

    base.children.push_back(frame);
    parts::ExcludeStaticParentContact(builder, "oven_frame", "oven_knob");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    e.SetJoint("oven_knob_joint", 0.0);
    parts::RequireReach(e, e.BodyPose("oven_knob").position, 0.3, 0.75);
  }

  ConditionPtr Success(const Episode&) const override { return JointMoved("oven_knob_joint", 1.5); }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Vec3 knob = e.BodyPose("oven_knob").position;
    const sim::Vec3 into = e.base().orientation * sim::Vec3::UnitX();  // into the oven
    // The file's waypoints: tool z into the oven, the fingers opening along the panel; the hand
    // half a turn about the tool's axis from the file's (tool x up rather than down).
    const sim::Quat grip =
        e.base().orientation * parts::FromAxes(sim::Vec3::UnitZ(), -sim::Vec3::UnitY(), sim::Vec3::UnitX());
    const sim::Quat turned = (grip * parts::AxisAngle(sim::Vec3::UnitZ(), -kTurn)).normalized();
    // Onto the knob and close there in one keyframe, as RLBench's waypoint1 closes the gripper.
    return {
        Keyframe(knob - kApproach * into, grip, true),
        Keyframe(knob, grip, false, true),
        Keyframe(knob, turned, false, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_turn_oven_on() { return std::make_unique<TurnOvenOn>(); }

}  // namespace mjbench::tasks
