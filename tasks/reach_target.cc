// reach_target: touch the sphere of the named colour; two spheres of other colours distract.
// RLBench's reach_target, and the worked example of tasks/README.md.
#include "tasks/colors.h"
#include "tasks/parts/geometry.h"
#include "tasks/task.h"

namespace mjbench::tasks {
namespace {

constexpr double kRadius = 0.025;
const char* kSpheres[] = {"target", "distractor0", "distractor1"};

class ReachTarget : public Task {
 public:
  std::string name() const override { return "reach_target"; }
  int variation_count() const override { return static_cast<int>(kColors.size()); }

  std::vector<std::string> Instructions(int variation) const override {
    const std::string c = kColors[variation].name;
    return {"reach the " + c + " target", "touch the " + c + " ball with the panda gripper",
            "reach the " + c + " sphere"};
  }

  void Build(sim::SceneBuilder& builder, sim::Body&) const override {
    // The spheres are markers, not obstacles: they neither collide nor weigh anything.
    for (const char* name : kSpheres) {
      sim::Body b;
      b.name = name;
      b.geoms.push_back(parts::VisualOnly(parts::Sphere({.name = std::string(name) + "_geom", .radius = kRadius})));
      builder.AddBody(b);
    }
  }

  void InitEpisode(Episode& e, sim::Rng& rng) const override {
    // Colours: the variation's for the target, two other distinct ones for the distractors.
    e.SetBodyColor("target", kColors[e.variation()].rgba());
    std::vector<int> others;
    for (int i = 0; i < static_cast<int>(kColors.size()); ++i) {
      if (i != e.variation()) others.push_back(i);
    }
    const int d0 = static_cast<int>(rng.Below(others.size()));
    int d1 = static_cast<int>(rng.Below(others.size() - 1));
    if (d1 >= d0) ++d1;
    e.SetBodyColor("distractor0", kColors[others[d0]].rgba());
    e.SetBodyColor("distractor1", kColors[others[d1]].rgba());
    // Places in the air above the table, at least 0.1 m apart.
    std::vector<sim::Vec3> placed;
    for (const char* name : kSpheres) {
      sim::Vec3 p;
      for (int tries = 0;; ++tries) {
        if (tries > 100) throw PlacementError("spheres do not fit");
        p = sim::Vec3(rng.Uniform(0.0, 0.45), rng.Uniform(-0.3, 0.3),
                      sim::TableGeometry::kTopZ + rng.Uniform(0.1, 0.45));
        bool far = true;
        for (const sim::Vec3& q : placed) far &= (p - q).norm() > 0.1;
        if (far) break;
      }
      placed.push_back(p);
      e.PlaceStatic(name, p, sim::Quat::Identity());
    }
  }

  ConditionPtr Success(const Episode& e) const override {
    // RLBench's `success` sensor: a cylinder of radius 0.05 m, 0.08 m tall, centred on the target.
    return Detected(e.scene().robot_description().tool_link, Cylinder("target", sim::Vec3::Zero(), 0.05, 0.04));
  }

  std::vector<planner::KeyframeAction> Expert(const Episode& e) const override {
    return {Keyframe(e.BodyPose("target").position, TopDownGrasp(0.0), true)};
  }
};

}  // namespace

std::unique_ptr<Task> Make_reach_target() { return std::make_unique<ReachTarget>(); }

}  // namespace mjbench::tasks
