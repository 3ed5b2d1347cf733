// The Python module `mjbench` (pybind11): RLBench's Environment / TaskEnvironment API on mjbench's
// own libraries (docs/python.md). A task's world is a tasks::TaskWorld with a sim::Renderer of the
// environment's cameras, reset with TaskWorld::Reset(variation, seed) and stepped with
// TaskWorld::Step(KeyframeAction), as benchmark::EpisodeRunner does; observations come from
// sim::Observe, demos from tasks::RecordExpertDemo. This file converts between those and Python
// (numpy arrays with RLBench's field names, RLBench's exceptions); it simulates nothing itself.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "planner/action.h"
#include "python/observation_fields.h"
#include "sim/mujoco_guard.h"
#include "sim/observation.h"
#include "sim/random.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/simulation.h"
#include "tasks/demo.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace py = pybind11;

namespace mjbench::python {
namespace {

// RLBench's exceptions (rlbench/backend/exceptions.py, pyrep/errors.py), created in the module's
// init. InvalidActionError is a ValueError: a malformed action is bad input.
PyObject* invalid_action_error = nullptr;
PyObject* ik_error = nullptr;
PyObject* configuration_path_error = nullptr;
PyObject* simulation_error = nullptr;

[[noreturn]] void Raise(PyObject* type, const std::string& message) {
  PyErr_SetString(type, message.c_str());
  throw py::error_already_set();
}

std::string Join(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

// What the Environment was asked for: the cameras and what each renders, the image size, and the
// seed of the draws that reset() without a seed and sample_variation() make.
struct EnvironmentConfig {
  std::vector<std::string> cameras;
  int width = 128;
  int height = 128;
  bool rgb = true, depth = true, point_cloud = true, mask = true;
  uint64_t seed = 0;
};

// An observation as C++ data, taken while the task's lock is held; converted to Python after.
struct Snapshot {
  sim::Observation observation;
  int variation = 0;
  double ignore_collisions = 0;
};

// One task's world: what an EpisodeRunner's World holds for a task (the TaskWorld and the renderer
// of the observation cameras), the variation set with set_variation(), and the current episode.
// Every method that touches the world runs with the GIL released and the lock held.
class TaskSession {
 public:
  TaskSession(const std::string& task, const EnvironmentConfig& config)
      : name_(task), config_(config), rng_(config.seed) {
    tasks::TaskWorldOptions options;
    options.scene.image_width = config.width;
    options.scene.image_height = config.height;
    world_ = std::make_unique<tasks::TaskWorld>(tasks::MakeTask(task), options);
    sim::RenderOptions render;
    render.cameras = config.cameras;
    render.rgb = config.rgb;
    render.depth = config.depth;
    render.point_cloud = config.point_cloud;
    render.mask = config.mask;
    renderer_ = std::make_unique<sim::Renderer>(world_->scene(), render);
  }

  std::mutex& mutex() { return mutex_; }
  const EnvironmentConfig& config() const { return config_; }
  tasks::TaskWorld& world() { return *world_; }
  const std::string& task_name() const { return name_; }

  int variation() const { return variation_; }
  void set_variation(int v) { variation_ = v; }
  // A draw of the environment's generator (RLBench draws from numpy's global state).
  uint64_t Draw() { return rng_.Next(); }
  bool closed() const { return !world_; }
  void Close() {
    renderer_.reset();
    world_.reset();
    ready_ = false;
  }

  // The variation an episode of `seed` gets: the one set, or, with -1, the one drawn from the seed
  // (tasks::VariationForSeed, as `mjbench eval --variation all` and the protocols draw it).
  int VariationFor(uint64_t seed) const {
    return variation_ >= 0 ? variation_ : tasks::VariationForSeed(seed, world_->task().variation_count());
  }

  // TaskWorld::Reset, then the expert's keyframes for the episode (computed now, from the objects'
  // initial poses, as the runner gives them to the oracle) and the first observation.
  Snapshot Reset(uint64_t seed) {
    ready_ = false;
    const int v = VariationFor(seed);
    world_->Reset(v, seed);
    sim::TakeMujocoWarnings();
    expert_ = world_->task().Expert(world_->episode());
    seed_ = seed;
    ignore_collisions_ = 0;
    ready_ = true;
    return Observe();
  }

  Snapshot Observe() {
    Snapshot s;
    s.observation = sim::Observe(world_->sim(), *renderer_);
    s.variation = world_->episode().variation();
    s.ignore_collisions = ignore_collisions_;
    return s;
  }

  // TaskWorld::Step; an action that did not run becomes RLBench's exception for it (the world is
  // untouched then, as after RLBench's), a MuJoCo warning or divergence a SimulationError that
  // ends the episode (the runner records both as failures).
  struct StepResult {
    Snapshot snapshot;
    bool success = false;
    PyObject* error = nullptr;  // null: no exception
    std::string message;
  };
  StepResult Step(const planner::KeyframeAction& action) {
    StepResult r;
    const tasks::StepOutcome out = world_->Step(action);
    std::string warning;
    const int warnings = sim::TakeMujocoWarnings(&warning);
    const std::string step = "step " + std::to_string(world_->steps_taken() - 1) + ": ";
    switch (out.action.status) {
      case planner::ActionStatus::kOk:
      case planner::ActionStatus::kUnsettled:
        break;
      case planner::ActionStatus::kInvalidAction:
        r.error = invalid_action_error;
        break;
      case planner::ActionStatus::kIkFailed:
        r.error = ik_error;
        break;
      case planner::ActionStatus::kPlanningFailed:
      case planner::ActionStatus::kPlanningTimeout:
        r.error = configuration_path_error;
        break;
      case planner::ActionStatus::kSimulationError:
        r.error = simulation_error;
        ready_ = false;
        break;
    }
    if (r.error) {
      r.message = step + planner::ActionStatusName(out.action.status) + ": " + out.action.message;
      return r;
    }
    if (warnings > 0) {
      ready_ = false;
      r.error = simulation_error;
      r.message = step + "MuJoCo warning: " + warning + " (the episode is invalid; reset() starts a new one)";
      return r;
    }
    ignore_collisions_ = action.ignore_collisions ? 1.0 : 0.0;
    r.success = out.success;
    r.snapshot = Observe();
    return r;
  }

  // tasks::RecordExpertDemo on training episode `index` (its seed tasks::EpisodeSeed(task, train,
  // index, base_seed): `mjbench demos --episodes N` records the same ones). The world is left at
  // the demo's end: reset() starts the next episode.
  tasks::DemoAttempt RecordDemo(uint64_t index, uint64_t base_seed, tasks::Demo* demo) {
    ready_ = false;
    const uint64_t seed = tasks::EpisodeSeed(world_->task().name(), tasks::Split::kTrain, index, base_seed);
    const tasks::DemoAttempt a =
        tasks::RecordExpertDemo(*world_, *renderer_, VariationFor(seed), seed, tasks::Split::kTrain, demo);
    sim::TakeMujocoWarnings();
    return a;
  }

  bool ready() const { return ready_; }
  uint64_t seed() const { return seed_; }
  const std::vector<planner::KeyframeAction>& expert() const { return expert_; }

 private:
  std::string name_;
  EnvironmentConfig config_;
  std::unique_ptr<tasks::TaskWorld> world_;
  std::unique_ptr<sim::Renderer> renderer_;
  std::mutex mutex_;
  sim::Rng rng_;
  int variation_ = 0;  // RLBench's default; -1: drawn from each episode's seed
  bool ready_ = false;
  uint64_t seed_ = 0;
  double ignore_collisions_ = 0;
  std::vector<planner::KeyframeAction> expert_;
};

// --- C++ -> numpy ---------------------------------------------------------------------------------

py::array_t<double> KeyframesArray(const std::vector<planner::KeyframeAction>& keyframes) {
  std::vector<double> values;
  for (const planner::KeyframeAction& k : keyframes) {
    for (double v : k.ToVector()) values.push_back(v);
  }
  return ToArray<double>(values, {static_cast<py::ssize_t>(keyframes.size()), planner::KeyframeAction::kVectorSize});
}

// The Python classes' C++ sides: their attributes are set when they are made (py::dynamic_attr).
struct ObservationObject {};
struct DemoObject {
  DemoObject() : observations() {}
  py::list observations;
};

// An mjbench.Observation with ObservationFields as its attributes.
py::object ToPython(const Snapshot& s, const EnvironmentConfig& config) {
  py::object obs = py::cast(ObservationObject{});
  const ImageKinds kinds{config.rgb, config.depth, config.point_cloud, config.mask};
  for (const auto& [name, value] : ObservationFields(s.observation, kinds, s.variation, s.ignore_collisions)) {
    py::setattr(obs, name, value);
  }
  return obs;
}

py::object DemoToPython(const tasks::Demo& demo, const EnvironmentConfig& config) {
  py::object object = py::cast(DemoObject());
  DemoObject& d = object.cast<DemoObject&>();
  for (size_t k = 0; k < demo.keyframes.size(); ++k) {
    Snapshot s;
    s.observation = demo.keyframes[k];
    s.variation = demo.variation;
    // PerAct reads an action's ignore_collisions from the observation before it.
    s.ignore_collisions = k < demo.actions.size() && demo.actions[k].ignore_collisions ? 1.0 : 0.0;
    d.observations.append(ToPython(s, config));
  }
  object.attr("actions") = KeyframesArray(demo.actions);
  object.attr("variation_number") = demo.variation;
  object.attr("random_seed") = demo.seed;
  object.attr("instructions") = demo.instructions;
  object.attr("keyframe_ticks") = demo.keyframe_ticks;
  std::vector<double> pose, open, fingers, q, qd;
  for (const sim::LowDimState& s : demo.dense) {
    const sim::Quat& o = s.gripper_orientation;
    for (double v :
         {s.gripper_position.x(), s.gripper_position.y(), s.gripper_position.z(), o.x(), o.y(), o.z(), o.w()}) {
      pose.push_back(v);
    }
    open.push_back(s.gripper_open ? 1.0 : 0.0);
    fingers.insert(fingers.end(), s.finger_positions.begin(), s.finger_positions.end());
    q.insert(q.end(), s.joint_positions.data(), s.joint_positions.data() + s.joint_positions.size());
    qd.insert(qd.end(), s.joint_velocities.data(), s.joint_velocities.data() + s.joint_velocities.size());
  }
  const py::ssize_t n = static_cast<py::ssize_t>(demo.dense.size());
  const py::ssize_t dof = n ? static_cast<py::ssize_t>(demo.dense[0].joint_positions.size()) : 0;
  py::dict dense;
  dense["time"] = ToArray(demo.dense_time, {n});
  dense["joint_positions"] = ToArray(q, {n, dof});
  dense["joint_velocities"] = ToArray(qd, {n, dof});
  dense["gripper_pose"] = ToArray(pose, {n, 7});
  dense["gripper_open"] = ToArray(open, {n});
  dense["gripper_joint_positions"] = ToArray(fingers, {n, 2});
  object.attr("dense") = dense;
  return object;
}

// --- Python -> C++ --------------------------------------------------------------------------------

// A Python int in [0, 2^64) (seeds), or ValueError naming `what`.
uint64_t ToSeed(const py::handle& value, const std::string& what) {
  if (!py::isinstance<py::int_>(value) || py::isinstance<py::bool_>(value)) {
    throw py::type_error(what + " must be an int, not " + std::string(py::str(py::type::of(value).attr("__name__"))));
  }
  const py::int_ i = py::reinterpret_borrow<py::int_>(value);
  if (i < py::int_(0) || i > py::int_(std::numeric_limits<uint64_t>::max())) {
    throw py::value_error(what + " " + std::string(py::repr(i)) + " is out of range; expected 0..2^64-1");
  }
  return i.cast<uint64_t>();
}

// The 9-value action from any array-like of numbers, checked (planner::InvalidActionError, which
// the module raises as mjbench.InvalidActionError, names what is wrong).
planner::KeyframeAction ToAction(const py::handle& value) {
  const auto v = ActionValues(value);
  return planner::KeyframeAction::FromVector(v);
}

std::vector<std::string> ToStrings(const py::handle& value, const std::string& what) {
  if (py::isinstance<py::str>(value)) {
    throw py::value_error(what + " must be a list of names, not the string " + std::string(py::repr(value)));
  }
  std::vector<std::string> out;
  for (const py::handle& item : py::iter(value)) {
    if (!py::isinstance<py::str>(item)) {
      throw py::value_error(what + " holds " + std::string(py::repr(item)) + "; expected names (str)");
    }
    out.push_back(item.cast<std::string>());
  }
  return out;
}

EnvironmentConfig MakeConfig(const py::object& cameras, const py::object& image_size, bool headless,
                             const py::object& observation, const py::object& seed) {
  if (!headless) {
    throw py::value_error(
        "headless=False: mjbench renders off-screen only (OSMesa or EGL) and has no viewer window; expected "
        "headless=True");
  }
  EnvironmentConfig c;
  c.cameras = ToStrings(cameras, "cameras");
  const std::vector<std::string>& known = sim::AllCameraNames();
  for (size_t i = 0; i < c.cameras.size(); ++i) {
    if (std::find(known.begin(), known.end(), c.cameras[i]) == known.end()) {
      throw py::value_error("camera '" + c.cameras[i] + "' is not one of RLBench's cameras: " + Join(known));
    }
    if (std::find(c.cameras.begin(), c.cameras.begin() + static_cast<long>(i), c.cameras[i]) !=
        c.cameras.begin() + static_cast<long>(i)) {
      throw py::value_error("camera '" + c.cameras[i] + "' is listed twice in cameras");
    }
  }
  auto size = [](const py::handle& v, const char* what) {
    if (!py::isinstance<py::int_>(v) || py::isinstance<py::bool_>(v)) {
      throw py::value_error("image_size " + std::string(what) + std::string(py::repr(v)) +
                            " is not an int; expected 16..1024 pixels");
    }
    const long n = v.cast<long>();
    if (n < 16 || n > 1024) {
      throw py::value_error("image_size " + std::string(what) + std::to_string(n) + " is out of range; expected " +
                            "16..1024 pixels");
    }
    return static_cast<int>(n);
  };
  if (py::isinstance<py::int_>(image_size)) {
    c.width = c.height = size(image_size, "");
  } else if (py::isinstance<py::sequence>(image_size) && py::len(image_size) == 2) {
    const py::sequence s = py::reinterpret_borrow<py::sequence>(image_size);
    c.width = size(s[0], "width ");
    c.height = size(s[1], "height ");
  } else {
    throw py::value_error("image_size " + std::string(py::repr(image_size)) +
                          " is neither an int nor (width, height); expected for example 128 or (128, 128)");
  }
  const std::vector<std::string> kinds = ToStrings(observation, "observation");
  const std::vector<std::string> known_kinds = {"rgb", "depth", "point_cloud", "mask"};
  for (const std::string& k : kinds) {
    if (std::find(known_kinds.begin(), known_kinds.end(), k) == known_kinds.end()) {
      throw py::value_error("observation '" + k + "' is not one of " + Join(known_kinds));
    }
  }
  auto has = [&](const char* k) { return std::find(kinds.begin(), kinds.end(), k) != kinds.end(); };
  c.rgb = has("rgb");
  c.depth = has("depth");
  c.point_cloud = has("point_cloud");
  c.mask = has("mask");
  c.seed = ToSeed(seed, "seed");
  return c;
}

// --- the Python classes ---------------------------------------------------------------------------

// RLBench's TaskEnvironment (rlbench/task_environment.py).
class TaskEnvironment {
 public:
  explicit TaskEnvironment(std::shared_ptr<TaskSession> session) : session_(std::move(session)) {}

  TaskSession& session() {
    if (session_->closed()) throw std::runtime_error("the environment was shut down; make a new one");
    return *session_;
  }

  std::string get_name() { return session().task_name(); }
  int variation_count() { return session().world().task().variation_count(); }

  void set_variation(const py::object& value) {
    TaskSession& s = session();
    const int n = s.world().task().variation_count();
    if (!py::isinstance<py::int_>(value) || py::isinstance<py::bool_>(value)) {
      throw py::value_error("variation " + std::string(py::repr(value)) + " of task " + s.task_name() +
                            " is not an int; expected 0.." + std::to_string(n - 1) + " or -1");
    }
    const long v = value.cast<long>();
    if (v < -1 || v >= n) {
      throw py::value_error("variation " + std::to_string(v) + " of task " + s.task_name() +
                            " is out of range; expected 0.." + std::to_string(n - 1) +
                            " (or -1: each episode's variation drawn from its seed)");
    }
    s.set_variation(static_cast<int>(v));
  }

  int get_variation() { return session().variation(); }

  int sample_variation() {
    TaskSession& s = session();
    const int v = static_cast<int>(sim::SplitMix64(s.Draw()) % static_cast<uint64_t>(variation_count()));
    s.set_variation(v);
    return v;
  }

  // (descriptions, observation). seed: an episode seed (a record's "seed"); episode: test episode
  // k of a protocol (seed tasks::EpisodeSeed(task, test, k, base_seed)); neither: a placement drawn
  // from the environment's generator, with an even seed as the training split has, so never a
  // test episode's.
  py::tuple reset(const py::object& seed, const py::object& episode, const py::object& base_seed) {
    TaskSession& s = session();
    if (!seed.is_none() && !episode.is_none()) {
      throw py::value_error("reset() got both seed and episode; expected one of them (or neither)");
    }
    uint64_t episode_seed = 0;
    if (!seed.is_none()) {
      episode_seed = ToSeed(seed, "seed");
    } else if (!episode.is_none()) {
      const uint64_t k = ToSeed(episode, "episode");
      episode_seed = tasks::EpisodeSeed(s.task_name(), tasks::Split::kTest, k, ToSeed(base_seed, "base_seed"));
    } else {
      std::lock_guard<std::mutex> lock(s.mutex());
      episode_seed = s.Draw() << 1;
    }
    Snapshot snapshot;
    std::vector<std::string> descriptions;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(s.mutex());
      snapshot = s.Reset(episode_seed);
      descriptions = s.world().Instructions();
    }
    return py::make_tuple(descriptions, ToPython(snapshot, s.config()));
  }

  py::object get_observation() {
    TaskSession& s = session();
    RequireEpisode(s, "get_observation()");
    Snapshot snapshot;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(s.mutex());
      snapshot = s.Observe();
    }
    return ToPython(snapshot, s.config());
  }

