#include "tasks/task_world.h"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "sim/random.h"

#include "sim/mujoco_guard.h"

namespace mjbench::tasks {
namespace {

uint64_t Mix(uint64_t x) { return sim::SplitMix64(x); }

// A 64-bit string hash of the FNV-1a form. Its offset basis is not FNV's standard one; episode
// seeds are defined by this exact function, so it stays as it is.
uint64_t StringHash(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

constexpr char kBaseBody[] = "task_base";

}  // namespace

const char* SplitName(Split split) { return split == Split::kTrain ? "train" : "test"; }

Split ParseSplit(const std::string& name) {
  if (name == "train") return Split::kTrain;
  if (name == "test") return Split::kTest;
  throw std::invalid_argument("split '" + name + "' is not train or test");
}

uint64_t EpisodeSeed(const std::string& task, Split split, uint64_t index, uint64_t base_seed) {
  // Mix into 63 bits, then the lowest bit carries the split.
  const uint64_t mixed = Mix(StringHash(task) ^ Mix(base_seed) ^ Mix(index * 0x100000001B3ull + 7));
  return (mixed << 1) | (split == Split::kTest ? 1u : 0u);
}

int VariationForSeed(uint64_t seed, int variation_count) {
  return static_cast<int>(Mix(seed ^ 0xA5A5A5A5ull) % static_cast<uint64_t>(variation_count));
}

TaskWorld::TaskWorld(std::unique_ptr<Task> task, TaskWorldOptions options)
    : task_(std::move(task)), options_(std::move(options)) {
  sim::SceneBuilder builder(options_.scene);
  sim::Body base;
  base.name = kBaseBody;
  base.pos = sim::Vec3(0.2, 0.0, sim::TableGeometry::kTopZ);
  task_->Build(builder, base);
  builder.AddBody(std::move(base));
  for (const auto& m : options_.modifiers) m->AddToScene(builder);
  scene_ = builder.Build();
  base_body_ = scene_->BodyId(kBaseBody);
  std::set<int> obstacles;
  for (const auto& modifier : options_.modifiers) {
    for (const std::string& body : modifier->ExpertObstacles()) obstacles.insert(scene_->BodyId(body));
  }
  const mjModel* m = scene_->model();
  for (int b = 1; b < m->nbody; ++b) {
    const int j = m->body_jntadr[b];
    if (j >= 0 && m->jnt_type[j] == mjJNT_FREE && obstacles.count(b) == 0) movable_bodies_.push_back(b);
  }
  if (!obstacles.empty()) {
    const std::vector<int>& links = scene_->robot().link_bodies;
    for (int b = 1; b < m->nbody; ++b) {
      if (obstacles.count(b) == 0 && std::find(links.begin(), links.end(), b) == links.end()) {
        all_but_obstacles_.push_back(b);
      }
    }
  }
  sim_ = std::make_unique<sim::Simulation>(*scene_);
  gripper_ = std::make_unique<sim::Gripper>(*sim_, options_.action.gripper);
  executor_ = std::make_unique<planner::ActionExecutor>(*scene_, options_.action);
  episode_ = std::make_unique<Episode>(*task_, *sim_, 0, 0);
}

TaskWorld::~TaskWorld() = default;

void TaskWorld::PlaceBase(sim::Rng& rng) {
  const sim::Bounds region = task_->base_region();
  const auto [lo, hi] = task_->base_rotation_bounds();
  sim::Pose base;
  base.position = sim::Vec3(rng.Uniform(region.min.x(), region.max.x()), rng.Uniform(region.min.y(), region.max.y()),
                            sim::TableGeometry::kTopZ);
  base.orientation = sim::Quat(Eigen::AngleAxisd(rng.Uniform(lo, hi), sim::Vec3::UnitZ()));
  scene_->SetStaticBodyPose(base_body_, base.position, base.orientation);
  episode_->set_base(base);
  // The base's children where the base now is: InitEpisode reads their poses (BodyPose) before
  // anything else runs the kinematics, and without this saw them at the compiled base pose.
  sim_->Forward();
}

uint64_t ModifierSeed(uint64_t episode_seed, const std::string& modifier) {
  return Mix(episode_seed ^ Mix(StringHash(modifier)));
}

std::string TaskWorld::ExpertUnreachable() {
  // RLBench's task.validate(): every waypoint must be reachable. RLBench ignores collisions
  // there; here a keyframe that does not ignore collisions must also have an IK solution free of
  // the scene's static parts (the table, fixtures, the task base's children) and of the
  // modifiers' obstacles (distractors): otherwise the planner cannot reach it either. The task's
  // free objects are left out, since earlier keyframes move them.
  // A keyframe that ignores collisions (an approach to grasp, a push) may touch the task's objects
  // but must not run the arm into an obstacle: the straight move to its plain IK solution, checked
  // at a few points, is kept clear of them.
  // The chain of IK starts is the plain solutions', as without the collision test.
  planner::IkOptions ik = options_.action.ik;
  struct Move {
    size_t keyframe;
    Eigen::VectorXd from, to;
  };
  std::vector<Move> moves_ignoring_collisions;
  Eigen::VectorXd q = sim_->ArmPositions();
  uint64_t seed = episode_->seed();
  planner::FclCollisionChecker& checker = executor_->checker();
  bool world_set = false;
  const std::vector<planner::KeyframeAction> keys = task_->Expert(*episode_);
  for (size_t i = 0; i < keys.size(); ++i) {
    const planner::KeyframeAction& k = keys[i];
    if (!planner::ValidateAction(k, options_.action.bounds).empty()) {
      return "expert keyframe " + std::to_string(i) + " is outside the action bounds";
    }
    const planner::IkResult r = executor_->ik().Solve(sim::Pose{k.position, k.orientation}, q, ik, ++seed);
    if (!r.converged) return "expert keyframe " + std::to_string(i) + " is out of reach";
    const Eigen::VectorXd start = q;
    q = r.q;
    if (k.ignore_collisions) {
      if (!all_but_obstacles_.empty()) moves_ignoring_collisions.push_back({i, start, q});
      continue;
    }
    if (!world_set) {
      planner::CollisionQuery query;
      query.ignore_start_contacts = false;
      query.ignored_bodies = movable_bodies_;
      checker.SetWorld(sim_->data(), query);
      world_set = true;
    }
    if (checker.IsCollisionFree(q)) continue;
    const std::string collision = checker.DescribeCollision(q);
    const planner::IkResult free =
        executor_->ik().Solve(sim::Pose{k.position, k.orientation}, start, ik, seed,
                              [&checker](const Eigen::VectorXd& c) { return checker.IsCollisionFree(c); });
    if (!free.converged) {
      return "every IK solution of expert keyframe " + std::to_string(i) + " collides (" + collision + ")";
    }
  }
  if (moves_ignoring_collisions.empty()) return "";
  planner::CollisionQuery obstacles_only;
  obstacles_only.ignore_start_contacts = false;
  obstacles_only.ignored_bodies = all_but_obstacles_;
  checker.SetWorld(sim_->data(), obstacles_only);
  constexpr int kPoints = 5;  // along each move, its end included
  for (const Move& move : moves_ignoring_collisions) {
    for (int p = 1; p <= kPoints; ++p) {
      const Eigen::VectorXd c = move.from + (move.to - move.from) * (static_cast<double>(p) / kPoints);
      if (!checker.IsCollisionFree(c)) {
        return "expert keyframe " + std::to_string(move.keyframe) + " ignores collisions and runs the arm into (" +
               checker.DescribeCollision(c) + ")";
      }
    }
  }
  return "";
}

bool TaskWorld::TryInitEpisode(sim::Rng& rng, std::vector<sim::Rng>& modifier_rngs, std::string& reason) {
  gripper_->ReleaseAll();
  scene_->RestoreCompiled();
  sim_->ResetHome();
  episode_->choice.clear();
  episode_->value.clear();
  episode_->applied.clear();
  PlaceBase(rng);
  try {
    for (size_t i = 0; i < options_.modifiers.size(); ++i)
      options_.modifiers[i]->BeforeTaskInit(*episode_, modifier_rngs[i]);
    task_->InitEpisode(*episode_, rng);
    for (size_t i = 0; i < options_.modifiers.size(); ++i)
      options_.modifiers[i]->AfterTaskInit(*episode_, modifier_rngs[i]);
  } catch (const PlacementError& e) {
    reason = e.what();
    return false;
  }
  sim_->Forward();
  if (options_.check_expert_reachable) {
    try {
      reason = ExpertUnreachable();
    } catch (const PlacementError& e) {  // an expert that finds the placement unworkable
      reason = e.what();
    }
    if (!reason.empty()) return false;
  }
  return true;
}

Episode& TaskWorld::Reset(int variation, uint64_t seed) {
  if (variation < 0 || variation >= task_->variation_count()) {
    throw std::invalid_argument("variation " + std::to_string(variation) + " of task " + task_->name() +
                                " is out of range; expected 0.." + std::to_string(task_->variation_count() - 1));
  }
  sim::Rng rng(seed);
  episode_ = std::make_unique<Episode>(*task_, *sim_, variation, seed);
  steps_ = 0;
  std::vector<sim::Rng> modifier_rngs;
  for (const auto& m : options_.modifiers) modifier_rngs.emplace_back(ModifierSeed(seed, m->name()));
  std::string last_reason = "no attempt";
  for (int attempt = 0; attempt < options_.max_reset_attempts; ++attempt) {
    if (!TryInitEpisode(rng, modifier_rngs, last_reason)) continue;
    // Let objects settle under gravity with the arm holding home (RLBench: 10 steps).
    sim_->Step(options_.settle_ticks * options_.action.tracking.control_interval_steps);
    success_ = task_->Success(*episode_);
    success_->Reset(*sim_);
    return *episode_;
  }
  throw PlacementError("task " + task_->name() + " variation " + std::to_string(variation) +
                       ": no valid placement in " + std::to_string(options_.max_reset_attempts) +
                       " attempts (last: " + last_reason + ")");
}

bool TaskWorld::Success() { return success_ && success_->Met(*sim_); }

void TaskWorld::Tick() {
  task_->Tick(*episode_);
  if (observer_) observer_(*sim_);
}

StepOutcome TaskWorld::Step(const planner::KeyframeAction& action) {
  StepOutcome out;
  executor_->options().seed = episode_->seed() * 1000003ull + static_cast<uint64_t>(steps_);
  bool solved = false;
  out.action = executor_->Execute(*sim_, action, [&](const sim::Simulation&) {
    Tick();
    solved = solved || Success();
    return solved;
  });
  ++steps_;
  out.success = solved || Success();
  return out;
}

TaskWorld::ExpertRun TaskWorld::RunExpert(const std::function<void(size_t)>& before_keyframe) {
  ExpertRun run;
  std::vector<std::string> unsettled;
  run.keyframes = task_->Expert(*episode_);
  for (size_t i = 0; i < run.keyframes.size(); ++i) {
    if (before_keyframe) before_keyframe(i);
    StepOutcome s = Step(run.keyframes[i]);
    run.results.push_back(s.action);
    // An action the arm executed without settling (pushing a heavy object, pressing on something)
    // is not a failure in an evaluation (benchmark::EpisodeRunner) nor in RLBench, which has no
    // settle check: the expert goes on too, and the task's condition decides.
    if (!s.action.ran()) {
      run.failure =
          "keyframe " + std::to_string(i) + ": " + planner::ActionStatusName(s.action.status) + ": " + s.action.message;
      for (const std::string& u : unsettled) run.failure += "; " + u;
      return run;
    }
    if (!s.action.ok()) unsettled.push_back("keyframe " + std::to_string(i) + " unsettled: " + s.action.message);
    if (s.success) {  // solved: an evaluation would end the episode here too
      run.success = true;
      run.keyframes.resize(i + 1);
      return run;
    }
  }
  for (int tick = 0; tick < 10 && !run.success; ++tick) {
    sim_->Step(options_.action.tracking.control_interval_steps);
    Tick();
    run.success = Success();
  }
  if (!run.success) {
    run.failure = "expert finished its keyframes but the task was not solved";
    for (const std::string& u : unsettled) run.failure += "; " + u;
  }
  return run;
}

}  // namespace mjbench::tasks
