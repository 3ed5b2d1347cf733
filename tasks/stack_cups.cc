// stack_cups: stack the other two cups into the cup of the named colour. RLBench's stack_cups task
// (rlbench/tasks/stack_cups.py in RLBench's repository; the PerAct fork's is the same).
//
// Success: cup1 and cup3 are both detected in cup2's `success` sensor and nothing is grasped
// (RLBench: DetectedCondition(cup1, success), DetectedCondition(cup3, success), NothingGrasped).
// The sensor is the scene file's: a cylinder of radius 0.02 m on cup2's axis, 0.1 m tall from
// 1 cm above cup2's bottom. A cup nested in cup2 has its bottom 2.4 cm above cup2's, inside it;
// the third nested in that one, 4.7 cm; a cup standing on the table beside cup2 is not.
//
// Variations: cup2 (the base of the stack) is coloured colors[variation]; cup1 and cup3 each take
// another colour drawn at random, never the variation's (they may be the same colour).
//
// Laid out as RLBench's scene file has it, in the task base's frame (any base yaw: the task keeps
// RLBench's default bounds): the three cups are dropped, cup2 first, then cup1 and cup3, into the
// 0.4 x 0.6 m `boundary` centred at (-0.008, -0.001), upright and unturned (RLBench samples them
// with no rotation), their centres at least 0.05 m apart (RLBench's SpawnBoundary). A cup is the
// file's compound: eighteen boards 1 mm thick and 0.14 m long, tilted 7.5 degrees outward, their
// mid-planes 36.6 mm from the axis at mid-height (so 27.4 mm at the bottom and 45.7 mm at the
// rim, 0.139 m up), on a bottom 0.06 m across; 0.053 kg. The bottom reaches 2.6 mm beyond the
// walls' foot, so a cup put into another rests with its bottom's edge on the other's walls,
// 2.4 cm up, its walls 2 mm inside the other's all the way up: the cups nest, never touching wall
// to wall.
//
// The expert follows the file's waypoints: for cup1 and then cup3, above the cup's rim on the
// base's +y side (waypoint0/5), down to pinch the wall there, the fingers straddling it 1.7 cm
// below the rim (waypoint1/6), straight up 0.174 m (waypoint2/7), over cup2 with the cup held
// concentric with it (waypoint3/8), down 0.1 m (waypoint4/9), where it lets go and the cup drops
// the rest of the way into the stack.
//
// Where this differs from RLBench, and why:
// - The bottom collides as nine crossed rods 1 mm thick whose ends lie on the file's 0.03 m disc
//   (the disc itself is only seen): MuJoCo 2.2 gives a cylinder on a flat face a single contact
//   point, so a disc-bottomed cup would rock on the table, and its box-box test gave flat 1 mm
//   bars on the table metre-deep contacts that launched the cup; capsules touch boxes reliably.
// - The boards are 1.6 cm wide, not 2 cm: eighteen boards meet edge to edge at 1.6 cm around the
//   rim, and the file's wider ones overlap and stick out 1.8 mm past their neighbours at the
//   cup's foot, which would leave 0.4 mm between a nested cup's foot and the walls around it
//   (1 mm here). The boards are turned 10 degrees about the axis from the file's so that one
//   faces the grasp squarely (the file's grasp pinches the ridge between two boards).
// - The sensor sits on the cup's axis; the file's is 2 mm off it.
// - Where the outer finger would come down on another cup (RLBench's fixed side of the rim can
//   face one: its cups may stand 5 cm apart beyond their rims), the expert pinches the wall
//   nearest that side whose outer finger misses the other cups; the hand's yaw is RLBench's or
//   its half turn, whichever keeps the wrist nearer the middle of its range.
// - Contacts: the cups' geoms carry a stiff solref/solimp at a higher priority (with MuJoCo's
//   defaults a nested cup, wedged by the 7.5 degree taper, sank 4 mm deeper than its bottom's
//   edge allows).
#include <algorithm>
#include <cmath>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::Capsule;
using parts::CollisionOnly;
using parts::Cylinder;
using parts::VisualShell;

