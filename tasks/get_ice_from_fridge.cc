// get_ice_from_fridge: pick up the cup and push it against the tongue of the fridge's ice
// dispenser, so that ice comes out into it. COLOSSEUM's get_ice_from_fridge
// (colosseum/rlbench/tasks/get_ice_from_fridge.py in COLOSSEUM's repository), which is RLBench's
// but for a reset of the cup's pose every episode.
//
// Success (COLOSSEUM and RLBench, both at the same tick): the tongue's hinge turned by more than
// 1 degree (JointCondition(joint, deg2rad(1))) and the cup detected by the sensor on the tongue
// (DetectedCondition(cup, success)). The sensor is the file's: a cylinder of radius 2 cm and 6 cm
// high, upright, fixed to the tongue, its foot at the tongue's lower end (0.298, 0.130, 0.732),
// reaching up to 1.3 cm under the hinge; the cup's front wall pressed on the tongue is inside it.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw within +-pi/4, the
// task's bounds): the fridge, the file's six collision shapes of fridge_base around its frame at
// (0.575, 0, 0.594), stands behind the base with its front at x 0.289 facing -x, the robot: the
// body (0.52 x 0.61 x 1.18 m) from x 0.341, and a 4 cm front panel with the dispenser's recess in
// it, 19 x 19 cm at y 0.034-0.226 and z 0.643-0.833; the outlet, a 1 cm nozzle 2 cm long, hangs in
// the recess's top at (0.294, 0.130, 0.806-0.826). The tongue, the file's 6.8 x 40 x 72 mm plate of
// 2 g tilted 7 degrees (its lower end further in), hangs from its hinge at (0.295, 0.128, 0.805)
// about -y (pushed in is positive), range [0, 15 degrees], free as the file's (no motor): its own
// weight holds it on its stop at 0. The cup (15.8 g, 6.2 cm across, 9.8 cm tall, open at the top,
// the file's pink) stands on the table at (-0.006, -0.184), to the robot's right of the fridge.
// COLOSSEUM puts it back there every episode (RLBench leaves it where the last episode did).
//
// The ice: RLBench's and COLOSSEUM's fridge gives none (nothing in the scene file or the task's
// code makes any; the task ends as the tongue moves). Here the dispenser gives real ice, which
// success does not ask for: six 1 cm cubes of 1.1 g, compiled once and parked on the floor
// behind the room's front wall, out of every camera's sight. Tick() drops the next cube, every
// other control tick while the tongue is pushed in by more than the 1 degree of success, just in
// front of the tongue under the nozzle (its centre 6 mm below the hinge's height, 1.85 cm in front
// of the hinge, 1.5 cm above the rim of a cup held where the expert holds it); from there it
// falls: into a cup held against the tongue, onto the table without one. The cubes' contacts are
// stiff (solref 0.004 1, priority 1) and the cup's floor 6 mm thick: with MuJoCo's defaults a cube
// falling the 11 cm to the cup's floor (1.5 m/s) sank through it, and through the table top.
// Every reset parks all six again.
//
// The expert follows the file's waypoints, the hand tilted 45 degrees (tool z forward along the
// base's x and down, the fingers closing across the cup along the base's y): waypoint0 20.6 cm
// above the grasp, waypoint1 the grasp 3.2 cm above the cup's middle (1.7 cm under its rim),
// where the gripper closes across the cup, waypoint2 43.8 cm up, waypoint3 10 cm in front of the
// push point, and waypoint4, the push, along the base's x until the rim presses the tongue in.
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - The dispenser drops ice (above); success is still only COLOSSEUM's two conditions, so an
//   episode ends at the tick the tongue passes 1 degree with the cup on it, with the first cube
//   just out of the nozzle. The ice falls on after that if the world is ticked on.
// - The push stops with the rim 4 mm past the tongue's resting face, the tongue turned about 9
//   degrees, and the cup 2.6 cm under the hinge (times the fridge's scale); the file's waypoint4
//   lies 3.4 cm further in, which would press the cup 2.8 cm past the tongue's 15-degree stop
//   (a 6.8 mm travel at the rim) and into the recess's back: RLBench's cup is parented to the
//   hand and goes through; here it is welded to the hand and the arm would stall against the
//   stop. waypoint3 is 10 cm in front of the push (the file's 13.4 cm in front of its waypoint4).
// - The cup is 16 boxes 3 mm thick round a 6.2 cm circle and a 6 mm two-square floor, seen and
//   touched, standing on eight 2 mm spheres under its wall (the file's collision cup is 18 strips
//   0.67 mm thick, too thin for MuJoCo's contacts, and its visual a mesh of that size; thin boxes
//   resting flush on the table got MuJoCo 2.2's deep box-box contact and flew off, 2 of 10 test
//   episodes); its frame is at the middle of its bottom, so that a scaled cup (MO_Size) still
//   stands on the table.
// - The fridge's look is its collision boxes, white at the front and grey behind, with a dark
//   plate at the recess's back and the file's display plane above the dispenser; the file's
//   visual is a mesh. Each box is cut into pieces under 0.3 m across (the distractor factor keeps
//   its objects off every geom's bounding circle; whole, the body's 0.73 m circle and the
//   panels' covered most of the table). COLOSSEUM's RO texture targets fridge_visual, a compound
//   shape, which its texture code skips: here it textures nothing either (the factor is left out).
// - RLBench drops the task base anywhere on its workspace (fridge_root, a 0.3 m square in front
//   of the fridge); here the base is drawn in x -0.02-0.10, y -0.1-0.1, where the push, 0.8 m
//   above the table, is in the arm's reach, and a placement is drawn again unless the grasp lies
//   0.35-0.7 m from the robot's base (closer in, the arm's swing onto the tilted grasp knocked
//   the cup in 1 of 25 test episodes) and the push at most 0.62 m.
// - Under COLOSSEUM's MO_Size a cup scaled below about 0.9 ends 1.5-2.2 cm off-centre in the hand
//   after the close and the push leaves the tongue unturned: the expert solves 17 of 25 such test
//   episodes (All 18/25; docs/tasks/fidelity.md).
#include <array>
#include <cmath>
#include <string>

