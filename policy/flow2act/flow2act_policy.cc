// The flow2act and flowmatch policies: a checkpoint's network behind the harness's Policy
// interface. Each Act builds the same features as training (no augmentation), draws the initial
// noise from a generator seeded by (episode seed, step, seed option) and maps the sample back to
// a keyframe action (denormalised, Gram-Schmidt rotation, position clamped to the action bounds).
#include <algorithm>
#include <stdexcept>

#include "policy/flow2act/backbone.h"
#include "policy/flow2act/checkpoint.h"
#include "policy/flow2act/register.h"
#include "policy/flow2act/trainer.h"
#include "policy/registry.h"
#include "sim/random.h"

namespace mjbench::flow2act {
namespace {

std::string List(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ",") + item;
  return out.empty() ? "none" : out;
}

class Flow2ActPolicy : public policy::Policy {
 public:
  Flow2ActPolicy(std::string name, const policy::PolicyConfig& config, const std::string& expected_head,
                 int default_nfe)
      : name_(std::move(name)) {
    if (config.checkpoint.empty()) {
      throw std::invalid_argument(name_ + ": needs --checkpoint RUN_DIR/checkpoint.pt (from mjbench train)");
    }
    torch::set_num_threads(1);  // more threads than cores only slows OpenBLAS down
    LoadedCheckpoint loaded = LoadCheckpoint(config.checkpoint);
    meta_ = loaded.meta;
    if (meta_.config.model.head != expected_head) {
      throw std::invalid_argument(name_ + ": checkpoint '" + config.checkpoint + "' has head '" +
                                  meta_.config.model.head + "'; this policy needs a '" + expected_head +
                                  "' checkpoint (use --policy " +
                                  (expected_head == "meanflow" ? "flowmatch" : "flow2act") + ")");
    }
    backbone_ = MakeFrozenBackbone(meta_.config.model);
    nfe_ = static_cast<int>(config.options.GetInt("nfe", default_nfe));
    if (nfe_ < 1) throw std::invalid_argument(name_ + ": nfe=" + std::to_string(nfe_) + "; expected >= 1");
    net_ = config.options.GetBool("ema", true) ? loaded.ema : loaded.model;
    net_->eval();
    seed_ = static_cast<uint64_t>(config.options.GetInt("seed", 0));
  }

  std::string name() const override { return name_; }

  std::map<std::string, std::string> settings() const override {
    const ModelConfig& m = meta_.config.model;
    return {{"nfe", std::to_string(nfe_)}, {"head", m.head},
            {"backbone", m.backbone},      {"fusion", m.fusion.kind},
            {"drs", m.drs ? "1" : "0"},    {"curriculum_fraction", std::to_string(m.curriculum_fraction)},
            {"config", meta_.config.name}, {"trained_steps", std::to_string(meta_.step)},
            {"trained_tasks", meta_.tasks}};
  }

  std::string Incompatibility(const policy::ObservationSpec& spec) const override {
    const ModelConfig& m = meta_.config.model;
    for (const std::string& cam : m.cameras) {
      if (std::find(spec.cameras.begin(), spec.cameras.end(), cam) == spec.cameras.end()) {
        return name_ + ": the checkpoint reads camera '" + cam + "', which the evaluation does not render (cameras " +
               List(spec.cameras) + ")";
      }
    }
    if (spec.image_width != m.image_size || spec.image_height != m.image_size) {
      return name_ + ": the checkpoint was trained on " + std::to_string(m.image_size) + "x" +
             std::to_string(m.image_size) + " images, the evaluation renders " + std::to_string(spec.image_width) +
             "x" + std::to_string(spec.image_height);
    }
    // The features are each camera's colours and its point cloud.
    for (const char* kind : {"rgb", "point_cloud"}) {
      if (!spec.observation.empty() &&
          std::find(spec.observation.begin(), spec.observation.end(), kind) == spec.observation.end()) {
        return name_ + ": needs '" + kind + "' observations; the evaluation renders " + List(spec.observation);
      }
    }
    return "";
  }

  void Reset(const policy::TaskDescription& task) override {
    const std::string incompatible = Incompatibility({task.cameras, task.image_width, task.image_height, {}});
    if (!incompatible.empty()) throw std::invalid_argument(incompatible);
    instructions_ = task.instructions.empty() ? std::vector<std::string>{task.instruction} : task.instructions;
    poses_.clear();
    episode_seed_ = sim::SplitMix64(task.episode_seed ^ sim::SplitMix64(seed_ + 1000003ULL * task.seed_index));
    step_ = 0;
  }

  planner::KeyframeAction Act(const sim::Observation& observation) override {
    poses_.push_back(PoseOf(observation.low_dim));
    const RawSample raw = SampleFromObservation(observation, meta_.config.model, poses_, instructions_);
    const uint64_t seed = sim::SplitMix64(episode_seed_ + static_cast<uint64_t>(step_++));
    return PredictAction(net_, meta_, backbone_.get(), raw, nfe_, seed, seed);
  }

 private:
  std::string name_;
  Checkpoint meta_;
  Flow2ActNet net_{nullptr};
  std::unique_ptr<FrozenBackbone> backbone_;  // null for the scratch encoder
  int nfe_ = 1;
  uint64_t seed_ = 0;
  std::vector<std::string> instructions_;
  std::vector<GripperPose> poses_;
  uint64_t episode_seed_ = 0;
  int64_t step_ = 0;
};

}  // namespace

std::unique_ptr<policy::Policy> MakeFlow2ActFamilyPolicy(const std::string& name, const policy::PolicyConfig& config) {
  if (name == "flow2act") return std::make_unique<Flow2ActPolicy>("flow2act", config, "meanflow", 1);
  if (name == "flowmatch") return std::make_unique<Flow2ActPolicy>("flowmatch", config, "flowmatch", 16);
  throw std::invalid_argument("policy '" + name + "': not one of Flow2Act's (flow2act, flowmatch)");
}

void RegisterFlow2ActPolicies() {
  for (policy::PolicyInfo info : Flow2ActPolicyInfos()) {
    info.factory = [name = info.name](const policy::PolicyConfig& config) {
      return MakeFlow2ActFamilyPolicy(name, config);
    };
    policy::RegisterPolicy(std::move(info));
  }
}

}  // namespace mjbench::flow2act
