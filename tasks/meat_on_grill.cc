// meat_on_grill: pick up the chicken leg or the steak from the table beside the grill and put it
// on the grill (COLOSSEUM's task file, which is RLBench's rlbench/tasks/meat_on_grill.py: 2
// variations, chicken and steak; success NothingGrasped + DetectedCondition(meat, success), the
// sensor on the grill; RLBench's three templates; any base yaw; COLOSSEUM changes nothing but
// formatting, so nothing differs from RLBench).
//
// RLBench's scene file could not be read (tasks/parts/grill.h): the grill is meat_off_grill's,
// at the task base, and the rest of the layout is inferred: from the task file, that both meats
// lie at fixed places (init_episode only moves waypoint1 over the chosen one) off the grill
// (the task is to put one on it); from meat_off_grill, where they lie on the grill and where a
// meat taken off it goes. So the meats lie on the table 0.2 m to the grill's -y, the chicken at
// x -0.07 along the base's y, the steak at x 0.07 along its x, and the chosen one goes onto the
// grate where meat_off_grill's lies (chicken at x -0.055, steak at x 0.055), turned as it lay.
// The success volume is ours: a box over the grate's bars (0.23 x 0.13 m) from 5 mm below their
// top to 3.5 cm above it.
//
// The expert: above the meat, down and close, up over the grill's height, above its place on the
// grate, down to 5 mm above the bars and let go (5 keyframes, as meat_off_grill's).
#include <cmath>

#include "tasks/parts/grill.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

using parts::kGrateTop;
using parts::kMeats;
using parts::Scale;

// In the task base's frame (the grill's, parts/grill.h): where each meat lies beside the grill and
// where it goes on the grate.
const sim::Vec3 kBeside[2] = {{-0.07, -0.2, 0}, {0.07, -0.2, 0}};
const sim::Vec3 kOnGrill[2] = {{-0.055, 0, kGrateTop}, {0.055, 0, kGrateTop}};
// The success volume, over the bars (grill frame).
const sim::Vec3 kSensorCentre(0, 0, kGrateTop + 0.015);
const sim::Vec3 kSensorHalf(parts::kGrillBoxHalfX - 0.005, 0.065, 0.02);
constexpr double kApproach = 0.10;
constexpr double kDropGap = 0.005;
constexpr double kMinReach = 0.32;  // from the robot's base to the meat and to its place

class MeatOnGrill : public Task {
 public:
  std::string name() const override { return "meat_on_grill"; }
  int variation_count() const override { return 2; }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string m = kMeats[variation];
    return {"put the " + m + " on the grill", "pick up the " + m + " and place it on the grill", "grill the " + m};
  }

  ColosseumObjects colosseum_objects() const override { return {{"chicken", "steak"}, {"grill"}}; }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    base.children.push_back(parts::Grill());
    builder.AddBody(parts::Chicken());
    builder.AddGraspable("chicken");
    builder.AddBody(parts::Steak());
    builder.AddGraspable("steak");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    // Half a millimetre above the table (tasks/README.md), turned with the base.
    for (int m = 0; m < 2; ++m)
      e.PlaceFree(kMeats[m], e.ToWorld(kBeside[m] + sim::Vec3(0, 0, parts::kRestGap)), e.base().orientation);
    for (const planner::KeyframeAction& k : Keys(e, e.ToWorld(kBeside[e.variation()]), e.base().orientation))
      parts::RequireReach(e, k.position, kMinReach);
  }

  ConditionPtr Success(const Episode& e) const override {
    return AllOf({NothingGrasped(), Detected(kMeats[e.variation()], Volume{"grill", kSensorCentre, kSensorHalf})});
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const sim::Pose pose = e.BodyPose(kMeats[e.variation()]);
    return Keys(e, pose.position, pose.orientation);
  }

 private:
  // The keyframes for the chosen meat lying at `at` (world, its origin under its middle) turned by
  // `orientation`.
  static std::vector<planner::KeyframeAction> Keys(const Episode& e, const sim::Vec3& at,
                                                   const sim::Quat& orientation) {
    const std::string meat = kMeats[e.variation()];
    // The fingers open across the drumstick's axis (its y) and across the steak's width (its y).
    const sim::Vec3 open_along = orientation * (e.variation() == 0 ? sim::Vec3::UnitX() : sim::Vec3::UnitY());
    const sim::Quat down = TopDownGrasp(std::remainder(std::atan2(open_along.y(), open_along.x()) - M_PI / 2, M_PI));
    const double grasp_height = Scale(e, meat) * parts::kMeatGraspHeight;  // the meat as scaled
    const sim::Vec3 grasp = at + sim::Vec3(0, 0, grasp_height);
    const sim::Vec3 place = e.ToWorld(kOnGrill[e.variation()] + sim::Vec3(0, 0, grasp_height + kDropGap));
    const sim::Vec3 up(0, 0, kApproach);
    // Lifted to the height above the grate that the hand comes down from, so that the meat
    // clears the grill on the way over.
    const sim::Vec3 lifted(grasp.x(), grasp.y(), place.z() + kApproach);
    return {
        Keyframe(grasp + up, down, true),  Keyframe(grasp, down, false, true), Keyframe(lifted, down, false, true),
        Keyframe(place + up, down, false), Keyframe(place, down, true, true),
    };
  }
};

}  // namespace

std::unique_ptr<Task> Make_meat_on_grill() { return std::make_unique<MeatOnGrill>(); }

}  // namespace mjbench::tasks
