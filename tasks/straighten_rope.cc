// straighten_rope: pull the rope straight, its head onto one green area and its tail onto the
// other. COLOSSEUM's straighten_rope (colosseum/rlbench/tasks/straighten_rope.py in COLOSSEUM's
// repository), identical to RLBench's.
//
// Success: the rope's head and its tail each detected by its sensor at the same tick (COLOSSEUM and
// RLBench: DetectedCondition(head, success_head) and DetectedCondition(tail, success_tail)). Each
// sensor is the file's box of 0.1 m across the rope's line by 0.06 m along it, from 2 mm below
// the task base to 18 mm above it, over its green area: some of the end segment's capsule must
// lie inside it, so an end held higher than about 2 cm above the table does not count.
//
// Laid out as RLBench's scene file has it, in the task base's frame (any base yaw in [-3.14, 3.14],
// RLBench's default): the rope is the file's chain of 18 segments, 1 cm thick and 2 cm long (the
// head, Cylinder1-16 and the tail), 22.6-23.2 mm apart, each joined to the next by a ball joint
// (the file's spherical Joint0-16, free in force mode). It lies on the table in the file's S
// curve from the head at (-0.147, -0.166) to the tail at (-0.047, 0.083); 0.388 m from the head's
// centre to the tail's along the chain, which is also the distance between the two areas' centres:
// the head's area (the file's head_target, 0.1 x 0.05 m) at (-0.127, -0.293), the tail's (the
// file's head_tail) at (-0.127, 0.095). The segments weigh the file's 25.1 g, the tail 1.6 g.
//
// The expert follows the file's waypoints, gripping each end in turn: down onto the tail
// (waypoint0) and close, drag it to (-0.107, 0.179) (waypoint1) while the hand turns 90 degrees,
// which lays the tail's end along the line to the head, let go and lift (waypoint2), then over the
// head (waypoint3), down and close (waypoint4), and drag the head to (-0.131, -0.308) (waypoint5)
// while the hand turns 110 degrees. The hand's turn in the first stroke matters: it turns the tail,
// held in the pads, until the rope leaves it along the line to the head (in a stand-alone model,
// dragged without turning, the tail stayed crosswise and the last pull left it hooked across the
// line, its centre 1.3 cm short of its area). The last pull lays the rope straight and drags the
// tail back from beyond its area towards it; the task is solved in that stroke, as soon as both
// ends reach into their sensors (test episode 0: the head's centre at y -0.256, the tail's at
// 0.124), and the stroke stops there.
//
// Physics. The chain is one free body (the tail, the file's root) with the other segments nested
// below it, each on a ball joint midway between its centre and its parent's. The segments are
// capsules (radius 5 mm, 2 cm long, the file's cylinders' size): a capsule on the table box gets
// two contact points in MuJoCo 2.2 where a cylinder gets one and rolls. Every ball joint has a
// damping of 1e-3 N m s/rad and an armature of 1e-4 kg m^2 and no stiffness (the file's joints are
// free: the rope has no rest shape to spring back to). Measured on a stand-alone model of the rope
// dragged by its ends with the platform's settings (2 ms, Euler, 50 iterations): with neither
// damping nor armature the chain blew up in the first stroke (joint speeds of 1e7); damping 1e-4
// held (peak joint speeds of 19 as the rope went taut; 12 with these values); 1e-2 made it creep
// (its fastest joint still at 0.0044 half a second after it was laid down, against 0.0001). With
// these values the rope is at rest after the set-up's 10 ticks and within a second after each
// stroke. It is the physics' price: the 35 contacts of its 18 capsules on the table make this scene
// step about 10 times slower than a one-block task's (about 2,600 against 31,000 steps/s on the
// busy 2-core VM; the rope alone 4,100, without its contacts 11,000-18,000).
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - The head and the tail are graspable (the gripper welds them to the hand when it closes on
//   them). RLBench registers no graspable objects here, so its fingers hold the rope by friction
//   alone; a weld does not depend on how well MuJoCo's soft contacts pinch a 1 cm capsule between
//   the pads while the 0.43 kg rope drags on the table (a friction grip was not tried).
// - The segments are capsules, not cylinders (above); the ends are rounded, 2 cm long overall
//   like the file's.
// - The rope rests on the table (its axis 5.5 mm above it as placed, 5 mm once it has settled); in
//   the file its axis is 2.4 mm above the task base, which here is the table's top.
// - The expert's tool point is 15 mm above the table when it grips an end (the fingertips 2 mm
//   above it): the file's waypoints are at the table (its tool point is at the fingertips). It
//   comes down onto the tail from 6 cm above it, as it does onto the head (RLBench plans straight
//   to waypoint0). Of the two equivalent hand turns (the gripper is symmetric) it takes, for each
//   end, the one that keeps the wrist nearer the middle of its range along the stroke.
// - RLBench randomises nothing in the rope: its shape is the file's in every episode (the task's
//   init_episode only returns the instructions); the episode draws the base's place and yaw.
// - RLBench drops the task base anywhere on its workspace and retries placements whose waypoints
//   the arm cannot reach; here the base is drawn where the rope lies in front of the robot, and a
//   placement whose tool points are out of comfortable reach, or where a segment comes within
//   0.25 m of the robot's base, is drawn again.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr int kSegments = 18;
// The segments' centres in the task base's frame (x, y), from the tail (the file's root, index 0)
// through Cylinder16 ... Cylinder1 to the head (index 17).
constexpr std::array<std::array<double, 2>, kSegments> kCentres = {{
    {-0.0474, 0.0826},   // tail
    {-0.0699, 0.0806},   // Cylinder16
    {-0.0912, 0.0729},   // Cylinder15
    {-0.1091, 0.0590},   // Cylinder14
    {-0.1230, 0.0412},   // Cylinder13
    {-0.1306, 0.0198},   // Cylinder12
    {-0.1303, -0.0029},  // Cylinder11
    {-0.1224, -0.0241},  // Cylinder10
    {-0.1084, -0.0419},  // Cylinder9
    {-0.0917, -0.0570},  // Cylinder8
    {-0.0763, -0.0735},  // Cylinder7
    {-0.0666, -0.0940},  // Cylinder6
    {-0.0644, -0.1166},  // Cylinder5
    {-0.0702, -0.1386},  // Cylinder4
    {-0.0831, -0.1573},  // Cylinder3
    {-0.1022, -0.1697},  // Cylinder2
    {-0.1249, -0.1728},  // Cylinder1
    {-0.1467, -0.1661},  // head
}};
constexpr double kRadius = 0.005;                         // the file's 1 cm thick cylinders
constexpr double kHalfLength = 0.005;                     // the capsule's cylinder part: 2 cm long overall
constexpr double kSegmentMass = 0.025133;                 // the file's
constexpr double kTailMass = 0.001571;                    // the file's
constexpr double kJointDamping = 1e-3;                    // N m s/rad (see the header)
constexpr double kJointArmature = 1e-4;                   // kg m^2
constexpr sim::Rgba kRopeColor = {1.0, 0.25, 0.25, 1.0};  // the file's segments and tail
constexpr sim::Rgba kHeadColor = {1.0, 0.0, 0.0, 1.0};    // the file's head

// The two areas (the file's planes, 0.1 x 0.05 m, in the base's frame) and their sensors, boxes
// over them: 0.1 m along x, 0.06 m along y, z from -0.002 to 0.018 above the base.
const sim::Vec3 kHeadTargetAt(-0.127, -0.293, 0.0);
const sim::Vec3 kTailTargetAt(-0.127, 0.095, 0.0);
const sim::Vec3 kAreaHalf(0.05, 0.025, 0.0001);
constexpr sim::Rgba kHeadTargetColor = {0.2, 0.5, 0.2, 1.0};
constexpr sim::Rgba kTailTargetColor = {0.2, 0.7, 0.2, 1.0};
const sim::Vec3 kSensorCentre(0, 0, 0.008);  // in the area's frame
const sim::Vec3 kSensorHalf(0.05, 0.03, 0.01);

// The file's waypoints (x, y in the base's frame) and the yaw of the hand's opening (tool y)
// there, from the base's +y.
struct Waypoint {
  double x, y, yaw;
};
constexpr Waypoint kOnTail = {-0.047, 0.082, 0.0};                  // waypoint0
constexpr Waypoint kTailTo = {-0.107, 0.179, M_PI / 2};             // waypoint1
constexpr Waypoint kOnHead = {-0.149, -0.164, -25.0 * M_PI / 180};  // waypoint4 (and 3 above it)
constexpr Waypoint kHeadTo = {-0.131, -0.308, 85.0 * M_PI / 180};   // waypoint5
constexpr double kGripHeight = 0.015;     // tool point above the table: fingertips 2 mm above it
constexpr double kLiftAfterTail = 0.053;  // waypoint2 above waypoint1
constexpr double kAboveHead = 0.06;       // waypoint3 above waypoint4, and the approach to the tail
constexpr double kClearOfRobot = 0.25;    // every segment from the robot's base, horizontally

std::string SegmentName(int i) {
  if (i == 0) return "rope_tail";
  if (i == kSegments - 1) return "rope_head";
  return "rope_segment" + std::to_string(kSegments - 1 - i);  // the file's CylinderN
}

sim::Vec3 Centre(int i) { return {kCentres[i][0], kCentres[i][1], kRadius + parts::kRestGap}; }

// The ball joint between segment i - 1 and segment i: midway between their centres.
sim::Vec3 JointAt(int i) { return 0.5 * (Centre(i - 1) + Centre(i)); }

// The direction of segment i's axis, towards the head: the tail's from its centre to its joint,
// the head's from its joint to its centre, the others' from joint to joint.
double AxisYaw(int i) {
  const sim::Vec3 from = i == 0 ? Centre(0) : JointAt(i);
  const sim::Vec3 to = i == 0 ? JointAt(1) : i == kSegments - 1 ? Centre(i) : JointAt(i + 1);
  return std::atan2(to.y() - from.y(), to.x() - from.x());
}

// The chain as nested bodies: segment i's frame lies at its joint (the tail's at its centre) with
// x along its axis; its capsule lies along x, centred on its centre.
sim::Body Segment(int i) {
  sim::Body b;
  b.name = SegmentName(i);
  const sim::Vec3 origin = i == 0 ? Centre(0) : JointAt(i);
  if (i > 0) {
    const sim::Vec3 parent_origin = i == 1 ? Centre(0) : JointAt(i - 1);
    b.pos = parts::Yaw(-AxisYaw(i - 1)) * (origin - parent_origin);
    b.quat = parts::Yaw(AxisYaw(i) - AxisYaw(i - 1));
    sim::Joint ball;  // unlimited, as the file's cyclic spherical joints
    ball.name = b.name + "_joint";
    ball.type = sim::JointType::kBall;
    ball.damping = kJointDamping;
    ball.armature = kJointArmature;
    b.joints.push_back(ball);
  }
  const double along = i == 0 ? 0.0 : (Centre(i) - origin).norm();
  b.geoms.push_back(parts::Capsule({.name = b.name + "_geom",
                                    .radius = kRadius,
                                    .half_length = kHalfLength,
                                    .pos = {along, 0, 0},
                                    .quat = parts::AxisAngle(sim::Vec3::UnitY(), M_PI / 2),
                                    .rgba = i == kSegments - 1 ? kHeadColor : kRopeColor,
                                    .mass = i == 0 ? kTailMass : kSegmentMass}));
  if (i + 1 < kSegments) b.children.push_back(Segment(i + 1));
  return b;
}

sim::Body Area(const std::string& name, const sim::Vec3& at, const sim::Rgba& rgba) {
  sim::Body area;
  area.name = name;
  area.pos = at;
  area.geoms.push_back(parts::VisualOnly(
      parts::Box({.name = name + "_plane", .half = kAreaHalf, .pos = {0, 0, kAreaHalf.z()}, .rgba = rgba})));
  return area;
}

class StraightenRope : public Task {
 public:
  std::string name() const override { return "straighten_rope"; }
  int variation_count() const override { return 1; }

  std::vector<std::string> Instructions(int) const override {
    return {"straighten rope",
            "pull the rope straight",
            "grasping each end of the rope in turn, leave the rope straight on the table",
            "pull each end of the rope until is is straight",
            "tighten the rope",
            "pull the rope tight"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-3.14, 3.14}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.18, -0.10, sim::TableGeometry::kTopZ), sim::Vec3(0.32, 0.10, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override {
    std::vector<std::string> rope = {"rope_tail_target", "rope_head_target"};
    for (int i = 1; i + 1 < kSegments; ++i) rope.push_back(SegmentName(i));
    return {rope, {}};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    base.children.push_back(Area("rope_head_target", kHeadTargetAt, kHeadTargetColor));
    base.children.push_back(Area("rope_tail_target", kTailTargetAt, kTailTargetColor));
    sim::Body rope = Segment(0);
    rope.joints.insert(rope.joints.begin(), sim::FreeJoint("rope_free"));
    builder.AddBody(rope);
    builder.AddGraspable("rope_tail");
    builder.AddGraspable("rope_head");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    // The chain's ball joints are at rest (the file's curve) after every reset; only the tail,
    // its root, is placed.
    e.PlaceFree("rope_tail", e.ToWorld(Centre(0)), e.ToWorld(parts::Yaw(AxisYaw(0))));
    for (const Waypoint& w : {kOnTail, kTailTo, kOnHead, kHeadTo}) parts::RequireReach(e, Point(e, w, 0), 0.32, 0.7);
    for (int i = 0; i < kSegments; ++i) {
      sim::Vec3 d = e.ToWorld(Centre(i)) - e.scene().options().robot_base;
      d.z() = 0;
      if (d.norm() < kClearOfRobot) throw PlacementError("the rope lies too close to the robot's base");
    }
  }

  ConditionPtr Success(const Episode&) const override {
    return AllOf({Detected("rope_head", Volume{"rope_head_target", kSensorCentre, kSensorHalf}),
                  Detected("rope_tail", Volume{"rope_tail_target", kSensorCentre, kSensorHalf})});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Vec3 up = sim::Vec3::UnitZ();
    const double tail_turn = HalfTurn(e, kOnTail, kTailTo) ? M_PI : 0.0;
    const double head_turn = HalfTurn(e, kOnHead, kHeadTo) ? M_PI : 0.0;
    const sim::Quat on_tail = Hand(e, kOnTail, tail_turn), tail_to = Hand(e, kTailTo, tail_turn);
    const sim::Quat on_head = Hand(e, kOnHead, head_turn), head_to = Hand(e, kHeadTo, head_turn);
    const sim::Vec3 tail = Point(e, kOnTail, kGripHeight), tail_end = Point(e, kTailTo, kGripHeight);
    const sim::Vec3 head = Point(e, kOnHead, kGripHeight), head_end = Point(e, kHeadTo, kGripHeight);
    return {
        Keyframe(tail + kAboveHead * up, on_tail, true),
        Keyframe(tail, on_tail, false, true),                           // waypoint0: onto the tail and close
        Keyframe(tail_end, tail_to, false, true),                       // waypoint1
        Keyframe(tail_end, tail_to, true, true),                        // let go
        Keyframe(tail_end + kLiftAfterTail * up, tail_to, true, true),  // waypoint2
        Keyframe(head + kAboveHead * up, on_head, true),                // waypoint3
        Keyframe(head, on_head, false, true),                           // waypoint4: onto the head and close
        Keyframe(head_end, head_to, false, true),                       // waypoint5
    };
  }

 private:
  // A waypoint's tool point in the world, `height` above the table.
  static sim::Vec3 Point(const Episode& e, const Waypoint& w, double height) {
    return e.ToWorld(sim::Vec3(w.x, w.y, height));
  }
  // The hand over a waypoint: fingers down, the opening turned as the file's, plus `turn`.
  static sim::Quat Hand(const Episode& e, const Waypoint& w, double turn) {
    return TopDownGrasp(parts::WrapAngle(e.base_yaw() + w.yaw + turn));
  }

  // Whether the hand turned half a turn keeps the wrist nearer the middle of its range over a
  // stroke from `from` to `to`: the hand turns with the stroke (and the end it holds with it), so
  // the wrist goes on from where it starts, its start angle wrapped into [-pi, pi].
  static bool HalfTurn(const Episode& e, const Waypoint& from, const Waypoint& to) {
    auto worst = [&](double turn) {
      const double start = parts::WristEstimate(e, Point(e, from, 0), e.base_yaw() + from.yaw + turn);
      const double end = parts::WristEstimate(e, Point(e, to, 0), e.base_yaw() + to.yaw + turn);
      const double wrapped = parts::WrapAngle(start);
      return std::max(std::abs(wrapped), std::abs(wrapped + end - start));
    };
    return worst(M_PI) < worst(0.0);
  }
};

}  // namespace

std::unique_ptr<Task> Make_straighten_rope() { return std::make_unique<StraightenRope>(); }

}  // namespace mjbench::tasks