#include "tasks/parts/articulation.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr sim::Rgba kFront = {0.95, 0.95, 0.95, 1.0};
constexpr sim::Rgba kBody = {0.6, 0.6, 0.6, 1.0};
constexpr sim::Rgba kRecess = {0.41, 0.41, 0.41, 1.0};
constexpr sim::Rgba kTongueGrey = {0.75, 0.75, 0.75, 1.0};
constexpr sim::Rgba kDisplay = {0.15, 0.2, 0.3, 1.0};
constexpr sim::Rgba kCupPink = {1.0, 0.0, 0.5, 1.0};
constexpr sim::Rgba kIceColor = {0.82, 0.93, 1.0, 1.0};

std::string Fridge() { return "fridge"; }
std::string Tongue() { return "fridge_tongue"; }
std::string TongueJoint() { return "fridge_tongue_joint"; }
std::string Cup() { return "cup"; }
std::string Ice(int k) { return "ice" + std::to_string(k); }

// The fridge's frame (the file's fridge_base), in the base's frame; everything of the fridge is
// given relative to it.
const sim::Vec3 kFridgeAt(0.575, 0.0, 0.59443);
const sim::Vec3 kHingeInFridge(-0.27961, 0.12802, 0.2105);  // the tongue's hinge
// The tongue plate: centre from the hinge, half extents, and its tilt about y.
const sim::Vec3 kTongueFromHinge(0.00265, 0.002, -0.03212);
const sim::Vec3 kTongueHalf(0.0034, 0.02, 0.03622);
constexpr double kTongueTilt = -0.1223;  // rad about y: the lower end further in
constexpr double kTongueMass = 0.002018;
constexpr double kTongueRange = 0.261799;  // 15 degrees
// The success sensor on the tongue: an upright cylinder, its centre from the hinge.
const sim::Vec3 kSensorFromHinge(0.00263, 0.002, -0.04311);
constexpr double kSensorRadius = 0.02, kSensorHalfHeight = 0.03;
constexpr double kJointThreshold = M_PI / 180;  // 1 degree

