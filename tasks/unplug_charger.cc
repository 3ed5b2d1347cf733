// unplug_charger: pull the black charger out of the wall socket. RLBench's unplug_charger
// (rlbench/tasks/unplug_charger.py in RLBench's repository).
//
// Success: the charger is detected in `charger_success` (RLBench: DetectedCondition(charger,
// charger_success), not negated, and no NothingGrasped): the file's 5 cm cube in front of the
// socket, x -0.056 to -0.006, y -0.061 to -0.011, z 0.195 to 0.245 in the task base's frame. The
// plugged charger's back is at x 0.054, so it counts once pulled 6 cm straight out; its prongs
// leave the holes after 2.6 cm.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw within +-pi/4, the
// file's task): the wall, the socket plate and the two hole tubes of parts/charger_socket.h, the
// plate centred at x 0.132; the charger (dynamic, 7 g) plugged in where the file has it, its
// prongs 25.3 mm into the tubes. Nothing is sampled but the base's pose. The charger settles 0.25
// mm onto the tubes' lower walls and stays there, held by them and by friction (MuJoCo's default,
// 1): it moved under 0.02 mm in 5 s over 100 training seeds, and a pull of 0.19-0.21 N along the
// holes, three times its weight, was needed before it slid out (5 test seeds).
//
// The expert follows the file's two waypoints: onto the charger's body from the robot's right,
// the hand's axis along the base's +y and its fingers closing top and bottom (waypoint0, with the
// gripper closing there), then 0.117 m straight out along the holes' axis (waypoint1).
//
// Where this differs from RLBench, and why (the socket and the charger: parts/charger_socket.h):
// - The grasp is over the middle of the charger's body, level with the charger's axis: RLBench's
//   waypoint0 is 2.2 cm further back and 6 mm higher; the Panda's fingers here are coupled and
//   close about the tool point, so a grasp 6 mm off the axis would push the plugged charger 6 mm
//   against the tubes' walls.
// - RLBench drops the task base anywhere in its workspace and retries placements the arm cannot
//   reach; here the base is drawn between 0.15 and 0.35 m along the table and the socket must lie
//   0.5-0.75 m from the arm's base: closer in, the arm reaches the socket with its shoulder
//   (joint 2) at its limit, and the straight pull could only be done by a swing of the arm that
//   tore the charger out sideways (training seed 27 of a first version, prongs 7.5 mm into the
//   walls).
#include <cmath>

#include "tasks/parts/charger_socket.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

// charger_success: the file's 5 cm pyramid whose near and far faces are the same size (a box).
const sim::Vec3 kSuccessCentre(-0.03062, -0.03602, 0.21999);
constexpr double kSuccessHalf = 0.025;

// The expert's grasp in the charger's frame: over the body's middle along the prongs' axis, the
// fingertips 1.3 cm past the tool point reaching the charger's middle line.
const sim::Vec3 kGraspInCharger(0.0, -0.013, 0.022);
// RLBench's waypoint1: 0.117 m out from waypoint0.
constexpr double kPull = 0.117;
// Where the socket lies from the arm's base (see the top comment).
constexpr double kMinReach = 0.5, kMaxReach = 0.75;

class UnplugCharger : public Task {
 public:
  std::string name() const override { return "unplug_charger"; }
  int variation_count() const override { return 1; }
  std::vector<std::string> Instructions(int) const override {
    return {"unplug charger",
            "take the charger out of the wall",
            "grip the black charger and pull it out of its socket",
            "slide the plug out from the wall",
            "remove the charger from the mains",
            "get the charger from the wall plug"};
  }
  std::pair<double, double> base_rotation_bounds() const override { return {-M_PI / 4, M_PI / 4}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.15, -0.2, sim::TableGeometry::kTopZ), sim::Vec3(0.35, 0.2, sim::TableGeometry::kTopZ)};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    parts::AddWallSocket(base, parts::kUnplugPlateX);
    builder.AddBody(parts::Charger(false));
    builder.AddGraspable("charger");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    e.PlaceFree("charger", e.ToWorld(parts::kPluggedChargerAt), e.ToWorld(parts::PluggedChargerOrientation()));
    parts::RequireReach(e, e.ToWorld(parts::kPluggedChargerAt), kMinReach, kMaxReach);
  }

  ConditionPtr Success(const Episode&) const override {
    return Detected(
        "charger",
        Volume{.body = "task_base", .centre = kSuccessCentre, .half_extents = sim::Vec3::Constant(kSuccessHalf)});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    // Where the charger has settled in the socket.
    const sim::Pose charger = e.BodyPose("charger");
    // The tool in the charger's frame: x towards the wall (-z), y down across its thickness (-x),
    // z into it across its width (+y): RLBench's waypoint0.
    const sim::Quat tool = charger.orientation * parts::FromAxes({0, 0, -1}, {-1, 0, 0}, {0, 1, 0});
    const sim::Vec3 grasp = charger.position + charger.orientation * kGraspInCharger;
    // Out along the holes' axis (the settled charger droops by about a degree).
    const sim::Vec3 out = e.base().orientation * sim::Vec3(-1, 0, 0);
    return {
        Keyframe(grasp, tool, false),
        Keyframe(grasp + kPull * out, tool, false, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_unplug_charger() { return std::make_unique<UnplugCharger>(); }

}  // namespace mjbench::tasks
