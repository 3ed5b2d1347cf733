// empty_dishwasher: open the dishwasher's door, slide its rack out and lift the plate out of the
// rack. COLOSSEUM's empty_dishwasher (colosseum/rlbench/tasks/empty_dishwasher.py in COLOSSEUM's
// repository), which is RLBench's but for a reset of the door, the rack and the plate every
// episode.
//
// Success (COLOSSEUM and RLBench): the plate no longer detected by the rack's sensor
// (DetectedCondition(plate, success, negated=True)). The sensor is the file's: a 0.3 x 0.35 x
// 0.05 m box fixed to the rack, its floor 1.4 cm above the rack's floor, so that the plate counts
// as out once none of it is lower than 6.4 cm above the rack's floor.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw within +-1.57, the
// task's bounds): the dishwasher, the file's five collision boxes of a 0.44 x 0.43 x 0.53 m
// cabinet centred at x 0.375, open towards -x, the robot: two side walls, a back wall, a 9 cm
// plinth and an 8.4 cm top. The door (0.4 x 0.35 m, 1.2 cm thick, 0.1 kg, the file's) hangs on
// dishwasher_door_joint, a hinge about +y along its lower edge at (0.165, 0.001, 0.100), range
// [0, pi/2]: at pi/2, where every episode sets it, it stands closed across the opening; at 0 it
// lies flat towards the robot. Its handle is a 12 mm square bar 0.3 m long across the door's top,
// 9 mm in front of it on two posts, its centre at (0.144, 0.001, 0.391). The rack (the file's 19
// boxes: a floor, eleven 6 cm dividers along x 3.6 cm apart, three low cross bars, a front wall
// with two rails above it and a back wall; 0.85 kg) slides on dishwasher_tray_joint along -x,
// range [0, 0.36] m, 0 (in) every episode. The plate (0.5 kg, 13.9 cm across, 7 mm thick, the
// file's pale teal) stands upright in the slot between the dividers at y -0.109 and -0.073, its
// face across y, resting on the cross bars at x 0.262 and 0.348.
//
// The expert follows the file's waypoints (16 keyframes): waypoint0 5 cm in front of the handle,
// the tool pointing into the door and the fingers opening vertically; waypoint1 on the handle,
// where the gripper closes round the bar; waypoint2, the file's path of the handle about the
// hinge, as four keyframes 12.5 degrees apart (the arm moves in straight lines between them, at
// most 1.7 mm inside the circle) that pull the door 50 degrees open (the file's path: 50), where
// the gripper opens; back 5 cm off the bar; waypoint4 above the door's inside, the hand tilted 30
// degrees, closing; waypoint5, the push that lays the door flat on its stop; waypoint6 10 cm back
// along the tool's axis from waypoint7, where the closed fingers stand down behind the rack's top
// front rail, pointing 40 degrees below the horizontal; waypoint8, the pull 0.33 m along -x (the
// fingers' front face pushes the rail, which cannot slide down it); waypoint9 5 cm back out along
// the tool's axis and 1.6 cm off the rail; waypoint10 10 cm above the plate's centre (where the
// pull leaves it), pointing down with the fingers across the plate, opening; waypoint11 5 cm above
// its centre, closing on its rim; waypoint12 the lift, 13.8 cm up and 3.2 cm in.
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - The scene file's README describes the door's saved joint value (pi/2) as open flat; its
//   geometry says otherwise: at pi/2 the door stands upright across the opening, and at 0 it lies
//   flat. The task follows the geometry (and RLBench's expert, which opens it).
// - The plate's collision shape is four thin boxes whose union is a regular octagon of the file's
//   size (a cylinder standing on thin bars gets MuJoCo 2.2's single-point contact and rocks); the
//   seen plate is the file's disc. The file's plate floats 1.6 cm above the rack's cross bars (it
//   is dynamic there and drops onto them); here it stands on the two bars under it from the
//   start, 5 mm further in than the file's, in the groove between them.
// - The plinth ends at the table's top: the file's goes 5 mm into the table. The cabinet's boxes
//   are cut into pieces under 0.3 m across (the distractor factor keeps its objects off every
//   geom's bounding circle; whole, the cabinet's covered most of the table). Its look is its
//   collision boxes; the file's visuals are meshes of 75 and 2 parts.
// - RLBench holds the door and the rack with their joints' motors (force mode, no target); here
//   each joint has friction: the door stays where the hand leaves it (creeping about 1 degree a
//   second under its weight), the rack too.
// - The file's waypoint3 backs 1.4 cm off the handle; here the hand backs 5 cm, clear of the
//   bar with its fingers open. The push (waypoint5) ends 1.6 cm lower than the file's, with the
//   closed fingers' lower corner on the door laid flat: at the file's height the door would stay
//   5 degrees up and the rack, sliding out over it, would run into it.
// - The rack: the file's hand points 25 degrees below the horizontal with the fingers opening
//   nearly vertically, its tool point between the top and middle front rails; open, the fingers
//   do not fit between the rails (3.1 cm apart); closed, they go through the gap touching both
//   rails and stuck there in 1 of 25 test episodes, and backing out dragged the rack on. Here
//   the closed fingers stand behind the top rail, 40 degrees below the horizontal, and push it
//   out with their face (above).
// - Each stage's hand (door, push, rack, plate) is the file's or half a turn about the tool's
//   axis from it (the gripper is symmetric), whichever the arm can follow along the straight
//   paths from where the previous stage left it.
// - RLBench drops the task base anywhere on its workspace and retries placements whose waypoints
//   the arm cannot reach; here the base is drawn in x 0.05-0.30, y -0.25-0.25 of the table, and a
//   placement is drawn again unless every keyframe lies 0.3-0.75 m from the robot's base, the arm
//   can follow each stage's straight paths, the arm backed off the handle is clear of the door
//   left open, and the arm from the rack's stage on is clear of the dishwasher with the door laid
//   flat. Most accepted placements turn the dishwasher's front 50-90 degrees to the side, where
//   the arm reaches in along the rack's rails; facing the robot, the rack and the door's arc lie
//   too close to its base.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "planner/action.h"
#include "planner/collision.h"
#include "planner/ik.h"
#include "planner/motion.h"
#include "tasks/parts/articulation.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/hand.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using sim::Vec3;

