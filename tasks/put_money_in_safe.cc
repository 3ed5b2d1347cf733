// put_money_in_safe: take the stack of bank notes from the top of the safe and put it on the named
// shelf (bottom, middle or top) inside it, through the open door. RLBench's put_money_in_safe
// (rlbench/tasks/put_money_in_safe.py in RLBench's repository; the PerAct fork's is the same).
//
// Success: the stack is detected by the shelf's success_detector<variation> and nothing is
// grasped (RLBench: NothingGrasped + DetectedCondition(dollar_stack, success_detector<i>)). Each
// sensor is the scene file's: a 0.2 x 0.2 m box 0.01 m tall lying on its shelf's top.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw in [0, pi/2], the
// task's bounds): the safe (static, 0.236 x 0.31 x 0.495 m, 1 cm walls, 2.25 cm boards) stands at
// (-0.048, -0.25) turned by -1.22 rad, so that its open front faces the safe frame's -x, the base's
// (-0.34, 0.94). Inside it two shelves split it into three compartments 0.124, 0.133 and 0.149 m
// tall. The door hangs on safe_joint (a hinge about +z at the front's edge, (0.047, -0.09) of the
// base) and stands swung fully open in the saved state, flat beside the front. The stack (0.053 x
// 0.125 x 0.032 m, 0.5 kg as in the file) is dropped on dollar_stack_boundary, a 0.223 x 0.283 m
// rectangle on the safe's top, turned from its saved yaw by U(0, pi/2) (RLBench's SpawnBoundary
// with min_rotation 0, max_rotation pi/2), its long side then anywhere from pointing out of the
// front to lying across the safe.
//
// The expert follows the file's waypoints, all with the file's tool orientation (tool z pointing
// into the safe and 42 degrees down, the fingers opening across the safe): 12.6 cm out from the
// stack's front end (waypoint0, fixed to the stack, so turned with it), down to it and close across
// its width, 4.56 cm from its centre (waypoint1, with RLBench's close), 0.19 m in front of the
// safe's face at its top's height (waypoint2, fixed to the safe), 12.6 cm in front of the shelf's
// place (waypoint3), onto the shelf 2.9 cm inside the front, the stack 2-4 mm above the board
// (waypoint4, moved to dummy_shelf<i> as RLBench's init_episode does), and release.
//
// Where this differs from RLBench, and why:
// - The safe and the door are boxes (the file's are 8-vertex box meshes; the same sizes).
// - The door's hinge holds it by friction: RLBench's door is a static shape on a joint whose motor
//   is off, so nothing ever moves it; here a bump of the arm would not swing it either.
// - The boundary keeps the stack's own box (0.053 x 0.125 m) inside the rectangle; RLBench uses
//   the bounding box of the shape's vertices in the shape's frame, which is turned 20 degrees from
//   the notes and so is 0.093 x 0.136 m: its stacks stay a little further from the boundary's
//   edges than ours.
// - The expert lifts the stack 4 cm straight up after closing (a keyframe RLBench's path does not
//   have): waypoint2 is at the grasp's height, so RLBench drags the stack off the safe's top.
//   Its waypoint0 is 1 cm and its waypoint3 5 mm higher than the file's (the file's waypoint3 is
//   4 mm below waypoint4): the planner keeps 5 mm from the safe, and there the tilted fingertips
//   would reach into that margin over the safe's top and the stack's front end, already 1 cm
//   inside the compartment, into it over the shelf's board.
// - RLBench drops the task base anywhere on its workspace and retries placements whose waypoints
//   the arm cannot reach; here the base is drawn where the safe stays on the table in view, and a
//   placement whose stack, shelf place or points in front of the safe are out of comfortable reach
//   is drawn again.
#include <algorithm>
#include <cmath>

#include "tasks/parts/articulation.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;

constexpr const char* kLevels[] = {"bottom", "middle", "top"};

// The safe body: its centre in the task base's frame and its yaw; everything else is in its frame
// (x towards its back, the front open at -x; z up from its centre, the table at -0.246).
const sim::Vec3 kSafeAt(-0.04805, -0.25, 0.246);
constexpr double kSafeYaw = -1.22;
constexpr sim::Rgba kSafeGrey = {0.8, 0.8, 0.8, 1.0};

// The safe's seven boxes as the file has them: centre and half extents in the safe's frame.
struct Part {
  const char* name;
  sim::Vec3 centre, half;
};
const Part kSafeParts[] = {
    {"safe_side_right", {-0.00005, -0.15, -0.00043}, {0.1179, 0.005, 0.24707}},
    {"safe_side_left", {-0.00005, 0.15, -0.00043}, {0.1179, 0.005, 0.24707}},
    {"safe_back", {0.11295, 0.0, -0.00043}, {0.005, 0.14491, 0.24707}},
    {"safe_top", {-0.00005, 0.0, 0.23625}, {0.1179, 0.14488, 0.01125}},
    {"safe_bottom", {-0.00005, 0.0, -0.23625}, {0.1179, 0.14488, 0.01125}},
    {"safe_shelf_lower", {-0.00005, 0.0, -0.09}, {0.11672, 0.14488, 0.01125}},
    {"safe_shelf_upper", {-0.00005, 0.0, 0.06525}, {0.11672, 0.14488, 0.01125}},
};
constexpr double kSafeTopZ = 0.2475;  // the top board's upper face

