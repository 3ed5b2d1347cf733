// light_bulb_in: take the light bulb out of the holder of the named colour and put it into the lamp;
// the other holder, of another colour, holds a second bulb. RLBench's light_bulb_in task
// (rlbench/tasks/light_bulb_in.py in RLBench's repository; the PerAct fork's is the same).
//
// Success: the target bulb is detected in the sensor at the bottom of the lamp's socket and
// nothing is grasped (RLBench: DetectedCondition(bulb_phys[variation % 2], success) +
// NothingGrasped). The sensor's volume is the scene file's: a box 0.02 x 0.02 m across and 0.035 m
// tall on the socket's axis, from inside the socket's floor up to 2 cm below its mouth (0.279-0.314
// m above the table). The file stores it as a "pyramid" whose near and far faces are both 0.02 m
// square, which is a box; the reading that it may be a cylinder of radius 0.1 has no field behind
// it in the file, and such a cylinder (0.2 m across) would count a bulb held beside the lamp. A
// bulb counts once its screw base is 2 cm down the 4 cm socket; one resting on the socket's mouth
// does not. The glass stays white, as it does in RLBench: its step() means to turn the target bulb
// yellow once it is detected, but it compares DetectedCondition.condition_met() with (True, True)
// while that returns (met, False), so the test never holds and RLBench's demos and evaluations
// never show a lit bulb (the same as push_buttons' plates).
//
// Laid out as RLBench's scene file has it, in the task base's frame (any base yaw: the file's task
// does not override RLBench's default bounds): the lamp stands fixed at (0.033, 0.002), its socket
// (a ring of eight walls, 3.6 cm across inside, on a 5.1 cm floor disc) reaching 0.333 m up; the
// two bulb holders (0.099 m across, 0.074 m tall, static, sunk 9 mm into the table as in the file)
// are dropped into a 0.333 x 0.298 m boundary centred at (0, 0.255) with any yaw, 1 cm apart
// (RLBench's SpawnBoundary); each holds a bulb whose glass (a 0.068 m sphere) rests on the rim of
// the holder's ring of walls. The target is holder variation % 2, coloured colors[variation], the
// other a random other colour.
//
// The expert follows the file's waypoints: above the bulb (waypoint0), down to grasp it by the
// glass (waypoint1), up (waypoint2's height), over the lamp (waypoint3), the screw base into the
// socket's mouth (waypoint4), down onto the socket's floor turning the bulb clockwise (waypoint5),
// where it lets go.
//
// Where this differs from RLBench, and why:
// - No thread: the bulb's screw base drops into the socket and rests on its floor. RLBench's bulb
//   has no thread either (its collision shape is a sphere on a plain cylinder) and its success is
//   only the detection; its expert's turn while going down is kept, but nothing needs it.
// - The screw base collides as the square prism inscribed in RLBench's cylinder (the same 3.3 cm
//   diagonal), and the lamp's socket floor as a box: MuJoCo 2.2 gives a cylinder standing on a
//   flat face a single contact point, so it would rock in the socket.
// - The bulb weighs 0.05 kg, a household bulb's weight; the file gives bulb_phys 1 kg (and the
//   glass mesh it carries 0.018 kg).
// - The expert grasps the glass with the tool point 8 mm above its centre, 2.4 cm higher than
//   RLBench's waypoint1: our tool point is 1.3 cm above the fingertips and the hand's underside
//   3.45 cm above it, so there the hand clears the glass's top and the fingertips the holder's
//   walls while the pads close on the glass's widest part. It lifts the bulb straight up rather
//   than over the boundary's centre (waypoint2), so as not to carry it over the other bulb, and
//   picks the hand's yaw that keeps the hand clear of the other holder and the lamp and the wrist
//   in range through the turn (RLBench's is fixed). Its descent to the grasp does not ignore
//   collisions: a placement where every arm pose for the grasp hits the lamp, which stands 0.33 m
//   tall beside the holders, is drawn again (the reset's reachability check).
#include <algorithm>
#include <cmath>
#include <limits>