  // (observation, reward, terminate): reward 1.0 and terminate True once the task is solved.
  py::tuple step(const py::object& action) {
    TaskSession& s = session();
    RequireEpisode(s, "step()");
    const planner::KeyframeAction a = ToAction(action);
    TaskSession::StepResult r;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(s.mutex());
      r = s.Step(a);
    }
    if (r.error) Raise(r.error, r.message);
    return py::make_tuple(ToPython(r.snapshot, s.config()), r.success ? 1.0 : 0.0, r.success);
  }

  // The expert's keyframes for the current episode, [K, 9] (privileged: what the oracle replays).
  py::array_t<double> expert_keyframes() {
    TaskSession& s = session();
    RequireEpisode(s, "expert_keyframes()");
    return KeyframesArray(s.expert());
  }

  uint64_t episode_seed() {
    TaskSession& s = session();
    RequireEpisode(s, "episode_seed()");
    return s.seed();
  }

  // Expert demos of training episodes from_episode_number.. (RLBench's get_demos with live demos).
  py::list get_demos(const py::object& amount, const py::object& live_demos, const py::object& live,
                     const py::object& from_episode_number, const py::object& base_seed) {
    TaskSession& s = session();
    const uint64_t n = ToSeed(amount, "amount");
    if (n < 1 || n > 100000) {
      throw py::value_error("amount " + std::to_string(n) + " is out of range; expected 1..100000 demos");
    }
    bool is_live = true;
    if (!live.is_none()) is_live = py::bool_(live);
    if (!live_demos.is_none()) is_live = is_live && py::bool_(live_demos);
    if (!is_live) {
      throw py::value_error(
          "live_demos=False reads RLBench's saved dataset, which mjbench does not have; expected live_demos=True "
          "(the expert records them now; `mjbench demos` writes them to HDF5 files for h5py)");
    }
    const uint64_t first = ToSeed(from_episode_number, "from_episode_number");
    const uint64_t base = ToSeed(base_seed, "base_seed");
    py::list demos;
    for (uint64_t k = first; k < first + n; ++k) {
      tasks::Demo demo;
      tasks::DemoAttempt a;
      {
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(s.mutex());
        a = s.RecordDemo(k, base, &demo);
      }
      if (!a.success) {
        throw std::runtime_error("the expert of " + s.task_name() + " failed training episode " + std::to_string(k) +
                                 " in " + std::to_string(a.attempts) + " attempts (last: " + a.failure + ")");
      }
      demos.append(DemoToPython(demo, s.config()));
    }
    return demos;
  }

