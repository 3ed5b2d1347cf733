// meat_off_grill: take the chicken leg or the steak off the grill and set it down on the table
// beside the grill. RLBench's meat_off_grill task (rlbench/tasks/meat_off_grill.py in RLBench's
// repository; one of PerAct's 18 tasks): 2 variations, success NothingGrasped +
// DetectedCondition(meat, success) with the success volume on the table beside the grill.
//
// Simplified: RLBench's grill is a mesh with a lid; ours is a firebox on four legs with a grate
// of bars on top (no lid), and the meats are composed of primitives: the chicken leg is a meaty
// capsule with a round end and a bone, the steak a flattened ellipsoid with grill marks.
#include <algorithm>
#include <cmath>

#include "tasks/parts/geometry.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

// Grill, in the task base's frame (origin on the table under the grill's centre).
constexpr double kLegHeight = 0.06;
constexpr double kBoxHalfX = 0.12;
constexpr double kBoxHalfY = 0.08;
constexpr double kBoxHalfZ = 0.035;
constexpr double kBoxTop = kLegHeight + 2 * kBoxHalfZ;
constexpr double kBarHalfZ = 0.003;
constexpr double kGrateTop = kBoxTop + 2 * kBarHalfZ;  // where the meat lies
// Where each meat lies on the grate, and where it goes: on the table beside the grill.
const sim::Vec3 kChickenOnGrill(-0.055, 0.0, kGrateTop);
const sim::Vec3 kSteakOnGrill(0.055, 0.0, kGrateTop);
const sim::Vec3 kPlaceSpot(0.0, -0.2, 0.0);
constexpr double kMeatMass = 0.1;
// Tool point above the meat's bottom when grasping (fingertips just clear the grate).
constexpr double kGraspHeight = 0.022;
constexpr double kApproach = 0.10;
constexpr double kDropGap = 0.005;
constexpr double kMinReach = 0.32;  // from the robot's base to the meat and to where it goes

const char* kMeats[] = {"chicken", "steak"};

double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }

using parts::Box;
using parts::Capsule;
using parts::Cylinder;
using parts::Sphere;

// A capsule or cylinder lying along the body's y axis.
const sim::Quat kAlongY = parts::AxisAngle(sim::Vec3::UnitX(), M_PI / 2);

sim::Body Chicken() {
  // A drumstick lying along its y axis, origin under its middle on the surface it rests on.
  const sim::Rgba meat = {0.62, 0.34, 0.13, 1};
  const sim::Rgba bone = {0.93, 0.89, 0.78, 1};
  sim::Body b;
  b.name = "chicken";
  b.joints.push_back(sim::FreeJoint("chicken_free"));
  b.geoms = {
      Capsule({.name = "chicken_meat",
               .radius = 0.02,
               .half_length = 0.025,
               .pos = {0, -0.005, 0.02},
               .quat = kAlongY,
               .rgba = meat,
               .mass = 0.7 * kMeatMass}),
      Sphere(
          {.name = "chicken_bulb", .radius = 0.026, .pos = {0, -0.035, 0.026}, .rgba = meat, .mass = 0.2 * kMeatMass}),
      Capsule({.name = "chicken_bone",
               .radius = 0.007,
               .half_length = 0.018,
               .pos = {0, 0.04, 0.016},
               .quat = kAlongY,
               .rgba = bone,
               .mass = 0.05 * kMeatMass}),
      Sphere(
          {.name = "chicken_knob", .radius = 0.011, .pos = {0, 0.062, 0.011}, .rgba = bone, .mass = 0.05 * kMeatMass}),
  };
  return b;
}

sim::Body Steak() {
  // A flat oval steak, long along its x axis, origin under its centre.
  sim::Body b;
  b.name = "steak";
  b.joints.push_back(sim::FreeJoint("steak_free"));
  // MuJoCo 2.2 finds one contact point between an ellipsoid and a box, so a resting ellipsoid
  // rocks: the steak touches things with a hidden box inside the ellipsoid that is seen.
  const sim::Rgba red_meat = {0.58, 0.22, 0.18, 1};
  b.geoms.push_back(parts::VisualShell(parts::Ellipsoid(
      {.name = "steak_meat", .radii = {0.05, 0.03, 0.014}, .pos = {0, 0, 0.014}, .rgba = red_meat, .mass = 0.001})));
  b.geoms.push_back(parts::CollisionOnly(Box({.name = "steak_box",
                                              .half = {0.038, 0.022, 0.011},
                                              .pos = {0, 0, 0.011},
                                              .rgba = red_meat,
                                              .mass = kMeatMass})));
  // Grill marks across the top (visual only).
  for (int k = -1; k <= 1; ++k) {
    b.geoms.push_back(parts::VisualShell(Box({.name = "steak_mark" + std::to_string(k + 1),
                                              .half = {0.004, 0.022, 0.001},
                                              .pos = {0.022 * k, 0, 0.0272},
                                              .rgba = {0.25, 0.08, 0.05, 1},
                                              .mass = 0.0001})));
  }
  return b;
}

