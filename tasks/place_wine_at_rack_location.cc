// place_wine_at_rack_location: take the wine bottle standing on the table and lay it into the
// named slot (left, middle or right) of the wine rack. RLBench's place_wine_at_rack_location
// (rlbench/tasks/place_wine_at_rack_location.py of the PerAct fork; not in stepjam/RLBench).
//
// Success: the bottle is detected by the slot's sensor and nothing is grasped (RLBench:
// DetectedCondition(wine_bottle, success_<location>) + NothingGrasped). Each sensor is the scene
// file's cylinder of radius 0.02 m and range 0.2 m, fixed to the task base: its axis runs along
// the slot (+y) from y 0.175 to 0.375, 0.113 m above the table, at x = 0.170 (left), 0.051
// (middle) and -0.065 (right). A bottle lying on the slot's two rods reaches into it; one held
// above the rack, or lying in another slot, does not.
//
// Laid out as RLBench's scene file has it, in the task base's frame (base yaw within +-pi/4, the
// file's task): the rack is fixed at (0.05, 0.275), two levels 0.071 m apart (rack_bottom,
// rack_top). Each level is the file's collision compound: six rods (1.28 cm across, 0.18 m long)
// along y, 6 cm apart, so that the three slots lie between the first and second, third and
// fourth, fifth and sixth; a 5 cm tall end plate at each end in x, a 5 cm tall rail closing the
// far (+y) end and a low rail under the near end. The bottle (0.246 m tall: a 0.06 m body and a
// 0.024 m neck) stands upright at (0.099, -0.284); nothing is sampled but the base's pose.
//
// The expert follows the file's waypoints: 5 cm behind the neck, the tool pointing along the
// base's +x (waypoint0); onto the neck, 0.1 m above the bottle's centre, and grasp (waypoint1);
// 2.5 cm up (waypoint2); with the tool turned down and tilted 15 degrees, 0.2 m in front of the
// slot, 0.174 m above the table (waypoint3, or 5 / 7 for left / right); then straight along the
// slot to 0.2 m further in, level, where the bottle lies over its slot, and let go (waypoint4, 6
// or 8): the bottle drops about 5 cm onto the slot's rods.
//
// Where this differs from RLBench, and why:
// - The rods collide as the square bars inscribed in them, standing on an edge, and the bottle as
//   boxes inside its round shapes (two crossed boxes 5.6 x 2.2 cm in the body, the inscribed
//   square prism in the neck): MuJoCo 2.2 gives round shapes resting on each other a single
//   contact point, so the bottle would rock on the rods and on the table. The bottle rests about
//   5 mm lower in its slot than RLBench's cylinder would, well inside the sensor.
// - The rack's look is made of simple shapes (the file's visuals are 40,000-vertex meshes): its
//   collision parts in wood colour plus four corner posts that are only seen. Its collision
//   parts float 1 cm above the table as in the file (the file's visual reaches down to it).
// - The bottle weighs the file's 0.54 kg and stands 0.5 mm above the table (file: 1.6 mm into
//   it).
// - RLBench drops the task base anywhere in its workspace and retries placements the arm cannot
//   reach; here the base is drawn where the bottle and the rack are in reach, and a placement
//   whose grasp or path over the named slot lies too close to or too far from the arm's base is
//   drawn again.
#include <cmath>
#include <string>

#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::Box;
using parts::CollisionOnly;
using parts::Cylinder;
using parts::VisualOnly;
using parts::VisualShell;

// Variation i names slot kSlots[i] (RLBench's order).
const char* kSlots[] = {"middle", "left", "right"};
// The success sensors' axes, in the task base's frame (success_middle, success_left, success_right).
constexpr double kSensorX[] = {0.05119, 0.17019, -0.06481};
constexpr double kSensorY = 0.275, kSensorZ = 0.11312;  // the middle of the 0.2 m range
constexpr double kSensorRadius = 0.02, kSensorHalfRange = 0.1;

// The rack: the two levels' frames in the task base's frame (their parts below are in them).
const char* kLevels[] = {"rack_bottom", "rack_top"};
const sim::Vec3 kLevelAt[] = {{0.05019, 0.275, 0.03412}, {0.05019, 0.275, 0.10512}};
struct Rod {
  double x, y;
};
const Rod kRods[] = {{-0.14646, 0.013}, {-0.08646, 0.014}, {-0.02646, 0.014},
                     {0.03154, 0.015},  {0.09054, 0.013},  {0.15154, 0.018}};