  // Mask ids -> body names.
  py::dict body_names() {
    TaskSession& s = session();
    py::dict names;
    const sim::Scene& scene = s.world().sim().scene();
    for (int b = 0; b < scene.model()->nbody; ++b) names[py::int_(b)] = scene.BodyName(b);
    return names;
  }

 private:
  static void RequireEpisode(TaskSession& s, const char* call) {
    if (!s.ready()) {
      throw std::runtime_error(std::string(call) + " needs an episode: call task.reset() first (after get_demos() " +
                               "or a SimulationError too)");
    }
  }

  std::shared_ptr<TaskSession> session_;
};

// RLBench's Environment (rlbench/environment.py): the configuration, and the tasks made with it.
class Environment {
 public:
  explicit Environment(EnvironmentConfig config) : config_(std::move(config)) {}

  void launch() {}  // nothing to start: every task builds its own world
  void shutdown() {
    for (const std::weak_ptr<TaskSession>& w : sessions_) {
      if (auto s = w.lock()) {
        std::lock_guard<std::mutex> lock(s->mutex());
        s->Close();
      }
    }
    sessions_.clear();
    shut_down_ = true;
  }

  TaskEnvironment get_task(const py::object& task) {
    if (shut_down_) throw std::runtime_error("the environment was shut down; make a new one");
    if (!py::isinstance<py::str>(task)) {
      throw py::type_error("get_task() takes a task name (str) such as 'close_jar', not " +
                           std::string(py::repr(task)) + "; mjbench.task_names() lists them");
    }
    const std::string name = task.cast<std::string>();
    if (!tasks::HasTask(name)) {
      throw py::key_error("unknown task '" + name + "'; expected one of: " + Join(tasks::TaskNames()));
    }
    std::shared_ptr<TaskSession> session;
    {
      py::gil_scoped_release release;
      session = std::make_shared<TaskSession>(name, config_);
    }
    std::erase_if(sessions_, [](const std::weak_ptr<TaskSession>& w) { return w.expired(); });
    sessions_.push_back(session);
    return TaskEnvironment(session);
  }

