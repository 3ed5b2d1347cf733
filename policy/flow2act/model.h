// The Flow2Act network (the paper's Fig. 2): semantic tokens from a vision backbone, geometric
// tokens from a point encoder cropped by the Dynamic Radius Schedule, language and gripper-history
// tokens, fused by SG-SSD (or attention), read by the average-velocity head u(z, r, t | c) and two
// binary heads (gripper open, ignore collisions).
//
// Token order of the velocity pass: [semantic | geometric | text | history | noisy action]. The SSD
// scan is causal left to right, so the noisy-action token goes last: it is the only token whose
// state has read every other one, and its output feeds the velocity head; the instruction and the
// gripper history come just before it (the scan's state decays with distance, and the later
// keyframes hang on the current pose). The binary heads read a readout token in a pass of their own
// over [semantic | text | history | readout] (ObservationLogits): the geometric tokens are cropped
// around the noisy action's position (DRS), so a readout that read them would depend on the noise
// draw and on t, and the heads would be trained on views (phase II's crops at the sampled t) they
// never see at inference. Without them the heads see the images, the instruction and the gripper
// history, the same in training and at inference, with either fusion.
//
// Split in calls because only Velocity depends on (z, r, t): EncodeContext and ObservationLogits run
// once per observation, Velocity once per network evaluation (and inside the MeanFlow JVP).
// Geometric tokens are in Velocity because DRS crops the cloud around the noisy action's position.
//
// model.target_pointer (an extension beyond the paper, experiments/flow2act_cpu_levers): EncodeContext
// also encodes the whole cloud into pointer tokens, fuses them with the instruction and the gripper history
// (one attention layer), and points: the softmax over the tokens weights their centres, and an offset
// regressed from the pointed features is added. The trainer pulls that target toward the keyframe's
// position; the velocity head reads the noisy action's offset from it (detached, so the flow loss leaves the
// pointer to its own objective). It depends on the observation only, like the binary heads.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <torch/torch.h>

#include "policy/flow2act/config.h"
#include "policy/flow2act/inputs.h"
#include "policy/flow2act/ssd.h"

namespace mjbench::flow2act {

// The "w/o vision foundation model" encoder: stride-2 convolutions from S pixels to S/16 patches.
class ScratchEncoderImpl : public torch::nn::Module {
 public:
  ScratchEncoderImpl(const std::vector<int64_t>& channels, int64_t out_dim);
  // [N, 3, S, S] in [0, 1] -> [N, (S/16)^2, out_dim]
  torch::Tensor forward(const torch::Tensor& images);

 private:
  torch::nn::Sequential layers_;
  torch::nn::Linear proj_{nullptr};
};
TORCH_MODULE(ScratchEncoder);

// PointNet++ set abstraction over DRS-cropped groups: [local offset, absolute position, colour] ->
// shared MLP -> max over the group -> token.
class PointEncoderImpl : public torch::nn::Module {
 public:
  explicit PointEncoderImpl(int64_t out_dim);
  // points [Bt, N, 6], groups from GroupPoints -> tokens [Bt, M, D] and their positions [Bt, M, 3].
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& points, const torch::Tensor& centres,
                                                  const torch::Tensor& groups);

 private:
  torch::nn::Sequential mlp_;
  torch::nn::Linear proj_{nullptr};
};
TORCH_MODULE(PointEncoder);

struct Context {
  torch::Tensor tokens;     // [Bt, Lc, D]: semantic, text, history, readout (geometric come later)
  torch::Tensor positions;  // [Bt, Lc, 3]
  torch::Tensor has;        // [Bt, Lc]
  int64_t semantic = 0;     // how many of the tokens are semantic (they lead)
  torch::Tensor points;     // [Bt, N, 6] for the geometric tokens
  torch::Tensor target;     // [Bt, 3] the pointer's target (normalised position); undefined without target_pointer
};

struct VelocityOutput {
  torch::Tensor u;  // [Bt, 9] average (MeanFlow) or instantaneous (flow matching) velocity
};

class Flow2ActNetImpl : public torch::nn::Module {
 public:
  Flow2ActNetImpl(const ModelConfig& config, int64_t vocab_size, int64_t backbone_dim);

  // `features` [Bt, C, F, S/16, S/16] from a frozen backbone, or undefined to run the scratch encoder
  // on batch.rgb.
  Context EncodeContext(const Batch& batch, const torch::Tensor& features);
  // z [Bt, 9], r, t [Bt]; radii[b] the DRS crop radius of sample b (kGlobalRadius: all points).
  VelocityOutput Velocity(const Context& context, const torch::Tensor& z, const torch::Tensor& r,
                          const torch::Tensor& t, const std::vector<double>& radii);
  // The binary heads' logits [Bt, 2] (gripper open, ignore collisions), from a pass of the fusion over the
  // context tokens alone: they depend on the observation only.
  torch::Tensor ObservationLogits(const Context& context);

  const ModelConfig& config() const { return config_; }

 private:
  torch::Tensor TimeEmbedding(const torch::Tensor& r, const torch::Tensor& t);
  // The target pointer's position [Bt, 3] from the cloud and the (unfused) text and history tokens.
  torch::Tensor PointTarget(const torch::Tensor& points, const torch::Tensor& text, const torch::Tensor& history,
                            const torch::Tensor& history_pos);

  ModelConfig config_;
  ScratchEncoder scratch_{nullptr};
  torch::nn::Linear feature_proj_{nullptr};  // frozen backbone features -> d_model
  torch::Tensor camera_embedding_;           // [C, D]
  PointEncoder point_encoder_{nullptr};
  torch::nn::Embedding word_embedding_{nullptr};
  torch::Tensor text_position_;  // [T, D]
  std::shared_ptr<TokenFusion> text_encoder_;
  torch::nn::Linear history_proj_{nullptr};
  torch::Tensor history_index_;  // [H, D]
  torch::Tensor readout_;        // [D]
  torch::nn::Sequential time_mlp_{nullptr};
  torch::nn::Linear action_proj_{nullptr};
  std::shared_ptr<TokenFusion> fusion_;
  torch::nn::Sequential velocity_head_{nullptr};
  torch::nn::Sequential binary_head_{nullptr};
  PointEncoder pointer_encoder_{nullptr};  // target_pointer only
  std::shared_ptr<TokenFusion> pointer_fusion_;
  torch::nn::Linear pointer_score_{nullptr};
  torch::nn::Linear pointer_query_{nullptr}, pointer_key_{nullptr};  // pointer_query only
  torch::nn::Sequential pointer_offset_{nullptr};
};
TORCH_MODULE(Flow2ActNet);

FusionOptions FusionOptionsFrom(const FusionConfig& fusion, int64_t d_model);

}  // namespace mjbench::flow2act