constexpr double kRodZ = 0.00163, kRodRadius = 0.0064, kRodHalfLength = 0.09011;
struct Slab {
  const char* name;
  sim::Vec3 half, pos;
};
const Slab kSlabs[] = {
    {"end_right", {0.005, 0.121, 0.025}, {-0.15347, 0.0, 0.00162}},
    {"end_left", {0.005, 0.121, 0.025}, {0.15953, 0.0, 0.00163}},
    {"far_rail", {0.16105, 0.005, 0.025}, {-0.00347, 0.109, 0.00162}},
    {"low_rail", {0.16105, 0.005, 0.00625}, {-0.00347, -0.073, -0.02037}},
};
const sim::Rgba kWood = {0.9919, 0.928, 0.7361, 1.0};  // rack_*_visual's colour in the file

// The bottle, about its centre, neck up.
const sim::Vec3 kBottleAt(0.09897, -0.28423, 0.0);  // wine_bottle, in the task base's frame
constexpr double kBottleHalfHeight = 0.12323;
constexpr double kBodyRadius = 0.03, kBodyCentre = -0.03323, kBodyHalf = 0.09;
constexpr double kNeckRadius = 0.01215, kNeckCentre = 0.08678, kNeckHalf = 0.03645;
constexpr double kBottleMass = 0.542747;
// The body's two crossed collision boxes: their corners on the body's circle.
constexpr double kCrossLong = 0.028, kCrossShort = 0.0108;
const sim::Rgba kGlass = {0.05, 0.16, 0.06, 1.0};
const sim::Rgba kLabel = {0.86, 0.82, 0.66, 1.0};
const sim::Rgba kCap = {0.4139, 0.2298, 0.1082, 1.0};  // the foil's colour in the file

// The expert's path. Grasp (waypoint1) and lift (waypoint2) above the bottle's centre, the
// approach (waypoint0) behind the grasp along the base's -x; the tool points along the base's +x
// with its opening along the base's y.
constexpr double kGraspAbove = 0.1, kLiftAbove = 0.125, kApproachBack = 0.05;
// Over the slot: 0.0008 m along x from the sensor's axis, 0.174 m above the table, at y -0.05
// (waypoint3, before the rack) and 0.15 (waypoint4, the bottle then over the slot's rods).
constexpr double kOverSlotDx = 0.0008, kOverSlotZ = 0.174;
constexpr double kBeforeSlotY = -0.05025, kInSlotY = 0.14975;
constexpr double kTilt = 15.0 * M_PI / 180.0;  // waypoint3's tilt about the base's x
// Horizontal distances from the robot's base within which the expert's waypoints must lie.
constexpr double kMinReach = 0.33, kMaxReach = 0.72;

// The tool's orientations of the file's waypoints, in the base's (or the bottle's) frame.
sim::Quat NeckGrasp() { return parts::FromAxes({0, 0, 1}, {0, -1, 0}, {1, 0, 0}); }
sim::Quat BeforeSlot() {
  const double c = std::cos(kTilt), s = std::sin(kTilt);
  return parts::FromAxes({0, -c, -s}, {-1, 0, 0}, {0, s, -c});
}
sim::Quat InSlot() { return parts::FromAxes({0, -1, 0}, {-1, 0, 0}, {0, 0, -1}); }

double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }

