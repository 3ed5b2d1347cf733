// What Task::InitEpisode sees: the task base already placed for the episode, and its children's
// poses (Episode::BodyPose, which reads MuJoCo's kinematics) where the base now is, not where the
// compiled model had it. Tasks check reach from those poses (turn_oven_on's knob).
#include <gtest/gtest.h>

#include "tasks/task_world.h"

namespace mjbench::tasks {
namespace {

const sim::Vec3 kKnobOnBase(0.1, -0.05, 0.2);

// A base with one child; InitEpisode records the child's pose as BodyPose reads it and as the
// episode's base says it must be.
class BaseChildProbe : public Task {
 public:
  std::string name() const override { return "base_child_probe"; }
  int variation_count() const override { return 1; }
  std::vector<std::string> Instructions(int) const override { return {"wait"}; }
  std::pair<double, double> base_rotation_bounds() const override { return {-1.0, 1.0}; }
  void Build(sim::SceneBuilder&, sim::Body& base) const override {
    sim::Body knob;
    knob.name = "knob";
    knob.pos = kKnobOnBase;
    sim::Geom g;
    g.name = "knob_geom";
    g.type = sim::GeomType::kSphere;
    g.size = sim::Vec3::Constant(0.01);
    g.contype = g.conaffinity = 0;
    knob.geoms.push_back(g);
    base.children.push_back(knob);
  }
  void InitEpisode(Episode& e, sim::Rng&) const override {
    const sim::Vec3 read = e.BodyPose("knob").position, expected = e.ToWorld(kKnobOnBase);
    for (int i = 0; i < 3; ++i) {
      e.value["read" + std::to_string(i)] = read[i];
      e.value["expected" + std::to_string(i)] = expected[i];
    }
  }
  ConditionPtr Success(const Episode&) const override { return NothingGrasped(); }
  std::vector<planner::KeyframeAction> Expert(const Episode&) const override { return {}; }
};

TEST(TaskInitEpisodeTest, SeesTheBaseChildrenWhereThePlacedBaseHasThem) {
  TaskWorld world(std::make_unique<BaseChildProbe>());
  double moved = 0;  // how far the base's placements moved the knob between episodes
  sim::Vec3 first;
  for (int episode = 0; episode < 4; ++episode) {
    world.Reset(0, 100 + episode);
    const auto& v = world.episode().value;
    const sim::Vec3 read(v.at("read0"), v.at("read1"), v.at("read2"));
    const sim::Vec3 expected(v.at("expected0"), v.at("expected1"), v.at("expected2"));
    EXPECT_LT((read - expected).norm(), 1e-9) << "episode " << episode;
    if (episode == 0) first = expected;
    moved = std::max(moved, (expected - first).norm());
  }
  EXPECT_GT(moved, 0.01);  // the seeds placed the base in different places
}

}  // namespace
}  // namespace mjbench::tasks