#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/grasp.h"
#include "tasks/parts/reach.h"
#include "tasks/parts/spawn_boundary.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::CollisionOnly;
using parts::Cylinder;
using parts::Sphere;
using parts::VisualOnly;
using parts::VisualShell;

// Heights are above the table (the task base's z), as in the scene file.
// The lamp: a stand of four stacked round parts (foot, body, column, neck) and the socket on top.
const sim::Vec3 kLampAt(0.033, 0.002, 0.0);
struct Round {
  const char* name;
  double radius, bottom, top;
};
const Round kLampStand[] = {{"lamp_foot", 0.0402, 0.0005, 0.0221},
                            {"lamp_body", 0.0471, 0.0221, 0.1026},
                            {"lamp_column", 0.0360, 0.1026, 0.2308},
                            {"lamp_neck", 0.0099, 0.2308, 0.2738}};
// The socket (lamp_screw): a floor disc and a ring of eight walls around the bulb's screw base.
constexpr double kSocketFloorRadius = 0.0255;
constexpr double kSocketFloorBottom = 0.2758;
constexpr double kSocketFloorTop = 0.2930;
constexpr double kSocketWallCentre = 0.021;                         // from the socket's axis to a wall's centre
constexpr double kSocketWallHalf[3] = {0.00295, 0.00965, 0.02595};  // thickness, width, height
constexpr double kSocketWallBottom = 0.2815;                        // the walls reach 0.3334 m, the socket's top
// RLBench's `success` sensor, in the lamp's frame.
const sim::Vec3 kSensorCentre(0, 0, 0.2788 + 0.0175), kSensorHalf(0.01, 0.01, 0.0175);

// A bulb holder: a base disc (sunk into the table as in the file) and a ring of eight walls whose
// rim holds the bulb's glass.
constexpr double kHolderRadius = 0.0497;
constexpr double kHolderDiscBottom = -0.0091;
constexpr double kHolderDiscTop = 0.0133;
constexpr double kHolderWallCentre = 0.0273;
constexpr double kHolderWallHalf[3] = {0.003835, 0.01254, 0.02624};
constexpr double kHolderWallBottom = 0.0128;  // the walls reach 0.0652 m, the holder's rim

// The bulb (bulb_phys), about its origin: the glass sphere above, the screw base below.
constexpr double kBulbInHolder = 0.0712;  // the origin's height in its holder
constexpr double kGlassRadius = 0.0342;
constexpr double kGlassAbove = 0.0187;  // the glass's centre above the origin
constexpr double kBaseRadius = 0.0166;
constexpr double kBaseBottom = -0.0529;  // the screw base's bottom, below the origin
constexpr double kBaseTop = -0.0037;
constexpr double kBulbMass = 0.05;
// The tool point when grasping, above the glass's centre: the hand's underside (3.45 cm above the
// tool point) then clears the glass's top by 8 mm, and the pads (from 1.3 cm below the tool point)
// still close on the glass's widest part.
constexpr double kGraspAboveCentre = 0.008;
// The screw base collides as the square prism inscribed in its cylinder.
constexpr double kBaseBoxHalf = kBaseRadius / M_SQRT2;
// The origin's height with the screw base on the socket's floor.
constexpr double kSeated = kSocketFloorTop - kBaseBottom;

// spawn_boundary, in the task base's frame.
const Eigen::Vector2d kBoundaryCentre(0.0, 0.255), kBoundaryHalf(0.3328 / 2, 0.29819 / 2);
constexpr double kHolderMinDistance = 0.01;

