#include "benchmark/episode_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <thread>

#include <unistd.h>

#include "benchmark/checkpoint_hash.h"
#include "benchmark/video.h"
#include "perturbations/factor.h"
#include "sim/mujoco_guard.h"
#include "sim/observation.h"
#include "sim/renderer.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::benchmark {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

bool Finite(const planner::KeyframeAction& a) { return a.position.allFinite() && a.orientation.coeffs().allFinite(); }

std::string Describe(const planner::KeyframeAction& a) {
  char s[256];
  std::snprintf(s, sizeof s, "[%g, %g, %g, %g, %g, %g, %g, %d, %d]", a.position.x(), a.position.y(), a.position.z(),
                a.orientation.x(), a.orientation.y(), a.orientation.z(), a.orientation.w(), a.gripper_open ? 1 : 0,
                a.ignore_collisions ? 1 : 0);
  return s;
}

struct PolicyTimeout : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The failure of an executed action: kNone for one that ran (kOk, kUnsettled).
Failure ActionFailure(planner::ActionStatus status) {
  switch (status) {
    case planner::ActionStatus::kOk:
    case planner::ActionStatus::kUnsettled:
      return Failure::kNone;
    case planner::ActionStatus::kInvalidAction:
      return Failure::kInvalidAction;
    case planner::ActionStatus::kIkFailed:
      return Failure::kIkFailed;
    case planner::ActionStatus::kPlanningFailed:
      return Failure::kPlanningFailed;
    case planner::ActionStatus::kPlanningTimeout:
      return Failure::kPlanningTimeout;
    case planner::ActionStatus::kSimulationError:
      return Failure::kSimulationError;
  }
  return Failure::kSimulationError;
}

}  // namespace

std::string CheckpointForSeed(const std::string& pattern, int seed_index) {
  std::string out = pattern;
  const std::string token = "{seed}";
  for (size_t at = out.find(token); at != std::string::npos; at = out.find(token, at)) {
    out.replace(at, token.size(), std::to_string(seed_index));
  }
  return out;
}

EpisodeRecord PlannedRecord(const RunnerOptions& options, const EpisodeSpec& spec) {
  EpisodeRecord r;
  r.method = options.method.empty() ? options.policy : options.method;
  r.policy = options.policy;
  r.policy_options = options.policy_options;
  r.checkpoint = CheckpointForSeed(options.checkpoint, spec.seed_index);
  r.protocol = spec.protocol;
  r.setting = spec.setting;
  r.perturbations = spec.perturbations;
  r.task = spec.task;
  r.variation_mode = spec.variation >= 0 ? "fixed" : "all";
  r.variation = spec.variation >= 0 ? spec.variation : -1;
  r.episode = spec.episode;
  r.base_seed = spec.base_seed;
  r.seed = tasks::EpisodeSeed(spec.task, tasks::Split::kTest, static_cast<uint64_t>(spec.episode), spec.base_seed);
  r.seed_index = spec.seed_index;
  r.episode_length = options.episode_length;
  r.cameras = options.cameras;
  r.image_size = options.image_size;
  return r;
}

void DrawVariation(EpisodeRecord& record, int variation_count) {
  if (record.variation_mode != "fixed") record.variation = tasks::VariationForSeed(record.seed, variation_count);
}

// Runs policy calls on a helper thread so that an overrunning call can be given up on. The job
// owns what it touches (shared pointers), so an abandoned call finishing later harms nobody.
class EpisodeRunner::CallThread {
 public:
  ~CallThread() { Abandon(); }

  // Runs job() and returns true, rethrowing what it threw; false when it overran timeout_s (the
  // thread is then abandoned to finish on its own and a new one serves the next call).
  bool Run(std::function<void()> job, double timeout_s) {
    if (!state_) Start();
    std::unique_lock<std::mutex> lock(state_->mutex);
    state_->job = std::move(job);
    state_->has_job = true;
    state_->done = false;
    state_->error = nullptr;
    state_->cv.notify_all();
    if (!state_->cv.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return state_->done; })) {
      lock.unlock();
      Abandon();
      return false;
    }
    if (state_->error) std::rethrow_exception(state_->error);
    return true;
  }

 private:
  struct State {
    std::mutex mutex;
    std::condition_variable cv;
    std::function<void()> job;
    bool has_job = false, done = false, stop = false;
    std::exception_ptr error;
  };

  void Start() {
    state_ = std::make_shared<State>();
    std::thread([state = state_] {
      std::unique_lock<std::mutex> lock(state->mutex);
      for (;;) {
        state->cv.wait(lock, [&] { return state->has_job || state->stop; });
        if (!state->has_job) return;
        std::function<void()> job = std::move(state->job);
        state->has_job = false;
        lock.unlock();
        std::exception_ptr error;
        try {
          job();
        } catch (...) {
          error = std::current_exception();
        }
        job = nullptr;
        lock.lock();
        state->error = error;
        state->done = true;
        state->cv.notify_all();
      }
    }).detach();
  }

  void Abandon() {
    if (!state_) return;
    {
      std::lock_guard<std::mutex> lock(state_->mutex);
      state_->stop = true;
      state_->cv.notify_all();
    }
    state_.reset();
  }

  std::shared_ptr<State> state_;
};

