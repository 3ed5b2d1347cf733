// The policy interface of the evaluation harness: what a method sees of an episode and what it
// answers. The runner (benchmark/episode_runner.h) calls
//
//   policy.Reset(description);              // once per episode
//   action = policy.Act(observation);       // once per keyframe, until success or the step limit
//
// An Act that throws, returns a non-finite value or takes longer than the runner's timeout fails
// that episode (and only that one); the reason goes into the episode's record.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "planner/action.h"
#include "sim/observation.h"
#include "sim/scene.h"

namespace mjbench::policy {

// What a policy is told when an episode starts.
struct TaskDescription {
  std::string task;
  int variation = 0;
  int episode_index = 0;
  uint64_t episode_seed = 0;
  int seed_index = 0;                     // training seed (the checkpoint's); random policies draw from it
  std::string instruction;                // the first template, the one PerAct trains on
  std::vector<std::string> instructions;  // every template of the variation
  std::vector<std::string> cameras;       // the protocol's cameras, in observation order
  int image_width = 128;
  int image_height = 128;
  sim::Bounds workspace = sim::ActionBounds();  // actions outside are invalid
  std::vector<double> scene_bounds;             // the protocol's observation volume (x/y/z min, max), may be empty
  int episode_length = 25;                      // keyframe actions allowed

  // PRIVILEGED: the task expert's keyframes for this episode. The runner fills them only for a
  // policy whose privileged() is true; only the oracle may read them.
  std::vector<planner::KeyframeAction> expert_keyframes;
};

// What the runner will give a policy to observe, checked against what the policy needs before
// its first episode (Policy::Incompatibility).
struct ObservationSpec {
  std::vector<std::string> cameras;  // in observation order
  int image_width = 128;
  int image_height = 128;
  std::vector<std::string> observation;  // what each camera renders: rgb, depth, point_cloud, mask
};

// String options of a policy (`--policy-opt k=v`), with typed reads that name the bad value.
class PolicyOptions {
 public:
  PolicyOptions() = default;
  explicit PolicyOptions(std::map<std::string, std::string> values) : values_(std::move(values)) {}

  const std::map<std::string, std::string>& values() const { return values_; }
  bool Has(const std::string& key) const { return values_.count(key) > 0; }
  std::string GetString(const std::string& key, const std::string& fallback) const;
  double GetDouble(const std::string& key, double fallback) const;
  long GetInt(const std::string& key, long fallback) const;
  bool GetBool(const std::string& key, bool fallback) const;  // 1/0, true/false, yes/no, on/off
  // Throws std::invalid_argument naming the first key not in `known` (and listing the known ones).
  void CheckKnown(const std::string& policy, const std::vector<std::string>& known) const;

 private:
  std::map<std::string, std::string> values_;
};

// "k=v" -> {k, v}; throws std::invalid_argument on a missing '=' or an empty key.
std::pair<std::string, std::string> ParsePolicyOption(const std::string& text);
// A list of "k=v" into options; a repeated key is an error.
PolicyOptions ParsePolicyOptions(const std::vector<std::string>& items);

class Policy {
 public:
  virtual ~Policy() = default;

  virtual std::string name() const = 0;
  // True for a policy that reads TaskDescription::expert_keyframes (the oracle).
  virtual bool privileged() const { return false; }
  // False for a policy that never looks at camera images: the runner then skips rendering and
  // passes observations with the low-dimensional state only.
  virtual bool uses_images() const { return true; }
  // What the policy is beyond its options (a learned one: its checkpoint's switches, nfe), copied
  // into every record's policy_settings; not part of the record key.
  virtual std::map<std::string, std::string> settings() const { return {}; }

  // "" when observations as `spec` describes serve the policy; otherwise why not, in one line
  // (a learned policy: a camera or an image size its checkpoint was not trained on). The runner
  // asks before the first episode and refuses the evaluation instead of failing every episode.
  virtual std::string Incompatibility(const ObservationSpec& spec) const {
    (void)spec;
    return "";
  }

  virtual void Reset(const TaskDescription& task) = 0;
  virtual planner::KeyframeAction Act(const sim::Observation& observation) = 0;
};

}  // namespace mjbench::policy