// The expert's path, from the scene file's waypoints: the tool above the grasp before it
// (waypoint0 - waypoint1), the carrying height (waypoint2), and the bulb's origin above its seat
// at waypoint3 and waypoint4; waypoint5 turns the tool by -165.7 degrees (clockwise from above)
// while going down onto the seat.
constexpr double kApproach = 0.151;
constexpr double kCarryZ = 0.4207;
constexpr double kOverLamp = 0.073;
constexpr double kIntoSocket = 0.036;
constexpr double kReleaseGap = 0.002;  // the bulb is let go this far above its seat
constexpr double kScrewTurn = -165.7 * M_PI / 180.0;
// Joint 7's range is about +-2.9 rad; the expert keeps its estimate inside this.
constexpr double kWristLimit = 2.6;

const char* kHolders[] = {"bulb_holder0", "bulb_holder1"};
const char* kBulbs[] = {"bulb_phys0", "bulb_phys1"};
const char* kGlass[] = {"bulb0", "bulb1"};

const sim::Rgba kGlassWhite = {0.95, 0.95, 0.92, 1.0};
const sim::Rgba kMetal = {0.6, 0.6, 0.6, 1.0};  // light_bulb%d's colour in the file

// Eight walls of a ring around the body's z axis, their centres `centre` out, every 45 degrees.
void AddRing(sim::Body& body, const std::string& name, double centre, const double half[3], double bottom,
             const sim::Rgba& rgba) {
  for (int k = 0; k < 8; ++k) {
    const double a = k * M_PI / 4;
    body.geoms.push_back(Box({.name = name + std::to_string(k),
                              .half = {half[0], half[1], half[2]},
                              .pos = {centre * std::cos(a), centre * std::sin(a), bottom + half[2]},
                              .quat = parts::Yaw(a),
                              .rgba = rgba}));
  }
}

Volume SuccessSensor() { return Volume{"lamp_screw", kSensorCentre, kSensorHalf}; }

class LightBulbIn : public Task {
 public:
  std::string name() const override { return "light_bulb_in"; }
  int variation_count() const override { return static_cast<int>(kColors.size()); }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string c = kColors[variation].name;
    return {"screw in the " + c + " light bulb", "screw the light bulb from the " + c + " holder into the lamp",
            "pick up the light bulb from the " + c +
                " stand, lift it up to just above the lamp, then screw it down into the lamp in a clockwise fashion",
            "put the light bulb from the " + c + " casing into the lamp"};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    // The lamp: lamp_base with the socket (lamp_screw) as its child, both static.
    sim::Body lamp;
    lamp.name = "lamp_base";
    lamp.pos = kLampAt;
    const sim::Rgba stand = {0.22, 0.22, 0.24, 1};
    for (const Round& r : kLampStand) {
      lamp.geoms.push_back(Cylinder({.name = r.name,
                                     .radius = r.radius,
                                     .half_length = (r.top - r.bottom) / 2,
                                     .pos = {0, 0, (r.top + r.bottom) / 2},
                                     .rgba = stand}));
    }
    sim::Body socket;
    socket.name = "lamp_screw";
    const sim::Rgba brass = {0.78, 0.66, 0.38, 1};
    const double floor_half = (kSocketFloorTop - kSocketFloorBottom) / 2;
    socket.geoms.push_back(VisualShell(Cylinder({.name = "lamp_screw_floor",
                                                 .radius = kSocketFloorRadius,
                                                 .half_length = floor_half,
                                                 .pos = {0, 0, kSocketFloorBottom + floor_half},
                                                 .rgba = brass})));
    // What the bulb stands on: a box inside the disc (a cylinder would give it one contact point).
    socket.geoms.push_back(CollisionOnly(Box({.name = "lamp_screw_floor_box",
                                              .half = {0.018, 0.018, floor_half},
                                              .pos = {0, 0, kSocketFloorBottom + floor_half},
                                              .rgba = brass})));
    AddRing(socket, "lamp_screw_wall", kSocketWallCentre, kSocketWallHalf, kSocketWallBottom, brass);
    lamp.children.push_back(socket);
    base.children.push_back(lamp);

