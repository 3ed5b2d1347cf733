// hockey: pick up the hockey stick by its handle and swing it so that its blade hits the ball into
// the goal. COLOSSEUM's hockey (colosseum/rlbench/tasks/hockey.py in COLOSSEUM's repository),
// RLBench's task with the stick's and the ball's poses reset every episode.
//
// Success: the ball detected by the goal's sensor while the stick is still held (COLOSSEUM and
// RLBench: DetectedCondition(hockey_ball, success) and GraspedCondition(hockey_stick), at the same
// tick). The sensor is the file's pyramid with equal faces (a box) 5.6 cm deep from just inside the
// goal's mouth, as wide as the goal and 11.2 cm tall from the table: the ball counts while it rolls
// in through the goal's front; one resting against the back of the net (4.5 mm behind the sensor)
// or beside the goal does not. Success is checked at every control tick, so a ball that rolls in
// is seen on its way.
//
// Laid out as RLBench's scene file has it, in the task base's frame (any base yaw, RLBench's
// default bounds):
// - The goal (static): the file's collision compound hockey_goal, six plates round a 16.4 x 8 x
//   11.6 cm box centred at (0.006, -0.155): two side walls (x -0.077 and 0.088), the roof 11.7 cm
//   up and three back panels leaning back 19 degrees, the middle one square to the goal and the
//   outer two turned 11 degrees towards it; its mouth faces +y, the ball. The file's visual (a net
//   mesh) is not re-created: the plates are what is seen. The compound's seventh part, a 7 mm bar
//   inside the roof, is left out.
// - The ball (dynamic): the file's 2.8 cm sphere of 0.1 kg at (-0.008, 0.188) on the table, 30 cm
//   in front of the goal's mouth.
// - The stick (dynamic, 5.5 g, the file's): leaning over the front edge of the goal's roof (on a
//   hidden rest, below) with its blade on the table in front of the goal, at the file's pose. The file's stick is two
//   meshes (shaft and blade) of which only the bounding boxes were decoded; here it is two 4.9 mm thick boxes that fill
//   them: a 1.3 cm wide, 22.4 cm shaft, 9.75 degrees off the boxes' long axis, and a 4.7 x 3.0 cm blade bent 50 degrees
//   from the shaft. These are the sizes at which the blade's bottom edge lies flat on the table (within 1 mm) with the
//   hand at the file's waypoint4_, which is what the file's grasp and swing waypoints make of the blade's box.
//
// Ball physics (the issue asks for the ball's roll, measured): MuJoCo's default sphere has no
// rolling friction (condim 3) and at the first touch rolls on across the table for ever. The ball
// has condim 6 with a rolling friction of 5e-5 m (a rolling resistance of 0.0036, a hard ball on a
// hard table), torsional 0.005 and sliding 1 (COLOSSEUM's Object_Friction sets 0.75-1 on it), and
// the basketball's stiff, critically damped contacts (solref 0.004 1, solimp 0.99 0.99 0.001,
// priority 2, above the stick's, so that they rule its pairs with the table, the goal and the
// blade). Measured (tests/task_hockey_test.cc): it lies still where it is put (0.000 mm in 10 s);
// launched along the table at 0.2 m/s without spin it rolls after 6 ms and 0.7 mm, at 0.143 m/s
// (5/7, a solid sphere's), then rolls 0.95 m in 25.8 s (0.011 m/s^2) and stops, on its line; the
// expert's hit sends it off at 0.25-0.7 m/s (0.47 in test episode 1), and it crosses the 30 cm
// to the goal in about a second.
//
// The expert follows the file's waypoints: waypoint0, 3 cm back from waypoint1 along the tool's
// axis; waypoint1 on the handle 7 mm from its top end, the hand tilted 25 degrees as the stick
// leans, the fingers closing across its thickness, where it closes; waypoint2, the stick lifted
// (the hand 9.6 cm towards the ball and 4 cm up, pointing straight down); waypoint3 above the
// ball's far side from the goal, the hand turned half a turn; waypoint4_ 5 cm lower, the blade on
// the table 2 cm behind the ball; then waypoint4, the file's path: back to its first point (the
// hand tilted 30 degrees away from the goal, the blade drawn back) and in one stroke through to
// its last (tilted 20 degrees towards the goal): the blade sweeps through the ball at the bottom
// of its arc and the ball rolls into the goal. The expert then lifts the stick 25 cm, which takes
// the time the rolling ball needs to reach the sensor (RLBench's path runs on that long; success
// is only seen while actions run).
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - The stick is two boxes (the file's meshes were not decoded; see above); the goal is seen as
//   its collision plates; the ball is red and the stick orange, the file's colours.
// - The stick lies in a hidden rest: a plate under the shaft's lower face and a lip under its
//   lower edge, 4 cm long, just above the roof and clear of the grasp and of the lift. Without it
//   the boxes standing in for the file's meshes do not balance where the file's stick leans: they
//   slid off the roof's edge and fell flat within 1.5 s with MuJoCo's default, stiff or
//   high-torsion contacts. Its contacts are stiff (priority 1): with the soft defaults the 5.5 g
//   stick crept 11 mm down the rest in 10 s, now 0.2 mm. It starts 3.7 mm above the file's pose
//   (there its blade's edge is 3.2 mm inside the table) and settles before the episode starts.
// - waypoint4_ and the swing are raised 2 mm so that the blade clears the table (in the file its
//   edge is on it), and the path's last point is lowered so that the blade's edge ends 8 mm above
//   the table (the file's is 2 cm up): a blade rising that fast through the hit rode up onto a
//   ball scaled 0.75 and pinned it to the table. The stroke from the path's first point to its
//   last is one straight move of the tool (the planner's, as every keyframe that ignores
//   collisions) instead of PyRep's path through its four points, and the final lift is added.
// - MO_Size scales the stick (COLOSSEUM's [0.95, 1.05]) about its frame; it is placed so that its
//   blade's edge stays on the table where the file's is, the grasp follows it, and the swing's hand
//   poses are scaled about the blade's edge so that the scaled blade sweeps the table at the same
//   height (COLOSSEUM's waypoint3 and waypoint4 belong to the goal and do not scale). RO_Size
//   scales the ball; its centre rests at its radius.
// - RLBench drops the task base anywhere on its workspace and retries placements the arm cannot
//   reach; here the base is drawn in front of the robot, and a placement whose keyframes are out
//   of comfortable reach (0.3-0.75 m) is drawn again.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;

constexpr sim::Rgba kGoalBlue = {0.7, 0.7, 1.0, 1.0};  // the file's goal visual
constexpr sim::Rgba kStickOrange = {0.9, 0.514, 0.0, 1.0};
constexpr sim::Rgba kBallRed = {1.0, 0.0, 0.0, 1.0};

// A box of the goal's compound, in the task base's frame: centre, edge lengths, its x and y axes.
struct Plate {
  sim::Vec3 centre, size, x, y;
};
const std::array<Plate, 6> kGoalPlates = {{
    // The side walls (thin along base x).
    {{-0.07654, -0.15632, 0.06033},
     {0.07922, 0.00376, 0.11642},
     {0.04623, -0.99894, 0.0055},
     {0.9989, 0.04627, 0.00862}},
    {{0.08809, -0.15287, 0.06031},
     {0.07922, 0.00414, 0.11642},
     {0.04623, -0.99894, 0.0055},
     {0.9989, 0.04627, 0.00862}},
    // The roof.
    {{0.00609, -0.15487, 0.11732},
     {0.07922, 0.00414, 0.16417},
     {0.04623, -0.99892, 0.0055},
     {-0.00888, 0.00509, 0.99995}},
    // The back panels, leaning back.
    {{0.00659, -0.19324, 0.05642},
     {0.05952, 0.00588, 0.11642},
     {-0.99978, -0.02094, 0.00003},
     {0.01978, -0.94358, 0.33054}},
    {{-0.04782, -0.18878, 0.05642},
     {0.05952, 0.00588, 0.11642},
     {-0.98095, 0.19424, 0.00001},
     {-0.18331, -0.92582, 0.33053}},
    {{0.05801, -0.18878, 0.05529},
     {0.05952, 0.00588, 0.11642},
     {-0.98162, -0.19037, 0.01323},
     {0.18425, -0.92745, 0.3254}},
}};
// The goal body's frame: the middle of its footprint (base frame).
const sim::Vec3 kGoalAt(0.0055, -0.16, 0.0);

// `success`: the file's box (base frame): 16.8 cm along x (the sensor's range), 5.6 cm along y
// from just inside the mouth, 11.2 cm up from the table; turned 1.2 degrees about z as the file's.
const sim::Vec3 kSensorCentre(0.00543, -0.1436, 0.05682);
const sim::Vec3 kSensorHalf(0.084, 0.028, 0.056);
const sim::Vec3 kSensorX(0.9998, 0.0209, -0.004);
const sim::Vec3 kSensorY(-0.0208, 0.9995, 0.0217);

// The ball: the file's 2.8 cm sphere of 0.1 kg.
constexpr double kBallRadius = 0.014;
constexpr double kBallMass = 0.1;
const sim::Vec3 kBallAt(-0.00824, 0.18813, 0.0);
const sim::Vec3 kBallFriction(1.0, 0.005, 5e-5);  // sliding, torsional, rolling (m)
constexpr const char* kBallSolref = "0.004 1";
constexpr const char* kBallSolimp = "0.99 0.99 0.001";

// The stick, in its own frame (the file's shape frame: x across its thickness, z along it from
// the handle's top end at z -0.131 to the blade's toe at z 0.131).
constexpr double kStickHalfThickness = 0.00244;
const sim::Vec3 kShaftCentre(0.0, 0.00105, -0.02075);
const sim::Vec3 kShaftHalf(kStickHalfThickness, 0.0065, 0.11185);
constexpr double kShaftTilt = 0.1702;  // about x
const sim::Vec3 kBladeCentre(0.0, -0.00004, 0.1045);
const sim::Vec3 kBladeHalf(kStickHalfThickness, 0.02335, 0.015);
constexpr double kBladeBend = 0.7013;  // about x: the blade's y along its length, its z down its face
constexpr double kShaftMass = 0.0037, kBladeMass = 0.0018;  // the file's 5.5 g, by area
// The file's pose of the stick (base frame), and how far above it it starts.
const sim::Vec3 kStickAt(-0.00131, -0.09569, 0.08252);
const sim::Quat kStickTurn(0.08368, 0.69461, 0.59765, 0.39156);  // w, x, y, z
constexpr double kStickRaise = 0.0037;
// The hidden rest under the shaft: how thick (half) and long (half) its parts are, and where along
// the stick (its frame's z) its middle is.
constexpr double kRestThickness = 0.002, kRestHalfLength = 0.02;  // half extents
constexpr double kRestAlong = -0.075;

// The grasp (waypoint1) in the stick's frame: the tool point, its y across the stick's thickness
// and its z along the stick's plane, 40 degrees off the shaft's axis.
const sim::Vec3 kGraspAt(0.0, 0.02241, -0.12438);
const sim::Vec3 kGraspZ(0.0, -0.6446, 0.7645);
constexpr double kApproach = 0.0298;  // waypoint0, back along the tool's axis
// waypoint2 from waypoint1 (base frame), the hand pointing straight down, its x along the base's -x.
const sim::Vec3 kLift(-0.00001, 0.09587, 0.04162);
// The file's waypoint4 path (base frame): the tool points and the hand's tilt about its x (the
// base's x turned by kSwingYaw) towards +y, away from the goal; waypoint4_ is its point 1 and
// waypoint3 5 cm above it.
struct PathPoint {
  sim::Vec3 at;
  double tilt;
};
constexpr double kSwingYaw = 0.0209;
const PathPoint kBackswing = {{0.11801, 0.25883, 0.21441}, 30.0 * M_PI / 180};       // point 0
const PathPoint kAddress = {{0.11696, 0.22762, 0.20331}, 0.0};                       // waypoint4_
const PathPoint kFollowThrough = {{0.11748, 0.18312, 0.20948}, -20.0 * M_PI / 180};  // point 3
constexpr double kAbove = 0.04984;                                                   // waypoint3 over waypoint4_
constexpr double kBladeClearance = 0.002;  // the swing raised by this (see the top comment)
// The blade's bottom edge above the table at the end of the stroke: the file's point 3 has it 2 cm
// up, and a blade rising that fast through the hit rode up onto a small ball and pinned it.
constexpr double kFollowThroughEdge = 0.008;
constexpr double kFinalLift = 0.25;

std::string Goal() { return "hockey_goal"; }
std::string Stick() { return "hockey_stick"; }
std::string Ball() { return "hockey_ball"; }

double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }

