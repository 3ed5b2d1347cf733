// The interface through which a perturbation factor edits an episode's scene, and the registry
// that turns factor names into the scene modifiers a TaskWorld applies at every reset.
//
// A factor is a tasks::SceneModifier (tasks/task_world.h): at every reset it draws from its own
// stream (seeded from the episode seed and its name) and edits the scene through sim::Scene's
// edit API, before the task's InitEpisode() (sizes, masses, distractors: what the task's placement
// and expert must see) or after it (colours and textures the task's set-up would overwrite).
// What it edits, and by how much, is the task's TaskFactors (task_factors.h). What it set goes
// into Episode::applied under its name, and from there into the episode's record.
//
// Adding a factor: a class deriving from Factor in this folder, and a line in BuiltinFactors()
// (scene_factors.cc) under its COLOSSEUM name (factors.h).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "perturbations/task_factors.h"
#include "tasks/task.h"
#include "tasks/task_world.h"

namespace mjbench::perturbations {

class Factor : public tasks::SceneModifier {
 public:
  Factor(std::string name, TaskFactors config) : name_(std::move(name)), config_(std::move(config)) {}
  std::string name() const override { return name_; }
  const TaskFactors& config() const { return config_; }

 private:
  std::string name_;
  TaskFactors config_;
};

using FactorFactory = std::function<std::shared_ptr<const Factor>(const TaskFactors&)>;

// Registers the factory of a factor named as in FactorNames() (not "All"); replaces an earlier one
// (the built-in factors are registered before the first use of the registry).
void RegisterFactor(const std::string& name, FactorFactory factory);
// Names of the factors that can be applied (registered), in FactorNames() order.
std::vector<std::string> ImplementedFactors();

// The scene modifiers for a canonical factor list (ParseFactors) on a task: "All" expands to the
// factors COLOSSEUM's All turns on for the task (AllSettingFactors). Throws std::invalid_argument, in one line,
// for a factor that does not apply to the task (it has no such objects: COLOSSEUM does not run
// that setting for it either), naming those that do, and for factors not implemented yet, so
// that a perturbed evaluation never silently runs unperturbed.
// Whether the factors add bodies to the scene (Distractor, also inside All): a TaskWorld for them
// must be built with them (TaskWorldOptions::modifiers), and a world built so differs from one
// built without them, so unperturbed episodes never run in it.
bool AddsToScene(const std::vector<std::string>& factors, const tasks::Task& task);

// Whether every factor of a list applies to the task ("All" does when any factor does): a sweep
// skips the settings that do not, as COLOSSEUM does not run them for that task.
bool FactorsApply(const std::vector<std::string>& factors, const tasks::Task& task);

std::vector<std::shared_ptr<const tasks::SceneModifier>> MakeModifiers(const std::vector<std::string>& factors,
                                                                       const tasks::Task& task);

}  // namespace mjbench::perturbations
