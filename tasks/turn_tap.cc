// turn_tap: turn the left or the right handle of a tap by a quarter turn.
// RLBench's turn_tap: success is the handle's revolute joint turned by more than 1.57 rad.
//
// The tap faces -x in its base frame (the robot at base yaw 0); "left" is +y, the left of someone
// facing the tap. Each handle is a cross bar on a hub, hinged about the vertical axis through its
// centre; the expert closes the fingers on the bar top-down at the axis and turns the tool about
// the axis, the pads pushing the bar round. The handles are not graspable: a weld to a body that
// can only turn about one axis fights the arm's servos (the tool axis the IK reaches is only
// within 1 deg of vertical), while the pads' contacts give a little.
#include <cmath>

#include "tasks/parts/articulation.h"
#include "tasks/parts/geometry.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

const char* kSides[] = {"left", "right"};
constexpr double kHandleY = 0.14;         // handle axes at y = +-kHandleY (the hand clears the spout)
constexpr double kColumnTop = 0.075;      // height of the handle columns (hinge origin)
constexpr double kBarZ = 0.034;           // bar centre above the hinge origin
constexpr double kGripZ = kBarZ + 0.004;  // tool point: the fingertips stay above the hub
constexpr double kTurn = 1.80;            // the expert's turn, rad (success needs 1.57)

const sim::Rgba kChrome = {0.72, 0.74, 0.78, 1.0};
const sim::Rgba kDark = {0.30, 0.31, 0.34, 1.0};
const sim::Rgba kHot = {0.80, 0.15, 0.12, 1.0};
const sim::Rgba kCold = {0.12, 0.30, 0.80, 1.0};

std::string HandleBody(int side) { return std::string(kSides[side]) + "_handle"; }
std::string HandleJoint(int side) { return std::string(kSides[side]) + "_joint"; }

class TurnTap : public Task {
 public:
  std::string name() const override { return "turn_tap"; }
  int variation_count() const override { return 2; }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string s = kSides[variation];
    return {"turn " + s + " tap", "rotate the " + s + " tap", "grasp the " + s + " tap and turn it"};
  }

  sim::Bounds base_region() const override {
    return {sim::Vec3(0.05, -0.25, sim::TableGeometry::kTopZ), sim::Vec3(0.40, 0.25, sim::TableGeometry::kTopZ)};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    using parts::Cylinder;
    sim::Body tap;
    tap.name = "tap";
    // Plate, the spout's column and spout (a capsule leaning out towards the front), handle columns.
    tap.geoms.push_back(
        parts::Box({.name = "tap_plate", .half = {0.05, 0.19, 0.008}, .pos = {0.01, 0, 0.008}, .rgba = kDark}));
    tap.geoms.push_back(Cylinder(
        {.name = "tap_column", .radius = 0.02, .half_length = 0.062, .pos = {0.01, 0, 0.07}, .rgba = kChrome}));
    tap.geoms.push_back(parts::Capsule({.name = "tap_spout",
                                        .radius = 0.012,
                                        .half_length = 0.045,
                                        .pos = {-0.035, 0, 0.12},
                                        .quat = parts::AxisAngle(sim::Vec3::UnitY(), -M_PI / 2 - 0.25),
                                        .rgba = kChrome}));
    tap.geoms.push_back(
        parts::Sphere({.name = "tap_spout_cap", .radius = 0.022, .pos = {0.01, 0, 0.132}, .rgba = kChrome}));
    for (int s = 0; s < 2; ++s) {
      const double y = s == 0 ? kHandleY : -kHandleY;
      tap.geoms.push_back(Cylinder({.name = std::string("tap_") + kSides[s] + "_column",
                                    .radius = 0.02,
                                    .half_length = kColumnTop / 2,
                                    .pos = {0, y, kColumnTop / 2},
                                    .rgba = kChrome}));
      // The handle: hub, a cross bar (along y at joint 0) and a coloured cap (hot left, cold right).
      sim::Body h;
      h.name = HandleBody(s);
      h.pos = sim::Vec3(0, y, kColumnTop);
      h.joints.push_back(sim::Joint{.name = HandleJoint(s),
                                    .type = sim::JointType::kHinge,
                                    .axis = sim::Vec3::UnitZ(),
                                    .range = std::array<double, 2>{-2.6, 2.6},
                                    .damping = 0.05,
                                    .armature = 0.002,
                                    .frictionloss = 0.02});  // a tap stays where it was turned
      h.geoms = {
          Cylinder({.name = h.name + "_hub",
                    .radius = 0.013,
                    .half_length = 0.011,
                    .pos = {0, 0, 0.011},
                    .rgba = kChrome,
                    .mass = 0.03}),
          parts::Box({.name = h.name + "_bar",
                      .half = {0.009, 0.045, 0.012},
                      .pos = {0, 0, kBarZ},
                      .rgba = kChrome,
                      .mass = 0.04}),
          // Decoration.
          parts::VisualShell(Cylinder({.name = h.name + "_cap",
                                       .radius = 0.008,
                                       .half_length = 0.0015,
                                       .pos = {0, 0, kBarZ + 0.0135},
                                       .rgba = s == 0 ? kHot : kCold,
                                       .mass = 0.002})),
      };
      tap.children.push_back(h);
    }
    base.children.push_back(tap);
    for (int s = 0; s < 2; ++s) {
      parts::ExcludeStaticParentContact(builder, "tap", HandleBody(s));
    }
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    for (int s = 0; s < 2; ++s) e.SetJoint(HandleJoint(s), 0.0);
  }

  ConditionPtr Success(const Episode& e) const override { return JointMoved(HandleJoint(e.variation()), 1.57); }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose h = e.BodyPose(HandleBody(e.variation()));
    const sim::Vec3 across = h.orientation * sim::Vec3::UnitX();  // the bar's width direction
    const sim::Vec3 grip = h.position + h.orientation * sim::Vec3(0, 0, kGripZ);
    // Fingers close across the bar: the opening direction (tool y, -sin yaw, cos yaw) along `across`.
    const double yaw = parts::NearestTurn(std::atan2(-across.x(), across.y()), M_PI, 0.0);
    // Turn the way that keeps the wrist's last joint nearer the middle of its range.
    const double turn = yaw > 0 ? -kTurn : kTurn;
    const sim::Vec3 up(0, 0, 1);
    return {
        Keyframe(grip + 0.10 * up, TopDownGrasp(yaw), true),
        Keyframe(grip, TopDownGrasp(yaw), true, true),
        Keyframe(grip, TopDownGrasp(yaw), false, true),
        Keyframe(grip, TopDownGrasp(yaw + turn / 2), false, true),
        Keyframe(grip, TopDownGrasp(yaw + turn), false, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_turn_tap() { return std::make_unique<TurnTap>(); }

}  // namespace mjbench::tasks
