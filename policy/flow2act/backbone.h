// The frozen vision backbone of model.backbone = "radio": RADIOv2.5-B's ViT (radio.h) loaded from
// the user's safetensors file (docs/radio.md) and run without gradients. Training computes its
// features once per demo frame (CacheBackboneFeatures: the images never change under the
// rigid-motion augmentation, so one pass serves every epoch); the policy runs it per observation.
#pragma once

#include <memory>

#include <torch/torch.h>

#include "policy/flow2act/config.h"
#include "policy/flow2act/inputs.h"
#include "policy/flow2act/radio.h"

namespace mjbench::flow2act {

// The patch-feature width Flow2ActNet's projection expects from a frozen backbone (RADIO-B).
constexpr int64_t kRadioFeatureDim = 768;

class FrozenBackbone {
 public:
  // Throws std::runtime_error naming the file and the first missing, extra or mis-shaped tensor.
  explicit FrozenBackbone(const ModelConfig& model);
  // rgb [B, C, 3, S, S] in [0, 1] -> patch features [B, C, 768, S/16, S/16]; `chunk` images per pass.
  torch::Tensor Features(const torch::Tensor& rgb, int64_t chunk = 16);

 private:
  RadioVit vit_{nullptr};
};

// Null for model.backbone = "scratch".
std::unique_ptr<FrozenBackbone> MakeFrozenBackbone(const ModelConfig& model);

// Fills batch.backbone from a backbone or a feature cache (rows picked by batch.feature_index);
// a no-op for the scratch encoder.
void AttachBackboneFeatures(Batch& batch, FrozenBackbone* backbone);
void AttachBackboneFeatures(Batch& batch, const torch::Tensor& cache);

}  // namespace mjbench::flow2act
