#include "policy/flow2act/backbone.h"

#include <stdexcept>

namespace mjbench::flow2act {

FrozenBackbone::FrozenBackbone(const ModelConfig& model) {
  const RadioOptions options = ReadRadioOptions(model.radio_weights);
  if (options.dim != kRadioFeatureDim) {
    throw std::runtime_error("radio: '" + model.radio_weights + "' has width " + std::to_string(options.dim) +
                             "; Flow2Act expects RADIOv2.5-B (width " + std::to_string(kRadioFeatureDim) + ")");
  }
  vit_ = RadioVit(options);
  LoadRadioWeights(vit_, model.radio_weights);
  vit_->eval();
  for (auto& p : vit_->parameters()) p.set_requires_grad(false);
}

torch::Tensor FrozenBackbone::Features(const torch::Tensor& rgb, int64_t chunk) {
  torch::NoGradGuard no_grad;
  const auto images = rgb.flatten(0, 1);  // [B*C, 3, S, S]
  std::vector<torch::Tensor> parts;
  for (int64_t i = 0; i < images.size(0); i += chunk) {
    parts.push_back(vit_->forward(images.slice(0, i, std::min(images.size(0), i + chunk))));
  }
  const auto features = torch::cat(parts, 0);  // [B*C, dim, g, g]
  return features.view({rgb.size(0), rgb.size(1), features.size(1), features.size(2), features.size(3)});
}

std::unique_ptr<FrozenBackbone> MakeFrozenBackbone(const ModelConfig& model) {
  if (model.backbone == "scratch") return nullptr;
  return std::make_unique<FrozenBackbone>(model);
}

void AttachBackboneFeatures(Batch& batch, FrozenBackbone* backbone) {
  if (backbone) batch.backbone = backbone->Features(batch.rgb);
}

void AttachBackboneFeatures(Batch& batch, const torch::Tensor& cache) {
  if (!cache.defined()) return;
  if ((batch.feature_index < 0).any().item<bool>()) {
    throw std::logic_error("AttachBackboneFeatures: a sample has no row in the feature cache");
  }
  batch.backbone = cache.index_select(0, batch.feature_index);
}

}  // namespace mjbench::flow2act