// A cup, in its own frame: origin on its axis at the underside of its bottom, z up.
constexpr int kBoards = 18;
constexpr double kBoardHalf[3] = {0.0005, 0.008, 0.07};  // thickness, width, length
constexpr double kBoardTilt = 0.1309;                    // outward from the vertical, radians
constexpr double kBoardMidRadius = 0.0366;               // from the axis to a board's mid-plane, at its centre
constexpr double kBoardMidHeight = 0.0700;               // a board's centre above the cup's underside
constexpr double kBottomRadius = 0.03;
constexpr double kBottomHalf = 0.0005;
constexpr double kCupMass = 0.053227;
constexpr double kBoardMass = 0.0028;
constexpr double kRodMass = 0.0001;
constexpr double kBottomMass = kCupMass - kBoards * kBoardMass - 9 * kRodMass;
// Stiff contacts, ruling every pair a cup is in: with MuJoCo's defaults a nested cup, wedged by
// the walls' taper, sank 4 mm deeper than its bottom's edge allows (its bottom 0.5 mm into the
// walls).
constexpr const char* kCupSolref = "0.004 1";
constexpr const char* kCupSolimp = "0.99 0.99 0.001";
// The rim's top, above the underside.
const double kRimHeight = kBoardMidHeight + kBoardHalf[2] * std::cos(kBoardTilt);

// A board's mid-plane radius at height z above the underside.
double WallRadius(double z) { return kBoardMidRadius + (z - kBoardMidHeight) * std::tan(kBoardTilt); }

// `boundary`, in the task base's frame; a cup's footprint (its rim's bounding square) and
// RLBench's min_distance.
const Eigen::Vector2d kBoundaryCentre(-0.0079, -0.00112), kBoundaryHalf(0.2, 0.3);
constexpr double kFootprintHalf = 0.047;
constexpr double kMinDistance = 0.05;

// `success`, a child of cup2: a cylinder up the axis from 1.04 cm above the underside.
constexpr double kSensorBottom = 0.0104;
constexpr double kSensorRange = 0.1;
constexpr double kSensorRadius = 0.02;

// The expert's path, from the scene file's waypoints, relative to the cups' undersides: the tool
// pinches the wall 1.21 cm above the underside (waypoint1), is 6.8 cm higher before (waypoint0),
// lifts by 0.174 m (waypoint2), comes over cup2 0.3184 m above its underside (waypoint3) and lets
// go 0.1 m lower (waypoint4).
constexpr double kGraspHeight = 0.1214;
constexpr double kApproach = 0.0679;
constexpr double kLift = 0.174;
constexpr double kOverBase = 0.3184;
constexpr double kRelease = 0.2184;
// The pads' middle, below the tool point: where the grasp meets the wall.
constexpr double kPadsBelowTool = 0.023;
// The outer finger's centre beyond the wall with the hand open (half the 8 cm opening), and how
// far its centre keeps from another cup's rim: its half width and 5 mm.
constexpr double kFingerOut = 0.04;
constexpr double kFingerClearance = 0.015;

const char* kCups[] = {"cup1", "cup2", "cup3"};
const char* kBase = "cup2";
const char* kStacked[] = {"cup1", "cup3"};

double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }

