// place_cups: hang 1, 2 or 3 mugs by their handles on the spokes of the mug tree. RLBench's
// place_cups task (rlbench/tasks/place_cups.py, the PerAct fork's version).
//
// Variation i asks for i + 1 mugs. Success (RLBench): nothing is grasped and each of the first
// i + 1 mugs is detected by one of the three spokes' sensors (NothingGrasped +
// OrConditions([DetectedCondition(mug_c, success_detector_s) for s in 0..2]) for c <= i). A
// spoke's sensor is the file's: a cylinder of radius 7 mm around the spoke's axis (the spoke is
// 6.6 mm in radius), from 5 cm inside the spoke's centre along its whole 9.5 cm length, so a mug
// counts only where its handle rests on the spoke.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw within +-pi/2): the
// tree (place_cups_holder_base, static) stands at (0.03, -0.149): a foot disc 0.153 m across, a
// trunk 3.2 cm across reaching 0.316 m up, and four spokes (1.3 cm across, 9.5 cm long, tilted 20
// degrees up) every 90 degrees, two at 0.21 m and two at 0.149 m, each carrying its sensor. The
// three mugs are dropped into mug_boundary (0.476 x 0.314 m centred at (-0.025, 0.22)) with any
// yaw and their centres at least 0.10 m apart (RLBench's SpawnBoundary), none in the robot's base.
// Mug c goes on spoke c.
//
// A mug is a thin-walled cup 6.6 cm across and 8.3 cm tall with a handle ring on one side, as the
// file's 51-part collision compound has it: twelve 5 mm wall boxes around the body, a thick
// bottom, and a handle of two arms and a post around a 2.1 x 3.0 cm hole, which a spoke threads;
// it stands on a foot ring of twelve capsules.
//
// The expert follows the file's waypoints for each mug in turn (RLBench repeats them, moving
// waypoint1 to the next mug and waypoint5 to the next spoke): above the mug (waypoint0), down
// to grasp its body from above (waypoint1), back up (waypoint2), beyond the spoke's tip with the
// handle in line with the spoke (waypoint3, waypoint4), along the spoke until the handle is on
// it (waypoint5), down until the handle's arm rests on the spoke, where it lets go (the fork's
// waypoint6), then back out of the way.
//
// Where this differs from RLBench, and why:
// - The collision compounds (51 convex meshes per mug, the tree's two cylinders and the spokes)
//   are boxes and cylinders: the mug's round wall is twelve boxes, its handle three. MuJoCo 2.2
//   has no concave meshes; a convex hull would fill the handle's hole.
// - A mug weighs 0.3 kg (a ceramic mug's weight); the file gives 1.25 kg.
// - A mug stands on a foot ring of twelve 4 mm capsules along the feet of its wall boxes (the
//   walls and the thick bottom start 2 mm above the table), not on the boxes: standing flush on
//   the table's box, a wall got MuJoCo 2.2's metre-deep box-box contact (tasks/README.md). 17 of
//   120 resets tipped or flipped a waiting mug within 4 s (with the capsules 0.5 mm below the
//   walls still 3: the landing pressed them 0.6 mm in; on the ring none). In test episode 10 a
//   phantom contact 0.78 m deep tipped mug0 by 30 degrees while the reset let the mugs settle,
//   just as the expert read its pose; the grasp closed 2.4 cm off, a finger on the handle's arm,
//   and the handle jammed on the spoke's tip instead of threading on.
// - A mug the variation leaves on the table may not stand in the robot's base either (RLBench's
//   mug_boundary reaches it at some base poses; the base threw such a mug across the table).
// - The expert closes the fingers on the body 45 degrees off the handle's side (the file's
//   waypoint1 has 30, where a finger's 2 cm wide tip comes down on the handle's arm) and 1 cm
//   below the rim (the file's 2.3 cm: our fingertips would then sweep the spoke when the hand
//   opens). The mug's pose on the spoke is the file's waypoint5 with the handle's axis laid
//   exactly along the spoke (the file's is 17 degrees off) and the hole centred on it, or its
//   mirror image; of the four grasps and two leans, the expert takes the one that keeps the hand
//   farthest from the rest of the tree, then the wrist nearest the middle of its range. It backs
//   the hand out along its axis after letting go.
// - The file also hangs a fourth mug (mug3) on the fourth spoke; RLBench's task never uses it
//   (its mugs, spokes and sensors are 0-2) and it is left out here; the fourth spoke is kept.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tasks/parts/geometry.h"
#include "tasks/parts/hand.h"
#include "tasks/parts/reach.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::Capsule;
using parts::Cylinder;

