// perturbations/: factor names and parsing, the factor registry, and how a factor's scene edits
// reach an episode through TaskWorld: its own seeded stream, applied at every reset, gone at the
// next unperturbed reset.
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "perturbations/factor.h"
#include "perturbations/factors.h"
#include "perturbations/task_factors.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::perturbations {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(FactorNamesTest, ParseCanonicalisesAndRejectsUnknownNamesListingTheValidOnes) {
  EXPECT_EQ(FactorNames().size(), 15u);
  EXPECT_EQ(ParseFactors({"camera_pose,mo_color", "MO_Color"}), (std::vector<std::string>{"MO_Color", "Camera_Pose"}));
  EXPECT_EQ(ParseFactors({"Distractor", "all"}), std::vector<std::string>{"All"});
  const std::string e = ErrorOf([] { ParseFactors({"MO_Color,Gravity"}); });
  EXPECT_NE(e.find("'Gravity'"), std::string::npos) << e;
  EXPECT_NE(e.find("Object_Mass"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_EQ(SettingName({"MO_Color", "Camera_Pose"}), "mo_color+camera_pose");
  EXPECT_EQ(SettingName({"All"}), "all_perturbations");
}

// A factor for the tests: recolours the manipulated objects with a colour drawn from its stream
// (after the task's own colours) and records the draw.
class TintManipulated : public Factor {
 public:
  TintManipulated(std::string name, TaskFactors config) : Factor(std::move(name), std::move(config)) {}
  void AfterTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    const double red = rng.Uniform();
    episode.value[name()] = red;
    for (const std::string& body : config().mo_color.bodies) episode.SetBodyColor(body, {red, 1.0, 0.0, 1.0});
  }
};

std::vector<float> Colors(tasks::TaskWorld& world) {
  const mjModel* m = world.scene().model();
  return std::vector<float>(m->geom_rgba, m->geom_rgba + 4 * m->ngeom);
}

std::vector<double> State(tasks::TaskWorld& world) {
  const mjData* d = world.sim().data();
  return std::vector<double>(d->qpos, d->qpos + world.scene().model()->nq);
}

TEST(FactorRegistryTest, EveryColosseumFactorIsImplementedAndOnlyTheirNamesRegister) {
  std::vector<std::string> factors(FactorNames().begin() + 1, FactorNames().end());  // all but "All"
  EXPECT_EQ(ImplementedFactors(), factors);
  const auto task = tasks::MakeTask("close_jar");
  EXPECT_TRUE(MakeModifiers({}, *task).empty());
  EXPECT_THROW(RegisterFactor("Gravity", nullptr), std::invalid_argument);
  EXPECT_THROW(RegisterFactor("All", nullptr), std::invalid_argument);
}

// A modifier's obstacle: a 2 cm cube that AfterTaskInit puts where the hand is at one of
// open_drawer's expert keyframes (0: in front of the handle, planned with collisions; 1: on the
// handle, a move that ignores collisions), declared an obstacle or not.
class CubeAtKeyframe : public tasks::SceneModifier {
 public:
  CubeAtKeyframe(size_t keyframe, bool obstacle) : keyframe_(keyframe), obstacle_(obstacle) {}
  std::string name() const override { return "CubeAtKeyframe"; }
  void AddToScene(sim::SceneBuilder& builder) const override {
    sim::Body body;
    body.name = "test_obstacle";
    body.pos = sim::Vec3(2.0, 0, 0.1);
    body.joints.push_back(sim::FreeJoint("test_obstacle_free"));
    sim::Geom g;
    g.name = "test_obstacle_geom";
    g.type = sim::GeomType::kBox;
    g.size = sim::Vec3::Constant(0.01);
    g.mass = 0.05;
    body.geoms.push_back(g);
    builder.AddBody(std::move(body));
  }
  void AfterTaskInit(tasks::Episode& episode, sim::Rng&) const override {
    // Inside the hand: 8 cm behind the tool point along the approach (the tool point itself lies
    // between the open fingers, where nothing of the hand is).
    episode.sim().Forward();  // the poses the task's set-up wrote, for its expert
    const planner::KeyframeAction k = episode.task().Expert(episode).at(keyframe_);
    episode.PlaceFree("test_obstacle", k.position - 0.08 * (k.orientation * sim::Vec3::UnitZ()), sim::Quat::Identity());
  }
  std::vector<std::string> ExpertObstacles() const override {
    return obstacle_ ? std::vector<std::string>{"test_obstacle"} : std::vector<std::string>{};
  }