// The door (safe_door) on safe_joint: the hinge's axis at the front's left edge, the door's centre
// from it in the saved (open) state.
const sim::Vec3 kHingeAt(-0.11805, 0.144, -0.00019);
const sim::Vec3 kDoorFromHinge(-0.005, 0.144, -0.00024), kDoorHalf(0.005, 0.14492, 0.22571);

// The sensors success_detector0-2: 0.2 x 0.2 x 0.01 m boxes whose bottom face is at these points.
const sim::Vec3 kDetectorAt[] = {
    {-0.00884, -0.00115, -0.22671}, {-0.01168, -0.00115, -0.08158}, {-0.01168, -0.00115, 0.07342}};
const sim::Vec3 kDetectorHalf(0.1, 0.1, 0.005);

// The stack (dollar_stack): long side along its y. Its top and bottom faces carry the notes'
// print (dollar_back_visual, dollar_front_visual), only seen.
const sim::Vec3 kStackHalf(0.02657, 0.06271, 0.01603);
constexpr double kStackMass = 0.5;
constexpr sim::Rgba kStackColor = {0.7982, 0.8616, 0.7484, 1.0};
constexpr sim::Rgba kPrintColor = {0.52, 0.66, 0.5, 1.0};

// dollar_stack_boundary on the safe's top, in the safe's frame; the stack's saved yaw in that
// frame (its long side pointing out of the front), turned further by U(0, pi/2).
const Eigen::Vector2d kBoundaryCentre(0.00151, -0.00051), kBoundaryHalf(0.11154, 0.14135);
constexpr double kStackSavedYaw = M_PI / 2;

// The waypoints' tool orientation in the safe's frame (tool z into the safe, 42 degrees down;
// tool y, the fingers' opening, across it), and in the stack's frame as saved.
const sim::Quat kToolInSafe(0.40892, -0.014, 0.91246, -0.00243);
const sim::Quat kToolInStack(0.28743, 0.63531, 0.6551, -0.29086);
// waypoint1 in the stack's frame (scaled with the stack, as COLOSSEUM's scaling moves the
// stack's child dummies), and waypoint0 from it (in the stack's frame), 1 cm higher than the
// file's: at the file's height the tilted fingertips dip into the planner's 5 mm margin around
// the safe's top where the approach still lies over it.
const sim::Vec3 kGraspInStack(0.0, 0.04563, 0.00027);
const sim::Vec3 kApproachFromGrasp(0.0, 0.12595, -0.00326 + 0.01);
// The tool point at least this far above the safe's top when grasping: the tilted fingertips
// reach 1.6 cm below it. A stack scaled below 1 (COLOSSEUM's MO_Size, 0.5-1) is taken above its
// middle, and put down that much higher.
constexpr double kMinGraspAboveTop = 0.016;
constexpr double kLift = 0.04;  // straight up after the grasp, before waypoint2
// waypoint2 in the safe's frame; waypoint4 (dummy_shelf0-2) and waypoint3 from it.
const sim::Vec3 kInFront(-0.3073, -0.00115, 0.26643);
const sim::Vec3 kShelfPlace[] = {
    {-0.08652, -0.00114, -0.20544}, {-0.08935, -0.00114, -0.06031}, {-0.08935, -0.00114, 0.09469}};
const sim::Vec3 kBeforeShelf(-0.12592, -0.00067, 0.005);

double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }

