#include "python/python_policy.h"

#include <pybind11/embed.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "policy/registry.h"
#include "python/observation_fields.h"

namespace py = pybind11;

namespace mjbench::python {
namespace {

// RLBench's Observation as a plain class: the fields as attributes, and get_low_dim_data() as
// mjbench.Observation has it.
constexpr char kObservationClass[] = R"(
import types
import numpy as np

class Observation(types.SimpleNamespace):
    def get_low_dim_data(self):
        names = ["gripper_open", "joint_velocities", "joint_positions", "joint_forces", "gripper_pose",
                 "gripper_joint_positions", "gripper_touch_forces", "task_low_dim_state"]
        return np.concatenate([np.atleast_1d(getattr(self, n)) for n in names if getattr(self, n) is not None])
)";

// Starts this process's interpreter once and lets go of the GIL, so that any thread (the runner
// calls policies on a helper thread) takes it for its calls. It is never finalised: workers end
// with _exit().
void StartInterpreter() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (Py_IsInitialized()) return;
    py::initialize_interpreter();
    PyEval_SaveThread();
  });
}

// "ValueError: boom (policy.py:12 in act)": the exception and the line that raised it, on one line.
std::string Describe(const py::error_already_set& e) {
  std::string what = py::str(e.type().attr("__name__")).cast<std::string>();
  const std::string message = py::str(e.value()).cast<std::string>();
  if (!message.empty()) what += ": " + message;
  py::object tb = e.trace();
  if (tb && !tb.is_none()) {
    while (!tb.attr("tb_next").is_none()) tb = tb.attr("tb_next");
    const py::object code = tb.attr("tb_frame").attr("f_code");
    what += " (" + std::filesystem::path(code.attr("co_filename").cast<std::string>()).filename().string() + ":" +
            std::to_string(tb.attr("tb_lineno").cast<int>()) + " in " + code.attr("co_name").cast<std::string>() + ")";
  }
  std::replace(what.begin(), what.end(), '\n', ' ');
  return what;
}

class PythonPolicy : public policy::Policy {
 public:
  PythonPolicy(std::string name, const std::string& file, const std::string& class_name) : name_(std::move(name)) {
    StartInterpreter();
    py::gil_scoped_acquire gil;
    try {
      const py::module_ sys = py::module_::import("sys");
      // The file's folder first on the path: the policy imports its neighbours as a script would.
      sys.attr("path").attr("insert")(0, std::filesystem::path(file).parent_path().string());
      const py::module_ util = py::module_::import("importlib.util");
      const std::string module_name = std::filesystem::path(file).stem().string();
      const py::object spec = util.attr("spec_from_file_location")(module_name, file);
      if (spec.is_none()) throw std::invalid_argument(file + " cannot be imported as a Python module");
      const py::object module = util.attr("module_from_spec")(spec);
      sys.attr("modules")[py::str(module_name)] = module;
      spec.attr("loader").attr("exec_module")(module);
      if (!py::hasattr(module, class_name.c_str())) {
        throw std::invalid_argument(file + " defines no class " + class_name);
      }
      // Held in locals until every check passed: members must never drop a reference without the GIL.
      py::object instance = module.attr(class_name.c_str())();
      for (const char* method : {"reset", "act"}) {
        if (!py::hasattr(instance, method)) throw std::invalid_argument(class_name + " has no method " + method + "()");
      }
      py::dict scope;
      py::exec(kObservationClass, scope);
      observation_class_ = scope["Observation"];
      instance_ = std::move(instance);
    } catch (const py::error_already_set& e) {
      throw std::runtime_error("importing " + file + " and making " + class_name + "(): " + Describe(e));
    }
  }

  ~PythonPolicy() override {
    py::gil_scoped_acquire gil;
    instance_ = py::object();
    observation_class_ = py::object();
  }

  std::string name() const override { return name_; }

  // Not an incompatibility: the observation kinds the runner renders, so that act() gets None for
  // the others, as through mjbench.Environment.
  std::string Incompatibility(const policy::ObservationSpec& spec) const override {
    auto has = [&](const char* k) {
      return std::find(spec.observation.begin(), spec.observation.end(), k) != spec.observation.end();
    };
    kinds_ = {has("rgb"), has("depth"), has("point_cloud"), has("mask")};
    return "";
  }

  void Reset(const policy::TaskDescription& d) override {
    variation_ = d.variation;
    ignore_collisions_ = 0;
    py::gil_scoped_acquire gil;
    try {
      py::dict description;
      description["task"] = d.task;
      description["variation"] = d.variation;
      description["episode_index"] = d.episode_index;
      description["episode_seed"] = d.episode_seed;
      description["seed_index"] = d.seed_index;
      description["instruction"] = d.instruction;
      description["instructions"] = d.instructions;
      description["cameras"] = d.cameras;
      description["image_size"] = py::make_tuple(d.image_width, d.image_height);
      description["episode_length"] = d.episode_length;
      description["scene_bounds"] = d.scene_bounds;
      description["workspace"] =
          py::make_tuple(std::vector<double>(d.workspace.min.data(), d.workspace.min.data() + 3),
                         std::vector<double>(d.workspace.max.data(), d.workspace.max.data() + 3));
      instance_.attr("reset")(description);
    } catch (const py::error_already_set& e) {
      throw std::runtime_error(Describe(e));
    }
  }

  planner::KeyframeAction Act(const sim::Observation& observation) override {
    py::gil_scoped_acquire gil;
    std::array<double, planner::KeyframeAction::kVectorSize> values;
    try {
      const py::dict fields = ObservationFields(observation, kinds_, variation_, ignore_collisions_);
      const py::object result = instance_.attr("act")(observation_class_(**fields));
      values = ActionValues(result);
    } catch (const py::error_already_set& e) {
      throw std::runtime_error(Describe(e));
    } catch (const planner::InvalidActionError& e) {
      throw std::runtime_error(std::string("act() returned a bad action: ") + e.what());
    }
    const planner::KeyframeAction action = UncheckedAction(values);
    ignore_collisions_ = action.ignore_collisions ? 1.0 : 0.0;
    return action;
  }

 private:
  std::string name_;
  py::object instance_;
  py::object observation_class_;
  mutable ImageKinds kinds_;
  int variation_ = 0;
  double ignore_collisions_ = 0;
};

bool IsIdentifier(const std::string& s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

}  // namespace

bool IsPythonPolicy(const std::string& policy) { return policy.rfind(kPythonPolicyPrefix, 0) == 0; }

void RegisterPythonPolicy(const std::string& policy) {
  const std::string usage = "; expected python:FILE.py:Class";
  if (!IsPythonPolicy(policy)) throw std::invalid_argument("policy '" + policy + "' is not a Python policy" + usage);
  const std::string rest = policy.substr(std::string(kPythonPolicyPrefix).size());
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos) throw std::invalid_argument("policy '" + policy + "' names no class" + usage);
  const std::string file = rest.substr(0, colon), class_name = rest.substr(colon + 1);
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    throw std::invalid_argument("policy '" + policy + "': " + file + " is not a file" + usage);
  }
  if (!IsIdentifier(class_name)) {
    throw std::invalid_argument("policy '" + policy + "': '" + class_name + "' is not a Python class name" + usage);
  }
  const std::string path = std::filesystem::absolute(file).string();
  policy::RegisterPolicy({policy,
                          "the Python class " + class_name + " of " + file + " (an interpreter in each worker)",
                          {},
                          [policy, path, class_name](const policy::PolicyConfig&) {
                            return std::make_unique<PythonPolicy>(policy, path, class_name);
                          }});
}

}  // namespace mjbench::python