constexpr sim::Rgba kCabinetColor = {0.9, 0.9, 0.93, 1.0};
constexpr sim::Rgba kDoorColor = {1.0, 1.0, 1.0, 1.0};
constexpr sim::Rgba kHandleColor = {0.75, 0.75, 0.8, 1.0};
constexpr sim::Rgba kRackColor = {0.85, 0.85, 1.0, 1.0};  // the file's
constexpr sim::Rgba kPlateColor = {0.6392, 0.8, 0.8, 1.0};

std::string Dishwasher() { return "dishwasher"; }
std::string Door() { return "dishwasher_door"; }
std::string DoorJoint() { return "dishwasher_door_joint"; }
std::string Rack() { return "dishwasher_tray"; }
std::string RackJoint() { return "dishwasher_tray_joint"; }
std::string Plate() { return "dishwasher_plate"; }

// The dishwasher's frame, in the base's: the middle of its underside. Everything of the
// dishwasher is given in the base's frame as the file has it and moved into this frame, about
// which COLOSSEUM's size factor scales it.
const Vec3 kDishwasherAt(0.375, 0.0, 0.0);

struct BoxPart {
  Vec3 centre, half;
};
// The cabinet (base frame): side walls, plinth (cut at the table's top), back wall, top.
constexpr int kCabinetParts = 5;
const std::array<BoxPart, kCabinetParts> kCabinet = {{
    {{0.375, -0.2106, 0.2661}, {0.22, 0.006, 0.186}},
    {{0.375, 0.2094, 0.2661}, {0.22, 0.006, 0.186}},
    {{0.375, 0.0006, 0.04545}, {0.22, 0.216, 0.04545}},
    {{0.58, 0.0006, 0.2661}, {0.006, 0.216, 0.192}},
    {{0.375, 0.0006, 0.4859}, {0.22, 0.216, 0.042}},
}};
// How many pieces each cabinet box is cut into along x, y, z (each under 0.3 m across).
const std::array<std::array<int, 3>, kCabinetParts> kCabinetCuts = {{
    {2, 1, 2},
    {2, 1, 2},
    {2, 2, 1},
    {1, 2, 2},
    {2, 2, 1},
}};

