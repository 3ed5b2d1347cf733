// insert_usb_in_computer: pick the USB stick up from the table and push its plug into the
// computer's USB port. RLBench's insert_usb_in_computer (rlbench/tasks/insert_usb_in_computer.py
// in RLBench's repository).
//
// Success: the stick's plug is in the port (RLBench: DetectedCondition(usb_tip, success), the
// Python file's `tip` shape in the `success` proximity sensor; no NothingGrasped). The plug is
// the body `usb_tip`, fixed to the stick; `success` is the port's channel from 6 mm inside its
// mouth to its end, 14 mm in: the plug counts once it is half in (its 12 mm go in until the
// stick's body meets the computer's face). Off the port by more than the clearance (0.25 mm
// across, 0.31 mm up and down) the plug stops on the computer's face, short of the sensor.
//
// RLBench's scene file (insert_usb_in_computer.ttm) is over 4 MiB and was not available, so the
// layout is ours, from the Python file's names and public dimensions: the plug is a USB-A plug's
// metal shell, 12.0 x 4.5 mm and 12 mm long; the port a USB-A receptacle's opening, 12.5 x 5.12
// mm (the USB 2.0 specification's), 14 mm deep, with no chamfer and no tongue (so the plug fits
// either way up). In the task base's frame (the base is not turned: RLBench's rotation bounds
// are 0): a desktop computer, a 0.30 x 0.20 x 0.10 m case lying flat, stands with its front at
// x 0.06 facing the robot, the port on the front 7 cm above the table; the stick, a 50 x 18 x 8
// mm body with the plug standing out of its front, 10 g, lies flat on the table in front of the
// computer and to the robot's right, its plug pointing at the computer (the Python file samples
// nothing: only the base's position changes between episodes). The case is low so that the
// front camera sees the stick over it and the hand stays above it while the plug goes in (with
// the port 0.2 m up a 0.34 m tower, the arm stopped 1 cm short of the port and 3 cm below it in
// each of the first five test episodes).
//
// The expert: above the stick, straight down to grasp it from above across its width, 12 cm
// up, over to the port with the plug 3 cm before the mouth, straight to 0.5 mm before the mouth,
// then straight in until the stick's body is 0.5 mm from the computer's face. The hand keeps
// the same top-down orientation throughout: the stick lies as it will go in. The keyframes come
// from the stick's pose as it lies and from where the grasp leaves it in the hand (see
// kSqueezeShift).
//
// Where this differs from RLBench, and why:
// - The layout, sizes and mass are ours (above); the sensor's place in the port too.
// - The stick's contacts are stiff and rule every pair it is in (solref 0.004 1, solimp 0.99
//   0.99 0.001, priority 1), as the charger's in parts/charger_socket.h, and its plug slides on
//   the case with a friction of 0.3 (metal on plastic), both chosen by measurement
//   (docs/tasks/fidelity.md): with MuJoCo's defaults the pads sank 3.6 mm into the stick and a
//   plug aimed 2 mm to the side of the port went in; with a friction of 1 the plug gripped the
//   face, pivoted in the hand and went in from 1 mm to the side.
// - It rests on two hidden capsules along its underside's edges, 0.3 mm below its body: a box
//   lying flush on the table can get MuJoCo 2.2's metre-deep box-box contacts.
// - The arm's servos stray up to 0.6 mm across their path while they speed up or slow down,
//   more than the port's clearance: the plug comes to rest 0.5 mm before the mouth at the end of
//   a straight 3 cm move (a straight move ends on its line; a planned one may end 1 mm off, the
//   IK's tolerance) and goes in with the next (as plug_charger_in_power_supply's expert does).
// - What the contacts do not stop: pushed against the face, the arm's hand sags up to 4.7 mm
//   (the servos give under the 60 N push), so a plug aimed 1-6 mm above the port slides down the
//   face into it and counts; aimed 1-3 mm below it or to either side it stops on the face.
#include <cmath>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::Capsule;
using parts::CollisionOnly;
using parts::VisualOnly;

// The computer's case, in the task base's frame: its front face, half its width and its
// height, its depth.
constexpr double kFaceX = 0.06;
constexpr double kCaseDepth = 0.30;
constexpr double kCaseHalfWidth = 0.10;
constexpr double kCaseHeight = 0.10;
// The port: its axis (along +x from the mouth on the face), the opening's half sizes (a USB-A
// receptacle's 12.5 x 5.12 mm) and its depth.
constexpr double kPortY = 0.0;
constexpr double kPortZ = 0.07;
constexpr double kPortHalfWidth = 0.00625;
constexpr double kPortHalfHeight = 0.00256;
constexpr double kPortDepth = 0.014;
// The success sensor: the channel from this far inside the mouth to its end.
constexpr double kSensorFrom = 0.006;

