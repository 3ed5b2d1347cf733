// basketball_in_hoop: pick up the ball from its stand and drop it through the hoop. COLOSSEUM's
// basketball_in_hoop (colosseum/rlbench/tasks/basketball_in_hoop.py in COLOSSEUM's repository),
// RLBench's task with the ball's pose reset every episode.
//
// Success: the ball detected by the hoop's sensor (COLOSSEUM and RLBench: DetectedCondition(ball,
// success); no NothingGrasped). The sensor is the file's pyramid with equal 5 cm faces (a box),
// 5 cm tall, fixed to the hoop, from 3.4 to 8.4 cm above the table inside the hoop's bottom: a
// ball that fell through the hoop and lies on the table under it counts (its top is 6 cm up);
// one beside the hoop, or one stuck higher up in it, does not.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw within +-pi/4, the
// task's bounds):
// - The hoop (static): the file's collision compound basket_ball_hoop_respondable, eight plates
//   0.5 x 5 x 22.5 cm standing on the table round (0.095, 0.03), each leaning out 5 degrees, so
//   that they make an octagonal funnel 7.7 cm across inside at its bottom (2.2 cm above the table)
//   and 11.6 cm at its rim (24.6 cm up); behind it (+x) the 5 cm block that holds it and the
//   1 x 42.4 x 30.3 cm backboard from 18.3 to 48.6 cm up. The file's visual (a mesh of rim, net,
//   board and pole) is not re-created: the collision plates and boards are what is seen.
// - The ball (dynamic, the file's 6 cm sphere of 0.111 kg) on the table at (-0.15, 0.035) inside
//   ball_stop, the file's hidden stop of four 1 x 1 x 5 cm bars round it (their inner edges 2.2-2.3
//   cm from its centre, 0.4 mm inside or 0.6 mm outside the ball's girth at their top): they keep
//   it from rolling off (MuJoCo 2.2's sphere on the bare table rolls away at the first touch).
//   It starts on the two nearer bars' edges and settles onto the table against them within a
//   second, then creeps by at most 1.1 mm in 20 s (measured), held by the bars.
// - The ball's contacts are stiff, critically damped and rule every pair it is in (solref 0.004 1,
//   the stiffest MuJoCo allows at the platform's 2 ms step, solimp 0.99 0.99 0.001, priority 1, as
//   the umbrella's and the charger's): let go, it must drop through the funnel and stay under it,
//   neither sinking into the plates and the table nor bouncing about. Measured, dropped 0.3 m onto
//   the table (2.4 m/s): it sinks 4.1 mm for an instant, rests with no measurable penetration, and
//   rebounds 9.9 mm; in the funnel it lands on the table under the sensor and stays there.
//
// The expert follows the file's waypoints with a top-down grasp: waypoint0, 7.7 cm above
// waypoint1; waypoint1, 1.24 cm above the ball's centre (the fingertips at its equator), where it
// closes; waypoint2, 35.5 cm straight up; waypoint3 over the hoop (the ball's centre 3.9 mm from
// the funnel's axis, 32 cm above the table), where it opens: the ball drops through the funnel
// (4.8 mm to spare at its narrowest) onto the table under it.
//
// Where this differs from COLOSSEUM and RLBench, and why:
// - The grasp is centred over the ball (the file's waypoint1 is 5.5 mm to one side of it along the
//   fingers' closing direction, which for a sphere only makes one pad touch first); the hand may be
//   turned half a turn about its axis from the file's (the gripper is symmetric), whichever keeps
//   the wrist nearer the middle of its range over the hoop.
// - The hoop is seen as its collision plates (the file's mesh visual is not decoded); the ball is
//   orange (the file's is white under a texture).
// - COLOSSEUM's RO_Size scales basket_ball_hoop_respondable, a static shape, about its frame 25 cm
//   above the table, so a hoop scaled 0.75 floats 5.8 cm up and a ball that falls through it ends
//   on the table below its sensor; here the hoop, its sensor and waypoint3 are scaled about the middle of the
//   funnel's footprint on the table, so it stands on the table at every scale.
// - RLBench drops the task base anywhere on its workspace and retries placements the arm cannot
//   reach; here the base is drawn in front of the robot, and a placement whose ball or waypoint3
//   is out of comfortable reach is drawn again.
// - A ball scaled above 1.2 by MO_Size (7.2 cm) holds the fingers wider than 90% of their 8 cm
//   opening, which RLBench's discrete gripper reads as open, so that its open action would change
//   nothing and the ball would stay in the hand; the planner reads a gripper that holds something
//   as closed (planner/action.cc), so the expert's last keyframe lets it go.
#include <algorithm>
#include <array>
#include <cmath>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;

const sim::Rgba kNetWhite = {0.95, 0.95, 0.95, 1.0};
const sim::Rgba kBoardRed = {0.75, 0.25, 0.25, 1.0};
const sim::Rgba kPoleGrey = {0.84, 0.84, 0.84, 1.0};
const sim::Rgba kBallOrange = {0.9, 0.45, 0.1, 1.0};