    for (int h = 0; h < 2; ++h) {
      sim::Body holder;
      holder.name = kHolders[h];
      holder.pos = sim::Vec3(0.0, h == 0 ? 0.2 : 0.3, 0.0);  // every episode places both
      const sim::Rgba white = {1, 1, 1, 1};                  // recoloured per episode
      const double disc_half = (kHolderDiscTop - kHolderDiscBottom) / 2;
      holder.geoms.push_back(Cylinder({.name = std::string(kHolders[h]) + "_disc",
                                       .radius = kHolderRadius,
                                       .half_length = disc_half,
                                       .pos = {0, 0, kHolderDiscBottom + disc_half},
                                       .rgba = white}));
      AddRing(holder, std::string(kHolders[h]) + "_wall", kHolderWallCentre, kHolderWallHalf, kHolderWallBottom, white);
      base.children.push_back(holder);

      // The bulb: bulb_phys%d collides (a sphere and the screw base's prism), bulb%d (the glass)
      // and light_bulb%d (the screw base) are what is seen.
      sim::Body bulb;
      bulb.name = kBulbs[h];
      bulb.joints.push_back(sim::FreeJoint(std::string(kBulbs[h]) + "_free"));
      bulb.geoms.push_back(VisualShell(Sphere({.name = kGlass[h],
                                               .radius = kGlassRadius,
                                               .pos = {0, 0, kGlassAbove},
                                               .rgba = kGlassWhite,
                                               .mass = 0.001})));
      // The glass narrows into a neck above the screw base.
      bulb.geoms.push_back(VisualOnly(Cylinder({.name = std::string(kGlass[h]) + "_neck",
                                                .radius = 0.019,
                                                .half_length = 0.008,
                                                .pos = {0, 0, -0.0197},
                                                .rgba = kGlassWhite})));
      const double base_half = (kBaseTop - kBaseBottom) / 2;
      const std::string metal = std::string("light_bulb") + std::to_string(h);
      bulb.geoms.push_back(VisualShell(Cylinder({.name = metal,
                                                 .radius = kBaseRadius,
                                                 .half_length = base_half,
                                                 .pos = {0, 0, kBaseBottom + base_half},
                                                 .rgba = kMetal,
                                                 .mass = 0.001})));
      // The thread's ridges and the dark contact at the tip, only seen.
      for (int t = 0; t < 3; ++t) {
        bulb.geoms.push_back(VisualOnly(Cylinder({.name = metal + "_thread" + std::to_string(t),
                                                  .radius = kBaseRadius + 0.0008,
                                                  .half_length = 0.0015,
                                                  .pos = {0, 0, kBaseBottom + 0.012 + 0.01 * t},
                                                  .rgba = {0.5, 0.5, 0.5, 1}})));
      }
      bulb.geoms.push_back(VisualOnly(Cylinder({.name = metal + "_tip",
                                                .radius = 0.007,
                                                .half_length = 0.002,
                                                .pos = {0, 0, kBaseBottom + 0.0015},
                                                .rgba = {0.1, 0.1, 0.1, 1}})));
      bulb.geoms.push_back(CollisionOnly(Sphere({.name = std::string(kBulbs[h]) + "_glass",
                                                 .radius = kGlassRadius,
                                                 .pos = {0, 0, kGlassAbove},
                                                 .rgba = kGlassWhite,
                                                 .mass = 0.7 * kBulbMass})));
      bulb.geoms.push_back(CollisionOnly(Box({.name = std::string(kBulbs[h]) + "_base",
                                              .half = {kBaseBoxHalf, kBaseBoxHalf, base_half},
                                              .pos = {0, 0, kBaseBottom + base_half},
                                              .rgba = kMetal,
                                              .mass = 0.3 * kBulbMass - 0.002})));
      builder.AddBody(bulb);
      builder.AddGraspable(kBulbs[h]);
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    // The holders into the boundary, each with its bulb standing in it, then the target's colour
    // and another colour for the other holder.
    parts::SpawnBoundary boundary(kBoundaryCentre, kBoundaryHalf);
    sim::Vec3 holder_at[2];
    for (int h = 0; h < 2; ++h) {
      const parts::SpawnBoundary::Placement at =
          boundary.Place(rng, Eigen::Vector2d(kHolderRadius, kHolderRadius), kHolderMinDistance);
      const sim::Vec3 p(at.position.x(), at.position.y(), 0.0);
      holder_at[h] = p;
      e.PlaceStatic(kHolders[h], p, parts::Yaw(at.yaw));
      e.PlaceFree(kBulbs[h], e.ToWorld(p + sim::Vec3(0, 0, kBulbInHolder + parts::kRestGap)),
                  e.ToWorld(parts::Yaw(at.yaw)));
    }
    const int target = e.variation() % 2;
    int other = static_cast<int>(rng.Below(kColors.size() - 1));
    if (other >= e.variation()) ++other;
    e.choice["target"] = target;
    e.SetBodyColor(kHolders[target], kColors[e.variation()].rgba());
    e.SetBodyColor(kHolders[1 - target], kColors[other].rgba());
    // The target bulb and the lamp where the arm works comfortably from above.
    parts::RequireReach(e, e.ToWorld(holder_at[target]));
    parts::RequireReach(e, e.ToWorld(kLampAt));
  }