// The stick, in its own frame (x along the plug, z up as it lies): the body's half sizes, the
// plug's (a USB-A plug's 12.0 x 4.5 mm shell, 12 mm long out of the body's front), its mass.
constexpr double kBodyHalfLength = 0.025;
constexpr double kBodyHalfWidth = 0.009;
constexpr double kBodyHalfThickness = 0.004;
constexpr double kPlugHalfLength = 0.006;
constexpr double kPlugHalfWidth = 0.006;
constexpr double kPlugHalfThickness = 0.00225;
constexpr double kStickMass = 0.010;
// The hidden capsules it lies on reach this far below its body (see the top comment).
constexpr double kFootRadius = 0.002;
constexpr double kFootBelow = 0.0003;
constexpr double kFootMass = 0.0002;
// Stiff contacts that rule every pair the stick is in (see the top comment).
constexpr const char* kStickSolref = "0.004 1";
constexpr const char* kStickSolimp = "0.99 0.99 0.001";
// The plug's metal shell slides on the case's plastic with a friction of 0.3 (see the top comment).
constexpr double kPlugFriction = 0.3;

// Where the stick lies, in the task base's frame: its body's centre on the table.
const Eigen::Vector2d kStickAt(-0.10, -0.17);
// Where the stick and the port lie from the arm's base.
constexpr double kMinReach = 0.3, kMaxReach = 0.72;

// The expert. The tool point over the stick's body, 5 mm behind its middle (the hand's front,
// 2 cm ahead of the tool point, then stays 1 cm off the computer's face), 1 cm above the middle
// line (the fingertips 3 mm above the body's underside).
const sim::Vec3 kGraspInStick(-0.005, 0.0, 0.010);
// Where the squeeze leaves the stick across the pads: its middle this far off the tool point
// towards the follower finger (the tool's +y; measured: see docs/tasks/fidelity.md).
constexpr double kSqueezeShift = 0.00013;
constexpr double kAbove = 0.08;          // the straight approach down to the grasp
constexpr double kLift = 0.12;           // straight up after the grasp
constexpr double kBeforeMouth = 0.0005;  // the plug's tip this far before the mouth ...
constexpr double kLinedUp = 0.03;        // ... reached in a straight line from this much further out
constexpr double kShortOfFace = 0.0005;  // pushed in until the body is this far from the face

const sim::Rgba kCaseDarkGrey = {0.28, 0.28, 0.3, 1.0};
const sim::Rgba kPortBlack = {0.05, 0.05, 0.05, 1.0};
const sim::Rgba kStickBlue = {0.1, 0.3, 0.8, 1.0};
const sim::Rgba kPlugMetal = {0.75, 0.75, 0.75, 1.0};

sim::Geom Stiff(sim::Geom g) {
  g.solref = kStickSolref;
  g.solimp = kStickSolimp;
  g.priority = 1;
  return g;
}

// The computer: the case behind the port and the front panel around it, four slabs as deep as
// the port whose inner faces are the channel's walls.
sim::Body Computer() {
  sim::Body computer;
  computer.name = "computer";
  computer.pos = sim::Vec3(kFaceX, 0, 0);
  const double back_half = (kCaseDepth - kPortDepth) / 2;
  computer.geoms.push_back(Box({.name = "computer_case",
                                .half = {back_half, kCaseHalfWidth, kCaseHeight / 2},
                                .pos = {kPortDepth + back_half, 0, kCaseHeight / 2},
                                .rgba = kCaseDarkGrey}));
  const double d = kPortDepth / 2;
  const double top = kPortZ + kPortHalfHeight, bottom = kPortZ - kPortHalfHeight;
  const double left = kPortY + kPortHalfWidth, right = kPortY - kPortHalfWidth;
  struct Slab {
    const char* name;
    sim::Vec3 lo, hi;  // y and z extents (x is the port's depth)
  };
  const Slab slabs[4] = {
      {"computer_panel_top", {0, -kCaseHalfWidth, top}, {0, kCaseHalfWidth, kCaseHeight}},
      {"computer_panel_bottom", {0, -kCaseHalfWidth, 0}, {0, kCaseHalfWidth, bottom}},
      {"computer_panel_left", {0, left, bottom}, {0, kCaseHalfWidth, top}},
      {"computer_panel_right", {0, -kCaseHalfWidth, bottom}, {0, right, top}},
  };
  for (const Slab& s : slabs) {
    const sim::Vec3 centre = (s.lo + s.hi) / 2, half = (s.hi - s.lo) / 2;
    computer.geoms.push_back(Box(
        {.name = s.name, .half = {d, half.y(), half.z()}, .pos = {d, centre.y(), centre.z()}, .rgba = kCaseDarkGrey}));
  }
  // The port seen from outside: dark at its end.
  computer.geoms.push_back(VisualOnly(Box({.name = "computer_port",
                                           .half = {0.0002, kPortHalfWidth, kPortHalfHeight},
                                           .pos = {kPortDepth - 0.0002, kPortY, kPortZ},
                                           .rgba = kPortBlack})));
  return computer;
}

