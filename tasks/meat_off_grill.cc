// meat_off_grill: take the chicken leg or the steak off the grill and set it down on the table
// beside the grill. RLBench's meat_off_grill task (rlbench/tasks/meat_off_grill.py in RLBench's
// repository; one of PerAct's 18 tasks): 2 variations, success NothingGrasped +
// DetectedCondition(meat, success) with the success volume on the table beside the grill.
//
// Simplified: RLBench's grill is a mesh with a lid; ours is a firebox on four legs with a grate
// of bars on top (no lid), and the meats are composed of primitives: the chicken leg is a meaty
// capsule with a round end and a bone, the steak a flattened ellipsoid with grill marks
// (tasks/parts/grill.h, shared with meat_on_grill).
#include <algorithm>
#include <cmath>

#include "tasks/parts/grill.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::kGrateTop;
using parts::kMeats;
using parts::Scale;

// Where each meat lies on the grate (the grill's frame, parts/grill.h), and where it goes: on the
// table beside the grill.
const sim::Vec3 kChickenOnGrill(-0.055, 0.0, kGrateTop);
const sim::Vec3 kSteakOnGrill(0.055, 0.0, kGrateTop);
const sim::Vec3 kPlaceSpot(0.0, -0.2, 0.0);
constexpr double kApproach = 0.10;
constexpr double kDropGap = 0.005;
constexpr double kMinReach = 0.32;  // from the robot's base to the meat and to where it goes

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
    base.children.push_back(parts::Grill());

    // The success volume's frame: on the table beside the grill.
    sim::Body spot;
    spot.name = "meat_place";
    spot.pos = kPlaceSpot;
    base.children.push_back(spot);

    builder.AddBody(parts::Chicken());
    builder.AddGraspable("chicken");
    builder.AddBody(parts::Steak());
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
    const sim::Quat down = parts::MeatGrasp(e, meat);
    const double grasp_height = Scale(e, meat) * parts::kMeatGraspHeight;  // the meat as scaled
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