  ConditionPtr Success(const Episode& e) const override {
    return AllOf({Detected(kBulbs[e.choice.at("target")], SuccessSensor()), NothingGrasped()});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const int target = e.choice.at("target");
    const sim::Pose bulb_pose = e.BodyPose(kBulbs[target]);
    const sim::Vec3 grasp =
        bulb_pose.position + bulb_pose.orientation * sim::Vec3(0, 0, kGlassAbove + kGraspAboveCentre);
    const double table = sim::TableGeometry::kTopZ;
    const sim::Vec3 lamp = e.ToWorld(kLampAt);
    // The bulb held upright below the tool: heights of the seated bulb's origin plus the grasp's.
    const double seat = table + kSeated + kGlassAbove + kGraspAboveCentre;

    // The glass is round: any yaw grasps it. Of yaws every 22.5 degrees, those whose hand stays
    // clear of the other holder and of the lamp, the one that keeps the wrist nearest the middle
    // of its range over the grasp, over the lamp and after the turn.
    const std::vector<parts::Column> around = {
        {e.BodyPose(kHolders[1 - target]).position, kHolderRadius},
        {lamp, kLampStand[1].radius},
    };
    double yaw = 0.0, best = std::numeric_limits<double>::infinity();
    for (int k = -8; k < 8; ++k) {
      const double y = k * M_PI / 8;
      const double wrist =
          std::max({std::abs(parts::WristEstimate(e, grasp, y)), std::abs(parts::WristEstimate(e, lamp, y)),
                    std::abs(parts::WristEstimate(e, lamp, y + kScrewTurn))});
      // Clearance counts first; among clear yaws, the wrist.
      const double cost = (parts::GraspClearance(grasp, y, around) < 0.005 ? 100.0 : 0.0) + wrist;
      if (cost < best) {
        best = cost;
        yaw = y;
      }
    }
    if (best > kWristLimit) throw PlacementError("no grasp yaw keeps the hand clear and the wrist in range");
    const sim::Quat down = TopDownGrasp(yaw);
    const sim::Quat screwed = TopDownGrasp(yaw + kScrewTurn);
    return {
        Keyframe({grasp.x(), grasp.y(), grasp.z() + kApproach}, down, true),
        Keyframe(grasp, down, false),
        Keyframe({grasp.x(), grasp.y(), table + kCarryZ}, down, false, true),
        Keyframe({lamp.x(), lamp.y(), seat + kOverLamp}, down, false),
        Keyframe({lamp.x(), lamp.y(), seat + kIntoSocket}, down, false, true),
        Keyframe({lamp.x(), lamp.y(), seat + kReleaseGap}, screwed, true, true),
        Keyframe({lamp.x(), lamp.y(), seat + kOverLamp}, screwed, true, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_light_bulb_in() { return std::make_unique<LightBulbIn>(); }

}  // namespace mjbench::tasks