 private:
  size_t keyframe_;
  bool obstacle_;
};

std::string ResetFailure(size_t keyframe, bool obstacle) {
  tasks::TaskWorldOptions options;
  options.modifiers = {std::make_shared<CubeAtKeyframe>(keyframe, obstacle)};
  options.max_reset_attempts = 3;
  tasks::TaskWorld world(tasks::MakeTask("open_drawer"), options);
  try {
    world.Reset(0, tasks::EpisodeSeed("open_drawer", tasks::Split::kTest, 0));
  } catch (const tasks::PlacementError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneModifierTest, APlacementThatPutsAnObstacleInTheArmsWayIsDrawnAgain) {
  // Not declared an obstacle: like the task's own free objects, the cube is left out of the check.
  EXPECT_EQ(ResetFailure(0, false), "");
  EXPECT_EQ(ResetFailure(1, false), "");
  // Declared: every IK solution of keyframe 0 puts the hand into it; the move onto the handle,
  // which ignores collisions, runs the hand into it.
  const std::string planned = ResetFailure(0, true);
  EXPECT_NE(planned.find("every IK solution of expert keyframe 0 collides"), std::string::npos) << planned;
  EXPECT_NE(planned.find("test_obstacle"), std::string::npos) << planned;
  const std::string ignoring = ResetFailure(1, true);
  EXPECT_NE(ignoring.find("expert keyframe 1 ignores collisions and runs the arm into"), std::string::npos) << ignoring;
  EXPECT_NE(ignoring.find("test_obstacle"), std::string::npos) << ignoring;
}

TEST(SceneModifierTest, AModifierReachesTheEpisodeAndIsGoneAtTheNextReset) {
  const uint64_t seed = tasks::EpisodeSeed("close_jar", tasks::Split::kTest, 3);
  tasks::TaskWorld fresh(tasks::MakeTask("close_jar"));
  fresh.Reset(2, seed);
  const std::vector<float> fresh_colors = Colors(fresh);
  const std::vector<double> fresh_state = State(fresh);

  tasks::TaskWorld world(tasks::MakeTask("close_jar"));
  world.set_modifiers({std::make_shared<TintManipulated>("Tint", FactorsOf(world.task()))});
  world.Reset(2, seed);
  const int lid = world.scene().BodyId("lid");
  const int lid_geom = world.scene().GeomId("lid_disc");
  EXPECT_EQ(world.scene().model()->geom_bodyid[lid_geom], lid);
  EXPECT_FLOAT_EQ(world.scene().model()->geom_rgba[4 * lid_geom + 1], 1.0f);  // the modifier's green
  EXPECT_NE(Colors(world), fresh_colors);
  // The same seed gives the same perturbed episode.
  const double draw = world.episode().value.at("Tint");
  world.Reset(2, seed);
  EXPECT_EQ(world.episode().value.at("Tint"), draw);

  // An unperturbed reset after a perturbed one is a fresh episode, bit for bit.
  world.set_modifiers({});
  world.Reset(2, seed);
  EXPECT_EQ(Colors(world), fresh_colors);
  EXPECT_EQ(State(world), fresh_state);
}

TEST(FactorRegistryTest, EachModifierDrawsFromItsOwnStream) {
  EXPECT_NE(tasks::ModifierSeed(7, "MO_Color"), tasks::ModifierSeed(7, "RO_Color"));
  EXPECT_NE(tasks::ModifierSeed(7, "MO_Color"), tasks::ModifierSeed(8, "MO_Color"));
  const uint64_t seed = tasks::EpisodeSeed("close_jar", tasks::Split::kTest, 5);
  const TaskFactors none;
  tasks::TaskWorld world(tasks::MakeTask("close_jar"));
  world.set_modifiers({std::make_shared<TintManipulated>("MO_Color", none)});
  world.Reset(0, seed);
  const double alone = world.episode().value.at("MO_Color");
  // Another modifier before it changes neither its draw nor the task's scene.
  world.set_modifiers(
      {std::make_shared<TintManipulated>("RO_Color", none), std::make_shared<TintManipulated>("MO_Color", none)});
  world.Reset(0, seed);
  EXPECT_EQ(world.episode().value.at("MO_Color"), alone);
  EXPECT_NE(world.episode().value.at("RO_Color"), alone);
}

}  // namespace
}  // namespace mjbench::perturbations