// The world of one task: compiled scene, simulation, planner, and the renderers it needs.
struct EpisodeRunner::World {
  std::string task;
  std::unique_ptr<tasks::TaskWorld> world;
  std::unique_ptr<sim::Renderer> observer;  // the protocol's cameras (null if the policy takes no images)
  std::unique_ptr<sim::Renderer> video;     // RGB of the video cameras (null without --video)
  std::vector<std::string> perturbations;   // the factors the world's modifiers apply
  bool scene_additions = false;             // built with factors that add bodies (distractors)
};

EpisodeRunner::EpisodeRunner(RunnerOptions options) : options_(std::move(options)) {
  if (options_.method.empty()) options_.method = options_.policy;
  // Fail early on a policy that does not exist or an option it does not take.
  policy::GetPolicyInfo(options_.policy);
  policy::PolicyOptions(options_.policy_options)
      .CheckKnown(options_.policy, policy::GetPolicyInfo(options_.policy).options);
}

EpisodeRunner::~EpisodeRunner() = default;

EpisodeRunner::World& EpisodeRunner::WorldFor(const EpisodeSpec& spec) {
  const std::string& task = spec.task;
  // A world built for factors that add bodies to the scene serves only such factors: every
  // episode runs in the world its own factors call for, whatever ran before.
  const bool additions = perturbations::AddsToScene(spec.perturbations, *tasks::MakeTask(task));
  if (world_ && world_->task == task && world_->scene_additions == additions) return *world_;
  world_.reset();  // one GL context and scene at a time
  auto w = std::make_unique<World>();
  w->task = task;
  w->scene_additions = additions;
  try {
    tasks::TaskWorldOptions wo;
    wo.scene.image_width = wo.scene.image_height = options_.image_size;
    std::unique_ptr<tasks::Task> definition = tasks::MakeTask(task);
    if (additions) {
      wo.modifiers = perturbations::MakeModifiers(spec.perturbations, *definition);
      w->perturbations = spec.perturbations;
    }
    w->world = std::make_unique<tasks::TaskWorld>(std::move(definition), wo);
    const bool images = policy_ ? policy_->uses_images() : true;
    if (images) {
      sim::RenderOptions ro;
      ro.cameras = options_.cameras;
      auto has = [&](const char* f) {
        return std::find(options_.observation.begin(), options_.observation.end(), f) != options_.observation.end();
      };
      ro.rgb = has("rgb");
      ro.depth = has("depth");
      ro.point_cloud = has("point_cloud");
      ro.mask = has("mask");
      w->observer = std::make_unique<sim::Renderer>(w->world->scene(), ro);
    }
    if (options_.video != VideoEpisodes::kNone) {
      sim::RenderOptions ro;
      ro.cameras = options_.video_cameras;
      ro.depth = ro.mask = ro.point_cloud = false;
      w->video = std::make_unique<sim::Renderer>(w->world->scene(), ro);
    }
  } catch (const std::exception& e) {
    throw SetupError("cannot set up task " + task + ": " + e.what());
  }
  world_ = std::move(w);
  return *world_;
}

