// What each perturbation factor changes in one task, and by how much: COLOSSEUM's per-task
// configuration (its colosseum/assets/configs/<task>.yaml) where COLOSSEUM covers the task, else
// the task's declared manipulated and receiver objects (Task::colosseum_objects()) with
// COLOSSEUM's default ranges.
//
// Targets are body names of our scenes: a COLOSSEUM target is a CoppeliaSim shape, and where one
// of its shapes has no body of its own here (open_drawer's drawer_legs is a geom of drawer_frame)
// the body that holds it stands for it.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sim/scene.h"
#include "tasks/task.h"

namespace mjbench::perturbations {

// Objects whose colour or texture a factor draws: one draw per body, or one for all of them
// (COLOSSEUM's color_same). A texture is mapped as COLOSSEUM maps it: projected along the
// object's z (plane, its default) or on every face (cube; also for its sphere mapping), the image
// spanning `uv` metres (its uv scale).
struct ObjectTargets {
  std::vector<std::string> bodies;
  bool same = false;
  sim::TextureMapping mapping = sim::TextureMapping::kPlane;
  double uv = 1.0;
};

// Objects a factor gives a value drawn uniformly from [low, high] (a scale, a friction
// coefficient, a mass): one draw per body, or one for all of them.
struct RangedTargets {
  std::vector<std::string> bodies;
  double low = 0.0;
  double high = 0.0;
  bool same = false;
};

struct TaskFactors {
  std::string task;
  bool from_colosseum = false;  // false: declared objects and default ranges
  ObjectTargets mo_color, ro_color, mo_texture, ro_texture;
  RangedTargets mo_size, ro_size;
  RangedTargets friction;  // sliding friction coefficient of the bodies' geoms
  RangedTargets mass;      // kg; with mass_relative, a factor on the compiled mass
  bool mass_relative = false;
  int distractors = 2;      // objects per episode (0: the task has no distractor factor)
  bool camera_pose = true;  // every task (get_ice_from_fridge only inside All: only_in_all)
  // Factors (FactorNames() spelling) that COLOSSEUM applies only inside All: its yaml has the
  // factor but the strategy json leaves the factor's own setting off, so no run perturbs by it
  // alone (close_box's lid texture, for one). They need targets like any other factor.
  std::vector<std::string> only_in_all;
};

// COLOSSEUM's defaults for a task it does not cover.
inline constexpr std::array<double, 2> kDefaultScaleRange = {0.75, 1.25};     // its code default
inline constexpr std::array<double, 2> kDefaultFrictionRange = {0.75, 1.0};   // every config that has one
inline constexpr std::array<double, 2> kDefaultRelativeMassRange = {0.5, 2};  // ours: see task_factors.cc

TaskFactors FactorsOf(const tasks::Task& task);

// The factors (FactorNames() order, without "All") that change something in the task on their
// own: those with targets, the scene-wide ones, and the distractors where it has any, less those
// COLOSSEUM runs only inside All (TaskFactors::only_in_all).
std::vector<std::string> ApplicableFactors(const TaskFactors& factors);

// The factors COLOSSEUM's "All" turns on for the task: ApplicableFactors plus the only_in_all
// ones, in FactorNames() order.
std::vector<std::string> AllSettingFactors(const TaskFactors& factors);

}  // namespace mjbench::perturbations
