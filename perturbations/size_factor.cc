// MO_Size and RO_Size: each target body (with everything under it: a cabinet's drawers) scaled by
// a draw from COLOSSEUM's range for it, before the task places its objects, so that the task's
// set-up and expert see the scaled sizes (sim::Scene::BodyScale). COLOSSEUM's scale is absolute:
// the compiled size is scale 1.
#include <map>
#include <string>
#include <vector>

#include "perturbations/factor.h"

namespace mjbench::perturbations {

std::map<std::string, FactorFactory> SizeFactors();

namespace {

class ObjectSize : public Factor {
 public:
  ObjectSize(std::string name, const TaskFactors& config, RangedTargets targets)
      : Factor(std::move(name), config), targets_(std::move(targets)) {}

  void BeforeTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    sim::Scene& scene = episode.scene();
    double same = -1;
    for (const std::string& target : targets_.bodies) {
      const double scale = targets_.same && same > 0 ? same : rng.Uniform(targets_.low, targets_.high);
      same = scale;
      scene.ScaleBody(scene.BodyId(target), scale);
      episode.applied[name()][target] = {scale};
    }
  }

 private:
  RangedTargets targets_;
};

}  // namespace

std::map<std::string, FactorFactory> SizeFactors() {
  return {
      {"MO_Size", [](const TaskFactors& c) { return std::make_shared<ObjectSize>("MO_Size", c, c.mo_size); }},
      {"RO_Size", [](const TaskFactors& c) { return std::make_shared<ObjectSize>("RO_Size", c, c.ro_size); }},
  };
}

}  // namespace mjbench::perturbations
