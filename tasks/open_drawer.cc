// open_drawer: pull the named drawer (bottom, middle or top) of a three-drawer cabinet open.
// RLBench's open_drawer: success is the drawer's joint extended by more than 0.15 m; the base
// turns by at most pi/8 so the handles stay within the Panda's reach.
#include <algorithm>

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
  // The cabinet centre; its handles are ~0.18 m nearer the robot.
  sim::Bounds base_region() const override {
    return {sim::Vec3(0.45, -0.15, sim::TableGeometry::kTopZ), sim::Vec3(0.55, 0.15, sim::TableGeometry::kTopZ)};
  }

  void Build(sim::SceneBuilder& builder, sim::Body& base) const override { drawer::AddDrawerUnit(builder, base); }

  void InitEpisode(Episode& e, sim::Rng&) const override { drawer::InitDrawerUnit(e); }

  ConditionPtr Success(const Episode& e) const override { return JointMoved(drawer::DrawerJoint(e.variation()), 0.15); }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    // 18 cm, or nearly the whole travel of a cabinet scaled down (success needs 15 cm): the
    // drawer trails the hand by a few millimetres, so 3 mm short of the travel left a cabinet
    // scaled 0.77 (travel 16.1 cm) just under 15 cm; 1 mm short opens it.
    return drawer::PullOpen(e, e.variation(), std::min(0.18, drawer::Travel(e) - 0.001));
  }
};

}  // namespace

std::unique_ptr<Task> Make_open_drawer() { return std::make_unique<OpenDrawer>(); }

}  // namespace mjbench::tasks
