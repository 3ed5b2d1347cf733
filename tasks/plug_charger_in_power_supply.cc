// plug_charger_in_power_supply: pick the charger up from the table and plug it into the wall
// socket. RLBench's plug_charger_in_power_supply (rlbench/tasks/plug_charger_in_power_supply.py in
// RLBench's repository).
//
// Success: both prongs are in their holes and nothing is grasped (RLBench:
// DetectedCondition(detector1, sensor1), DetectedCondition(detector2, sensor2), NothingGrasped).
// detector1/2 are the file's 1 cm spheres on the prongs' axes, 13.7 mm back from their tips (a
// part of the charger that touches nothing); sensor1/2 the file's 1 cm cubes on the holes' axes,
// from 2 mm before the mouths to 8 mm inside. A sphere counts while any of it is in its cube: with
// its prong in the hole, from a tip 6.7 mm inside the mouth to the tip 26.7 mm in, deeper than
// the neck lets it go (26 mm). Across the axis the sphere and the cube overlap while the centres
// are less than 10 mm apart, but a prong off its hole by more than the 0.25 mm clearance stops on
// the tube's mouth, short of the sensor. Each prong must be in its own hole (detector1's prong in
// hole0, on the base's -y): the charger turned over does not count.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw within +-pi/4, the
// file's task): the wall, the socket plate (centred at x 0.130) and the two hole tubes of
// parts/charger_socket.h; the charger (dynamic, 7 g) lies on its side on the table, prongs along
// the table and one above the other, its origin (RLBench's `charger_base` dummy) dropped anywhere
// in `charger_boundary`, 0.234 x 0.328 m centred at (-0.125, 0), with any yaw (RLBench's
// SpawnBoundary on a dummy keeps only its origin inside).
//
// The expert follows the file's waypoints: above the charger, then down to grasp it from above
// across its thickness (waypoint0), 15 cm up (waypoint1), turned so that its prongs point at
// the wall side by side, the hand's axis along the base's +y (waypoint2, 3 cm before the holes
// here, 7.6 cm in the file), in a straight line to 0.5 mm before the mouths, then straight in to
// where the unplug file has the charger, and let go there (waypoint3). The keyframes come from the
// charger's pose as it lies: the grasp leaves it centred between the pads, 0.16 mm towards the
// follower finger (panda_rightfinger: the coupling between the fingers gives a little under the
// squeeze; 0.14-0.17 mm in every one of the first 25 test grasps), and the expert plugs it in
// where it will be in the hand.
//
// Where this differs from RLBench, and why (the socket and the charger: parts/charger_socket.h):
// - With 0.25 mm of clearance and no chamfer (none in the file, none here), a prong more than
//   that off stops on the tube's mouth. A planned move may end 1 mm / 1 degree off its target (the
//   IK's tolerance); a straight move ends on its line. So the prongs come to rest 0.5 mm before the
//   mouths at the end of a straight 3 cm move and go in with the next, a straight 26 mm move.
//   Measured: 25/25 test and 150/150 training episodes, the prongs at most 0.006 mm into the
//   tubes' walls. Two planner faults made this expert miss 3 of 150 training episodes (and test
//   episode 1 in the clang build) before they were fixed: straight paths stood still until they
//   were 1 mm off their line (the IK returned any configuration within its tolerance), and the
//   servos lagged by the inertia's share of the torque, so the tool strayed up to 1.5 mm across
//   the path as a move began (planner/ik.cc, planner/trajectory.cc).
// - The file's waypoint4 (5 cm back along the hand's axis after letting go) is not needed: the
//   task is solved when the gripper opens.
#include <cmath>

#include "tasks/parts/charger_socket.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

// charger_boundary, in the task base's frame.
const Eigen::Vector2d kBoundaryCentre(-0.125, 0.0), kBoundaryHalf(0.117, 0.1638);
// Where the grasp and the socket lie from the arm's base.
constexpr double kMinReach = 0.3, kMaxReach = 0.75;

// The charger lies on its side on the table: its frame's y points down (the file's charger).
sim::Quat LyingCharger() { return parts::FromAxes({0, 1, 0}, {0, 0, -1}, {-1, 0, 0}); }

