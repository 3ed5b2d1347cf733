// put_item_in_drawer: open the named drawer (bottom, middle or top) and put the block in it.
// RLBench's put_item_in_drawer: success is the block detected by the drawer's success_<level>
// sensor, a 0.3 x 0.3 x 0.075 m box fixed to the drawer (so it moves with it); the base turns by at
// most pi/8.
//
// Laid out as RLBench's scene file has it: the cabinet of open_drawer (tasks/parts/drawer_unit.h)
// stands at (0.025, -0.175) of the task base, its drawers sliding out towards +y, and the block
// (a 4 cm cube of 0.064 kg) lies on the cabinet's top at a fixed place, (0.050, -0.150) of the
// base. Nothing is sampled but the base's pose. RLBench drops the task base anywhere on its
// workspace and retries placements whose waypoints the arm cannot reach; here the base is drawn
// where the cabinet's top and handles are in reach, and an unreachable placement is drawn again.
//
// The expert follows RLBench's waypoints: grasp the handle, pull the drawer 0.2 m open, let go and
// back away along the drawer, pick the block from the cabinet's top, and let it go 0.0374 m above
// the handle's height, 0.125 m in front of where the handle was.
#include <cmath>

#include "tasks/parts/drawer_unit.h"
#include "tasks/parts/geometry.h"
#include "tasks/parts/reach.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

const sim::Vec3 kCabinetAt(0.025, -0.175, 0.0);  // drawer_frame, in the task base's frame
constexpr double kHalf = 0.02;                   // the block's half size
const sim::Vec3 kItemAt(0.0502, -0.15, 0.0);     // the block on the cabinet's top, in the base's frame
constexpr double kCabinetTop = 0.466;            // above the table
constexpr double kPull = 0.20;                   // RLBench's waypoint3, past the handle
constexpr double kBackAway = 0.1125;             // RLBench's waypoint4, past waypoint3
// RLBench's waypoint10, from the handle's grasp point before the pull: the drop point.
constexpr double kDropOut = 0.1246, kDropUp = 0.0374;
constexpr double kAbove = 0.086;  // RLBench's waypoints 6 and 8 over the block
// RLBench's waypoints 5 and 9, between the drawer and the block, in the base's frame.
const sim::Vec3 kBetween(0.0999, 0.1452, 0.6132);

// A top-down grasp yaw equivalent to `yaw` under the symmetry `period`, closest to 0.
double NearestYaw(double yaw, double period) { return yaw - period * std::round(yaw / period); }

class PutItemInDrawer : public Task {
 public:
  std::string name() const override { return "put_item_in_drawer"; }
  int variation_count() const override { return 3; }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string d = drawer::kLevels[static_cast<size_t>(variation)];
    return {"put the item in the " + d + " drawer", "put the block away in the " + d + " drawer",
            "open the " + d + " drawer and place the block inside of it", "leave the block in the " + d + " drawer"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-M_PI / 8, M_PI / 8}; }
  // The task base; the cabinet stands 0.175 m to its right, so to the robot's right too.
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.075, -0.125, sim::TableGeometry::kTopZ), sim::Vec3(0.275, 0.125, sim::TableGeometry::kTopZ)};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    drawer::AddDrawerUnit(builder, base, kCabinetAt);
    sim::Body item;
    item.name = "item";
    item.joints.push_back(sim::FreeJoint("item_free"));
    item.geoms.push_back(parts::Box(
        {.name = "item_geom", .half = sim::Vec3::Constant(kHalf), .rgba = {0.85, 0.85, 1.0, 1.0}, .mass = 0.064}));
    builder.AddBody(item);
    builder.AddGraspable("item");
  }

  void InitEpisode(Episode& e, sim::Rng&) const override {
    drawer::InitDrawerUnit(e);
    e.PlaceFree("item", e.ToWorld(kItemAt + sim::Vec3(0, 0, kCabinetTop + kHalf + parts::kRestGap)),
                e.base().orientation);
  }

  ConditionPtr Success(const Episode& e) const override { return Detected("item", drawer::TrayVolume(e.variation())); }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const int level = e.variation();
    const sim::Vec3 out = drawer::OpenDirection(e);
    const sim::Vec3 up(0, 0, 1);
    // 1-3: open the drawer; 4: let go of the handle; 5: back away along the drawer.
    const sim::Vec3 handle = drawer::HandlePosition(e, level);
    std::vector<planner::KeyframeAction> k = drawer::PullOpen(e, level, kPull);
    const planner::KeyframeAction pulled = k.back();
    k.push_back(Keyframe(pulled.position, pulled.orientation, true, true));
    k.push_back(Keyframe(pulled.position + kBackAway * out, pulled.orientation, true));

    // 6: between the drawer and the block, the hand turned down.
    const sim::Quat place = TopDownGrasp(NearestYaw(e.base_yaw(), M_PI));
    const sim::Vec3 between = e.ToWorld(kBetween);
    k.push_back(Keyframe(between, place, true));

    // 7-9: pick the block from the cabinet's top, across two of its faces.
    const sim::Pose item = e.BodyPose("item");
    const sim::Vec3 ix = item.orientation * sim::Vec3::UnitX();
    const double face = std::atan2(ix.y(), ix.x());
    const sim::Quat pick = TopDownGrasp(NearestYaw(face, M_PI / 2));
    // Down to the block and close in one keyframe, as RLBench's waypoint7 closes the gripper once
    // there (with a keyframe of its own the arm stops there for a single tick before the fingers
    // move, too briefly for PerAct's keyframe discovery to see it).
    k.push_back(Keyframe(item.position + kAbove * up, pick, true));
    k.push_back(Keyframe(item.position, pick, false, true));
    k.push_back(Keyframe(item.position + kAbove * up, pick, false, true));

    // 10-12: back between, to the drop point over the open drawer, release.
    const sim::Vec3 drop = handle + kDropOut * out + kDropUp * up;
    k.push_back(Keyframe(between, place, false));
    k.push_back(Keyframe(drop, place, false));
    k.push_back(Keyframe(drop, place, true, true));
    return k;
  }
};

}  // namespace

std::unique_ptr<Task> Make_put_item_in_drawer() { return std::make_unique<PutItemInDrawer>(); }

}  // namespace mjbench::tasks
