// The interface through which a perturbation factor edits an episode's scene, and the registry
// that turns factor names into the scene modifiers a TaskWorld applies at every reset.
//
// A factor is a tasks::SceneModifier (tasks/task_world.h): at every reset it draws from its own
// stream (seeded from the episode seed and its name) and edits the scene through sim::Scene's
// edit API, before the task's InitEpisode() (sizes, masses, distractors: what the task's placement
// and expert must see) or after it (colours and textures the task's set-up would overwrite).
// What it edits is chosen from the task's COLOSSEUM targets (Targets below).
//
// Adding a factor: a class deriving from Factor in this folder, registered with RegisterFactor()
// under its COLOSSEUM name (factors.h).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tasks/task.h"
#include "tasks/task_world.h"

namespace mjbench::perturbations {

// What COLOSSEUM perturbs in a task: its manipulated objects (MO) and receiver objects (RO), by
// body name, as the task declares them (Task::colosseum_objects()).
struct Targets {
  std::vector<std::string> manipulated;
  std::vector<std::string> receivers;
};
Targets TargetsOf(const tasks::Task& task);

class Factor : public tasks::SceneModifier {
 public:
  explicit Factor(Targets targets) : targets_(std::move(targets)) {}
  const Targets& targets() const { return targets_; }

 private:
  Targets targets_;
};

using FactorFactory = std::function<std::shared_ptr<const Factor>(const Targets&)>;

// Registers the factory of a factor named as in FactorNames() (not "All"); replaces an earlier one.
void RegisterFactor(const std::string& name, FactorFactory factory);
// Names of the factors that can be applied (registered), in FactorNames() order.
std::vector<std::string> ImplementedFactors();

// The scene modifiers for a canonical factor list (ParseFactors) on a task: "All" expands to every
// factor. Throws std::invalid_argument naming the factors that are not implemented yet (and the
// ones that are), so that a perturbed evaluation never silently runs unperturbed.
std::vector<std::shared_ptr<const tasks::SceneModifier>> MakeModifiers(const std::vector<std::string>& factors,
                                                                       const tasks::Task& task);

}  // namespace mjbench::perturbations
