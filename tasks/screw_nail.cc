// screw_nail: pick up the screwdriver lying on the block and screw in the nail that sticks out of
// the block's top. RLBench's screw_nail (rlbench/tasks/screw_nail.py in RLBench's repository).
//
// Success: the screwdriver grasped, then the nail's revolute joint turned past 1.4 rad, in that
// order (RLBench: ConditionSet([GraspedCondition(gripper, screw_driver), JointCondition(screw_joint,
// 1.4)], order_matters=True)). As in RLBench, a nail turned before the grasp counts from the tick
// the screwdriver is grasped.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw within +-3.14/2, the
// file's task): the block (static, 0.1 m along x, 0.2 m along y, 0.1 m tall) at the base; the nail
// on `screw_joint`, vertical through (0, -0.075), 0.103 m up, from 0 to 1.745 rad; its head as the
// file's three parts (a 6 mm cylinder whose top is 1.4 mm above the block, and on it two ridges
// 2 x 9 x 3 mm, 2 mm apart: the groove, along the base's x at joint 0); the screwdriver (dynamic,
// 0.118 kg, 0.218 m long) lying across the block along x, its handle towards the robot and its
// tip towards +x. Nothing is sampled but the base's pose (1 variation).
//
// The turn is contact physics: the screwdriver is welded to the hand (the project's grasp), and
// its blade, 0.41 mm thick and 6.28 mm wide as the file's, goes 2 mm down into the 2 mm groove and
// pushes the ridges round as the hand turns; nothing sets the joint. The blade turns 14.6 degrees
// (0.255 rad) in the groove before its corners meet the ridges.
//
// The expert follows the file's waypoints: 10.6 cm behind the handle's end on the screwdriver's
// axis (waypoint0), straight in along the axis to the grasp 1.8 cm from the handle's end, the
// fingers closing across it (waypoint1 and the gripper), 7.5 cm up (waypoint2), over the nail
// with the tip down 11.7 cm above the ridges (waypoint3), straight down into the groove
// (waypoint4), and turned anticlockwise about the vertical (waypoint5): six keyframes, computed from
// the screwdriver as it lies (the grasp leaves it on the tool's axis: the tip within 0.5 mm of it).
//
// Where this differs from RLBench, and why:
// - The turn is 1.8 rad (103 degrees), the file's waypoint5 90: with the blade's 0.255 rad of play
//   in the groove a 90-degree turn of the hand turns a nail that stays where the blade leaves it by
//   75 degrees (1.32 rad), short of 1.4; RLBench's joint is free (force mode, motor off), so
//   RLBench's nail may spin on ahead of its blade. The nail here ends near 1.55 rad (its stop, at
//   1.745, would be met by a turn of 2 rad).
// - The nail's joint has friction (0.03 N m), a little damping and armature (3e-3 kg m^2): a nail in
//   a block stays where it was turned, and MuJoCo's limits and contacts are softer the lighter what
//   they hold: with an armature of 1e-5 (the nail's own inertia is 6e-7 kg m^2) the arm's servos,
//   turning it against its stop, pushed it 0.33 rad past the stop; with 3e-3, 0.022 rad.
// - The wrist's last joint turns 331 degrees, and the turn needs 103 of them after the wrist has
//   lined the blade up with the groove: at some base yaws the file's orientation over the nail
//   leaves too little, so the expert lines the blade up either way round (blade and groove look
//   the same turned half a turn), whichever leaves more room.
// - The hand grasps the handle turned half a turn about its axis from the file's waypoint0 and 1
//   (the fingers are alike; the blade's thin side still lies along the tool's x): with the file's,
//   the wrist's last joint was at or near its limit for most placements, and in 2 of the first 5
//   test episodes (clang's build) the straight approach along the handle ran into the joints'
//   limits, so that the planner moved the joints instead and the hand swung into the screwdriver.
// - The tip goes 2 mm into the groove (the file's waypoint4: 0.8 mm), 0.5 mm above its bottom.
// - The screwdriver collides as a hidden 25 mm square box along its handle (seen as the file's
//   round handle, 25 mm across; the file's collision is a 25 mm, 88-vertex mesh along the handle and
//   shaft that MuJoCo 2.2 would turn into its convex hull), a 6.8 mm capsule for the shaft and the
//   file's blade box, all on one axis (the file's blade sits 0.4 mm off its shaft's axis). The
//   handle's box rests on two hidden 2 mm capsules along its underside, 0.3 mm below it: a box
//   lying flush on the block can get MuJoCo 2.2's metre-deep box-box contacts (tasks/README.md).
//   They lie 2 mm inside the handle's sides: flush with them, the closing fingers pressed on them
//   too and pitched the screwdriver up to 5 mrad in the hand (the tip 0.7 mm off the tool's axis).
//   The screwdriver's mass is split between handle and shaft so that its centre of mass is the file's.
// - The nail is seen as a 9.2 mm disc, the ridges and a dark strip along the groove (the file's
//   look is a 548-vertex mesh).
// - The screwdriver's and the nail's contacts are stiff and rule every pair they are in (solref
//   0.004 1, solimp 0.99 0.99 0.001, priority 1, as the charger's in parts/charger_socket.h),
//   chosen by measurement: with MuJoCo's defaults the fingers' squeeze sank 5 mm into the handle
//   and the tip came down up to 3.4 mm off the groove's centre line (beside a ridge rather than in
//   the groove, in one test episode); with these the fingers sink at most 0.81 mm,
//   and the blade goes at most 0.11 mm into a ridge (25 test and 50 training episodes).
// - RLBench drops the base anywhere in its workspace and retries placements it cannot reach; here
//   it is drawn 0.1-0.4 m along the table, the grasp's approach must lie 0.32-0.75 m from the arm's
//   base and the nail 0.32-0.68 m.
#include <cmath>