// The tool's pose in the stick's frame at the grasp (for a stick of scale 1).
sim::Pose GraspInStick() {
  const sim::Vec3 y = sim::Vec3::UnitX();
  const sim::Vec3 z = kGraspZ.normalized();
  return {kGraspAt, parts::FromAxes(y.cross(z), y, z)};
}

// The middle of the blade's bottom edge, in the stick's frame (scale 1).
sim::Vec3 BladeEdgeInStick() {
  return kBladeCentre + parts::AxisAngle(sim::Vec3::UnitX(), kBladeBend) * sim::Vec3(0, 0, kBladeHalf.z());
}

sim::Quat ShaftTurn() { return parts::AxisAngle(sim::Vec3::UnitX(), kShaftTilt); }

// The stick's start (base frame) at scale s: the file's pose, raised by kStickRaise; a scaled stick
// (MO_Size scales it about its frame) keeps its blade's edge where the file's is.
sim::Pose StickStart(double s) {
  const sim::Quat turn = kStickTurn.normalized();
  return {kStickAt + (1 - s) * (turn * BladeEdgeInStick()) + sim::Vec3(0, 0, kStickRaise), turn};
}

// The point of the shaft's axis at the rest's middle, in the stick's frame (scale 1).
sim::Vec3 RestOnShaftAxis() {
  const sim::Vec3 along = ShaftTurn() * sim::Vec3::UnitZ();
  return kShaftCentre + ((kRestAlong - kShaftCentre.z()) / along.z()) * along;
}