void EpisodeRunner::PolicyFor(int seed_index, EpisodeRecord& record) {
  const std::string checkpoint = CheckpointForSeed(options_.checkpoint, seed_index);
  record.checkpoint = checkpoint;
  if (!checkpoint.empty()) {
    auto it = checkpoint_hashes_.find(checkpoint);
    if (it == checkpoint_hashes_.end()) {
      try {
        it = checkpoint_hashes_.emplace(checkpoint, CheckpointHash(checkpoint)).first;
      } catch (const std::exception& e) {
        throw SetupError(e.what());
      }
    }
    record.checkpoint_hash = it->second;
  }
  if (policy_ && policy_built_ && policy_checkpoint_ == checkpoint) return;
  try {
    policy_ = policy::MakePolicy(options_.policy, {policy::PolicyOptions(options_.policy_options), checkpoint});
  } catch (const std::exception& e) {
    throw SetupError("cannot create policy " + options_.policy + ": " + e.what());
  }
  const std::string incompatible =
      policy_->Incompatibility({options_.cameras, options_.image_size, options_.image_size, options_.observation});
  if (!incompatible.empty()) throw SetupError(incompatible);
  policy_checkpoint_ = checkpoint;
  policy_built_ = true;
}

// One episode in progress: its record, the policy it calls, its video and its timing sums. The
// steps below run in this order: ResetWorld, DescribeTask, StartVideo, ResetPolicy, then Step until
// success, a failure or the step limit; Finish completes the record.
struct EpisodeRunner::Episode {
  Episode(EpisodeRunner& runner, const EpisodeSpec& spec, World& w, EpisodeRecord& record)
      : runner(runner), options(runner.options_), spec(spec), w(w), world(*w.world), r(record), policy(runner.policy_) {
    r.policy_settings = policy->settings();
  }
  // The video's tick observer points into this episode: it must not outlive it (SetupError).
  ~Episode() {
    if (w.video) world.set_tick_observer({});
  }

  void Fail(Failure reason, const std::string& detail) {
    r.success = false;
    r.failure = reason;
    r.failure_detail = detail;
  }

  // Runs a policy call under the time limit; the call owns the policy it uses.
  void Call(const std::function<void(policy::Policy&)>& body) {
    if (!runner.calls_) {
      body(*policy);
      return;
    }
    std::shared_ptr<policy::Policy> owned = policy;
    if (!runner.calls_->Run([owned, body] { body(*owned); }, options.act_timeout_s)) {
      ++runner.abandoned_;
      runner.policy_.reset();  // the abandoned call still uses it; the next episode builds a new one
      runner.policy_built_ = false;
      runner.calls_ = std::make_unique<CallThread>();
      throw PolicyTimeout("policy call took longer than " + std::to_string(options.act_timeout_s) + " s");
    }
  }

  // The whole episode after its set-up; every exception but SetupError becomes its failure.
  void Play() {
    try {
      ResetWorld();
      const double sim_t0 = world.sim().time();
      if (r.failure == Failure::kNone) {
        const policy::TaskDescription d = DescribeTask();
        StartVideo();
        ResetPolicy(d);
        for (int step = 0; r.failure == Failure::kNone && !r.success && step < options.episode_length; ++step)
          Step(step);
        if (r.failure == Failure::kNone && !r.success) {
          Fail(Failure::kMaxSteps, "not solved after " + std::to_string(options.episode_length) + " actions");
        }
      }
      r.timings.sim_s = world.sim().time() - sim_t0;
    } catch (const SetupError&) {
      throw;
    } catch (const std::exception& e) {
      Fail(Failure::kSimulationError, std::string("unexpected: ") + e.what());
    }
  }

  // Episode set-up: the task's initial state for the record's variation and seed.
  void ResetWorld() {
    const Clock::time_point t_reset = Clock::now();
    try {
      world.Reset(r.variation, r.seed);
    } catch (const tasks::PlacementError& e) {
      Fail(Failure::kResetFailed, e.what());
    } catch (const sim::SimulationError& e) {
      Fail(Failure::kSimulationError, std::string("during set-up: ") + e.what());
    } catch (const std::exception& e) {
      Fail(Failure::kResetFailed, e.what());
    }
    r.timings.reset_s = Seconds(t_reset);
    if (r.failure == Failure::kNone && !spec.perturbations.empty()) {
      r.perturbations_applied = true;
      r.perturbation_parameters = world.episode().applied;
    }
    sim::TakeMujocoWarnings();
  }

  // What the policy is told about the episode (and the record's instruction).
  policy::TaskDescription DescribeTask() {
    const std::vector<std::string> instructions = world.Instructions();
    r.instruction = instructions.empty() ? "" : instructions[0];
    policy::TaskDescription d;
    d.task = spec.task;
    d.variation = r.variation;
    d.episode_index = spec.episode;
    d.episode_seed = r.seed;
    d.seed_index = spec.seed_index;
    d.instruction = r.instruction;
    d.instructions = instructions;
    d.cameras = options.cameras;
    d.image_width = d.image_height = options.image_size;
    d.workspace = world.executor().options().bounds;
    d.scene_bounds = options.scene_bounds;
    d.episode_length = options.episode_length;
    if (policy->privileged()) d.expert_keyframes = world.task().Expert(world.episode());
    return d;
  }