#include "tasks/parts/articulation.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::Capsule;
using parts::CollisionOnly;
using parts::Cylinder;
using parts::VisualOnly;
using parts::VisualShell;

// The block (static), in the task base's frame: 0.1 m along x, 0.2 m along y, 0.1 m tall.
const sim::Vec3 kBlockHalf(0.05, 0.1, 0.05);
constexpr double kBlockTop = 0.1;
const sim::Rgba kWood = {0.7648, 0.6391, 0.3952, 1.0};

// The nail: screw_joint's axis, vertical through (0, -0.075) of the base, its frame 0.103 m up.
const sim::Vec3 kScrewAt(0.0, -0.075, 0.103);
constexpr double kScrewMax = 1.745329;  // the joint's upper limit (100 degrees); it starts at 0
// Its head, in the joint's frame: a 6 mm cylinder from 1.6 mm below to 6.4 mm above it, and the
// two 2 x 9 x 3 mm ridges on top that make the groove, 2 mm wide, along x at joint 0.
constexpr double kHeadRadius = 0.003;
constexpr double kHeadBottom = -0.0016, kHeadTop = 0.0064;
constexpr double kRidgeHalfThickness = 0.001, kRidgeHalfLength = 0.0045, kRidgeHalfHeight = 0.0015;
constexpr double kGrooveHalfWidth = 0.001;
constexpr double kRidgeTop = 0.0089;
constexpr double kScrewMass = 0.1;
const sim::Rgba kSteel = {0.7, 0.7, 0.7, 1.0};
const sim::Rgba kSlotDark = {0.35, 0.35, 0.35, 1.0};

// The screwdriver's and the nail's contacts are stiff and rule every pair they are in.
sim::Geom Stiff(sim::Geom g) {
  g.solref = "0.004 1";
  g.solimp = "0.99 0.99 0.001";
  g.priority = 1;
  return g;
}