// The hand at a point of the swing, in the base's frame: x along the base's x (turned by
// kSwingYaw), z down, tilted by `tilt` about x towards +y.
sim::Quat SwingOrientation(double tilt) {
  const sim::Vec3 x = sim::Vec3::UnitX();
  const sim::Vec3 z(0, std::sin(tilt), -std::cos(tilt));
  return (parts::Yaw(kSwingYaw) * parts::FromAxes(x, z.cross(x), z)).normalized();
}

class Hockey : public Task {
 public:
  std::string name() const override { return "hockey"; }
  int variation_count() const override { return 1; }

  std::vector<std::string> Instructions(int) const override {
    return {"hit the ball into the net", "use the stick to push the hockey ball into the goal",
            "pick up the hockey stick, then swing at the ball in the direction of the net", "score a hockey goal",
            "grasping one end of the hockey stick, swing it such that the other end collides with the ball such "
            "that the ball goes into the goal"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-3.14, 3.14}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.15, -0.12, sim::TableGeometry::kTopZ), sim::Vec3(0.30, 0.12, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override { return {{Stick()}, {Ball()}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body goal;
    goal.name = Goal();
    goal.pos = kGoalAt;
    for (size_t i = 0; i < kGoalPlates.size(); ++i) {
      const Plate& p = kGoalPlates[i];
      const sim::Vec3 x = p.x.normalized();
      const sim::Vec3 z = x.cross(p.y).normalized();
      goal.geoms.push_back(Box({.name = "hockey_goal_plate" + std::to_string(i),
                                .half = p.size / 2,
                                .pos = p.centre - kGoalAt,
                                .quat = parts::FromAxes(x, z.cross(x), z),
                                .rgba = kGoalBlue}));
    }
    // The stick's rest (see the top comment): a plate under the shaft's lower face and a lip under
    // its lower edge, just above the roof.
    const sim::Pose start = StickStart(1.0);
    const sim::Quat rest_turn = start.orientation * ShaftTurn();
    const sim::Vec3 on_axis = RestOnShaftAxis();
    const double face = kStickHalfThickness + parts::kRestGap, edge = kShaftHalf.y() + parts::kRestGap;
    const sim::Vec3 plate(-face - kRestThickness, 0, 0);  // centre, in the shaft's frame
    const sim::Vec3 lip(-0.5 * (face + kRestThickness) + 0.5 * kStickHalfThickness, -edge - kRestThickness, 0);
    const sim::Vec3 plate_half(kRestThickness, kShaftHalf.y(), kRestHalfLength);
    const sim::Vec3 lip_half(0.5 * (face + kRestThickness + kStickHalfThickness), kRestThickness, kRestHalfLength);
    int part = 0;
    for (const auto& [centre, half] : {std::pair{plate, plate_half}, std::pair{lip, lip_half}}) {
      sim::Geom rest = parts::CollisionOnly(
          Box({.name = "hockey_stick_rest" + std::to_string(part++),
               .half = half,
               .pos = start.position + start.orientation * (on_axis + ShaftTurn() * centre) - kGoalAt,
               .quat = rest_turn}));
      goal.geoms.push_back(rest);
    }
    base.children.push_back(goal);

    sim::Body stick;
    stick.name = Stick();
    stick.joints.push_back(sim::FreeJoint("hockey_stick_free"));
    stick.geoms.push_back(Box({.name = "hockey_stick_shaft",
                               .half = kShaftHalf,
                               .pos = kShaftCentre,
                               .quat = ShaftTurn(),
                               .rgba = kStickOrange,
                               .mass = kShaftMass}));
    stick.geoms.push_back(Box({.name = "hockey_stick_blade",
                               .half = kBladeHalf,
                               .pos = kBladeCentre,
                               .quat = parts::AxisAngle(sim::Vec3::UnitX(), kBladeBend),
                               .rgba = kStickOrange,
                               .mass = kBladeMass}));
    for (sim::Geom& g : stick.geoms) {
      g.solref = kBallSolref;
      g.solimp = kBallSolimp;
      g.priority = 1;
    }
    builder.AddBody(stick);
    builder.AddGraspable(Stick());

    sim::Body ball;
    ball.name = Ball();
    ball.joints.push_back(sim::FreeJoint("hockey_ball_free"));
    sim::Geom g =
        parts::Sphere({.name = "hockey_ball_geom", .radius = kBallRadius, .rgba = kBallRed, .mass = kBallMass});
    g.condim = 6;
    g.friction = kBallFriction;
    g.solref = kBallSolref;
    g.solimp = kBallSolimp;
    g.priority = 2;  // above the stick's: the ball's contacts rule its pairs with the blade too
    ball.geoms.push_back(g);
    builder.AddBody(ball);
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    // COLOSSEUM's init_episode: the stick and the ball back at their places by the goal.
    const double r = kBallRadius * Scale(e, Ball());
    e.PlaceFree(Ball(), e.ToWorld(sim::Vec3(kBallAt.x(), kBallAt.y(), r + parts::kRestGap)), e.base().orientation);
    const double s = Scale(e, Stick());
    const sim::Pose start = StickStart(s);
    e.PlaceFree(Stick(), e.ToWorld(start.position), e.ToWorld(start.orientation));
    e.sim().Forward();
    for (const planner::KeyframeAction& k : Expert(e)) parts::RequireReach(e, k.position, 0.3, 0.75);
  }

  ConditionPtr Success(const Episode&) const override {
    const sim::Vec3 x = kSensorX.normalized();
    const sim::Vec3 z = x.cross(kSensorY).normalized();
    return AllOf({Detected(Ball(), Volume{.body = Goal(),
                                          .centre = kSensorCentre - kGoalAt,
                                          .half_extents = kSensorHalf,
                                          .orientation = parts::FromAxes(x, z.cross(x), z)}),
                  Grasped(Stick())});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const double s = Scale(e, Stick());
    // The grasp on the stick where it lies, and the approach back along the tool's axis.
    const sim::Pose stick = e.BodyPose(Stick());
    const sim::Pose in_stick = GraspInStick();
    const sim::Vec3 grasp = stick.position + stick.orientation * (s * in_stick.position);
    const sim::Quat hand = (stick.orientation * in_stick.orientation).normalized();
    const sim::Vec3 approach = grasp - s * kApproach * (hand * sim::Vec3::UnitZ());
    const sim::Vec3 lifted = grasp + e.base().orientation * kLift;
    // waypoint2's hand: straight down, half a turn from the swing's.
    const sim::Quat lift_hand = e.ToWorld(parts::Yaw(M_PI) * SwingOrientation(0.0));

    // The swing: the file's hand poses, raised by the clearance and scaled with the stick about
    // the blade's bottom edge under the hand at waypoint4_.
    const sim::Vec3 edge = BladeEdgeAtAddress();
    auto swing = [&](const PathPoint& p) {
      return e.ToWorld(edge + s * (p.at - edge) + sim::Vec3(0, 0, kBladeClearance));
    };
    const sim::Vec3 address = swing(kAddress);
    // The file's point 3 lowered so that the blade's edge ends kFollowThroughEdge above the table.
    const sim::Vec3 edge_from_hand = SwingOrientation(kAddress.tilt).inverse() * (edge - kAddress.at);
    PathPoint low = kFollowThrough;
    low.at.z() = kFollowThroughEdge - kBladeClearance - (SwingOrientation(low.tilt) * edge_from_hand).z();
    const sim::Vec3 through = swing(low);
    const sim::Quat level = e.ToWorld(SwingOrientation(kAddress.tilt));
    const sim::Quat end = e.ToWorld(SwingOrientation(kFollowThrough.tilt));
    return {
        Keyframe(approach, hand, true),
        Keyframe(grasp, hand, false, true),
        Keyframe(lifted, lift_hand, false, true),
        Keyframe(address + e.base().orientation * sim::Vec3(0, 0, s * kAbove), level, false),
        Keyframe(address, level, false, true),
        Keyframe(swing(kBackswing), e.ToWorld(SwingOrientation(kBackswing.tilt)), false, true),
        Keyframe(through, end, false, true),
        Keyframe(through + kFinalLift * sim::Vec3::UnitZ(), end, false, true),
    };
  }

 private:
  // The middle of the blade's bottom edge with the hand at waypoint4_ (base frame, stick of scale 1).
  static sim::Vec3 BladeEdgeAtAddress() {
    const sim::Pose in_stick = GraspInStick();
    const sim::Quat hand = SwingOrientation(kAddress.tilt);
    const sim::Quat stick = (hand * in_stick.orientation.inverse()).normalized();
    const sim::Vec3 origin = kAddress.at - stick * in_stick.position;
    return origin + stick * BladeEdgeInStick();
  }
};

}  // namespace

std::unique_ptr<Task> Make_hockey() { return std::make_unique<Hockey>(); }

}  // namespace mjbench::tasks
