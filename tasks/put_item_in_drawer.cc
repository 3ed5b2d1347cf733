// put_item_in_drawer: open the named drawer (bottom, middle or top) and put the block in it.
// RLBench's put_item_in_drawer: success is the block detected inside that drawer (the volume is
// fixed to the drawer, so it moves with it); the base turns by at most pi/8.
//
// Simplification: RLBench's item sits on top of the cabinet. Here it stands on the table beside
// the cabinet, on the robot's side: the horizontal handle grasps need the cabinet ~0.5 m from
// the robot (the Panda cannot hold its tool level much nearer its base), and a top-down grasp
// at the cabinet's top height (1.13 m) is out of the Panda's reach that far out.
#include <cmath>

#include "tasks/parts/drawer_unit.h"
#include "tasks/parts/geometry.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr double kHalf = 0.02;     // the block's half size
constexpr double kPull = 0.20;     // how far the expert opens the drawer
constexpr double kDropX = 0.07;    // drop point in the tray, from the drawer front
constexpr double kDropGap = 0.03;  // the block's bottom above the tray floor when released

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
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.48, -0.12, sim::TableGeometry::kTopZ), sim::Vec3(0.56, 0.12, sim::TableGeometry::kTopZ)};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override {
    drawer::AddDrawerUnit(builder, base);
    sim::Body item;
    item.name = "item";
    item.joints.push_back(sim::FreeJoint("item_free"));
    item.geoms.push_back(parts::Box(
        {.name = "item_geom", .half = sim::Vec3::Constant(kHalf), .rgba = {0.85, 0.12, 0.10, 1.0}, .mass = 0.1}));
    builder.AddBody(item);
    builder.AddGraspable("item");
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    drawer::InitDrawerUnit(e);
    // Beside the opened drawer's front, on a side where the front camera sees the block past the
    // cabinet (its offset across the view, from the base, is large), the one nearer the robot's
    // centre line when both are.
    const double x = rng.Uniform(-0.46, -0.36);
    const double y = rng.Uniform(drawer::kWidth / 2 + 0.12, drawer::kWidth / 2 + 0.17);
    const double yaw = rng.Uniform(-M_PI / 6, M_PI / 6);
    double side = rng.Uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0;
    auto across = [&](double s) { return std::abs((e.base().orientation * sim::Vec3(x, s * y, 0)).y()); };
    auto world_y = [&](double s) { return std::abs(e.ToWorld(sim::Vec3(x, s * y, 0)).y()); };
    constexpr double kVisible = 0.25;
    if (across(-side) >= kVisible && (across(side) < kVisible || world_y(-side) < world_y(side))) side = -side;
    const sim::Vec3 p = e.ToWorld(sim::Vec3(x, side * y, kHalf));
    e.PlaceFree("item", p, parts::Yaw(e.base_yaw() + yaw));
  }

  ConditionPtr Success(const Episode& e) const override { return Detected("item", drawer::TrayVolume(e.variation())); }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    const int level = e.variation();
    // 1-4: open the drawer; 5: let go of the handle.
    std::vector<planner::KeyframeAction> k = drawer::PullOpen(e, level, kPull);
    const planner::KeyframeAction pulled = k.back();
    k.push_back(Keyframe(pulled.position, pulled.orientation, true, true));

    // The drop point, over the open part of the tray (where the drawer will be), and the hand
    // across the tray there.
    const sim::Pose tray = e.BodyPose(drawer::DrawerBody(level));
    const sim::Vec3 drop = tray.position + kPull * drawer::OpenDirection(e) +
                           tray.orientation * (drawer::TrayPoint(kDropX, 0) + sim::Vec3(0, 0, kHalf + kDropGap));
    const sim::Quat place = TopDownGrasp(NearestYaw(e.base_yaw(), M_PI));
    const sim::Vec3 up(0, 0, 1);
    // 6: up over the drawer, turning the hand down. Reaching for the block straight from the
    // handle grasp's (contorted) posture leaves the wrist where it catches the open drawer more
    // often: 4 in 100 expert runs failed that way, against 1 with this keyframe.
    k.push_back(Keyframe(drop + 0.20 * up, place, true));

    // 7-10: pick the block from the table, the hand along the cabinet's side (clear of the drawer).
    const sim::Pose item = e.BodyPose("item");
    const sim::Vec3 ix = item.orientation * sim::Vec3::UnitX();
    // Grasp yaws across the cube's faces are its yaw + k pi/2; tool y along the base's x axis is
    // base_yaw + pi/2: take the face direction nearest that.
    const double face = std::atan2(ix.y(), ix.x());
    const double along = e.base_yaw() + M_PI / 2;
    const sim::Quat pick = TopDownGrasp(NearestYaw(along + NearestYaw(face - along, M_PI / 2), M_PI));
    k.push_back(Keyframe(item.position + 0.10 * up, pick, true));
    k.push_back(Keyframe(item.position, pick, true, true));
    k.push_back(Keyframe(item.position, pick, false, true));
    k.push_back(Keyframe(item.position + 0.12 * up, pick, false, true));

    // 11-13: over the drop point, down, release.
    k.push_back(Keyframe(drop + 0.10 * up, place, false));
    k.push_back(Keyframe(drop, place, false, true));
    k.push_back(Keyframe(drop, place, true, true));
    return k;
  }
};

}  // namespace

std::unique_ptr<Task> Make_put_item_in_drawer() { return std::make_unique<PutItemInDrawer>(); }

}  // namespace mjbench::tasks