  // With --video: the video cameras side by side (benchmark/video.h), one frame now and one at
  // every control tick, at the control rate, into a partial file of this process; the first
  // frame of the first camera is also the episode's thumbnail. A video that cannot be written is
  // noted in the record's failure detail, never the episode's failure.
  void StartVideo() {
    if (!w.video) return;
    const std::string dir = options.out_dir + "/videos";
    try {
      std::filesystem::create_directories(dir);
      const double tick_s = world.sim().timestep() * world.executor().options().tracking.control_interval_steps;
      recording =
          std::make_unique<EpisodeVideoWriter>(dir + "/.partial-" + std::to_string(::getpid()), options.video_cameras,
                                               options.image_size, options.image_size, 1.0 / tick_s);
    } catch (const std::exception& e) {
      video_problems.push_back(e.what());
      return;
    }
    const double t0 = world.sim().time();
    // During action k (from 0) the world has taken k steps: the caption shows keyframe k + 1.
    auto frame = [this, t0](bool initial) {
      if (!recording) return;
      try {
        std::vector<sim::CameraFrame> frames;
        std::vector<const std::vector<uint8_t>*> rgb;
        for (const std::string& camera : options.video_cameras) {
          frames.push_back(w.video->RenderCamera(world.sim().data(), camera));
        }
        for (const sim::CameraFrame& f : frames) rgb.push_back(&f.rgb);
        if (initial) {
          WriteRgbPng(options.out_dir + "/" + ThumbnailPath(r), frames[0].rgb, frames[0].camera.width,
                      frames[0].camera.height);
        }
        recording->AddFrame(rgb, {r.instruction, initial ? 0 : world.steps_taken() + 1, options.episode_length,
                                  world.sim().time() - t0});
      } catch (const std::exception& e) {
        video_problems.push_back(e.what());
        recording.reset();  // no further frames; FinishVideo removes the partial file
      }
    };
    frame(true);
    world.set_tick_observer([frame](const sim::Simulation&) { frame(false); });
  }

  void ResetPolicy(const policy::TaskDescription& d) {
    try {
      Call([d](policy::Policy& p) { p.Reset(d); });
    } catch (const PolicyTimeout& e) {
      Fail(Failure::kPolicyTimeout, std::string("Reset: ") + e.what());
    } catch (const std::exception& e) {
      Fail(Failure::kPolicyError, std::string("Reset threw: ") + e.what());
    }
  }

  // One keyframe action: observation, the policy's action, its execution (success is checked at
  // every control tick and after the action).
  void Step(int step) {
    auto obs = std::make_shared<sim::Observation>();
    const Clock::time_point t_obs = Clock::now();
    if (w.observer) {
      *obs = sim::Observe(world.sim(), *w.observer);
      render_ms_sum += 1e3 * Seconds(t_obs);
      ++renders;
    } else {
      obs->time = world.sim().time();
      obs->low_dim = sim::ReadLowDim(world.sim());
    }
    auto action = std::make_shared<planner::KeyframeAction>();
    auto ms = std::make_shared<double>(0.0);
    const Clock::time_point t_act = Clock::now();
    try {
      Call([obs, action, ms](policy::Policy& p) {
        const Clock::time_point t = Clock::now();
        *action = p.Act(*obs);
        *ms = 1e3 * Seconds(t);
      });
    } catch (const PolicyTimeout& e) {
      *ms = 1e3 * Seconds(t_act);
      Fail(Failure::kPolicyTimeout, "step " + std::to_string(step) + ": " + e.what());
    } catch (const std::exception& e) {
      *ms = 1e3 * Seconds(t_act);
      Fail(Failure::kPolicyError, "step " + std::to_string(step) + ": Act threw: " + e.what());
    }
    policy_ms_sum += *ms;
    r.timings.policy_ms_max = std::max(r.timings.policy_ms_max, *ms);
    ++policy_calls;
    if (r.failure != Failure::kNone) return;
    if (!Finite(*action)) {
      Fail(Failure::kPolicyNan, "step " + std::to_string(step) + ": non-finite action " + Describe(*action));
      return;
    }
    const tasks::StepOutcome out = world.Step(*action);
    ++actions;
    const double plan_ms = 1e3 * (out.action.ik_seconds + out.action.planning_seconds);
    planning_ms_sum += plan_ms;
    r.timings.planning_ms_max = std::max(r.timings.planning_ms_max, plan_ms);
    r.action_status.push_back(planner::ActionStatusName(out.action.status));
    r.success = out.success;
    std::string warning;
    const int warnings = sim::TakeMujocoWarnings(&warning);
    if (const Failure f = ActionFailure(out.action.status); f != Failure::kNone) {
      Fail(f, "step " + std::to_string(step) + ": " + out.action.message);
    }
    if (r.failure == Failure::kNone && warnings > 0) {
      Fail(Failure::kSimulationError, "step " + std::to_string(step) + ": MuJoCo warning: " + warning);
    }
  }

