// From what the harness gives (observations, gripper history, instructions, expert actions) to the
// tensors Flow2Act reads. The same code serves training samples and live episodes, so the two can
// not drift apart.
//
// A RawSample keeps metric world coordinates; Featurize applies the (optional) augmentation as one
// rigid motion of the whole scene (points, patch positions, gripper history and the target action
// move together: geometry stays consistent, RGB is untouched) and only then normalises.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "planner/action.h"
#include "policy/flow2act/config.h"
#include "policy/flow2act/geometry.h"
#include "sim/observation.h"
#include "sim/random.h"

namespace mjbench::flow2act {

constexpr int64_t kPatch = 16;     // pixels per semantic token side (RADIO's ViT-B/16 patch)
constexpr int64_t kActionDim = 9;  // normalised position (3) + 6D rotation (6)
constexpr int64_t kPoseDim = 10;   // history token: normalised position, 6D rotation, open

// Words of an instruction: lower case, split at anything that is not a letter or digit.
std::vector<std::string> Tokenize(const std::string& text);

// The instruction vocabulary, built from the training instructions: 0 = <pad>, 1 = <unk>.
struct Vocabulary {
  std::vector<std::string> words = {"<pad>", "<unk>"};
  static Vocabulary FromInstructions(const std::vector<std::string>& instructions);
  // Token ids, truncated or padded with 0 to max_tokens.
  std::vector<int64_t> Encode(const std::string& text, int64_t max_tokens) const;
};

struct GripperPose {
  sim::Vec3 position = sim::Vec3::Zero();
  sim::Quat orientation = sim::Quat::Identity();
  bool open = true;
};

struct RawSample {
  std::vector<std::vector<uint8_t>> rgb;          // per model camera: S x S x 3
  std::vector<std::vector<float>> xyz;            // per model camera: S x S x 3 world metres, NaN = no hit
  std::vector<GripperPose> history;               // oldest first, the current pose last (model.history long)
  std::vector<std::string> instructions;          // the variation's templates
  std::optional<planner::KeyframeAction> action;  // training target
  int64_t feature_index = -1;                     // row of a precomputed feature cache (frozen backbones), -1: none
};

// Copies the model's cameras out of an observation (throws std::invalid_argument naming a missing
// camera or a size that is not the model's).
RawSample SampleFromObservation(const sim::Observation& obs, const ModelConfig& model,
                                const std::vector<GripperPose>& history, const std::vector<std::string>& instructions);
GripperPose PoseOf(const sim::LowDimState& s);
// The sample's images, [C, 3, S, S] float in [0, 1] (throws std::invalid_argument naming a camera
// that is not S x S).
torch::Tensor ImagesOf(const RawSample& sample, int64_t image_size);
// The last `length` poses (padded at the front by repeating the oldest).
std::vector<GripperPose> PadHistory(const std::vector<GripperPose>& poses, int64_t length);

// One sample's tensors (CPU, float32).
struct Features {
  torch::Tensor rgb;        // [C, 3, S, S] in [0, 1]
  torch::Tensor points;     // [N, 6]: normalised xyz, rgb in [0, 1]
  torch::Tensor patch_pos;  // [C * (S/16)^2, 3] normalised: mean of the patch's points in the workspace
  torch::Tensor patch_has;  // [C * (S/16)^2] 1 where the patch has such points
  torch::Tensor history;    // [H, 10]
  torch::Tensor text;       // [T] int64
  int64_t feature_index = -1;
  // Targets (zeros when the sample has no action).
  torch::Tensor action;  // [9]
  float open = 0;
  float ignore_collisions = 0;
};

struct FeaturizeOptions {
  bool augment = false;
  AugmentConfig augment_config;
  bool random_instruction = false;
};
Features Featurize(const RawSample& sample, const ModelConfig& model, const Workspace& workspace,
                   const Vocabulary& vocab, const FeaturizeOptions& options, sim::Rng& rng);

// A batch: the per-sample tensors stacked along a new first dimension.
struct Batch {
  torch::Tensor rgb, points, patch_pos, patch_has, history, text, action, open, ignore_collisions;
  torch::Tensor feature_index;  // [Bt] int64
  torch::Tensor backbone;       // [Bt, C, 768, S/16, S/16] frozen-backbone features (undefined: scratch)
};
Batch Collate(const std::vector<Features>& samples);

// The action a model output stands for: denormalised, Gram-Schmidt rotation, clamped to the
// workspace's action bounds.
planner::KeyframeAction ActionFromPrediction(const torch::Tensor& action9, bool open, bool ignore_collisions,
                                             const Workspace& workspace);
// The normalised 9-vector of an action.
torch::Tensor ActionToVector(const planner::KeyframeAction& action, const Workspace& workspace);

}  // namespace mjbench::flow2act
