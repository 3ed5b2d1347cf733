// random: uniform tool positions in the workspace, uniform random unit quaternions (Shoemake),
// a fair coin for the gripper, collision-aware planning. Seeded per episode from the episode seed
// and the seed index (and the `seed` option), so reruns give the same actions.
#include <cmath>

#include "policy/registry.h"
#include "sim/random.h"

namespace mjbench::policy {
namespace {

uint64_t Mix(uint64_t x) { return sim::SplitMix64(x); }

class RandomPolicy : public Policy {
 public:
  explicit RandomPolicy(uint64_t seed) : seed_(seed) {}

  std::string name() const override { return "random"; }
  bool uses_images() const override { return false; }

  void Reset(const TaskDescription& task) override {
    rng_ = sim::Rng(Mix(task.episode_seed ^ Mix(static_cast<uint64_t>(task.seed_index) + Mix(seed_))));
    bounds_ = task.workspace;
  }

  planner::KeyframeAction Act(const sim::Observation&) override {
    planner::KeyframeAction a;
    for (int i = 0; i < 3; ++i) a.position[i] = rng_.Uniform(bounds_.min[i], bounds_.max[i]);
    const double u1 = rng_.Uniform(), u2 = 2 * M_PI * rng_.Uniform(), u3 = 2 * M_PI * rng_.Uniform();
    const double s1 = std::sqrt(1 - u1), s2 = std::sqrt(u1);
    a.orientation = sim::Quat(s2 * std::cos(u3), s1 * std::sin(u2), s1 * std::cos(u2), s2 * std::sin(u3));  // w x y z
    a.gripper_open = rng_.Uniform() < 0.5;
    a.ignore_collisions = false;
    return a;
  }

 private:
  uint64_t seed_;
  sim::Rng rng_{0};
  sim::Bounds bounds_;
};

}  // namespace

std::unique_ptr<Policy> MakeRandomPolicy(const PolicyConfig& config) {
  return std::make_unique<RandomPolicy>(static_cast<uint64_t>(config.options.GetInt("seed", 0)));
}

}  // namespace mjbench::policy