class MeatOffGrill : public Task {
 public:
  std::string name() const override { return "meat_off_grill"; }
  int variation_count() const override { return 2; }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string m = kMeats[variation];
    return {"take the " + m + " off the grill", "pick up the " + m + " and place it next to the grill",
            "remove the " + m + " from the grill and set it down to the side"};
  }

  ColosseumObjects colosseum_objects() const override { return {{"chicken", "steak"}, {"grill"}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    const sim::Rgba metal = {0.12, 0.12, 0.13, 1};
    const sim::Rgba steel = {0.72, 0.72, 0.74, 1};
    sim::Body grill;
    grill.name = "grill";
    for (int i = 0; i < 4; ++i) {
      const double x = (i % 2 ? 1 : -1) * (kBoxHalfX - 0.015);
      const double y = (i / 2 ? 1 : -1) * (kBoxHalfY - 0.015);
      grill.geoms.push_back(Cylinder({.name = "grill_leg" + std::to_string(i),
                                      .radius = 0.009,
                                      .half_length = kLegHeight / 2,
                                      .pos = {x, y, kLegHeight / 2},
                                      .rgba = steel}));
    }
    grill.geoms.push_back(Box({.name = "grill_box",
                               .half = {kBoxHalfX, kBoxHalfY, kBoxHalfZ},
                               .pos = {0, 0, kLegHeight + kBoxHalfZ},
                               .rgba = metal}));
    // The glowing bed under the grate (visual only) and the bars across it.
    grill.geoms.push_back(parts::VisualShell(Box({.name = "grill_coals",
                                                  .half = {kBoxHalfX - 0.012, kBoxHalfY - 0.012, 0.0008},
                                                  .pos = {0, 0, kBoxTop},
                                                  .rgba = {0.28, 0.09, 0.05, 1}})));
    for (int k = 0; k < 7; ++k) {
      const double y = -0.06 + 0.02 * k;
      grill.geoms.push_back(Box({.name = "grill_bar" + std::to_string(k),
                                 .half = {kBoxHalfX - 0.005, 0.003, kBarHalfZ},
                                 .pos = {0, y, kBoxTop + kBarHalfZ},
                                 .rgba = steel}));
    }
    // Side handles.
    for (int s : {-1, 1}) {
      grill.geoms.push_back(Box({.name = std::string("grill_handle") + (s < 0 ? "0" : "1"),
                                 .half = {0.012, 0.03, 0.006},
                                 .pos = {s * (kBoxHalfX + 0.012), 0, kBoxTop - 0.012},
                                 .rgba = metal}));
    }
    base.children.push_back(grill);

    // The success volume's frame: on the table beside the grill.
    sim::Body spot;
    spot.name = "meat_place";
    spot.pos = kPlaceSpot;
    base.children.push_back(spot);

    builder.AddBody(Chicken());
    builder.AddGraspable("chicken");
    builder.AddBody(Steak());
    builder.AddGraspable("steak");
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    (void)rng;  // as in RLBench, the meats lie at fixed places on the grill
    // Reaching down right in front of the robot's base needs a contorted arm that cannot move
    // in a straight line: ask for another placement of the grill then.
    // The grill's frame is the task base's: a scaled grill (COLOSSEUM's size factor) carries the
    // meats' places on its grate with it.
    const double grill = Scale(e, "grill");
    const sim::Vec3 meat = grill * (e.variation() == 0 ? kChickenOnGrill : kSteakOnGrill);
    for (const sim::Vec3& local : {meat, kPlaceSpot}) {
      const sim::Vec3 d = e.ToWorld(local) - e.scene().options().robot_base;
      if (std::hypot(d.x(), d.y()) < kMinReach) throw PlacementError("the meat or its place is too close to the robot");
    }
    // Half a millimetre above the bars: MuJoCo 2.2's box-box test can report a metre-deep
    // contact for boxes that exactly touch (at some yaws), which would launch the steak.
    const sim::Quat yaw = e.base().orientation;
    const sim::Vec3 lift(0, 0, 0.0005);
    e.PlaceFree("chicken", e.ToWorld(grill * kChickenOnGrill) + lift, yaw);
    e.PlaceFree("steak", e.ToWorld(grill * kSteakOnGrill) + lift, yaw);
  }

  ConditionPtr Success(const Episode& e) const override {
    const Volume beside{"meat_place", sim::Vec3(0, 0, 0.04), sim::Vec3(0.12, 0.07, 0.05)};
    return AllOf({NothingGrasped(), Detected(kMeats[e.variation()], beside)});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const std::string meat = kMeats[e.variation()];
    const sim::Pose pose = e.BodyPose(meat);
    // The fingers open along tool y: across the drumstick's axis (its y), so along its x; across
    // the steak's width, its y.
    const sim::Vec3 open_along = pose.orientation * (e.variation() == 0 ? sim::Vec3::UnitX() : sim::Vec3::UnitY());
    double yaw = std::atan2(open_along.y(), open_along.x()) - M_PI / 2;
    yaw = std::remainder(yaw, M_PI);  // the grasp is symmetric: take the turn closest to zero
    const sim::Quat down = TopDownGrasp(yaw);
    const double grasp_height = Scale(e, meat) * kGraspHeight;  // the meat as scaled
    const sim::Vec3 grasp = pose.position + sim::Vec3(0, 0, grasp_height);
    // Beside a grill scaled up, the meat goes as much farther out as the grill's side moved (the
    // arm clears the grill as at scale 1), still well inside the place's volume (0.07 m across y).
    const double out = std::max(0.0, Scale(e, "grill") - 1) * kPlaceSpot.norm();
    sim::Vec3 place = e.ToWorld(kPlaceSpot + out * kPlaceSpot.normalized());
    place.z() = sim::TableGeometry::kTopZ + grasp_height + kDropGap;
    return {
        Keyframe(grasp + sim::Vec3(0, 0, kApproach), down, true),
        Keyframe(grasp, down, false, true),
        Keyframe(grasp + sim::Vec3(0, 0, kApproach), down, false, true),
        Keyframe(place + sim::Vec3(0, 0, kApproach), down, false),
        Keyframe(place, down, true, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_meat_off_grill() { return std::make_unique<MeatOffGrill>(); }

}  // namespace mjbench::tasks
