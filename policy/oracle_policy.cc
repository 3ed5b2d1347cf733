// oracle: replays the task expert's keyframes for the current episode, then holds the last one.
// It is the only policy that reads TaskDescription::expert_keyframes; its success rate is the
// expert's through the same runner, and so the ceiling of every table.
#include <stdexcept>

#include "policy/registry.h"

namespace mjbench::policy {
namespace {

class OraclePolicy : public Policy {
 public:
  std::string name() const override { return "oracle"; }
  bool privileged() const override { return true; }
  bool uses_images() const override { return false; }

  void Reset(const TaskDescription& task) override {
    if (task.expert_keyframes.empty()) {
      throw std::runtime_error("oracle: no expert keyframes for " + task.task + " episode " +
                               std::to_string(task.episode_index));
    }
    keyframes_ = task.expert_keyframes;
    next_ = 0;
  }

  planner::KeyframeAction Act(const sim::Observation&) override {
    // Past the expert's last keyframe, hold it: the world keeps settling and success can still come.
    const size_t k = next_ < keyframes_.size() ? next_ : keyframes_.size() - 1;
    ++next_;
    return keyframes_[k];
  }

 private:
  std::vector<planner::KeyframeAction> keyframes_;
  size_t next_ = 0;
};

}  // namespace

std::unique_ptr<Policy> MakeOraclePolicy(const PolicyConfig&) { return std::make_unique<OraclePolicy>(); }

}  // namespace mjbench::policy