class PutMoneyInSafe : public Task {
 public:
  std::string name() const override { return "put_money_in_safe"; }
  int variation_count() const override { return 3; }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string s = kLevels[variation];
    return {"put the money away in the safe on the " + s + " shelf",
            "leave the money on the " + s + " shelf on the safe",
            "place the stack of bank notes on the " + s + " shelf of the safe"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {0.0, M_PI / 2}; }
  // The task base; the safe stands 0.26 m from it to the base's right, so the base is drawn to the
  // robot's left of the workspace's centre and the safe stays on the table in the cameras' view.
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.0, -0.05, sim::TableGeometry::kTopZ), sim::Vec3(0.35, 0.3, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override { return {{"dollar_stack"}, {"safe_body", "safe_door"}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body safe;
    safe.name = "safe_body";
    safe.pos = kSafeAt;
    safe.quat = parts::Yaw(kSafeYaw);
    for (const Part& p : kSafeParts)
      safe.geoms.push_back(Box({.name = p.name, .half = p.half, .pos = p.centre, .rgba = kSafeGrey}));

    sim::Body door;
    door.name = "safe_door";
    door.pos = kHingeAt;
    // Positive turns the free edge out and round towards the back; about +-pi it closes the front.
    // Cyclic in RLBench (no limits); its friction holds it where it stands.
    door.joints.push_back(sim::Joint{.name = "safe_joint",
                                     .type = sim::JointType::kHinge,
                                     .axis = {0, 0, 1},
                                     .range = std::nullopt,
                                     .damping = 2.0,
                                     .armature = 0.01,
                                     .frictionloss = 2.0});
    door.geoms.push_back(
        Box({.name = "safe_door", .half = kDoorHalf, .pos = kDoorFromHinge, .rgba = kSafeGrey, .mass = 1.0}));
    safe.children.push_back(door);
    base.children.push_back(safe);
    parts::ExcludeStaticParentContact(builder, "safe_body", "safe_door");

    sim::Body stack;
    stack.name = "dollar_stack";
    stack.joints.push_back(sim::FreeJoint("dollar_stack_free"));
    stack.geoms.push_back(Box({.name = "dollar_stack", .half = kStackHalf, .rgba = kStackColor, .mass = kStackMass}));
    const sim::Vec3 print_half(kStackHalf.x() - 0.001, kStackHalf.y() - 0.001, 0.0002);
    for (int side = -1; side <= 1; side += 2) {
      stack.geoms.push_back(parts::VisualOnly(Box({.name = side > 0 ? "dollar_back_visual" : "dollar_front_visual",
                                                   .half = print_half,
                                                   .pos = {0, 0, side * (kStackHalf.z() + print_half.z())},
                                                   .rgba = kPrintColor})));
    }
    builder.AddBody(stack);
    builder.AddGraspable("dollar_stack");
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    e.SetJoint("safe_joint", 0.0);
    // The boundary's rectangle in the safe's frame; the stack's yaw is drawn there.
    const double s = Scale(e, "dollar_stack");
    parts::SpawnBoundary boundary(kBoundaryCentre, kBoundaryHalf);
    const parts::SpawnBoundary::Placement at = boundary.Place(
        rng, Eigen::Vector2d(s * kStackHalf.x(), s * kStackHalf.y()), 0.01, kStackSavedYaw, kStackSavedYaw + M_PI / 2);
    const sim::Vec3 in_safe(at.position.x(), at.position.y(), kSafeTopZ + s * kStackHalf.z() + parts::kRestGap);
    e.PlaceFree("dollar_stack", e.ToWorld(SafeToBase(in_safe)), e.ToWorld(parts::Yaw(kSafeYaw + at.yaw)));
    // The stack, the shelf's place and the points in front of the safe where the arm works
    // comfortably (a safe facing the robot's base brings the last ones close in to it).
    parts::RequireReach(e, e.ToWorld(SafeToBase(in_safe)));
    const sim::Vec3 shelf = kShelfPlace[e.variation()];
    for (const sim::Vec3& p : std::vector<sim::Vec3>{shelf, shelf + kBeforeShelf, kInFront})
      parts::RequireReach(e, e.ToWorld(SafeToBase(p)));
  }

  ConditionPtr Success(const Episode& e) const override {
    const Volume sensor{"safe_body", kDetectorAt[e.variation()] + sim::Vec3(0, 0, kDetectorHalf.z()), kDetectorHalf};
    return AllOf({Detected("dollar_stack", sensor), NothingGrasped()});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const double s = Scale(e, "dollar_stack");
    const sim::Pose stack = e.BodyPose("dollar_stack");
    const sim::Quat pick = stack.orientation * kToolInStack;
    // Above the stack's middle by `raise` where the stack is too thin to be taken at its middle.
    const double raise = std::max(0.0, kMinGraspAboveTop - s * kStackHalf.z());
    const sim::Vec3 grasp = stack.position + stack.orientation * (s * kGraspInStack) + sim::Vec3(0, 0, raise);
    const sim::Vec3 approach = grasp + stack.orientation * kApproachFromGrasp;
    const sim::Quat carry = e.ToWorld(parts::Yaw(kSafeYaw) * kToolInSafe);
    auto in_safe = [&](const sim::Vec3& p) { return e.ToWorld(SafeToBase(p)); };
    // The file's place holds the stack's bottom 2-4 mm above the shelf: the same for a scaled one.
    const sim::Vec3 shelf = kShelfPlace[e.variation()] + sim::Vec3(0, 0, (s - 1) * kStackHalf.z() + raise);
    const sim::Vec3 place = in_safe(shelf);
    const sim::Vec3 before = in_safe(shelf + kBeforeShelf);

    std::vector<planner::KeyframeAction> k;
    k.push_back(Keyframe(approach, pick, true));                               // waypoint0
    k.push_back(Keyframe(grasp, pick, false, true));                           // waypoint1, closing
    k.push_back(Keyframe(grasp + sim::Vec3(0, 0, kLift), pick, false, true));  // off the safe's top
    k.push_back(Keyframe(in_safe(kInFront), carry, false));                    // waypoint2
    k.push_back(Keyframe(before, carry, false));                               // waypoint3
    k.push_back(Keyframe(place, carry, false, true));                          // waypoint4
    k.push_back(Keyframe(place, carry, true, true));                           // release
    return k;
  }

 private:
  static sim::Vec3 SafeToBase(const sim::Vec3& p) { return kSafeAt + parts::Yaw(kSafeYaw) * p; }
};

}  // namespace

std::unique_ptr<Task> Make_put_money_in_safe() { return std::make_unique<PutMoneyInSafe>(); }

}  // namespace mjbench::tasks