// The door's hinge (base frame) and its parts, relative to the hinge with the door laid flat
// (joint 0; the closed door's part at (dx, dz) from the hinge lies at (-dz, dx) here).
const Vec3 kHingeAt(0.1652, 0.0007, 0.10045);
const BoxPart kDoorPanel = {{-0.16795, -0.0001, 0.0}, {0.174, 0.2016, 0.006}};
const BoxPart kHandleBar = {{-0.29095, 0.0, -0.0211}, {0.006, 0.15, 0.006}};
constexpr double kPostY = 0.145;
const BoxPart kHandlePost = {{-0.29095, 0.0, -0.009}, {0.006, 0.006, 0.012}};
constexpr double kDoorMass = 0.1;  // the file's
constexpr double kDoorClosed = M_PI / 2;

// The rack's joint origin (base frame) and its 19 boxes relative to it (the file's).
const Vec3 kRackAt(0.35, 0.00002, 0.17552);
constexpr double kRackTravel = 0.36;
constexpr double kRackMass = 0.849;
const std::array<BoxPart, 19> kRackParts = {{
    {{-0.0012, 0.0018, -0.0522}, {0.1560, 0.1740, 0.0012}},   // floor
    {{-0.1548, 0.0018, -0.0402}, {0.0012, 0.1740, 0.0144}},   // front wall
    {{-0.1548, 0.0018, -0.0066}, {0.0012, 0.1740, 0.0012}},   // front rails
    {{-0.1548, 0.0018, 0.0270}, {0.0012, 0.1740, 0.0012}},    // (the top one)
    {{0.1524, 0.0018, -0.0138}, {0.0012, 0.1740, 0.0360}},    // back wall
    {{-0.0879, 0.0018, -0.0326}, {0.0012, 0.1740, 0.0012}},   // cross bars
    {{-0.0019, 0.0129, -0.0326}, {0.0012, 0.1740, 0.0012}},   //
    {{0.0871, 0.0018, -0.0326}, {0.0012, 0.1740, 0.0012}},    //
    {{0.0012, -0.1806, -0.0186}, {0.1560, 0.0012, 0.0300}},   // dividers
    {{-0.0012, -0.1470, -0.0186}, {0.1560, 0.0012, 0.0300}},  //
    {{-0.0012, -0.1086, -0.0186}, {0.1560, 0.0012, 0.0300}},  //
    {{-0.0012, -0.0726, -0.0186}, {0.1560, 0.0012, 0.0300}},  //
    {{-0.0012, -0.0366, -0.0186}, {0.1560, 0.0012, 0.0300}},  //
    {{-0.0012, 0.0018, -0.0186}, {0.1560, 0.0012, 0.0300}},   //
    {{-0.0012, 0.0378, -0.0186}, {0.1560, 0.0012, 0.0300}},   //
    {{-0.0012, 0.0738, -0.0186}, {0.1560, 0.0012, 0.0300}},   //
    {{-0.0012, 0.1122, -0.0186}, {0.1560, 0.0012, 0.0300}},   //
    {{-0.0012, 0.1482, -0.0186}, {0.1560, 0.0012, 0.0300}},   //
    {{-0.0012, 0.1818, -0.0186}, {0.1560, 0.0012, 0.0300}},   //
}};
// The success sensor, in the rack's frame.
const Vec3 kSensorCentre(-0.00002, 0.00057, -0.01321);
const Vec3 kSensorHalf(0.15, 0.175, 0.025);