// The hoop's frame: the middle of the funnel's footprint on the table (base frame), about which
// RO_Size scales it (see the top comment).
const sim::Vec3 kHoopAt(0.0945, 0.0295, 0.0);

// A box of the file's compound, in the task base's frame: centre, half extents, its x and y axes.
struct Plate {
  sim::Vec3 centre, half, x, y;
  sim::Rgba rgba;
};
// The eight funnel plates (0.5 cm thick along their x), the holding block and the backboard.
const std::array<Plate, 10> kHoopPlates = {{
    {{0.0557, 0.0640, 0.1338},
     {0.0025, 0.025, 0.1125},
     {0.7043, -0.7045, 0.0872},
     {0.7072, 0.7070, -0.0002},
     kNetWhite},
    {{0.0557, -0.0081, 0.1338},
     {0.0025, 0.025, 0.1125},
     {0.7045, 0.7043, 0.0872},
     {-0.7070, 0.7072, -0.0002},
     kNetWhite},
    {{0.1300, 0.0647, 0.1338},
     {0.0025, 0.025, 0.1125},
     {-0.7045, -0.7044, 0.0872},
     {0.7070, -0.7072, -0.0002},
     kNetWhite},
    {{0.1286, -0.0060, 0.1338},
     {0.0025, 0.025, 0.1125},
     {-0.7043, 0.7045, 0.0872},
     {-0.7072, -0.7070, -0.0002},
     kNetWhite},
    {{0.0947, 0.0810, 0.1338}, {0.0025, 0.025, 0.1125}, {-0.0001, -0.9962, 0.0872}, {1.0, -0.0001, -0.0002}, kNetWhite},
    {{0.0437, 0.0300, 0.1338}, {0.0025, 0.025, 0.1125}, {0.9962, -0.0001, 0.0872}, {0.0001, 1.0, -0.0002}, kNetWhite},
    {{0.1477, 0.0290, 0.1338}, {0.0025, 0.025, 0.1125}, {-0.9962, 0.0001, 0.0872}, {-0.0001, -1.0, -0.0002}, kNetWhite},
    {{0.0967, -0.0200, 0.1338}, {0.0025, 0.025, 0.1125}, {0.0001, 0.9962, 0.0872}, {-1.0, 0.0001, -0.0002}, kNetWhite},
    {{0.1906, 0.0331, 0.2204}, {0.025, 0.025, 0.025}, {1, 0, 0}, {0, 1, 0}, kPoleGrey},
    {{0.2136, 0.0311, 0.3344}, {0.005, 0.21175, 0.15125}, {1, 0, 0}, {0, 1, 0}, kBoardRed},
}};

// `success`: the file's 5 cm box inside the funnel's bottom (base frame).
const sim::Vec3 kSensorCentre(0.09462, 0.02409, 0.05934);
const sim::Vec3 kSensorHalf(0.025, 0.025, 0.025);

// ball_stop: four 5 x 1 x 1 cm bars on the table round the ball (base frame; the long side along
// base y for the first and third).
struct Bar {
  sim::Vec3 centre, half;
};
const std::array<Bar, 4> kCradleBars = {{
    {{-0.1770, 0.0320, 0.0048}, {0.005, 0.025, 0.005}},
    {{-0.1500, 0.0070, 0.0048}, {0.025, 0.005, 0.005}},
    {{-0.1220, 0.0330, 0.0048}, {0.005, 0.025, 0.005}},
    {{-0.1480, 0.0620, 0.0048}, {0.025, 0.005, 0.005}},
}};

// The ball: the file's 6 cm sphere, 0.111292 kg, at (-0.15, 0.035) in the cradle.
constexpr double kBallRadius = 0.03;
constexpr double kBallMass = 0.111292;
const sim::Vec3 kBallAt(-0.15, 0.035, 0.0);  // its centre's height follows from the cradle
constexpr const char* kBallSolref = "0.004 1";
constexpr const char* kBallSolimp = "0.99 0.99 0.001";

// The file's waypoints: waypoint1 this far above the ball's centre, waypoint0 above it,
// waypoint2 straight up from it; waypoint3 over the hoop (base frame, relative to the hoop's
// frame, scaled with it).
constexpr double kGraspAboveCentre = 0.01242;
constexpr double kApproach = 0.077;
constexpr double kLift = 0.355;
const sim::Vec3 kOverHoop = sim::Vec3(0.09322, 0.02649, 0.33523) - kHoopAt;

std::string Hoop() { return "basket_ball_hoop"; }
std::string Ball() { return "ball"; }

double HoopScale(const Episode& e) { return e.scene().BodyScale(e.scene().BodyId(Hoop())); }
double BallScale(const Episode& e) { return e.scene().BodyScale(e.scene().BodyId(Ball())); }