// The stick: a free body "usb" (its body, the capsules it lies on) and, fixed to it, the plug
// "usb_tip".
sim::Body Stick() {
  sim::Body usb;
  usb.name = "usb";
  usb.joints.push_back(sim::FreeJoint("usb_free"));
  const sim::Vec3 body_half(kBodyHalfLength, kBodyHalfWidth, kBodyHalfThickness);
  const sim::Vec3 plug_half(kPlugHalfLength, kPlugHalfWidth, kPlugHalfThickness);
  const double volume = 8 * body_half.prod() + 8 * plug_half.prod();
  const double shared = kStickMass - 2 * kFootMass;
  usb.geoms.push_back(Stiff(Box(
      {.name = "usb_body", .half = body_half, .rgba = kStickBlue, .mass = shared * 8 * body_half.prod() / volume})));
  for (int k = 0; k < 2; ++k) {
    usb.geoms.push_back(Stiff(CollisionOnly(Capsule(
        {.name = "usb_foot" + std::to_string(k + 1),
         .radius = kFootRadius,
         .half_length = kBodyHalfLength - kFootRadius,
         .pos = {0, (k == 0 ? -1 : 1) * (kBodyHalfWidth - kFootRadius), -kBodyHalfThickness - kFootBelow + kFootRadius},
         .quat = parts::AxisAngle(sim::Vec3::UnitY(), M_PI / 2),
         .rgba = kStickBlue,
         .mass = kFootMass}))));
  }
  sim::Body tip;
  tip.name = "usb_tip";
  tip.pos = sim::Vec3(kBodyHalfLength + kPlugHalfLength, 0, 0);
  sim::Geom plug = Stiff(
      Box({.name = "usb_tip", .half = plug_half, .rgba = kPlugMetal, .mass = shared * 8 * plug_half.prod() / volume}));
  plug.friction.x() = kPlugFriction;
  tip.geoms.push_back(plug);
  usb.children.push_back(tip);
  return usb;
}

class InsertUsbInComputer : public Task {
 public:
  std::string name() const override { return "insert_usb_in_computer"; }
  int variation_count() const override { return 1; }
  std::vector<std::string> Instructions(int) const override {
    return {"insert usb in computer", "pick up the usb and put it in the computer", "slide the usb into the usb slot",
            "insert the usb stick into the usb port"};
  }
  std::pair<double, double> base_rotation_bounds() const override { return {0.0, 0.0}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.1, -0.2, sim::TableGeometry::kTopZ), sim::Vec3(0.3, 0.2, sim::TableGeometry::kTopZ)};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    base.children.push_back(Computer());
    builder.AddBody(Stick());
    builder.AddGraspable("usb");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    const sim::Vec3 at(kStickAt.x(), kStickAt.y(), kBodyHalfThickness + kFootBelow + parts::kRestGap);
    e.PlaceFree("usb", e.ToWorld(at), e.ToWorld(sim::Quat::Identity()));
    parts::RequireReach(e, e.ToWorld(at), kMinReach, kMaxReach);
    parts::RequireReach(e, e.ToWorld(sim::Vec3(kFaceX, kPortY, kPortZ)), kMinReach, kMaxReach);
  }

  ConditionPtr Success(const Episode&) const override {
    const double length = kPortDepth - kSensorFrom;
    return Detected("usb_tip", Volume{.body = "computer",
                                      .centre = sim::Vec3(kSensorFrom + length / 2, kPortY, kPortZ),
                                      .half_extents = sim::Vec3(length / 2, kPortHalfWidth, kPortHalfHeight)});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose usb = e.BodyPose("usb");
    const sim::Quat hand = TopDownGrasp(e.base_yaw());
    const sim::Vec3 grasp = usb.position + usb.orientation * kGraspInStick;
    // In the port: the stick level, its plug on the port's axis, its body short of the face;
    // the tool where it will hold it (the squeeze leaves the stick kSqueezeShift along the
    // tool's y from where it lay).
    const sim::Vec3 along = e.base().orientation * sim::Vec3::UnitX();
    const sim::Vec3 in_port(kFaceX - kShortOfFace - kBodyHalfLength, kPortY, kPortZ);
    const sim::Vec3 in = e.ToWorld(in_port + kGraspInStick) - kSqueezeShift * (hand * sim::Vec3::UnitY());
    const sim::Vec3 mouth = in - (kPlugHalfLength * 2 - kShortOfFace + kBeforeMouth) * along;
    const sim::Vec3 up(0, 0, 1);
    return {
        Keyframe(grasp + kAbove * up, hand, true),
        Keyframe(grasp, hand, false, true),
        Keyframe(grasp + kLift * up, hand, false, true),
        Keyframe(mouth - kLinedUp * along, hand, false),
        Keyframe(mouth, hand, false, true),
        Keyframe(in, hand, false, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_insert_usb_in_computer() { return std::make_unique<InsertUsbInComputer>(); }

}  // namespace mjbench::tasks