  // The video under its final name (episode and outcome), or, with --video failures, deleted after
  // a success; a video that could not be written goes into the failure detail.
  void FinishVideo() {
    if (!w.video) return;
    world.set_tick_observer({});
    const std::string partial = options.out_dir + "/videos/.partial-" + std::to_string(::getpid());
    if (recording) {
      try {
        recording->Close();
        if (options.video == VideoEpisodes::kFailures && r.success) {
          std::filesystem::remove(recording->path());
        } else {
          const std::string name = EpisodeMediaStem(r) + (r.success ? "_success" : "_fail") + recording->extension();
          std::filesystem::rename(recording->path(), options.out_dir + "/videos/" + name);
          r.video = "videos/" + name;
        }
      } catch (const std::exception& e) {
        video_problems.push_back(e.what());
      }
      recording.reset();
    }
    // Whatever is left of the partial file (a video given up on) goes.
    for (const VideoCodec& c : BrowserVideoCodecs()) {
      std::error_code ignored;
      std::filesystem::remove(partial + c.extension, ignored);
    }
    for (const std::string& problem : video_problems) {
      r.failure_detail += (r.failure_detail.empty() ? "" : "; ") + std::string("video not written: ") + problem;
    }
    video_problems.clear();
  }

  // Steps taken, the video, and the timings (wall time since `start`).
  void Finish(Clock::time_point start) {
    r.steps = world.steps_taken();
    FinishVideo();
    r.timings.policy_ms_mean = policy_calls ? policy_ms_sum / policy_calls : 0;
    r.timings.planning_ms_mean = actions ? planning_ms_sum / actions : 0;
    r.timings.render_ms_mean = renders ? render_ms_sum / renders : 0;
    r.timings.wall_s = Seconds(start);
  }

  EpisodeRunner& runner;
  const RunnerOptions& options;
  const EpisodeSpec& spec;
  World& w;
  tasks::TaskWorld& world;
  EpisodeRecord& r;
  std::shared_ptr<policy::Policy> policy;         // this episode's; an abandoned call keeps its own reference
  std::unique_ptr<EpisodeVideoWriter> recording;  // null without --video or once it failed
  std::vector<std::string> video_problems;        // why the video or thumbnail was not written
  double policy_ms_sum = 0, planning_ms_sum = 0, render_ms_sum = 0;
  int policy_calls = 0, renders = 0, actions = 0;
};

EpisodeRecord EpisodeRunner::Run(const EpisodeSpec& spec) {
  EpisodeRecord r = PlannedRecord(options_, spec);
  PolicyFor(spec.seed_index, r);
  World& w = WorldFor(spec);
  const Clock::time_point start = Clock::now();  // the episode's wall time leaves out compiling the scene
  const int n_var = w.world->task().variation_count();
  DrawVariation(r, n_var);
  if (r.variation >= n_var) {
    throw SetupError("variation " + std::to_string(r.variation) + " of task " + spec.task +
                     " is out of range; expected 0.." + std::to_string(n_var - 1));
  }
  if (w.perturbations != spec.perturbations) {
    try {
      w.world->set_modifiers(perturbations::MakeModifiers(spec.perturbations, w.world->task()));
    } catch (const std::invalid_argument& e) {
      throw SetupError(e.what());
    }
    w.perturbations = spec.perturbations;
  }
  if (!calls_ && options_.act_timeout_s > 0) calls_ = std::make_unique<CallThread>();
  Episode episode(*this, spec, w, r);
  episode.Play();
  episode.Finish(start);
  return r;
}

}  // namespace mjbench::benchmark