// The screwdriver, in its own frame (the file's shape frame): its axis is z, the handle towards
// +z, the tip at -z; the blade is thin along x. It lies on the block along the base's x, tip
// towards +x, its x pointing down.
constexpr double kHandleHalfWidth = 0.0125;
constexpr double kHandleFront = 0.01334, kHandleBack = 0.10894;  // along z
constexpr double kShaftRadius = 0.00342;
constexpr double kTipZ = -0.10894;  // the blade's end
constexpr double kBladeHalfThickness = 0.000205, kBladeHalfWidth = 0.00314, kBladeHalfLength = 0.00314;
constexpr double kHandleMass = 0.0884, kShaftMass = 0.0296;  // 0.118 kg, its centre of mass 3.4 cm into the handle
const sim::Rgba kHandleRed = {0.41, 0.12, 0.08, 1.0};
const sim::Rgba kShaftGrey = {0.6, 0.6, 0.6, 1.0};
// Hidden capsules the handle lies on, along the edges of its underside, reaching past it.
constexpr double kFootRadius = 0.002;
constexpr double kFootBelow = 0.0003;
constexpr double kFootInset = 0.002;  // inside the handle's sides, where the fingers do not reach them
// Where it lies (the file's screw_driver), in the base's frame.
const sim::Vec3 kScrewdriverAt(0.00804, 0.05093, kBlockTop + kHandleHalfWidth + kFootBelow + parts::kRestGap);
sim::Quat LyingScrewdriver() { return parts::FromAxes({0, 0, -1}, {0, -1, 0}, {-1, 0, 0}); }

// The expert. The grasp (the file's waypoint1): on the handle's axis 1.8 cm from its end, the
// tool's z along the screwdriver towards the tip, its x along the blade's thin side.
constexpr double kGraspZ = 0.09113;
constexpr double kApproachZ = 0.19712;  // waypoint0: 10.6 cm further back along the axis
constexpr double kLift = 0.075;         // waypoint2
constexpr double kTipToTool = kGraspZ - kTipZ;
constexpr double kAboveScrew = 0.118;   // waypoint3: 11.8 cm above waypoint4
constexpr double kTipInGroove = 0.002;  // the tip this far below the ridges' tops (0.5 mm above the groove's bottom)
constexpr double kTurn = 1.8;           // anticlockwise about the vertical, rad

const char* kInstructions[] = {
    "screw the nail in to the block",
    "pick up the screwdriver and screw in the protruding nail",
    ("grasping the screw driver by its handle, slide its tip into the groove on the end of the nail, and rotate the "
     "screw driver in an anti clockwise direction around the vertical axis"),
    "lift the screwdriver up by its handle, lower its tip into the protruding nail, and screw in the nail",
};