// The plate: a disc of radius kPlateRadius, kPlateHalfThickness thick, its face across y. It
// stands on the cross bars at kBarX[0] and kBarX[1] (rack frame) in the groove between them.
constexpr double kPlateRadius = 0.0694;
constexpr double kPlateHalfThickness = 0.0035;
constexpr double kPlateMass = 0.5;  // the file's
constexpr double kPlateY = -0.0989;
constexpr std::array<double, 2> kBarX = {-0.0879, -0.0019};
constexpr double kBarZ = -0.0326, kBarHalf = 0.0012;
// The octagon's edges lie this far from its centre.
const double kOctagonApothem = kPlateRadius * std::cos(M_PI / 8);

// The expert's waypoints (base frame, the file's), and the hand at each.
const Vec3 kPreHandle(0.092, 0.0, 0.39037);  // waypoint0
constexpr double kOpenAngle = 50 * M_PI / 180;
constexpr int kArcSteps = 4;
constexpr double kBackOffHandle = 0.05;
const Vec3 kAboveDoor(-0.008, 0.0, 0.34035);  // waypoint4
const Vec3 kPushDoor(-0.133, 0.0, 0.0);       // waypoint5 (its height from the door laid flat)
// The top front rail (rack frame), at the file's y. waypoint7: the closed fingers behind it,
// their front face (the hand's -y) kFaceOffRail from the rail's centre line, the rail this far
// back from the fingertips along it; waypoint6 kRackApproach before that along the tool's axis;
// waypoint8 the pull.
const Vec3 kTopRail(-0.1548, 0.0197, 0.0270);
constexpr double kFaceOffRail = 0.016;         // closed fingers' half thickness 12 mm, the rail's 1.2, 3 mm clear
constexpr double kRailFromFingertips = 0.002;  // the tool point 13 mm above the fingertips: the rail 15 mm up
constexpr double kRackApproach = 0.10;
constexpr double kRackPull = 0.33;
constexpr double kBackOutOfRack = 0.05;                        // waypoint9, back along the tool's axis
constexpr double kAbovePlate = 0.10, kGraspAbovePlate = 0.05;  // waypoint10, waypoint11
const Vec3 kLift(0.032, 0.0, 0.138);                           // waypoint12, from waypoint11

sim::Quat HandleHand() { return parts::FromAxes({0, 1, 0}, {0, 0, 1}, {1, 0, 0}); }
sim::Quat PushHand() { return parts::FromAxes({-0.866025, 0, -0.5}, {0, 1, 0}, {0.5, 0, -0.866025}); }
// 40 degrees below the horizontal, the fingers closing along the base's x and up.
sim::Quat RackHand() { return parts::FromAxes({0, 1, 0}, {0.642788, 0, 0.766044}, {0.766044, 0, -0.642788}); }
sim::Quat PlateHand() { return parts::FromAxes({-1, 0, 0}, {0, 1, 0}, {0, 0, -1}); }

// The expert's keyframes in four stages (the door opened, the door laid flat, the rack pulled, the
// plate lifted): the first keyframe of each, and a past-the-end index. Each stage may take its
// hand half a turn about the tool's axis from the file's (the gripper is symmetric).
constexpr std::array<size_t, 5> kStageStart = {0, 7, 9, 13, 16};
std::string StageTurn(size_t stage) { return "half_turn" + std::to_string(stage); }

