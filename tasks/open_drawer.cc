// open_drawer: pull the named drawer (bottom, middle or top) of a three-drawer cabinet open.
// RLBench's open_drawer: success is the drawer's joint extended by more than 0.15 m; the base
// turns by at most pi/8.
//
// Laid out as RLBench's scene file has it: the cabinet stands at the task base and its drawers
// slide out towards the base's +y, the robot's left (tasks/parts/drawer_unit.h). RLBench drops the
// task base anywhere on its workspace and retries placements whose waypoints the arm cannot
// reach; here the cabinet is drawn 0.47-0.59 m ahead of the robot's base and 0.12-0.30 m to its
// right, where the arm reaches every handle from the side (nearer the robot or its centre line the
// elbow catches the cabinet's top edge on the way to the bottom handle), and a placement whose
// expert keyframes are out of reach is drawn again the same way.
#include "tasks/parts/drawer_unit.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

class OpenDrawer : public Task {
 public:
  std::string name() const override { return "open_drawer"; }
  int variation_count() const override { return 3; }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string d = drawer::kLevels[static_cast<size_t>(variation)];
    return {"open the " + d + " drawer", "grip the " + d + " handle and pull the " + d + " drawer open",
            "slide the " + d + " drawer open"};
  }

  std::pair<double, double> base_rotation_bounds() const override { return {-M_PI / 8, M_PI / 8}; }
  // The cabinet centre; its handles are 0.195 m to its +y.
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.20, -0.30, sim::TableGeometry::kTopZ), sim::Vec3(0.32, -0.12, sim::TableGeometry::kTopZ)};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override { drawer::AddDrawerUnit(builder, base); }

  void InitEpisode(Episode& e, sim::Rng&) const override { drawer::InitDrawerUnit(e); }

  ConditionPtr Success(const Episode& e) const override { return JointMoved(drawer::DrawerJoint(e.variation()), 0.15); }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    // RLBench's pull (waypoint2, 0.237 m past the handle; success needs 0.15 m), scaled with
    // the cabinet.
    return drawer::PullOpen(e, e.variation(), 0.237 * drawer::Scale(e));
  }
};

}  // namespace

std::unique_ptr<Task> Make_open_drawer() { return std::make_unique<OpenDrawer>(); }

}  // namespace mjbench::tasks