// The height of the ball's centre resting in the cradle (or on the table, for a ball small enough
// to fall between the bars), base frame.
double RestHeight(double radius) {
  double z = radius;
  for (const Bar& b : kCradleBars) {
    // The bar's inner top edge: its distance from the ball's centre across the bar.
    const sim::Vec3 d = b.centre - kBallAt;
    const double across = b.half.x() < b.half.y() ? std::abs(d.x()) - b.half.x() : std::abs(d.y()) - b.half.y();
    if (across < radius) z = std::max(z, b.centre.z() + b.half.z() + std::sqrt(radius * radius - across * across));
  }
  return z;
}

class BasketballInHoop : public Task {
 public:
  std::string name() const override { return "basketball_in_hoop"; }
  int variation_count() const override { return 1; }

  std::vector<std::string> Instructions(int) const override {
    return {"put the ball in the hoop",
            "play basketball",
            "shoot the ball through the net",
            "pick up the basketball and put it in the hoop",
            "throw the basketball through the hoop",
            "place the basket ball through the hoop"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-M_PI / 4, M_PI / 4}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.2, -0.15, sim::TableGeometry::kTopZ), sim::Vec3(0.36, 0.15, sim::TableGeometry::kTopZ)};
  }
  ColosseumObjects colosseum_objects() const override { return {{Ball()}, {Hoop()}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    sim::Body hoop;
    hoop.name = Hoop();
    hoop.pos = kHoopAt;
    for (size_t i = 0; i < kHoopPlates.size(); ++i) {
      const Plate& p = kHoopPlates[i];
      const sim::Vec3 x = p.x.normalized();
      const sim::Vec3 z = x.cross(p.y).normalized();
      hoop.geoms.push_back(Box({.name = "basket_ball_hoop_plate" + std::to_string(i),
                                .half = p.half,
                                .pos = p.centre - kHoopAt,
                                .quat = parts::FromAxes(x, z.cross(x), z),
                                .rgba = p.rgba}));
    }
    base.children.push_back(hoop);

    sim::Body cradle;
    cradle.name = "ball_stop";
    for (size_t i = 0; i < kCradleBars.size(); ++i)
      cradle.geoms.push_back(parts::CollisionOnly(Box(
          {.name = "ball_stop_bar" + std::to_string(i), .half = kCradleBars[i].half, .pos = kCradleBars[i].centre})));
    base.children.push_back(cradle);

    sim::Body ball;
    ball.name = Ball();
    ball.joints.push_back(sim::FreeJoint("ball_free"));
    sim::Geom g = parts::Sphere({.name = "ball_geom", .radius = kBallRadius, .rgba = kBallOrange, .mass = kBallMass});
    g.solref = kBallSolref;
    g.solimp = kBallSolimp;
    g.priority = 1;
    ball.geoms.push_back(g);
    builder.AddBody(ball);
    builder.AddGraspable(Ball());
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    // COLOSSEUM's init_episode: the ball back in its place (here its cradle, for its scaled size).
    const double radius = kBallRadius * BallScale(e);
    const sim::Vec3 at(kBallAt.x(), kBallAt.y(), RestHeight(radius) + parts::kRestGap);
    e.PlaceFree(Ball(), e.ToWorld(at), e.base().orientation);
    parts::RequireReach(e, e.ToWorld(at), 0.3, 0.75);
    parts::RequireReach(e, OverHoop(e), 0.3, 0.75);
  }

  ConditionPtr Success(const Episode& e) const override {
    const double s = HoopScale(e);
    return Detected(Ball(),
                    Volume{.body = Hoop(), .centre = s * (kSensorCentre - kHoopAt), .half_extents = s * kSensorHalf});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Vec3 ball = e.BodyPose(Ball()).position;
    const sim::Vec3 grasp = ball + kGraspAboveCentre * BallScale(e) * sim::Vec3::UnitZ();
    const sim::Vec3 over = OverHoop(e);
    // The file's orientation (tool x along the base's -x, fingers closing along its y), or half a
    // turn from it, whichever keeps the wrist nearer the middle of its range over the hoop.
    const double yaw = e.base_yaw();
    const double turned = parts::WrapAngle(yaw + M_PI);
    const sim::Quat hand = TopDownGrasp(
        std::abs(parts::WristEstimate(e, over, yaw)) <= std::abs(parts::WristEstimate(e, over, turned)) ? yaw : turned);
    return {
        Keyframe(grasp + kApproach * sim::Vec3::UnitZ(), hand, true),
        Keyframe(grasp, hand, false, true),
        Keyframe(grasp + kLift * sim::Vec3::UnitZ(), hand, false),
        Keyframe(over, hand, false),
        Keyframe(over, hand, true),
    };
  }

 private:
  // waypoint3 in world coordinates, scaled with the hoop about its footprint.
  static sim::Vec3 OverHoop(const Episode& e) { return e.ToWorld(kHoopAt + HoopScale(e) * kOverHoop); }
};

}  // namespace

std::unique_ptr<Task> Make_basketball_in_hoop() { return std::make_unique<BasketballInHoop>(); }

}  // namespace mjbench::tasks