class ScrewNail : public Task {
 public:
  std::string name() const override { return "screw_nail"; }
  int variation_count() const override { return 1; }
  std::vector<std::string> Instructions(int) const override {
    return {std::begin(kInstructions), std::end(kInstructions)};
  }
  std::pair<double, double> base_rotation_bounds() const override { return {-3.14 / 2, 3.14 / 2}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.1, -0.25, sim::TableGeometry::kTopZ), sim::Vec3(0.4, 0.25, sim::TableGeometry::kTopZ)};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body block;
    block.name = "block";
    block.pos = sim::Vec3(0, 0, kBlockHalf.z());
    block.geoms.push_back(Box({.name = "block", .half = kBlockHalf, .rgba = kWood}));

    sim::Body screw;
    screw.name = "screw";
    screw.pos = kScrewAt - block.pos;
    screw.joints.push_back(sim::Joint{.name = "screw_joint",
                                      .type = sim::JointType::kHinge,
                                      .axis = sim::Vec3::UnitZ(),
                                      .range = std::array<double, 2>{0.0, kScrewMax},
                                      .damping = 0.002,
                                      .armature = 3e-3,
                                      .frictionloss = 0.03});
    const double head_volume = M_PI * kHeadRadius * kHeadRadius * (kHeadTop - kHeadBottom);
    const double ridge_volume = 8 * kRidgeHalfThickness * kRidgeHalfLength * kRidgeHalfHeight;
    const double density = kScrewMass / (head_volume + 2 * ridge_volume);
    screw.geoms.push_back(Stiff(CollisionOnly(Cylinder({.name = "screw_head",
                                                        .radius = kHeadRadius,
                                                        .half_length = (kHeadTop - kHeadBottom) / 2,
                                                        .pos = {0, 0, (kHeadTop + kHeadBottom) / 2},
                                                        .rgba = kSteel,
                                                        .mass = density * head_volume}))));
    for (int side = 0; side < 2; ++side) {
      const double y = (side == 0 ? 1 : -1) * (kGrooveHalfWidth + kRidgeHalfThickness);
      screw.geoms.push_back(Stiff(Box({.name = std::string("screw_ridge") + (side == 0 ? "_left" : "_right"),
                                       .half = {kRidgeHalfLength, kRidgeHalfThickness, kRidgeHalfHeight},
                                       .pos = {0, y, kRidgeTop - kRidgeHalfHeight},
                                       .rgba = kSteel,
                                       .mass = density * ridge_volume})));
    }
    // What is seen of the head (the file's screw_visual): a 9.2 mm disc up to the groove's bottom,
    // sunk 1 cm into the block, and the dark strip along the groove.
    constexpr double kVisualRadius = 0.00462, kVisualBottom = -0.0039;
    screw.geoms.push_back(VisualOnly(Cylinder({.name = "screw_visual",
                                               .radius = kVisualRadius,
                                               .half_length = (kHeadTop - kVisualBottom) / 2 - 0.0002,
                                               .pos = {0, 0, (kHeadTop + kVisualBottom) / 2 - 0.0002},
                                               .rgba = kSteel})));
    screw.geoms.push_back(VisualOnly(Box({.name = "screw_visual_strip",
                                          .half = {0.004, 0.00098, 0.0001},
                                          .pos = {0, 0, kHeadTop - 0.0001},
                                          .rgba = kSlotDark})));
    block.children.push_back(screw);
    base.children.push_back(block);
    parts::ExcludeStaticParentContact(builder, "block", "screw");

    builder.AddBody(Screwdriver());
    builder.AddGraspable("screw_driver");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    e.SetJoint("screw_joint", 0.0);
    e.PlaceFree("screw_driver", e.ToWorld(kScrewdriverAt), e.ToWorld(LyingScrewdriver()));
    parts::RequireReach(e, e.ToWorld(kScrewdriverAt + LyingScrewdriver() * sim::Vec3(0, 0, kApproachZ)), 0.32, 0.75);
    // Farther out the arm reaches over the nail almost straight, and the straight way down from
    // there can leave the joints' range (test episode 12 of clang's build, 0.74 m out).
    parts::RequireReach(e, e.ToWorld(kScrewAt), 0.32, 0.68);
  }

  ConditionPtr Success(const Episode&) const override {
    return AllOf({Grasped("screw_driver"), JointMoved("screw_joint", 1.4)}, true);
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose driver = e.BodyPose("screw_driver");
    // The tool in the screwdriver's frame: z towards the tip, x along the blade's thin side, up
    // while it lies (the file's waypoint1 turned half a turn about the hand's axis; see the top).
    const sim::Quat take = driver.orientation * parts::AxisAngle(sim::Vec3::UnitY(), M_PI);
    const auto on_axis = [&](double z) { return sim::Vec3(driver.position + driver.orientation * sim::Vec3(0, 0, z)); };
    const sim::Vec3 up(0, 0, 1);
    const sim::Vec3 grasp = on_axis(kGraspZ);

    // Over the nail, pointing down: the blade's width (the tool's y) along the groove, either way
    // round (the blade and the groove look the same turned half a turn); of the two, the one that
    // leaves the wrist's last joint room for the turn.
    const sim::Pose screw = e.BodyPose("screw");
    const sim::Vec3 groove = screw.orientation * sim::Vec3::UnitX();
    const double along = std::atan2(groove.y(), groove.x());
    const sim::Vec3 tip = screw.position + sim::Vec3(0, 0, kRidgeTop - kTipInGroove);
    double best_yaw = 0, best_margin = -1e9;
    for (double yaw : {along - M_PI / 2, along + M_PI / 2}) {
      yaw = parts::WrapAngle(yaw);
      const double start = parts::WristEstimate(e, tip, yaw);
      const double margin = std::min(2.8973 - start, start - kTurn + 2.8973);
      if (margin > best_margin) best_margin = margin, best_yaw = yaw;
    }
    const sim::Vec3 in_groove = tip + kTipToTool * up;
    return {
        Keyframe(on_axis(kApproachZ), take, true),
        Keyframe(grasp, take, false, true),
        Keyframe(grasp + kLift * up, take, false, true),
        Keyframe(in_groove + kAboveScrew * up, TopDownGrasp(best_yaw), false),
        Keyframe(in_groove, TopDownGrasp(best_yaw), false, true),
        Keyframe(in_groove, TopDownGrasp(best_yaw + kTurn), false, true),
    };
  }

 private:
  static sim::Body Screwdriver() {
    sim::Body d;
    d.name = "screw_driver";
    d.joints.push_back(sim::FreeJoint("screw_driver_free"));
    const double handle_half = (kHandleBack - kHandleFront) / 2, handle_mid = (kHandleBack + kHandleFront) / 2;
    d.geoms.push_back(VisualShell(Cylinder({.name = "screw_driver_handle",
                                            .radius = kHandleHalfWidth,
                                            .half_length = handle_half,
                                            .pos = {0, 0, handle_mid},
                                            .rgba = kHandleRed,
                                            .mass = 0.0})));
    d.geoms.push_back(Stiff(CollisionOnly(Box({.name = "screw_driver_grip",
                                               .half = {kHandleHalfWidth, kHandleHalfWidth, handle_half},
                                               .pos = {0, 0, handle_mid},
                                               .rgba = kHandleRed,
                                               .mass = kHandleMass - 2 * 0.0005}))));
    for (int k = 0; k < 2; ++k) {
      d.geoms.push_back(Stiff(
          CollisionOnly(Capsule({.name = "screw_driver_foot" + std::to_string(k + 1),
                                 .radius = kFootRadius,
                                 .half_length = handle_half - kFootRadius,
                                 .pos = {kHandleHalfWidth + kFootBelow - kFootRadius,
                                         (k == 0 ? -1 : 1) * (kHandleHalfWidth - kFootRadius - kFootInset), handle_mid},
                                 .rgba = kHandleRed,
                                 .mass = 0.0005}))));
    }
    const double blade_root = kTipZ + 2 * kBladeHalfLength;
    d.geoms.push_back(Stiff(Capsule({.name = "screw_driver_shaft",
                                     .radius = kShaftRadius,
                                     .half_length = (kHandleFront - blade_root - kShaftRadius) / 2,
                                     .pos = {0, 0, (kHandleFront + blade_root + kShaftRadius) / 2},
                                     .rgba = kShaftGrey,
                                     .mass = kShaftMass - 0.0003})));
    d.geoms.push_back(Stiff(Box({.name = "screw_driver_blade",
                                 .half = {kBladeHalfThickness, kBladeHalfWidth, kBladeHalfLength},
                                 .pos = {0, 0, kTipZ + kBladeHalfLength},
                                 .rgba = kShaftGrey,
                                 .mass = 0.0003})));
    return d;
  }
};

}  // namespace

std::unique_ptr<Task> Make_screw_nail() { return std::make_unique<ScrewNail>(); }

}  // namespace mjbench::tasks
