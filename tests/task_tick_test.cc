// Task::Tick, RLBench's Task.step(): it runs at every control tick of an episode, after the tick's
// physics and before success is checked and the tick observer runs; its edits go through the
// scene and are undone at the next reset.
#include <gtest/gtest.h>

#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

constexpr int kLightAtTick = 7;
const sim::Vec3 kAway(1.5, -1.0, 0.3), kInside(1.5, 1.0, 0.3);

// A marker that Tick() moves into the success volume at its kLightAtTick-th call, and recolours.
class TickProbe : public Task {
 public:
  std::string name() const override { return "tick_probe"; }
  int variation_count() const override { return 1; }
  std::vector<std::string> Instructions(int) const override { return {"wait"}; }
  void Build(sim::SceneBuilder& builder, sim::Body&) const override {
    sim::Body marker;
    marker.name = "marker";
    marker.pos = kAway;
    sim::Geom g;
    g.name = "marker_geom";
    g.type = sim::GeomType::kSphere;
    g.size = sim::Vec3::Constant(0.01);
    g.contype = g.conaffinity = 0;
    g.rgba = {1, 0, 0, 1};
    marker.geoms.push_back(g);
    builder.AddBody(marker);
  }
  void InitEpisode(Episode& e, sim::Rng&) const override { e.value["ticks"] = 0; }
  ConditionPtr Success(const Episode&) const override {
    return Detected("marker", Volume{.body = "world", .centre = kInside, .half_extents = sim::Vec3::Constant(0.05)});
  }
  std::vector<planner::KeyframeAction> Expert(const Episode&) const override { return {}; }
  void Tick(Episode& e) const override {
    if (++e.value["ticks"] == kLightAtTick) {
      e.PlaceStatic("marker", kInside, sim::Quat::Identity());
      e.SetGeomColor("marker_geom", {0, 1, 0, 1});
      e.sim().Forward();  // the marker's new place, for the success check of this very tick
    }
  }
};

TEST(TaskTickTest, RunsEveryTickBeforeSuccessAndTheObserverAndIsUndoneByReset) {
  TaskWorld world(std::make_unique<TickProbe>());
  world.Reset(0, 3);
  int observed = 0;
  double ticks_seen_by_observer = -1;
  world.set_tick_observer([&](const sim::Simulation&) {
    ++observed;
    ticks_seen_by_observer = world.episode().value.at("ticks");
  });
  // A move of about a second: the episode ends at the tick the marker arrives.
  const sim::Pose tool = world.sim().BodyPose(world.scene().BodyId(world.scene().robot_description().tool_link));
  const StepOutcome s = world.Step(Keyframe(tool.position + sim::Vec3(0.05, 0, -0.1), tool.orientation, true));
  EXPECT_TRUE(s.success);
  EXPECT_EQ(world.episode().value.at("ticks"), kLightAtTick);  // success ended the action at that tick
  EXPECT_EQ(observed, kLightAtTick);
  EXPECT_EQ(ticks_seen_by_observer, kLightAtTick);  // the observer ran after Tick()
  const mjModel* m = world.scene().model();
  const int g = mj_name2id(m, mjOBJ_GEOM, "marker_geom");
  EXPECT_EQ(m->geom_rgba[4 * g + 1], 1.0f);
  world.Reset(0, 3);
  EXPECT_FALSE(world.Success());
  EXPECT_EQ(m->geom_rgba[4 * g + 1], 0.0f);
  EXPECT_EQ(world.episode().value.at("ticks"), 0);
}

}  // namespace
}  // namespace mjbench::tasks