// The cup: its frame at the middle of its floor.
const sim::Vec3 kCupAt(-0.006, -0.18411, 0.0);
constexpr double kCupRadius = 0.031, kCupHeight = 0.098, kCupWall = 0.0015;  // wall: half thickness
constexpr int kCupWalls = 16;
constexpr double kCupFloorHalf = 0.003;               // a 6 mm floor: the falling ice's contacts need the depth
constexpr double kFootRadius = 0.002, kFeet = 0.003;  // the feet's radius; walls and floor start kFeet up
constexpr double kCupMass = 0.01577;
// The file's grasp (waypoint1) from the cup's frame, 1.7 cm under the rim.
const sim::Vec3 kGraspFromCup(-0.003, 0.0, 0.081);
constexpr double kPregraspAbove = 0.206;  // waypoint0
constexpr double kLift = 0.438;           // waypoint2
constexpr double kApproach = 0.10;        // waypoint3, in front of the push
// The push: the rim this far under the hinge (times the fridge's scale), and this far past the
// tongue's resting face at that height.
constexpr double kRimUnderHinge = 0.026;
constexpr double kPressIn = 0.004;
// The tongue's front face at rest, along the base's x from the hinge: at the hinge's height, and
// its slope (further in per metre down).
constexpr double kFaceAtHinge = -0.0047, kFaceSlope = 0.1229;

// The ice: cubes, where they wait, and the nozzle's mouth (their centre when dropped, in the
// fridge's frame).
constexpr int kIceCount = 6;
constexpr double kIceHalf = 0.005, kIceMass = 0.0011;
constexpr int kTicksBetweenCubes = 2;
const sim::Vec3 kIceMouthInFridge(-0.2980, 0.13, 0.2045);
sim::Vec3 IceParked(int k) { return {3.5, -0.5 + 0.05 * k, kIceHalf + parts::kRestGap}; }

// The file's hand: tool z forward along the base's x and 45 degrees down, y along the base's y.
const sim::Quat kHand(0.38268, 0.0, 0.92388, 0.0);

double ScaleOf(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }

class GetIceFromFridge : public Task {
 public:
  std::string name() const override { return "get_ice_from_fridge"; }
  int variation_count() const override { return 1; }