// Whether the arm, from q, can take the keyframes: those that ignore collisions along RLBench's
// straight tool path, the others by IK from where it is, and (with a checker) keeping off its
// world, on the straight paths too unless only_planned; q ends where the arm would.
bool ArmFollows(planner::IkSolver& ik, planner::FclCollisionChecker* world, bool only_planned, Eigen::VectorXd& q,
                const std::vector<planner::KeyframeAction>& keys, size_t from, size_t to) {
  const planner::IkOptions options;
  for (size_t i = from; i < to; ++i) {
    const sim::Pose pose{keys[i].position, keys[i].orientation};
    if (keys[i].ignore_collisions) {
      const std::vector<Eigen::VectorXd> line =
          planner::LinearToolPath(ik, q, pose, planner::ActionOptions().linear_steps, options);
      if (line.empty()) return false;
      for (size_t j = 5; world && !only_planned && j < line.size(); j += 5)
        if (!world->IsCollisionFree(line[j])) return false;
      q = line.back();
      if (world && !only_planned && !world->IsCollisionFree(q)) return false;
    } else if (!ik.SolveFrom(pose, q, options) || (world && !world->IsCollisionFree(q))) {
      return false;
    }
  }
  return true;
}

double ScaleOf(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }

// The box between two corners as pieces[0] x pieces[1] x pieces[2] boxes that fill it.
void AddCutBox(sim::Body& body, const std::string& name, const BoxPart& part, const std::array<int, 3>& pieces,
               const sim::Rgba& rgba) {
  const Vec3 lo = part.centre - part.half - kDishwasherAt;
  const Vec3 step = (2 * part.half).cwiseQuotient(Vec3(pieces[0], pieces[1], pieces[2]));
  for (int i = 0; i < pieces[0]; ++i) {
    for (int j = 0; j < pieces[1]; ++j) {
      for (int k = 0; k < pieces[2]; ++k) {
        const Vec3 a = lo + Vec3(i, j, k).cwiseProduct(step);
        body.geoms.push_back(parts::Box({.name = name + std::to_string(i) + std::to_string(j) + std::to_string(k),
                                         .half = step / 2,
                                         .pos = a + step / 2,
                                         .rgba = rgba}));
      }
    }
  }
}

class EmptyDishwasher : public Task {
 public:
  std::string name() const override { return "empty_dishwasher"; }
  int variation_count() const override { return 1; }