constexpr int kMugs = 3;

// The tree, in the task base's frame (heights above the table).
const sim::Vec3 kTreeAt(0.02999, -0.149, 0.0);
constexpr double kTreeFootRadius = 0.0767, kTreeFootBottom = -0.0018, kTreeFootTop = 0.0168;
constexpr double kTrunkRadius = 0.0161, kTrunkBottom = 0.0106, kTrunkTop = 0.3160;
// Spoke k points at azimuth -170 - 90 k degrees (in the base's frame), tilted 20 degrees up; its
// centre is 5.04 cm out from the trunk's axis, at 0.2099 m (spokes 0, 2) or 0.1489 m (1, 3).
constexpr double kSpokeRadius = 0.0066, kSpokeHalfLength = 0.0477;
constexpr double kSpokeTilt = 20.0 * M_PI / 180.0;
constexpr double kSpokeOut = 0.0504;
constexpr double kSpokeHigh = 0.2099, kSpokeLow = 0.1489;
// success_detector%d: a cylinder of radius 7 mm along the spoke, from 5 cm behind its centre for
// 9.54 cm.
constexpr double kSensorRadius = 0.007, kSensorOffset = -0.05, kSensorRange = 0.09544;

// A mug, about its origin (the centre of its bounding box, as in the file): the body's axis is
// 1.6 cm behind the origin (along -y), the handle in front (+y).
constexpr double kBodyAxisY = -0.016;
constexpr double kOuterRadius = 0.033, kWall = 0.005;
constexpr double kBottom = -0.0414, kRim = 0.0419;
constexpr double kFloorTop = -0.0177;  // the thick bottom
constexpr int kWallBoxes = 12;
constexpr double kHandleHalfX = 0.006;
constexpr double kArmFromY = 0.012, kArmToY = 0.046;  // the arms reach into the wall
constexpr double kPostFromY = 0.038;
constexpr double kUpperArm[2] = {0.016, 0.026}, kLowerArm[2] = {-0.024, -0.014};
// The handle's hole: between the wall (y 0.017) and the post, between the arms: 2.1 x 3.0 cm.
const sim::Vec3 kHoleCentre(0.0, (kBodyAxisY + kOuterRadius + kPostFromY) / 2, (kLowerArm[1] + kUpperArm[0]) / 2);
constexpr double kMugMass = 0.3;
// What a mug stands on (see the top comment): a foot ring of twelve capsules, one along the foot
// of each wall box, reaching down to kBottom; the walls and the thick bottom start this much
// higher, at the capsules' axes.
constexpr double kFootRadius = 0.002;
const sim::Rgba kMugColor = {0.92, 0.91, 0.87, 1.0};
const sim::Rgba kWood = {0.55, 0.38, 0.22, 1.0};

// mug_boundary, in the task base's frame.
const Eigen::Vector2d kBoundaryCentre(-0.025, 0.22), kBoundaryHalf(0.47606 / 2, 0.31353 / 2);
const Eigen::Vector2d kMugFootprint(kOuterRadius, 0.049);
constexpr double kMugMinDistance = 0.10;
// The least distance of a mug's centre from the robot's base axis: the base's plate and column
// reach 0.11 m from it, a mug 0.05 m from its centre.
constexpr double kClearOfRobot = 0.2;