class PlaceWineAtRackLocation : public Task {
 public:
  std::string name() const override { return "place_wine_at_rack_location"; }
  int variation_count() const override { return 3; }
  std::pair<double, double> base_rotation_bounds() const override { return {-M_PI / 4, M_PI / 4}; }
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.1, -0.15, sim::TableGeometry::kTopZ), sim::Vec3(0.25, 0.15, sim::TableGeometry::kTopZ)};
  }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string s = kSlots[variation];
    return {"stack the wine bottle to the " + s + " of the rack",
            "slide the bottle onto the " + s + " part of the rack", "put the wine on the " + s,
            "leave the wine on the " + s + " section of the shelf", "grasp the bottle and put it away on the " + s};
  }

  // COLOSSEUM: the bottle is manipulated, the rack's two levels receive it.
  ColosseumObjects colosseum_objects() const override { return {{"wine_bottle"}, {"rack_bottom", "rack_top"}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    for (int l = 0; l < 2; ++l) {
      sim::Body level;
      level.name = kLevels[l];
      level.pos = kLevelAt[l];
      const std::string n = kLevels[l];
      // Round rods are seen; square bars inscribed in them, standing on an edge, carry the
      // contacts (a bottle on round rods would get one contact point per rod in MuJoCo 2.2 and
      // rock). On an edge, their inner faces slope as a round rod's side does where a bottle
      // rests on it: a bottle dropped onto the rods slides down into the slot and rests on both,
      // rather than wedging its edges between flat-topped bars.
      for (int r = 0; r < 6; ++r) {
        const sim::Vec3 at(kRods[r].x, kRods[r].y, kRodZ);
        const std::string rod = n + "_rod" + std::to_string(r);
        level.geoms.push_back(VisualOnly(Cylinder({.name = rod,
                                                   .radius = kRodRadius,
                                                   .half_length = kRodHalfLength,
                                                   .pos = at,
                                                   .quat = parts::AxisAngle(sim::Vec3::UnitX(), M_PI / 2),
                                                   .rgba = kWood})));
        level.geoms.push_back(CollisionOnly(Box({.name = rod + "_bar",
                                                 .half = {kRodRadius / M_SQRT2, kRodHalfLength, kRodRadius / M_SQRT2},
                                                 .pos = at,
                                                 .quat = parts::AxisAngle(sim::Vec3::UnitY(), M_PI / 4),
                                                 .rgba = kWood})));
      }
      for (const Slab& s : kSlabs) {
        level.geoms.push_back(Box({.name = n + "_" + s.name, .half = s.half, .pos = s.pos, .rgba = kWood}));
      }
      // The posts at the end plates' corners, standing on the table (only seen).
      const double top = kLevelAt[1].z() + kSlabs[0].pos.z() + kSlabs[0].half.z();
      if (l == 0) {
        for (int k = 0; k < 4; ++k) {
          const Slab& end = kSlabs[k / 2];
          const double y = (k % 2 == 0 ? -1 : 1) * (end.half.y() - 0.005);
          level.geoms.push_back(VisualOnly(Box({.name = n + "_post" + std::to_string(k),
                                                .half = {0.0051, 0.005, top / 2},
                                                .pos = {end.pos.x(), y, top / 2 - kLevelAt[0].z()},
                                                .rgba = kWood})));
        }
      }
      base.children.push_back(level);
    }

    sim::Body bottle;
    bottle.name = "wine_bottle";
    bottle.joints.push_back(sim::FreeJoint("wine_bottle_free"));
    bottle.geoms.push_back(VisualShell(Cylinder({.name = "wine_bottle_glass",
                                                 .radius = kBodyRadius - 0.0003,
                                                 .half_length = kBodyHalf - 0.012,
                                                 .pos = {0, 0, kBodyCentre - 0.012},
                                                 .rgba = kGlass,
                                                 .mass = 0.001})));
    // The shoulder narrowing to the neck.
    bottle.geoms.push_back(VisualShell(parts::Ellipsoid({.name = "wine_bottle_shoulder",
                                                         .radii = {kBodyRadius - 0.0003, kBodyRadius - 0.0003, 0.036},
                                                         .pos = {0, 0, kBodyCentre + kBodyHalf - 0.024},
                                                         .rgba = kGlass,
                                                         .mass = 0.001})));
    bottle.geoms.push_back(VisualShell(Cylinder({.name = "wine_bottle_label",
                                                 .radius = kBodyRadius,
                                                 .half_length = 0.04,
                                                 .pos = {0, 0, kBodyCentre - 0.01},
                                                 .rgba = kLabel,
                                                 .mass = 0.001})));
    bottle.geoms.push_back(VisualShell(Cylinder({.name = "wine_bottle_neck",
                                                 .radius = kNeckRadius,
                                                 .half_length = kNeckHalf,
                                                 .pos = {0, 0, kNeckCentre},
                                                 .rgba = kGlass,
                                                 .mass = 0.001})));
    bottle.geoms.push_back(VisualShell(Cylinder({.name = "wine_bottle_cap",
                                                 .radius = kNeckRadius + 0.0008,
                                                 .half_length = 0.0154,
                                                 .pos = {0, 0, kBottleHalfHeight - 0.0154},
                                                 .rgba = kCap,
                                                 .mass = 0.001})));
    const double body_mass = (kBottleMass - 0.005) * 0.95 / 2, neck_mass = (kBottleMass - 0.005) * 0.05;
    bottle.geoms.push_back(CollisionOnly(Box({.name = "wine_bottle_body_x",
                                              .half = {kCrossLong, kCrossShort, kBodyHalf},
                                              .pos = {0, 0, kBodyCentre},
                                              .rgba = kGlass,
                                              .mass = body_mass})));
    bottle.geoms.push_back(CollisionOnly(Box({.name = "wine_bottle_body_y",
                                              .half = {kCrossShort, kCrossLong, kBodyHalf},
                                              .pos = {0, 0, kBodyCentre},
                                              .rgba = kGlass,
                                              .mass = body_mass})));
    bottle.geoms.push_back(CollisionOnly(Box({.name = "wine_bottle_neck_box",
                                              .half = {kNeckRadius / M_SQRT2, kNeckRadius / M_SQRT2, kNeckHalf},
                                              .pos = {0, 0, kNeckCentre},
                                              .rgba = kGlass,
                                              .mass = neck_mass})));
    builder.AddBody(bottle);
    builder.AddGraspable("wine_bottle");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    const double half_height = Scale(e, "wine_bottle") * kBottleHalfHeight;
    e.PlaceFree("wine_bottle", e.ToWorld(kBottleAt + sim::Vec3(0, 0, half_height + 0.0005)), e.base().orientation);
    // The grasp and the path over the named slot where the arm works comfortably: closer in, the
    // hand carrying the bottle along the slot runs into the arm's own base.
    const double x = kSensorX[e.variation()] + kOverSlotDx;
    const sim::Vec3 approach = kBottleAt - sim::Vec3(kApproachBack, 0, 0);
    for (const sim::Vec3& p : {approach, sim::Vec3(x, kBeforeSlotY, 0), sim::Vec3(x, kInSlotY, 0)}) {
      parts::RequireReach(e, e.ToWorld(p), kMinReach, kMaxReach);
    }
  }

  ConditionPtr Success(const Episode& e) const override {
    const int v = e.variation();
    // The sensor's axis along the base's y.
    const Volume sensor = tasks::Cylinder("task_base", {kSensorX[v], kSensorY, kSensorZ}, kSensorRadius,
                                          kSensorHalfRange, parts::AxisAngle(sim::Vec3::UnitX(), M_PI / 2));
    return AllOf({Detected("wine_bottle", sensor), NothingGrasped()});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    // Waypoints 0-2 are the bottle's children in the file: they follow its pose and scale.
    const sim::Pose bottle = e.BodyPose("wine_bottle");
    const double s = Scale(e, "wine_bottle");
    const sim::Quat grasp = bottle.orientation * NeckGrasp();
    const sim::Vec3 up = bottle.orientation * sim::Vec3::UnitZ();
    const sim::Vec3 back = e.ToWorld(sim::Vec3(-kApproachBack, 0, 0)) - e.base().position;
    const sim::Vec3 neck = bottle.position + s * kGraspAbove * up;
    // Waypoints 3-8 are the sensors' children: fixed to the base.
    const double x = kSensorX[e.variation()] + kOverSlotDx;
    return {
        Keyframe(neck + back, grasp, true),
        Keyframe(neck, grasp, false, true),
        Keyframe(bottle.position + s * kLiftAbove * up, grasp, false, true),
        Keyframe(e.ToWorld(sim::Vec3(x, kBeforeSlotY, kOverSlotZ)), e.ToWorld(BeforeSlot()), false),
        Keyframe(e.ToWorld(sim::Vec3(x, kInSlotY, kOverSlotZ)), e.ToWorld(InSlot()), true, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_place_wine_at_rack_location() { return std::make_unique<PlaceWineAtRackLocation>(); }

}  // namespace mjbench::tasks