  std::vector<std::string> Instructions(int) const override {
    return {"empty the dishwasher", "take dishes out of dishwasher",
            "open the  dishwasher door, slide the rack out and remove the dishes"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-1.57, 1.57}; }
  sim::Bounds base_region() const override {
    return {Vec3(0.05, -0.25, sim::TableGeometry::kTopZ), Vec3(0.30, 0.25, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override { return {{Dishwasher(), Door()}, {Plate()}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body dishwasher;
    dishwasher.name = Dishwasher();
    dishwasher.pos = kDishwasherAt;
    for (int k = 0; k < kCabinetParts; ++k)
      AddCutBox(dishwasher, "dishwasher_box" + std::to_string(k) + "_", kCabinet[static_cast<size_t>(k)],
                kCabinetCuts[static_cast<size_t>(k)], kCabinetColor);

    // The door, in its frame on the hinge, laid flat (joint 0); positive raises it.
    sim::Body door;
    door.name = Door();
    door.pos = kHingeAt - kDishwasherAt;
    door.joints.push_back(sim::Joint{.name = DoorJoint(),
                                     .type = sim::JointType::kHinge,
                                     .axis = Vec3::UnitY(),
                                     .range = std::array<double, 2>{0.0, kDoorClosed},
                                     .damping = 0.02,
                                     .armature = 0.002,
                                     .frictionloss = 0.3});  // holds the 0.1 kg door where it is left
    door.geoms.push_back(parts::Box({.name = "dishwasher_door_panel",
                                     .half = kDoorPanel.half,
                                     .pos = kDoorPanel.centre,
                                     .rgba = kDoorColor,
                                     .mass = kDoorMass - 0.02}));
    sim::Geom bar = parts::Box({.name = "dishwasher_door_handle",
                                .half = kHandleBar.half,
                                .pos = kHandleBar.centre,
                                .rgba = kHandleColor,
                                .mass = 0.01});
    // The pads pull the door open by friction (the drawers' grippy bar, parts/drawer_unit.cc).
    bar.friction = Vec3(2.5, 0.005, 0.0001);
    door.geoms.push_back(bar);
    for (int s = -1; s <= 1; s += 2) {
      door.geoms.push_back(parts::Box({.name = std::string("dishwasher_door_post") + (s < 0 ? "_right" : "_left"),
                                       .half = kHandlePost.half,
                                       .pos = kHandlePost.centre + Vec3(0, s * kPostY, 0),
                                       .rgba = kHandleColor,
                                       .mass = 0.005}));
    }
    dishwasher.children.push_back(door);

    sim::Body rack;
    rack.name = Rack();
    rack.pos = kRackAt - kDishwasherAt;
    rack.joints.push_back(sim::Joint{.name = RackJoint(),
                                     .type = sim::JointType::kSlide,
                                     .axis = -Vec3::UnitX(),  // positive slides it out, towards the robot
                                     .range = std::array<double, 2>{0.0, kRackTravel},
                                     .damping = 2.0,
                                     .armature = 0.01,
                                     .frictionloss = 0.5});
    for (size_t k = 0; k < kRackParts.size(); ++k) {
      sim::Geom part = parts::Box({.name = "dishwasher_tray_part" + std::to_string(k),
                                   .half = kRackParts[k].half,
                                   .pos = kRackParts[k].centre,
                                   .rgba = kRackColor,
                                   .mass = kRackMass / kRackParts.size()});
      rack.geoms.push_back(part);
    }
    dishwasher.children.push_back(rack);
    base.children.push_back(dishwasher);
    parts::ExcludeStaticParentContact(builder, Dishwasher(), Door());
    parts::ExcludeStaticParentContact(builder, Dishwasher(), Rack());

    // The plate, its frame at its centre, its face across its y.
    sim::Body plate;
    plate.name = Plate();
    plate.pos = Vec3(1.5, 1.5, 0.1);  // every episode places it
    plate.joints.push_back(sim::FreeJoint("dishwasher_plate_free"));
    const double half_chord = kPlateRadius * std::sin(M_PI / 8);
    constexpr double kShellMass = 0.3;
    for (int k = 0; k < 4; ++k) {
      plate.geoms.push_back(parts::CollisionOnly(parts::Box({.name = "dishwasher_plate_box" + std::to_string(k),
                                                             .half = {kOctagonApothem, kPlateHalfThickness, half_chord},
                                                             .quat = parts::AxisAngle(Vec3::UnitY(), k * M_PI / 4),
                                                             .rgba = kPlateColor,
                                                             .mass = (kPlateMass - kShellMass) / 4})));
    }
    plate.geoms.push_back(parts::VisualShell(parts::Cylinder({.name = "dishwasher_plate_visual",
                                                              .radius = kPlateRadius,
                                                              .half_length = kPlateHalfThickness,
                                                              .quat = parts::AxisAngle(Vec3::UnitX(), M_PI / 2),
                                                              .rgba = kPlateColor,
                                                              .mass = kShellMass})));
    builder.AddBody(plate);
    builder.AddGraspable(Plate());
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    // COLOSSEUM's resets: the door closed, the rack in, the plate back in its slot.
    e.SetJoint(DoorJoint(), kDoorClosed);
    e.SetJoint(RackJoint(), 0.0);
    e.sim().Forward();
    const double s = ScaleOf(e, Dishwasher()), p = ScaleOf(e, Plate());
    const sim::Pose rack = e.BodyPose(Rack());
    // On the two bars: a slanted edge of the octagon on each bar's inner top corner.
    const double bar_offset = s * ((kBarX[1] - kBarX[0]) / 2 - kBarHalf);
    const double above_bars = kOctagonApothem * p * std::sqrt(2.0) - bar_offset;
    const Vec3 centre(s * (kBarX[0] + kBarX[1]) / 2, s * kPlateY,
                      s * (kBarZ + kBarHalf) + above_bars + parts::kRestGap);
    e.PlaceFree(Plate(), rack.position + rack.orientation * centre, rack.orientation);
    e.sim().Forward();
    for (const planner::KeyframeAction& k : Expert(e)) parts::RequireReach(e, k.position, 0.3, 0.75);
    // Each stage's hand as the file has it, or else half a turn about the tool's axis, whichever
    // the arm can follow (straight lines near the arm's joint limits can be out of its reach
    // with one and not the other); neither: another placement.
    // The arm must also keep off the dishwasher: backed off the door left open, above it (the
    // planned move there), and from the rack's stage on with the door laid flat (the plate left out: the hand
    // goes round it).
    planner::IkSolver ik(e.scene());
    Eigen::VectorXd q = e.sim().ArmPositions();
    planner::CollisionQuery query;
    query.ignored_bodies = {e.scene().BodyId(Plate())};
    // Above the open door with the planner's own margin (its IK solutions there must be free);
    // along the straight paths exactly (they start and end on the door and the rail).
    planner::FclCollisionChecker door_open(e.scene()), door_flat(e.scene(), planner::CollisionOptions{.padding = 0.0});
    e.SetJoint(DoorJoint(), kDoorClosed - kOpenAngle);
    e.sim().Forward();
    door_open.SetWorld(e.sim().data(), query);
    e.SetJoint(DoorJoint(), 0.0);
    e.sim().Forward();
    door_flat.SetWorld(e.sim().data(), query);
    e.SetJoint(DoorJoint(), kDoorClosed);
    e.sim().Forward();
    for (size_t stage = 0; stage + 1 < kStageStart.size(); ++stage) {
      bool follows = false;
      for (int turn = 0; turn < 2 && !follows; ++turn) {
        e.choice[StageTurn(stage)] = turn;
        Eigen::VectorXd q_stage = q;
        planner::FclCollisionChecker* world = stage == 1 ? &door_open : stage >= 2 ? &door_flat : nullptr;
        follows = ArmFollows(ik, world, stage == 1, q_stage, Expert(e), kStageStart[stage], kStageStart[stage + 1]);
        // Backed off the handle, the arm must be clear of the open door (where the elbow is in
        // the door's way, the door swung into it as it opened).
        if (stage == 0) follows = follows && door_open.IsCollisionFree(q_stage);
        if (follows) q = q_stage;
      }
      if (!follows)
        throw PlacementError("the arm cannot follow the expert's keyframes of stage " + std::to_string(stage));
    }
  }

  ConditionPtr Success(const Episode& e) const override {
    const double s = ScaleOf(e, Dishwasher());
    return Detected(Plate(), Volume{.body = Rack(), .centre = s * kSensorCentre, .half_extents = s * kSensorHalf},
                    true);
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const double s = ScaleOf(e, Dishwasher()), p = ScaleOf(e, Plate());
    // A point of the dishwasher (base frame, the file's) in the world, and a direction.
    const auto at = [&](const Vec3& b) { return e.ToWorld(kDishwasherAt + s * (b - kDishwasherAt)); };
    const auto dir = [&](const Vec3& d) { return Vec3(e.base().orientation * d); };
    size_t stage = 0;
    const auto hand = [&](const sim::Quat& q) {
      const auto turn = e.choice.find(StageTurn(stage));
      const bool half = turn != e.choice.end() && turn->second != 0;
      return (e.ToWorld(q) * parts::AxisAngle(Vec3::UnitZ(), half ? M_PI : 0.0)).normalized();
    };
    std::vector<planner::KeyframeAction> keys;

    // The door: onto the handle, round the hinge, let go, back off.
    const Vec3 hinge = at(kHingeAt);
    const Vec3 handle = at(kHingeAt + Vec3(kHandleBar.centre.z(), kHandleBar.centre.y(), -kHandleBar.centre.x()));
    keys.push_back(Keyframe(at(kPreHandle), hand(HandleHand()), true));
    keys.push_back(Keyframe(handle, hand(HandleHand()), false, true));
    sim::Quat released = hand(HandleHand());
    Vec3 release_at = handle;
    for (int k = 1; k <= kArcSteps; ++k) {
      // Opening turns the door about the base's -y.
      const sim::Quat turn = parts::AxisAngle(dir(-Vec3::UnitY()), kOpenAngle * k / kArcSteps);
      release_at = hinge + turn * (handle - hinge);
      released = (turn * hand(HandleHand())).normalized();
      keys.push_back(Keyframe(release_at, released, k == kArcSteps, true));
    }
    keys.push_back(Keyframe(release_at - kBackOffHandle * s * (released * Vec3::UnitZ()), released, true, true));

    // Lay the door flat: the closed fingers' lower corner onto its inside.
    stage = 1;
    const sim::Quat push = hand(PushHand());
    keys.push_back(Keyframe(at(kAboveDoor), push, false));
    const double door_top = kHingeAt.z() + kDoorPanel.half.z();
    const double corner_below_tool = parts::kToolAboveFingertips * 0.866025 + parts::kClosedFingerHalfDepth * 0.5;
    Vec3 push_at = at(Vec3(kPushDoor.x(), kPushDoor.y(), door_top));
    push_at.z() += corner_below_tool;
    keys.push_back(Keyframe(push_at, push, false, true));

    // The rack: the closed fingers down behind its top front rail, their front face on it, the
    // pull (the face pushes the rail, which cannot slide down it), back out and off it.
    stage = 2;
    const sim::Quat rack_hand = hand(RackHand());
    // (The face's side is the file's hand's +y whichever way the hand is turned.)
    const Vec3 rack_axis = rack_hand * Vec3::UnitZ(), face_normal = e.ToWorld(RackHand()) * Vec3::UnitY();
    // (The offsets from the rail are the hand's sizes: they do not scale with the dishwasher.)
    const Vec3 behind_rail = at(kRackAt + kTopRail) + kFaceOffRail * face_normal + kRailFromFingertips * rack_axis;
    const Vec3 pulled = behind_rail - s * kRackPull * dir(Vec3::UnitX());
    // (Straight there: the check before the episode sees the door closed, across this point.)
    keys.push_back(Keyframe(behind_rail - s * kRackApproach * rack_axis, rack_hand, false, true));
    keys.push_back(Keyframe(behind_rail, rack_hand, false, true));
    keys.push_back(Keyframe(pulled, rack_hand, false, true));
    keys.push_back(
        Keyframe(pulled - s * kBackOutOfRack * rack_axis + kFaceOffRail * face_normal, rack_hand, false, true));

    // The plate, where the pull leaves it: from above onto its rim, close, lift.
    stage = 3;
    const Vec3 plate = e.BodyPose(Plate()).position - s * kRackPull * dir(Vec3::UnitX());
    const sim::Quat plate_hand = hand(PlateHand());
    const Vec3 grasp = plate + kGraspAbovePlate * p * Vec3::UnitZ();
    keys.push_back(Keyframe(plate + kAbovePlate * p * Vec3::UnitZ(), plate_hand, true));
    keys.push_back(Keyframe(grasp, plate_hand, false, true));
    keys.push_back(Keyframe(grasp + s * dir(kLift), plate_hand, false, true));
    return keys;
  }
};

}  // namespace

std::unique_ptr<Task> Make_empty_dishwasher() { return std::make_unique<EmptyDishwasher>(); }

}  // namespace mjbench::tasks
