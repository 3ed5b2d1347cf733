#include "perturbations/factor.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "perturbations/factors.h"

namespace mjbench::perturbations {

// The factors of this folder (scene_factors.cc).
std::map<std::string, FactorFactory> BuiltinFactors();

namespace {

std::map<std::string, FactorFactory>& Registry() {
  static std::map<std::string, FactorFactory> registry = BuiltinFactors();
  return registry;
}

}  // namespace

void RegisterFactor(const std::string& name, FactorFactory factory) {
  const auto& names = FactorNames();
  if (name == "All" || std::find(names.begin(), names.end(), name) == names.end()) {
    throw std::invalid_argument("cannot register factor '" + name + "'; COLOSSEUM factors: " + JoinNames(names));
  }
  Registry()[name] = std::move(factory);
}

std::vector<std::string> ImplementedFactors() {
  std::vector<std::string> out;
  for (const std::string& n : FactorNames()) {
    if (Registry().count(n) != 0) out.push_back(n);
  }
  return out;
}

bool AddsToScene(const std::vector<std::string>& factors, const tasks::Task& task) {
  const std::vector<std::string> in_all = AllSettingFactors(FactorsOf(task));
  const bool distractors = std::find(in_all.begin(), in_all.end(), "Distractor") != in_all.end();
  for (const std::string& f : factors) {
    if (f == "Distractor" || (f == "All" && distractors)) return true;
  }
  return false;
}

bool FactorsApply(const std::vector<std::string>& factors, const tasks::Task& task) {
  const TaskFactors config = FactorsOf(task);
  const std::vector<std::string> applicable = ApplicableFactors(config);
  for (const std::string& f : factors) {
    const bool applies = f == "All" ? !AllSettingFactors(config).empty()
                                    : std::find(applicable.begin(), applicable.end(), f) != applicable.end();
    if (!applies) return false;
  }
  return true;
}

std::vector<std::shared_ptr<const tasks::SceneModifier>> MakeModifiers(const std::vector<std::string>& factors,
                                                                       const tasks::Task& task) {
  if (factors.empty()) return {};
  const TaskFactors config = FactorsOf(task);
  const std::vector<std::string> applicable = ApplicableFactors(config);
  std::vector<std::string> wanted;
  for (const std::string& f : factors) {
    if (f == "All") {
      const std::vector<std::string> in_all = AllSettingFactors(config);
      wanted.insert(wanted.end(), in_all.begin(), in_all.end());
    } else if (std::find(config.only_in_all.begin(), config.only_in_all.end(), f) != config.only_in_all.end()) {
      throw std::invalid_argument("factor " + f + " applies to task " + task.name() +
                                  " only inside All, as in COLOSSEUM (its own setting is off there); factors that "
                                  "apply on their own: " +
                                  JoinNames(applicable));
    } else if (std::find(applicable.begin(), applicable.end(), f) == applicable.end()) {
      throw std::invalid_argument("factor " + f + " does not apply to task " + task.name() +
                                  " (it has no objects for it); factors that apply: " + JoinNames(applicable));
    } else {
      wanted.push_back(f);
    }
  }
  std::vector<std::string> missing;
  for (const std::string& f : wanted) {
    if (Registry().count(f) == 0) missing.push_back(f);
  }
  if (!missing.empty()) {
    const std::vector<std::string> implemented = ImplementedFactors();
    throw std::invalid_argument("perturbation factors not implemented yet: " + JoinNames(missing) + "; implemented: " +
                                (implemented.empty() ? std::string("none") : JoinNames(implemented)));
  }
  std::vector<std::shared_ptr<const tasks::SceneModifier>> out;
  for (const std::string& f : wanted) out.push_back(Registry().at(f)(config));
  return out;
}

}  // namespace mjbench::perturbations