  std::vector<std::string> Instructions(int) const override {
    return {"get ice from fridge", "use the cup to get ice from the fridge",
            "pick up the cup and fill it with ice from the fridge",
            "push the cup up against the tongue of the ice dispenser to retrieve ice from the fridge"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-M_PI / 4, M_PI / 4}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(-0.02, -0.10, sim::TableGeometry::kTopZ), sim::Vec3(0.10, 0.10, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override { return {{Cup()}, {Fridge()}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    using sim::Vec3;
    sim::Body fridge;
    fridge.name = Fridge();
    fridge.pos = kFridgeAt;
    // The file's boxes, each cut into pieces under 0.3 m across: the distractor factor keeps
    // its objects off every geom's bounding circle, and whole, the body's (0.73 m) and the panels'
    // covered most of the table.
    parts::AddCutBox(fridge, "fridge_body", {-0.234, -0.3054, -0.600}, {0.286, 0.3054, 0.576}, {3, 4, 7}, kBody);
    parts::AddCutBox(fridge, "fridge_front_top", {-0.286, -0.305, 0.240}, {-0.246, 0.305, 0.600}, {1, 4, 2}, kFront);
    parts::AddCutBox(fridge, "fridge_front_bottom", {-0.286, -0.305, -0.590}, {-0.246, 0.305, 0.050}, {1, 4, 4},
                     kFront);
    parts::AddCutBox(fridge, "fridge_front_right", {-0.286, -0.306, 0.049}, {-0.246, 0.034, 0.239}, {1, 2, 1}, kFront);
    parts::AddCutBox(fridge, "fridge_front_left", {-0.286, 0.226, 0.049}, {-0.246, 0.306, 0.239}, {1, 1, 1}, kFront);
    fridge.geoms.insert(fridge.geoms.end(),
                        {
                            parts::Cylinder({.name = "fridge_nozzle",
                                             .radius = 0.005,
                                             .half_length = 0.01,
                                             .pos = {-0.28056, 0.12999, 0.22205},
                                             .rgba = kBody}),
                            // The recess's back (the body's face, behind the panel's 1.2 cm gap) and the display
                            // plane above the dispenser.
                            parts::VisualOnly(parts::BoxBetween("fridge_recess_back", {-0.2365, 0.034, 0.049},
                                                                {-0.2345, 0.226, 0.239}, kRecess)),
                            parts::VisualOnly(parts::BoxBetween("fridge_display", {-0.2875, 0.076, 0.244},
                                                                {-0.2865, 0.176, 0.284}, kDisplay)),
                        });

    sim::Body tongue;
    tongue.name = Tongue();
    tongue.pos = kHingeInFridge;
    tongue.joints.push_back(sim::Joint{.name = TongueJoint(),
                                       .type = sim::JointType::kHinge,
                                       .axis = -Vec3::UnitY(),  // positive: the lower end pushed in
                                       .range = std::array<double, 2>{0.0, kTongueRange},
                                       .damping = 0.0005,
                                       .armature = 0.0002});
    tongue.geoms.push_back(parts::Box({.name = "fridge_tongue_plate",
                                       .half = kTongueHalf,
                                       .pos = kTongueFromHinge,
                                       .quat = parts::AxisAngle(Vec3::UnitY(), kTongueTilt),
                                       .rgba = kTongueGrey,
                                       .mass = kTongueMass}));
    fridge.children.push_back(tongue);
    base.children.push_back(fridge);
    parts::ExcludeStaticParentContact(builder, Fridge(), Tongue());

    sim::Body cup;
    cup.name = Cup();
    cup.pos = Vec3(1.5, -1.5, 0.0);  // every episode places it
    cup.joints.push_back(sim::FreeJoint("cup_free"));
    const double wall_mass = 0.0008, foot_mass = 0.0001;
    const double floor_mass = (kCupMass - kCupWalls * wall_mass - 8 * foot_mass) / 2;
    const double half_chord = kCupRadius * std::tan(M_PI / kCupWalls);
    // The walls and the floor stand kFeet above the cup's bottom: eight small spheres under the
    // walls carry its contacts with the table (thin boxes resting flush on the table got MuJoCo
    // 2.2's deep box-box contact and flew off: tasks/README.md).
    for (int k = 0; k < kCupWalls; ++k) {
      const double a = 2 * M_PI * k / kCupWalls;
      const double r = kCupRadius - kCupWall;
      cup.geoms.push_back(parts::Box({.name = "cup_wall" + std::to_string(k),
                                      .half = {kCupWall, half_chord, (kCupHeight - kFeet) / 2},
                                      .pos = {r * std::cos(a), r * std::sin(a), (kCupHeight + kFeet) / 2},
                                      .quat = parts::Yaw(a),
                                      .rgba = kCupPink,
                                      .mass = wall_mass}));
    }
    for (int k = 0; k < 2; ++k) {
      cup.geoms.push_back(parts::Box({.name = "cup_floor" + std::to_string(k),
                                      .half = {0.0205, 0.0205, kCupFloorHalf},
                                      .pos = {0, 0, kFeet + kCupFloorHalf},
                                      .quat = parts::Yaw(k * M_PI / 4),
                                      .rgba = kCupPink,
                                      .mass = floor_mass}));
    }
    for (int k = 0; k < 8; ++k) {
      const double a = 2 * M_PI * (k + 0.5) / 8, r = kCupRadius - kFootRadius;
      cup.geoms.push_back(parts::Sphere({.name = "cup_foot" + std::to_string(k),
                                         .radius = kFootRadius,
                                         .pos = {r * std::cos(a), r * std::sin(a), kFootRadius},
                                         .rgba = kCupPink,
                                         .mass = foot_mass}));
    }
    builder.AddBody(cup);
    builder.AddGraspable(Cup());

    for (int k = 0; k < kIceCount; ++k) {
      sim::Body ice;
      ice.name = Ice(k);
      ice.pos = IceParked(k);
      ice.joints.push_back(sim::FreeJoint(Ice(k) + "_free"));
      sim::Geom cube = parts::Box(
          {.name = Ice(k) + "_cube", .half = sim::Vec3::Constant(kIceHalf), .rgba = kIceColor, .mass = kIceMass});
      // Stiff contacts (the oven knob's): with MuJoCo's defaults a cube falling 11 cm into the
      // cup (1.5 m/s) sank through the cup's floor, and through the 4 cm table top after it.
      cube.solref = "0.004 1";
      cube.solimp = "0.99 0.99 0.001";
      cube.priority = 1;
      ice.geoms.push_back(cube);
      builder.AddBody(ice);
    }
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    e.SetJoint(TongueJoint(), 0.0);
    // COLOSSEUM's reset of the cup to its place in the file.
    e.PlaceFree(Cup(), e.ToWorld(kCupAt + sim::Vec3(0, 0, parts::kRestGap)), e.base().orientation);
    for (int k = 0; k < kIceCount; ++k) e.PlaceFree(Ice(k), IceParked(k), sim::Quat::Identity());
    e.choice["ice_dropped"] = 0;
    e.choice["ice_wait"] = 0;
    e.sim().Forward();
    const std::vector<planner::KeyframeAction> keys = Expert(e);
    parts::RequireReach(e, keys[1].position, 0.35, 0.7);
    parts::RequireReach(e, keys[4].position, 0.3, 0.62);
  }

  ConditionPtr Success(const Episode& e) const override {
    const double s = ScaleOf(e, Fridge());
    return AllOf({JointMoved(TongueJoint(), kJointThreshold),
                  Detected(Cup(), Cylinder(Tongue(), s * kSensorFromHinge, s * kSensorRadius, s * kSensorHalfHeight))});
  }

  // The dispenser: while the tongue is pushed in past 1 degree, the next cube every other tick.
  void Tick(Episode& e) const override {
    int& dropped = e.choice["ice_dropped"];
    int& wait = e.choice["ice_wait"];
    if (wait > 0) --wait;
    if (dropped >= kIceCount || wait > 0 || e.Joint(TongueJoint()) <= kJointThreshold) return;
    const sim::Pose fridge = e.BodyPose(Fridge());
    const sim::Vec3 mouth = fridge.position + fridge.orientation * (ScaleOf(e, Fridge()) * kIceMouthInFridge);
    e.PlaceFree(Ice(dropped), mouth, fridge.orientation);
    ++dropped;
    wait = kTicksBetweenCubes;
    e.sim().Forward();  // out for this tick's observers
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Vec3 up = sim::Vec3::UnitZ(), forward = e.base().orientation * sim::Vec3::UnitX();
    const sim::Pose cup = e.BodyPose(Cup());
    const double sc = ScaleOf(e, Cup()), sf = ScaleOf(e, Fridge());
    const sim::Vec3 grasp = cup.position + e.base().orientation * (sc * kGraspFromCup);
    // The push, in the base's frame: the rim kRimUnderHinge under the hinge and kPressIn past the
    // tongue's face there; the cup's front is kCupRadius + 3 mm ahead of the tool.
    const sim::Pose hinge_pose = e.BodyPose(Tongue());
    const sim::Vec3 hinge = e.base().orientation.inverse() * (hinge_pose.position - e.base().position);
    const double rim_drop = kRimUnderHinge * sf;
    const double face_x = hinge.x() + kFaceAtHinge * sf + kFaceSlope * rim_drop;
    const double tool_x = face_x + kPressIn - sc * (kCupRadius - kGraspFromCup.x());
    const double tool_z = hinge.z() - rim_drop - sc * (kCupHeight - kGraspFromCup.z());
    const sim::Vec3 push = e.ToWorld(sim::Vec3(tool_x, hinge.y(), tool_z));
    const sim::Quat hand = e.ToWorld(kHand);
    return {
        Keyframe(grasp + kPregraspAbove * up, hand, true),
        Keyframe(grasp, hand, false, true),
        Keyframe(grasp + kLift * up, hand, false),
        Keyframe(push - kApproach * forward, hand, false),
        Keyframe(push, hand, false, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_get_ice_from_fridge() { return std::make_unique<GetIceFromFridge>(); }

}  // namespace mjbench::tasks