class StackCups : public Task {
 public:
  std::string name() const override { return "stack_cups"; }
  int variation_count() const override { return static_cast<int>(kColors.size()); }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string c = kColors[variation].name;
    return {"stack the other cups on top of the " + c + " cup",
            "place two of the cups onto the odd cup out",
            "put the remaining two cups on top of the " + c + " cup",
            "pick up and set the cups down into the " + c + " cup",
            "create a stack of cups with the " + c + " cup as its base",
            "keeping the " + c + " cup on the table, stack the other two onto it"};
  }

  // COLOSSEUM's stack_cups config names the three cups as manipulated objects, no receiver.
  ColosseumObjects colosseum_objects() const override { return {{"cup1", "cup2", "cup3"}, {}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    (void)base;
    for (int c = 0; c < 3; ++c) {
      const std::string n = kCups[c];
      sim::Body cup;
      cup.name = n;
      // Compiled apart, above the table; every episode places all three.
      cup.pos = sim::Vec3(0.0, 0.2 * (c - 1), 1.5);
      cup.joints.push_back(sim::FreeJoint(n + "_free"));
      const sim::Rgba white = {1, 1, 1, 1};  // recoloured per episode
      for (int k = 0; k < kBoards; ++k) {
        const double a = (10.0 + 20.0 * k) * M_PI / 180.0;
        // Turned to face outward along `a`, then tilted outward about the board's own width.
        const sim::Quat q = parts::Yaw(a) * parts::AxisAngle(sim::Vec3::UnitY(), kBoardTilt);
        cup.geoms.push_back(Box({.name = n + "_wall" + std::to_string(k),
                                 .half = {kBoardHalf[0], kBoardHalf[1], kBoardHalf[2]},
                                 .pos = {kBoardMidRadius * std::cos(a), kBoardMidRadius * std::sin(a), kBoardMidHeight},
                                 .quat = q,
                                 .rgba = white,
                                 .mass = kBoardMass}));
      }
      cup.geoms.push_back(VisualShell(Cylinder({.name = n + "_bottom",
                                                .radius = kBottomRadius,
                                                .half_length = kBottomHalf,
                                                .pos = {0, 0, kBottomHalf},
                                                .rgba = white,
                                                .mass = kBottomMass})));
      // The bottom's contacts: nine thin rods crossing at the axis, their ends on the disc's edge.
      for (int k = 0; k < 9; ++k) {
        cup.geoms.push_back(CollisionOnly(Capsule(
            {.name = n + "_bottom_rod" + std::to_string(k),
             .radius = kBottomHalf,
             .half_length = kBottomRadius - kBottomHalf,
             .pos = {0, 0, kBottomHalf},
             .quat = parts::Yaw((10.0 + 20.0 * k) * M_PI / 180.0) * parts::AxisAngle(sim::Vec3::UnitY(), M_PI / 2),
             .rgba = white,
             .mass = kRodMass})));
      }
      for (sim::Geom& g : cup.geoms) {
        g.solref = kCupSolref;
        g.solimp = kCupSolimp;
        g.priority = 1;
      }
      builder.AddBody(cup);
      builder.AddGraspable(n);
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    // cup2, cup1, cup3 into the boundary, upright and unturned, as RLBench samples them.
    parts::SpawnBoundary boundary(kBoundaryCentre, kBoundaryHalf);
    for (const char* cup : {"cup2", "cup1", "cup3"}) {
      const double half = Scale(e, cup) * kFootprintHalf;
      const parts::SpawnBoundary::Placement at =
          boundary.Place(rng, Eigen::Vector2d(half, half), kMinDistance, 0.0, 0.0);
      sim::Vec3 p = e.ToWorld(sim::Vec3(at.position.x(), at.position.y(), 0.0));
      p.z() = sim::TableGeometry::kTopZ + parts::kRestGap;
      e.PlaceFree(cup, p, e.ToWorld(sim::Quat::Identity()));
    }
    // cup2 takes the variation's colour, the others each another colour.
    e.SetBodyColor(kBase, kColors[e.variation()].rgba());
    for (const char* cup : kStacked) {
      int other = static_cast<int>(rng.Below(kColors.size() - 1));
      if (other >= e.variation()) ++other;
      e.SetBodyColor(cup, kColors[other].rgba());
    }
    // Every cup's grasp and the stack where the arm works comfortably from above.
    e.sim().Forward();  // the poses just written, for the check
    for (const char* cup : kCups) parts::RequireReach(e, RimPoint(e, cup, e.base_yaw() + M_PI / 2));
  }

  ConditionPtr Success(const Episode& e) const override {
    // The sensor moves with cup2's size (COLOSSEUM's size factor scales the cups and moves the
    // sensor, a child of cup2, with it); its own size stays the file's.
    const double s = Scale(e, kBase);
    const Volume in_base =
        tasks::Cylinder(kBase, sim::Vec3(0, 0, s * kSensorBottom + kSensorRange / 2), kSensorRadius, kSensorRange / 2);
    return AllOf({Detected("cup1", in_base), Detected("cup3", in_base), NothingGrasped()});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose base_cup = e.BodyPose(kBase);
    const double sb = Scale(e, kBase);
    std::vector<planner::KeyframeAction> keys;
    for (const char* cup : kStacked) {
      // The cups the fingers must miss: for cup1 the other two where they stand, for cup3 the
      // stack (cup1 is in it by then).
      std::vector<sim::Vec3> others = {base_cup.position};
      if (std::string(cup) == "cup1") others.push_back(e.BodyPose("cup3").position);
      const Pinch pinch = ChoosePinch(e, cup, others);
      const sim::Vec3 bottom = e.BodyPose(cup).position;
      // The cup hangs from the tool as grasped: the tool over cup2 at the grasp's offset from
      // the cup's axis keeps the two concentric. One hand yaw from the grasp to the release.
      const sim::Vec3 offset(pinch.at.x() - bottom.x(), pinch.at.y() - bottom.y(), 0.0);
      const sim::Vec3 over = base_cup.position + offset;
      const sim::Quat down = TopDownGrasp(pinch.yaw);
      keys.push_back(Keyframe(pinch.at + sim::Vec3(0, 0, kApproach), down, true));
      keys.push_back(Keyframe(pinch.at, down, false, true));
      keys.push_back(Keyframe(pinch.at + sim::Vec3(0, 0, kLift), down, false, true));
      keys.push_back(Keyframe({over.x(), over.y(), base_cup.position.z() + sb * kOverBase}, down, false));
      keys.push_back(Keyframe({over.x(), over.y(), base_cup.position.z() + sb * kRelease}, down, true, true));
    }
    return keys;
  }

 private:
  struct Pinch {
    sim::Vec3 at;  // the tool point
    double yaw;    // the hand's (TopDownGrasp)
  };

  // The tool point pinching the cup's wall at `angle` (about the world z, from the world x).
  static sim::Vec3 RimPoint(const Episode& e, const std::string& cup, double angle) {
    const sim::Pose p = e.BodyPose(cup);
    const double s = Scale(e, cup);
    const double r = s * WallRadius(kGraspHeight - kPadsBelowTool);
    return p.position + sim::Vec3(r * std::cos(angle), r * std::sin(angle), s * kGraspHeight);
  }

  // Where on the rim to pinch the cup, and the hand's yaw. RLBench pinches it on the task base's
  // +y side with the hand at its home yaw; so does the expert when the outer finger misses the
  // other cups there (they stand lower than the hand, not than the fingers). Otherwise it pinches
  // the wall nearest that side, every 20 degrees (a board's middle), whose outer finger misses
  // them. Of the hand's two yaws across the wall, the one that keeps the wrist nearer the middle
  // of its range at the grasp and over cup2.
  static Pinch ChoosePinch(const Episode& e, const std::string& cup, const std::vector<sim::Vec3>& others) {
    const sim::Vec3 axis = e.BodyPose(cup).position;
    const sim::Vec3 base_cup = e.BodyPose(kBase).position;
    const double home = e.base_yaw() + M_PI / 2;
    for (int j = 0; j < kBoards; ++j) {
      // 0, +20, -20, +40, ... degrees from RLBench's side.
      const int step = (j + 1) / 2 * (j % 2 == 1 ? 1 : -1);
      const double angle = home + step * 20.0 * M_PI / 180.0;
      const sim::Vec3 at = RimPoint(e, cup, angle);
      const sim::Vec3 finger = at + kFingerOut * sim::Vec3(std::cos(angle), std::sin(angle), 0);
      bool clear = true;
      for (const sim::Vec3& o : others) {
        if (std::hypot(finger.x() - o.x(), finger.y() - o.y()) < Scale(e, cup) * kFootprintHalf + kFingerClearance) {
          clear = false;
        }
      }
      if (!clear) continue;
      const sim::Vec3 over = base_cup + (at - axis);
      const auto wrist = [&](double yaw) {
        return std::max(std::abs(parts::WristEstimate(e, at, yaw)), std::abs(parts::WristEstimate(e, over, yaw)));
      };
      const double yaw = parts::WrapAngle(angle - M_PI / 2);
      const double turned = parts::WrapAngle(yaw + M_PI);
      return {at, wrist(yaw) <= wrist(turned) ? yaw : turned};
    }
    throw PlacementError("no side of a cup to pinch whose outer finger misses the other cups");
  }
};

}  // namespace

std::unique_ptr<Task> Make_stack_cups() { return std::make_unique<StackCups>(); }

}  // namespace mjbench::tasks