  const EnvironmentConfig& config() const { return config_; }

 private:
  EnvironmentConfig config_;
  std::vector<std::weak_ptr<TaskSession>> sessions_;
  bool shut_down_ = false;
};

}  // namespace
}  // namespace mjbench::python

PYBIND11_MODULE(mjbench, m) {
  using namespace mjbench;
  using namespace mjbench::python;
  m.doc() =
      "mjbench: RLBench-style keyframe manipulation on MuJoCo, with RLBench's Python API shape "
      "(Environment, get_task, reset, step, get_demos). See docs/python.md.";

  static py::exception<planner::InvalidActionError> invalid_action(m, "InvalidActionError", PyExc_ValueError);
  static py::exception<std::runtime_error> ik(m, "IKError", PyExc_RuntimeError);
  static py::exception<std::runtime_error> configuration_path(m, "ConfigurationPathError", PyExc_RuntimeError);
  static py::exception<sim::SimulationError> simulation(m, "SimulationError", PyExc_RuntimeError);
  static py::exception<tasks::PlacementError> placement(m, "PlacementError", PyExc_RuntimeError);
  invalid_action_error = invalid_action.ptr();
  ik_error = ik.ptr();
  configuration_path_error = configuration_path.ptr();
  simulation_error = simulation.ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const planner::InvalidActionError& e) {
      PyErr_SetString(invalid_action.ptr(), e.what());
    } catch (const tasks::PlacementError& e) {
      PyErr_SetString(placement.ptr(), e.what());
    } catch (const sim::SimulationError& e) {
      PyErr_SetString(simulation.ptr(), e.what());
    }
  });

  py::class_<ObservationObject>(m, "Observation", py::dynamic_attr(),
                                "One observation, with RLBench's field names (docs/python.md)")
      .def(
          "get_low_dim_data",
          [](const py::object& self) {
            // RLBench's order: gripper_open, joint_velocities, joint_positions, joint_forces,
            // gripper_pose, gripper_joint_positions, gripper_touch_forces, task_low_dim_state.
            py::list parts;
            for (const char* f : {"gripper_open", "joint_velocities", "joint_positions", "joint_forces", "gripper_pose",
                                  "gripper_joint_positions", "gripper_touch_forces", "task_low_dim_state"}) {
              py::object v = self.attr(f);
              if (!v.is_none()) parts.append(py::module_::import("numpy").attr("atleast_1d")(v));
            }
            return py::module_::import("numpy").attr("concatenate")(parts);
          },
          "The low-dimensional fields that are set, concatenated in RLBench's order")
      .def("__repr__", [](const py::object& self) {
        std::string fields;
        for (const py::handle& k : self.attr("__dict__")) {
          fields += (fields.empty() ? "" : ", ") + k.cast<std::string>();
        }
        return "<mjbench.Observation " + fields + ">";
      });

  py::class_<DemoObject>(m, "Demo", py::dynamic_attr(),
                         "An expert demo: its keyframe observations (len(demo) = actions + 1), actions [K, 9], "
                         "dense low-dim rows, variation_number, random_seed, instructions")
      .def("__len__", [](const DemoObject& d) { return py::len(d.observations); })
      .def("__getitem__",
           [](const DemoObject& d, const py::object& i) { return d.observations.attr("__getitem__")(i); })
      .def("__iter__", [](const DemoObject& d) { return d.observations.attr("__iter__")(); });

  py::class_<TaskEnvironment>(m, "TaskEnvironment", "One task's world (RLBench's TaskEnvironment)")
      .def("get_name", &TaskEnvironment::get_name)
      .def("variation_count", &TaskEnvironment::variation_count)
      .def("set_variation", &TaskEnvironment::set_variation, py::arg("v"),
           "0..variation_count()-1, or -1: each episode's variation drawn from its seed (mjbench's 'all')")
      .def("get_variation", &TaskEnvironment::get_variation)
      .def("sample_variation", &TaskEnvironment::sample_variation,
           "Sets a variation drawn from the environment's generator and returns it")
      .def("reset", &TaskEnvironment::reset, py::arg("seed") = py::none(), py::arg("episode") = py::none(),
           py::arg("base_seed") = 0,
           "(descriptions, observation). seed=S: the episode of seed S (a record's 'seed'); episode=k: test episode k "
           "of a protocol (base_seed: the sweep's); neither: a placement drawn from the environment's generator")
      .def("step", &TaskEnvironment::step, py::arg("action"),
           "(observation, reward, terminate) for a 9-value keyframe action [x, y, z, qx, qy, qz, qw, gripper_open, "
           "ignore_collisions]")
      .def("get_observation", &TaskEnvironment::get_observation)
      .def("get_demos", &TaskEnvironment::get_demos, py::arg("amount"), py::arg("live_demos") = py::none(),
           py::kw_only(), py::arg("live") = py::none(), py::arg("from_episode_number") = 0, py::arg("base_seed") = 0,
           "Expert demos of training episodes from_episode_number.., recorded now (the same as `mjbench demos`)")
      .def("expert_keyframes", &TaskEnvironment::expert_keyframes,
           "The expert's keyframe actions for the current episode, [K, 9] (privileged: the oracle's)")
      .def("episode_seed", &TaskEnvironment::episode_seed, "The current episode's seed")
      .def("body_names", &TaskEnvironment::body_names, "Mask ids -> body names");

  py::class_<Environment>(m, "Environment", "RLBench's Environment: cameras, image size, what each camera renders")
      .def(py::init([](const py::object& cameras, const py::object& image_size, bool headless,
                       const py::object& observation, const py::object& seed) {
             return Environment(MakeConfig(cameras, image_size, headless, observation, seed));
           }),
           py::arg("cameras") = sim::DefaultCameraNames(), py::arg("image_size") = 128, py::arg("headless") = true,
           py::arg("observation") = std::vector<std::string>{"rgb", "depth", "point_cloud", "mask"},
           py::arg("seed") = 0)
      .def("launch", &Environment::launch)
      .def("shutdown", &Environment::shutdown)
      .def("get_task", &Environment::get_task, py::arg("task"))
      .def_property_readonly("cameras", [](const Environment& e) { return e.config().cameras; })
      .def_property_readonly("image_size",
                             [](const Environment& e) { return py::make_tuple(e.config().width, e.config().height); })
      .def_property_readonly("action_shape",
                             [](const Environment&) { return py::make_tuple(planner::KeyframeAction::kVectorSize); });

  m.def("task_names", &tasks::TaskNames, "The registered tasks");
  m.def(
      "episode_seed",
      [](const std::string& task, const py::object& episode, const std::string& split, const py::object& base_seed) {
        if (!tasks::HasTask(task)) {
          throw py::key_error("unknown task '" + task + "'; expected one of: " + Join(tasks::TaskNames()));
        }
        if (split != "train" && split != "test") {
          throw py::value_error("split '" + split + "' is not train or test");
        }
        return tasks::EpisodeSeed(task, tasks::ParseSplit(split), ToSeed(episode, "episode"),
                                  ToSeed(base_seed, "base_seed"));
      },
      py::arg("task"), py::arg("episode"), py::arg("split") = "test", py::arg("base_seed") = 0,
      "The seed of a task's episode k of a split (what `mjbench eval`/`sweep` and `mjbench demos` use)");
  m.def(
      "mujoco_warnings", [] { return sim::MujocoWarningsSoFar(); },
      "MuJoCo warnings this process has seen so far (the tests fail on any)");
  m.attr("cameras") = sim::AllCameraNames();
}