// The expert. The tool point over the body's axis, 1 cm below the rim (waypoint1 has 2.3 cm: our
// fingertips, 1.3 cm below the tool point, would then sweep the spoke when the hand opens around
// the hung mug), and 0.13 m above that before and after the grasp (waypoint0, waypoint2).
constexpr double kGraspZ = 0.032, kAboveGrasp = 0.13;
// The hand's opening (tool y) turned from the handle's axis (mug x), about the mug's axis: the
// fingers close on the body 45 degrees off the handle's side (the file's waypoint1 has 30, where
// a finger's 2 cm wide tip comes down on the handle's arm), the same with the fingers swapped,
// and their mirror images.
constexpr double kGraspTurns[4] = {135.0 * M_PI / 180.0, -45.0 * M_PI / 180.0, 45.0 * M_PI / 180.0,
                                   -135.0 * M_PI / 180.0};
// Along the spoke's axis from its centre (outwards), where the handle's hole is centred: beyond
// the tip (waypoint3, 1 cm higher; waypoint4), then on the spoke (waypoint5); waypoint6 lowers
// the mug along its axis until the arm above the hole is 1.4 mm above the spoke.
constexpr double kBeyondTip = 0.12, kBeforeTip = 0.10, kOnSpoke = 0.015;
constexpr double kAboveLine = 0.01, kLowered = 0.007;
// The mug's roll about the spoke: its handle-to-body direction (-y) turned this far from the spoke
// frame's x (which points down and inwards), the mirror image of the file's waypoint5 (-143.5
// degrees with the handle's axis pointing inwards) through the spoke's vertical plane.
constexpr double kHangRoll = 143.5 * M_PI / 180.0;

constexpr double kRetreat = 0.06;  // back out along the hand's axis after letting go

sim::Pose Compose(const sim::Pose& a, const sim::Pose& b) {
  return sim::Pose{a.position + a.orientation * b.position, (a.orientation * b.orientation).normalized()};
}

std::string Mug(int c) { return "mug" + std::to_string(c); }
std::string Spoke(int k) { return "place_cups_holder_spoke" + std::to_string(k); }

// Spoke k's frame in the tree's frame: z along the spoke (outwards, 20 degrees up), x down and
// inwards, y horizontal; the origin at the spoke's centre.
sim::Pose SpokeFrame(int k) {
  const double az = (-170.0 - 90.0 * k) * M_PI / 180.0;
  const sim::Vec3 out(std::cos(az), std::sin(az), 0.0);
  const double c = std::cos(kSpokeTilt), s = std::sin(kSpokeTilt);
  sim::Pose p;
  p.orientation = parts::FromAxes(s * out - c * sim::Vec3::UnitZ(), sim::Vec3(-out.y(), out.x(), 0.0),
                                  c * out + s * sim::Vec3::UnitZ());
  p.position = kSpokeOut * out + sim::Vec3(0, 0, k % 2 == 0 ? kSpokeHigh : kSpokeLow);
  return p;
}

Volume SpokeSensor(int k) {
  const sim::Pose f = SpokeFrame(k);
  const sim::Vec3 along = f.orientation * sim::Vec3::UnitZ();
  return tasks::Cylinder("place_cups_holder_base", f.position + (kSensorOffset + kSensorRange / 2) * along,
                         kSensorRadius, kSensorRange / 2, f.orientation);
}

// The tool in the mug's frame when grasping: fingers down over the body's axis, the opening along
// the handle's axis (mug x), one way (flip false) or the other.
sim::Pose GraspInMug(double a) {
  sim::Pose g;
  g.position = sim::Vec3(0, kBodyAxisY, kGraspZ);
  g.orientation = parts::FromAxes({-std::sin(a), std::cos(a), 0}, {std::cos(a), std::sin(a), 0}, {0, 0, -1});
  return g;
}

// The mug in the spoke's frame with its handle threaded, the hole's centre at `hole` (spoke frame),
// moved `lowered` along its own down (-z, towards the arm above the hole), and the hand holding it
// leaning up and to one side of the spoke: counterclockwise (seen from
// above) as in the file's waypoint5, the handle's axis pointing inwards, or its mirror image.
sim::Pose MugOnSpoke(const sim::Vec3& hole, bool clockwise, double lowered = 0.0) {
  const double roll = clockwise ? kHangRoll : -kHangRoll;
  const sim::Vec3 x(0, 0, clockwise ? 1 : -1), y(std::cos(roll), std::sin(roll), 0);
  sim::Pose m;
  m.orientation = parts::FromAxes(x, y, x.cross(y));
  m.position = hole - lowered * x.cross(y) - m.orientation * kHoleCentre;
  return m;
}