// The expert. The grasp in the charger's frame: from above across its thickness, the tool over
// the body's middle along the prongs' axis (RLBench's waypoint0 is 1.2 cm further back), 1.2 cm
// above the charger's middle line (waypoint0's height).
const sim::Vec3 kGraspInCharger(0.0, -0.012, 0.022);
// Where the squeeze leaves the charger across the pads: its middle this far off the tool point
// towards the follower finger (the tool's +y; see the top comment).
constexpr double kSqueezeShift = 0.00016;
// The tool's axes in the charger's frame: x along the charger away from the prongs (+z), y across
// its thickness (+x), z into it (+y): down while it lies, along the base's +y when plugged in
// (RLBench's waypoint3).
sim::Quat ToolInCharger() { return parts::FromAxes({0, 0, 1}, {1, 0, 0}, {0, 1, 0}); }
// The approach above the grasp: a straight move of 8 cm (its steps are then longer than the IK's
// 1 mm tolerance, so each is solved afresh and the grasp lands on its line).
constexpr double kAbove = 0.08;
constexpr double kLift = 0.15;           // straight up after the grasp (the file's waypoint1: to 0.22 m)
constexpr double kBeforeMouth = 0.0005;  // the prongs' tips this far before the holes' mouths ...
constexpr double kLinedUp = 0.03;        // ... reached in a straight line from this much further out

class PlugChargerInPowerSupply : public Task {
 public:
  std::string name() const override { return "plug_charger_in_power_supply"; }
  int variation_count() const override { return 1; }
  std::vector<std::string> Instructions(int) const override {
    return {"plug charger in power supply", "pick up the charger and plug in it", "plug the charger into the mains",
            "lift the charger up to the wall and plug it in", "plug the charger into the wall"};
  }
  std::pair<double, double> base_rotation_bounds() const override { return {-M_PI / 4, M_PI / 4}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.2, -0.2, sim::TableGeometry::kTopZ), sim::Vec3(0.45, 0.2, sim::TableGeometry::kTopZ)};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    parts::AddWallSocket(base, parts::kPlugPlateX);
    builder.AddBody(parts::Charger(true));
    builder.AddGraspable("charger");
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    // RLBench samples the charger_base dummy at the charger's origin: only the origin is kept
    // inside the boundary.
    parts::SpawnBoundary boundary(kBoundaryCentre, kBoundaryHalf);
    const parts::SpawnBoundary::Placement at = boundary.Place(rng, Eigen::Vector2d::Zero());
    const sim::Vec3 p(at.position.x(), at.position.y(), parts::kBodyHalfY + parts::kFootBelow + parts::kRestGap);
    e.PlaceFree("charger", e.ToWorld(p), e.ToWorld(parts::Yaw(at.yaw) * LyingCharger()));
    parts::RequireReach(e, e.ToWorld(p), kMinReach, kMaxReach);
    parts::RequireReach(e, e.ToWorld(parts::kPluggedChargerAt), kMinReach, kMaxReach);
  }

  ConditionPtr Success(const Episode&) const override {
    return AllOf(
        {Detected("detector1", parts::HoleSensor(0)), Detected("detector2", parts::HoleSensor(1)), NothingGrasped()});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose charger = e.BodyPose("charger");
    const sim::Vec3 grasp = charger.position + charger.orientation * kGraspInCharger;
    const sim::Quat take = charger.orientation * ToolInCharger();
    // Plugged in: the charger where the unplug file has it, the tool where it will hold it.
    const sim::Quat plugged = e.ToWorld(parts::PluggedChargerOrientation());
    const sim::Vec3 plugged_at = e.ToWorld(parts::kPluggedChargerAt);
    const sim::Quat put = plugged * ToolInCharger();
    const sim::Vec3 in = plugged_at + plugged * (kGraspInCharger - sim::Vec3(kSqueezeShift, 0, 0));
    // The prongs' tips when plugged in, past the mouths by this much.
    const double depth = parts::kPluggedChargerAt.x() - parts::kProngTipZ - parts::kHoleMouthX;
    const sim::Vec3 wall = e.base().orientation * sim::Vec3::UnitX();  // along the holes' axis
    const sim::Vec3 mouth = in - (depth + kBeforeMouth) * wall;
    const sim::Vec3 up(0, 0, 1);
    return {
        Keyframe(grasp + kAbove * up, take, true),
        Keyframe(grasp, take, false, true),
        Keyframe(grasp + kLift * up, take, false, true),
        Keyframe(mouth - kLinedUp * wall, put, false),
        Keyframe(mouth, put, false, true),
        Keyframe(in, put, true, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_plug_charger_in_power_supply() { return std::make_unique<PlugChargerInPowerSupply>(); }

}  // namespace mjbench::tasks
