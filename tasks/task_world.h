// A task's world for one worker: the compiled scene, the simulation, the gripper and the
// planner, and the current episode. Reset(variation, seed) is deterministic: the same pair gives
// the same initial state, bit for bit, whatever ran before.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "planner/action.h"
#include "sim/gripper.h"
#include "sim/scene.h"
#include "sim/simulation.h"
#include "tasks/task.h"

namespace mjbench::tasks {

enum class Split { kTrain, kTest };
const char* SplitName(Split split);
Split ParseSplit(const std::string& name);  // "train" | "test"; throws otherwise

// Seed of episode `index` of a task and split. Train seeds are even and test seeds odd, so the
// splits never share one; episode k of the test split is the same scene for every method.
uint64_t EpisodeSeed(const std::string& task, Split split, uint64_t index, uint64_t base_seed = 0);
// The variation of an "all variations" episode, drawn from its seed.
int VariationForSeed(uint64_t seed, int variation_count);

// A change of the scene an episode carries besides the task's own set-up: COLOSSEUM's
// perturbation factors (perturbations/) are these. At every reset attempt, after the scene was
// restored to its compiled state and the task base was placed, BeforeTaskInit() runs, then the
// task's InitEpisode(), then AfterTaskInit() (for edits the task's set-up would overwrite, such as
// colours). Edits go through the episode's scene (sim::Scene's edit API). `rng` is the
// modifier's own stream, seeded from (episode seed, name()) once per reset, so enabling one
// modifier never changes another's draws or the task's.
class SceneModifier {
 public:
  virtual ~SceneModifier() = default;
  virtual std::string name() const = 0;
  // Bodies the modifier needs in the compiled scene (distractors): called once, when the
  // TaskWorld it comes with in TaskWorldOptions::modifiers is built.
  virtual void AddToScene(sim::SceneBuilder& builder) const { (void)builder; }
  virtual void BeforeTaskInit(Episode& episode, sim::Rng& rng) const { (void)episode, (void)rng; }
  virtual void AfterTaskInit(Episode& episode, sim::Rng& rng) const { (void)episode, (void)rng; }
  // Free bodies of AddToScene() that the expert must keep clear of (distractors): the reset's
  // reachability check (TaskWorldOptions::check_expert_reachable) counts them as obstacles, where
  // it leaves out the task's free objects, which earlier keyframes move.
  virtual std::vector<std::string> ExpertObstacles() const { return {}; }
};

// The seed of a modifier's stream for an episode.
uint64_t ModifierSeed(uint64_t episode_seed, const std::string& modifier);

struct TaskWorldOptions {
  sim::SceneOptions scene;
  planner::ActionOptions action;
  int settle_ticks = 10;        // RLBench steps 10 times after init_episode
  int max_reset_attempts = 40;  // RLBench's _MAX_RESET_ATTEMPTS
  // Reject placements whose expert keyframes IK cannot reach, or whose IK solution for a
  // keyframe that does not ignore collisions collides with the scene's static parts or with a
  // modifier's obstacles (SceneModifier::ExpertObstacles).
  bool check_expert_reachable = true;
  std::vector<std::shared_ptr<const SceneModifier>> modifiers;  // applied in this order
};

struct StepOutcome {
  planner::ActionResult action;
  bool success = false;
};

class TaskWorld {
 public:
  TaskWorld(std::unique_ptr<Task> task, TaskWorldOptions options = {});
  ~TaskWorld();

  const Task& task() const { return *task_; }
  sim::Scene& scene() { return *scene_; }
  sim::Simulation& sim() { return *sim_; }
  sim::Gripper& gripper() { return *gripper_; }
  planner::ActionExecutor& executor() { return *executor_; }
  Episode& episode() { return *episode_; }
  const TaskWorldOptions& options() const { return options_; }
  // The modifiers the next Reset() applies (a sweep's worker changes them between settings). A
  // modifier that adds to the scene (AddToScene) must come in TaskWorldOptions instead.
  void set_modifiers(std::vector<std::shared_ptr<const SceneModifier>> modifiers) {
    options_.modifiers = std::move(modifiers);
  }

  // Sets up an episode; throws PlacementError after max_reset_attempts failed placements and
  // std::invalid_argument for a variation out of range.
  Episode& Reset(int variation, uint64_t seed);
  std::vector<std::string> Instructions() const { return task_->Instructions(episode_->variation()); }

  // Success of the current state (the condition keeps its own progress for ordered sets).
  bool Success();
  // Executes one keyframe action; success is checked at every control tick and ends it early.
  StepOutcome Step(const planner::KeyframeAction& action);
  int steps_taken() const { return steps_; }
  // Called at every control tick while actions execute (demo recording, videos), after the task's
  // Tick().
  void set_tick_observer(std::function<void(const sim::Simulation&)> observer) { observer_ = std::move(observer); }

  struct ExpertRun {
    bool success = false;
    std::vector<planner::KeyframeAction> keyframes;
    std::vector<planner::ActionResult> results;
    std::string failure;  // empty on success
  };
  // Executes the expert's keyframes from the current episode start, then up to 10 more ticks to
  // allow success (RLBench's get_demo). before_keyframe(k) runs before keyframe k is executed.
  // An unsettled action does not stop it (as in an evaluation); any other failed action does.
  ExpertRun RunExpert(const std::function<void(size_t)>& before_keyframe = {});

 private:
  void PlaceBase(sim::Rng& rng);
  // What runs after the physics of every control tick of an episode: the task's Tick(), then the
  // tick observer.
  void Tick();
  // "" when every expert keyframe is reachable (and, unless it ignores collisions, collision-free
  // against the static scene and the modifiers' obstacles; a keyframe that ignores collisions must
  // not run the arm into an obstacle on its way), else why not.
  std::string ExpertUnreachable();
  bool TryInitEpisode(sim::Rng& rng, std::vector<sim::Rng>& modifier_rngs, std::string& reason);

  std::unique_ptr<Task> task_;
  TaskWorldOptions options_;
  std::unique_ptr<sim::Scene> scene_;
  std::unique_ptr<sim::Simulation> sim_;
  std::unique_ptr<sim::Gripper> gripper_;
  std::unique_ptr<planner::ActionExecutor> executor_;
  std::unique_ptr<Episode> episode_;
  ConditionPtr success_;
  std::function<void(const sim::Simulation&)> observer_;
  int base_body_ = -1;
  // Bodies on a free joint that the reachability check leaves out: the task's objects, which the
  // expert moves (a modifier's obstacles are not among them).
  std::vector<int> movable_bodies_;
  std::vector<int> all_but_obstacles_;  // every non-robot body but the obstacles; empty without obstacles
  int steps_ = 0;
};

}  // namespace mjbench::tasks