// Distance from p to the segment a-b.
double ToSegment(const sim::Vec3& p, const sim::Vec3& a, const sim::Vec3& b) {
  const sim::Vec3 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// How far the hand (its body across the opening, and the two fingers) stays from the tree's trunk
// and the spokes other than `target` with the tool at `tool` (metres; negative: it hits one).
double TreeClearance(const sim::Pose& tree, const sim::Pose& tool, int target) {
  const sim::Vec3 x = tool.orientation * sim::Vec3::UnitX(), y = tool.orientation * sim::Vec3::UnitY(),
                  z = tool.orientation * sim::Vec3::UnitZ();
  std::vector<sim::Vec3> hand;
  for (double t = -parts::kHandHalfWidth; t <= parts::kHandHalfWidth + 1e-9; t += parts::kHandHalfWidth / 5) {
    for (double up : {parts::kHandUndersideAboveTool, parts::kHandUndersideAboveTool + 0.04}) {
      for (double d : {-parts::kHandHalfDepth, parts::kHandHalfDepth})
        hand.push_back(tool.position - up * z + t * y + d * x);
    }
  }
  for (double up = 0.0; up < parts::kHandUndersideAboveTool; up += 0.015) {
    for (double side : {-0.04, 0.04}) hand.push_back(tool.position - up * z + side * y);
  }
  double clear = std::numeric_limits<double>::infinity();
  const sim::Vec3 trunk_foot = tree.position + tree.orientation * sim::Vec3(0, 0, kTrunkBottom);
  const sim::Vec3 trunk_top = tree.position + tree.orientation * sim::Vec3(0, 0, kTrunkTop);
  for (const sim::Vec3& p : hand) {
    clear = std::min(clear, ToSegment(p, trunk_foot, trunk_top) - kTrunkRadius);
    for (int k = 0; k < 4; ++k) {
      if (k == target) continue;
      const sim::Pose f = Compose(tree, SpokeFrame(k));
      const sim::Vec3 along = f.orientation * sim::Vec3(0, 0, kSpokeHalfLength);
      clear = std::min(clear, ToSegment(p, f.position - along, f.position + along) - kSpokeRadius);
    }
  }
  return clear;
}

class PlaceCups : public Task {
 public:
  std::string name() const override { return "place_cups"; }
  int variation_count() const override { return 3; }
  std::pair<double, double> base_rotation_bounds() const override { return {-M_PI / 2, M_PI / 2}; }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string n = std::to_string(variation + 1);
    return {variation == 0 ? "place 1 cup on the cup holder" : "place " + n + " cups on the cup holder",
            "pick up " + n + " cups and place them on the holder", "move " + n + " cups from the table to the mug tree",
            "pick up " + n + " mugs and slide their handles onto the cup holder spokes"};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body tree;
    tree.name = "place_cups_holder_base";
    tree.pos = kTreeAt;
    tree.geoms.push_back(Cylinder({.name = "place_cups_holder_foot",
                                   .radius = kTreeFootRadius,
                                   .half_length = (kTreeFootTop - kTreeFootBottom) / 2,
                                   .pos = {0, 0, (kTreeFootTop + kTreeFootBottom) / 2},
                                   .rgba = kWood}));
    tree.geoms.push_back(Cylinder({.name = "place_cups_holder_trunk",
                                   .radius = kTrunkRadius,
                                   .half_length = (kTrunkTop - kTrunkBottom) / 2,
                                   .pos = {0, 0, (kTrunkTop + kTrunkBottom) / 2},
                                   .rgba = kWood}));
    for (int k = 0; k < 4; ++k) {
      const sim::Pose f = SpokeFrame(k);
      tree.geoms.push_back(Cylinder({.name = Spoke(k),
                                     .radius = kSpokeRadius,
                                     .half_length = kSpokeHalfLength,
                                     .pos = f.position,
                                     .quat = f.orientation,
                                     .rgba = kWood}));
    }
    base.children.push_back(tree);

    // Each mug: a ring of wall boxes on a foot ring of capsules, a thick bottom and the handle
    // (two arms and a post), all seen and touched.
    const double ring = kOuterRadius - kWall / 2;
    const double wall_half_width = (kOuterRadius)*std::tan(M_PI / kWallBoxes);
    const double walls_from = kBottom + kFootRadius;
    const double wall_half_height = (kRim - walls_from) / 2;
    for (int c = 0; c < kMugs; ++c) {
      sim::Body mug;
      mug.name = Mug(c);
      mug.pos = sim::Vec3(0.3, 0.1 * c, 0.1);  // every episode places it
      mug.joints.push_back(sim::FreeJoint(Mug(c) + "_free"));
      for (int k = 0; k < kWallBoxes; ++k) {
        const double a = 2 * M_PI * k / kWallBoxes;
        mug.geoms.push_back(
            Box({.name = Mug(c) + "_wall" + std::to_string(k),
                 .half = {kWall / 2, wall_half_width, wall_half_height},
                 .pos = {ring * std::cos(a), kBodyAxisY + ring * std::sin(a), walls_from + wall_half_height},
                 .quat = parts::Yaw(a),
                 .rgba = kMugColor,
                 .mass = 0.58 * kMugMass / kWallBoxes}));
        mug.geoms.push_back(Capsule({.name = Mug(c) + "_foot" + std::to_string(k),
                                     .radius = kFootRadius,
                                     .half_length = wall_half_width - kFootRadius,
                                     .pos = {ring * std::cos(a), kBodyAxisY + ring * std::sin(a), walls_from},
                                     .quat = parts::Yaw(a) * parts::AxisAngle(sim::Vec3::UnitX(), M_PI / 2),
                                     .rgba = kMugColor,
                                     .mass = 0.02 * kMugMass / kWallBoxes}));
      }
      const double floor_half = (kFloorTop - walls_from) / 2, floor_side = (kOuterRadius - kWall) * std::cos(M_PI / 4);
      mug.geoms.push_back(Box({.name = Mug(c) + "_bottom",
                               .half = {floor_side, floor_side, floor_half},
                               .pos = {0, kBodyAxisY, walls_from + floor_half},
                               .rgba = kMugColor,
                               .mass = 0.3 * kMugMass}));
      const double arm_half_y = (kArmToY - kArmFromY) / 2;
      for (const double* arm : {kUpperArm, kLowerArm}) {
        mug.geoms.push_back(Box({.name = Mug(c) + (arm == kUpperArm ? "_handle_upper" : "_handle_lower"),
                                 .half = {kHandleHalfX, arm_half_y, (arm[1] - arm[0]) / 2},
                                 .pos = {0, kArmFromY + arm_half_y, (arm[0] + arm[1]) / 2},
                                 .rgba = kMugColor,
                                 .mass = 0.035 * kMugMass}));
      }
      mug.geoms.push_back(Box({.name = Mug(c) + "_handle_post",
                               .half = {kHandleHalfX, (kArmToY - kPostFromY) / 2, (kUpperArm[0] - kLowerArm[1]) / 2},
                               .pos = {0, (kArmToY + kPostFromY) / 2, (kUpperArm[0] + kLowerArm[1]) / 2},
                               .rgba = kMugColor,
                               .mass = 0.03 * kMugMass}));
      builder.AddBody(mug);
      builder.AddGraspable(Mug(c));
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    parts::SpawnBoundary boundary(kBoundaryCentre, kBoundaryHalf);
    for (int c = 0; c < kMugs; ++c) {
      const parts::SpawnBoundary::Placement at = boundary.Place(rng, kMugFootprint, kMugMinDistance);
      const sim::Vec3 p(at.position.x(), at.position.y(), -kBottom + parts::kRestGap);
      e.PlaceFree(Mug(c), e.ToWorld(p), e.ToWorld(parts::Yaw(at.yaw)));
      if (c <= e.variation()) parts::RequireReach(e, e.ToWorld(p));
      // A mug the variation leaves on the table may still not stand in the robot's base, which
      // would throw it across the table (mug_boundary reaches the base at some base poses).
      sim::Vec3 from_robot = e.ToWorld(p) - e.scene().options().robot_base;
      from_robot.z() = 0;
      if (from_robot.norm() < kClearOfRobot) throw PlacementError("a mug stands in the robot's base");
    }
    for (int k = 0; k <= e.variation(); ++k) parts::RequireReach(e, e.ToWorld(kTreeAt + SpokeFrame(k).position));
  }

  ConditionPtr Success(const Episode& e) const override {
    std::vector<ConditionPtr> all = {NothingGrasped()};
    for (int c = 0; c <= e.variation(); ++c) {
      std::vector<ConditionPtr> on_a_spoke;
      for (int k = 0; k < kMugs; ++k) on_a_spoke.push_back(Detected(Mug(c), SpokeSensor(k)));
      all.push_back(AnyOf(on_a_spoke));
    }
    return AllOf(all);
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    std::vector<planner::KeyframeAction> keys;
    const sim::Pose tree{e.ToWorld(kTreeAt), e.base().orientation};
    for (int c = 0; c <= e.variation(); ++c) {
      const sim::Pose mug = e.BodyPose(Mug(c));
      const sim::Pose spoke = Compose(tree, SpokeFrame(c));
      // Of the four hands and the two sides the hand may lean to on the spoke, the one that keeps
      // the hand farthest from the rest of the tree while it threads the handle on; among those
      // clear by 2 cm, the one whose wrist is nearest the middle of its range at the grasp.
      double turn = kGraspTurns[0], best = -std::numeric_limits<double>::infinity();
      bool clockwise = false;
      for (const double a : kGraspTurns) {
        for (const bool cw : {false, true}) {
          const sim::Pose hold = GraspInMug(a);
          const sim::Pose g = Compose(mug, hold);
          const sim::Vec3 x = g.orientation * sim::Vec3::UnitX();
          const double wrist = std::abs(parts::WristEstimate(e, g.position, std::atan2(-x.y(), -x.x())));
          double clear = std::numeric_limits<double>::infinity();
          for (const double along : {kBeforeTip, kOnSpoke}) {
            const sim::Pose on = Compose(spoke, MugOnSpoke({0, 0, along}, cw, along == kOnSpoke ? kLowered : 0.0));
            clear = std::min(clear, TreeClearance(tree, Compose(on, hold), c));
          }
          const double score = std::min(clear, 0.02) - 0.001 * wrist;
          if (score > best) {
            best = score;
            turn = a;
            clockwise = cw;
          }
        }
      }
      const sim::Pose hold = GraspInMug(turn);
      const sim::Pose grasp = Compose(mug, hold);
      auto hand_with_hole_at = [&](const sim::Vec3& hole, double lowered = 0.0) {
        return Compose(Compose(spoke, MugOnSpoke(hole, clockwise, lowered)), hold);
      };
      const sim::Vec3 above = grasp.position + sim::Vec3(0, 0, kAboveGrasp);
      const sim::Pose beyond = hand_with_hole_at({-kAboveLine, 0, kBeyondTip});
      const sim::Pose before = hand_with_hole_at({0, 0, kBeforeTip});
      const sim::Pose on = hand_with_hole_at({0, 0, kOnSpoke});
      const sim::Pose lowered = hand_with_hole_at({0, 0, kOnSpoke}, kLowered);
      const sim::Vec3 back = lowered.position - kRetreat * (lowered.orientation * sim::Vec3::UnitZ());
      keys.push_back(Keyframe(above, grasp.orientation, true));
      keys.push_back(Keyframe(grasp.position, grasp.orientation, false, true));
      keys.push_back(Keyframe(above, grasp.orientation, false));
      keys.push_back(Keyframe(beyond.position, beyond.orientation, false));
      keys.push_back(Keyframe(before.position, before.orientation, false, true));
      keys.push_back(Keyframe(on.position, on.orientation, false, true));
      keys.push_back(Keyframe(lowered.position, lowered.orientation, true, true));
      keys.push_back(Keyframe(back, lowered.orientation, true, true));
    }
    return keys;
  }
};

}  // namespace

std::unique_ptr<Task> Make_place_cups() { return std::make_unique<PlaceCups>(); }

}  // namespace mjbench::tasks
