#include "policy/flow2act/model.h"

#include <cmath>
#include <stdexcept>

#include "policy/flow2act/points.h"

namespace mjbench::flow2act {
namespace {

namespace nn = torch::nn;
using torch::indexing::Slice;

constexpr int64_t kTimeFrequencies = 32;
constexpr double kPointerResidualMinTime = 0.05;

nn::Sequential Mlp(int64_t in, int64_t hidden, int64_t out) {
  return nn::Sequential(nn::Linear(in, hidden), nn::SiLU(), nn::Linear(hidden, hidden), nn::SiLU(),
                        nn::Linear(hidden, out));
}

}  // namespace

FusionOptions FusionOptionsFrom(const FusionConfig& f, int64_t d_model) {
  FusionOptions o;
  o.kind = f.kind;
  o.d_model = d_model;
  o.layers = f.layers;
  o.d_state = f.d_state;
  o.headdim = f.headdim;
  o.expand = f.expand;
  o.d_conv = f.d_conv;
  o.chunk = f.chunk;
  o.spatial_injection = f.spatial_injection;
  o.heads = f.heads;
  o.mlp_ratio = f.mlp_ratio;
  return o;
}

ScratchEncoderImpl::ScratchEncoderImpl(const std::vector<int64_t>& channels, int64_t out_dim) {
  // Four stride-2 convolutions take S pixels to S/16 cells: one token per 16x16 patch, as RADIO's.
  if (channels.size() != 4) {
    throw std::invalid_argument("model.scratch_channels has " + std::to_string(channels.size()) +
                                " entries; expected 4 (one per stride-2 stage, 16x down-sampling)");
  }
  int64_t in = 3;
  for (int64_t c : channels) {
    layers_->push_back(nn::Conv2d(nn::Conv2dOptions(in, c, 3).stride(2).padding(1)));
    layers_->push_back(nn::GroupNorm(nn::GroupNormOptions(std::min<int64_t>(8, c), c)));
    layers_->push_back(nn::SiLU());
    in = c;
  }
  register_module("layers", layers_);
  proj_ = register_module("proj", nn::Linear(in, out_dim));
}

torch::Tensor ScratchEncoderImpl::forward(const torch::Tensor& images) {
  // ImageNet-style centring keeps the first layer's inputs near zero mean.
  const auto x = layers_->forward((images - 0.45) / 0.25);  // [N, c, g, g]
  return proj_(x.flatten(2).transpose(1, 2));
}

PointEncoderImpl::PointEncoderImpl(int64_t out_dim) {
  mlp_ = register_module("mlp",
                         nn::Sequential(nn::Linear(9, 64), nn::LayerNorm(nn::LayerNormOptions({64})), nn::SiLU(),
                                        nn::Linear(64, 128), nn::LayerNorm(nn::LayerNormOptions({128})), nn::SiLU()));
  proj_ = register_module("proj", nn::Linear(128, out_dim));
}

std::pair<torch::Tensor, torch::Tensor> PointEncoderImpl::forward(const torch::Tensor& points,
                                                                  const torch::Tensor& centres,
                                                                  const torch::Tensor& groups) {
  const int64_t B = points.size(0), M = groups.size(1), K = groups.size(2), Fdim = points.size(2);
  const auto batch_index = torch::arange(B, torch::kInt64).view({B, 1, 1});
  const auto grouped = points.index({batch_index.expand({B, M, K}), groups});            // [B, M, K, 6]
  const auto centre = points.index({batch_index.view({B, 1}).expand({B, M}), centres});  // [B, M, 6]
  const auto centre_xyz = centre.index({Slice(), Slice(), Slice(0, 3)});
  const auto xyz = grouped.index({Slice(), Slice(), Slice(), Slice(0, 3)});
  // Local offsets scaled to ~unit size (groups span a few hundredths of the normalised workspace).
  const auto local = (xyz - centre_xyz.unsqueeze(2)) * 10.0;
  const auto colour = grouped.index({Slice(), Slice(), Slice(), Slice(3, Fdim)});
  const auto f = mlp_->forward(torch::cat({local, xyz, colour}, -1));  // [B, M, K, 128]
  const auto pooled = std::get<0>(f.max(2));
  return {proj_(pooled), centre_xyz};
}

Flow2ActNetImpl::Flow2ActNetImpl(const ModelConfig& config, int64_t vocab_size, int64_t backbone_dim)
    : config_(config) {
  const int64_t D = config.d_model;
  const int64_t C = static_cast<int64_t>(config.cameras.size());
  if (!config.image_tokens) {
    // no semantic tokens: neither encoder
  } else if (config.backbone == "scratch") {
    scratch_ = register_module("scratch", ScratchEncoder(config.scratch_channels, D));
  } else {
    feature_proj_ = register_module("feature_proj", nn::Linear(backbone_dim, D));
  }
  camera_embedding_ = register_parameter("camera_embedding", torch::randn({C, D}) * 0.02);
  point_encoder_ = register_module("point_encoder", PointEncoder(D));
  word_embedding_ = register_module("word_embedding", nn::Embedding(vocab_size, D));
  text_position_ = register_parameter("text_position", torch::randn({config.text_max_tokens, D}) * 0.02);
  FusionOptions text_options;
  text_options.kind = "attention";
  text_options.d_model = D;
  text_options.layers = config.text_layers;
  text_options.heads = config.fusion.heads;
  text_encoder_ = register_module("text_encoder", MakeFusion(text_options));
  history_proj_ = register_module("history_proj", nn::Linear(kPoseDim, D));
  history_index_ = register_parameter("history_index", torch::randn({config.history, D}) * 0.02);
  readout_ = register_parameter("readout", torch::randn({D}) * 0.02);
  time_mlp_ =
      register_module("time_mlp", nn::Sequential(nn::Linear(4 * kTimeFrequencies, D), nn::SiLU(), nn::Linear(D, D)));
  action_proj_ = register_module("action_proj", nn::Linear(kActionDim, D));
  fusion_ = register_module("fusion", MakeFusion(FusionOptionsFrom(config.fusion, D)));
  // The head also sees the noisy action itself: at t = 1 the target e - a is linear in z, which the head can then
  // pass through directly instead of carrying every noise coordinate through the fusion.
  // target_pointer adds the noisy action's offset from the pointer's target to the head's input.
  const int64_t pointer_inputs = config.target_pointer ? 3 : 0;
  velocity_head_ =
      register_module("velocity_head", Mlp(2 * D + kActionDim + pointer_inputs, config.head_hidden, kActionDim));
  binary_head_ = register_module("binary_head", Mlp(D, config.head_hidden, 2));
  if (config.target_pointer) {
    pointer_encoder_ = register_module("pointer_encoder", PointEncoder(D));
    FusionOptions pointer_options;
    pointer_options.kind = "attention";  // every token reads the instruction, and the instruction every token
    pointer_options.d_model = D;
    pointer_options.layers = 1;
    pointer_options.heads = config.fusion.heads;
    pointer_fusion_ = register_module("pointer_fusion", MakeFusion(pointer_options));
    pointer_score_ = register_module("pointer_score", nn::Linear(D, 1));
    if (config.pointer_query) {
      pointer_query_ = register_module("pointer_query", nn::Linear(D, D));
      pointer_key_ = register_module("pointer_key", nn::Linear(D, D));
    }
    pointer_offset_ = register_module("pointer_offset", Mlp(D, config.head_hidden, 3));
  }
}

torch::Tensor Flow2ActNetImpl::PointTarget(const torch::Tensor& points, const torch::Tensor& text,
                                           const torch::Tensor& history, const torch::Tensor& history_pos) {
  const int64_t B = points.size(0), T = text.size(1), H = history.size(1);
  // The global view: every point a candidate, whatever the noise (the crop centre is ignored).
  const PointGroups groups =
      GroupPoints(points, torch::zeros({B, 3}, points.options()), std::vector<double>(B, kGlobalRadius),
                  config_.pointer_tokens, config_.group_size);
  const auto [tokens, centres] = pointer_encoder_->forward(points, groups.centres, groups.groups);
  const int64_t M = tokens.size(1);
  const auto zeros3 = torch::zeros({B, T, 3}, points.options());
  const auto fused = pointer_fusion_->forward(
      torch::cat({tokens, text, history}, 1), torch::cat({centres, zeros3, history_pos}, 1),
      torch::cat({torch::ones({B, M}, points.options()), torch::zeros({B, T}, points.options()),
                  torch::ones({B, H}, points.options())},
                 1));
  const auto on_points = fused.index({Slice(), Slice(0, M)});  // [B, M, D]
  auto scores = pointer_score_(on_points).squeeze(-1);         // [B, M]
  if (pointer_query_) {
    // The query is the mean of the fused instruction and history tokens.
    const auto query = pointer_query_(fused.index({Slice(), Slice(M, torch::indexing::None)}).mean(1));  // [B, D]
    const auto keys = pointer_key_(on_points);                                                           // [B, M, D]
    scores = scores + (keys * query.unsqueeze(1)).sum(-1) / std::sqrt(static_cast<double>(keys.size(-1)));
  }
  const auto weights = torch::softmax(scores, 1);                            // [B, M]
  const auto pointed = (weights.unsqueeze(-1) * centres).sum(1);             // [B, 3]
  const auto pointed_features = (weights.unsqueeze(-1) * on_points).sum(1);  // [B, D]
  return pointed + pointer_offset_->forward(pointed_features);
}

torch::Tensor Flow2ActNetImpl::TimeEmbedding(const torch::Tensor& r, const torch::Tensor& t) {
  // MeanFlow's official networks see (t, t - r); sinusoids of both. The frequencies stop at 30 (not the
  // diffusion-style 1000): the MeanFlow target contains du/dt, and a sin(1000 t) feature makes that derivative
  // O(1000) at initialisation, so the regression target is noise for most of training.
  const auto freqs = torch::exp(torch::linspace(0, std::log(30.0), kTimeFrequencies, t.options()));
  auto features = [&](const torch::Tensor& s) {
    const auto arg = s.unsqueeze(-1) * freqs;
    return torch::cat({torch::sin(arg), torch::cos(arg)}, -1);
  };
  return time_mlp_->forward(torch::cat({features(t), features(t - r)}, -1));
}

Context Flow2ActNetImpl::EncodeContext(const Batch& batch, const torch::Tensor& features) {
  const int64_t B = batch.history.size(0);
  const int64_t C = static_cast<int64_t>(config_.cameras.size());
  torch::Tensor semantic;  // [B, C * P, D]
  Batch without_images;    // image_tokens off: no patch positions either
  const Batch* patches = &batch;
  if (!config_.image_tokens) {
    semantic = torch::zeros({B, C, 0, config_.d_model}, batch.history.options());
    without_images.patch_pos = batch.patch_pos.index({Slice(), Slice(0, 0)});
    without_images.patch_has = batch.patch_has.index({Slice(), Slice(0, 0)});
    patches = &without_images;
  } else if (scratch_) {
    const auto images = batch.rgb.flatten(0, 1);  // [B*C, 3, S, S]
    semantic = scratch_->forward(images).view({B, C, -1, config_.d_model});
  } else {
    if (!features.defined())
      throw std::invalid_argument("Flow2ActNet: backbone '" + config_.backbone + "' needs features");
    semantic = feature_proj_(features.flatten(3).transpose(2, 3));  // [B, C, P, D]
  }
  semantic = (semantic + camera_embedding_.view({1, C, 1, -1})).flatten(1, 2);

  const auto zeros3 = [&](int64_t n) { return torch::zeros({B, n, 3}, semantic.options()); };
  const auto none = [&](int64_t n) { return torch::zeros({B, n}, semantic.options()); };
  const int64_t T = batch.text.size(1);
  auto text = word_embedding_(batch.text) + text_position_.index({Slice(0, T)});
  text = text_encoder_->forward(text, zeros3(T), none(T));
  const int64_t H = batch.history.size(1);
  const auto history = history_proj_(batch.history) + history_index_.index({Slice(0, H)});
  const auto readout = readout_.view({1, 1, -1}).expand({B, 1, config_.d_model});

  Context c;
  c.semantic = semantic.size(1);
  c.tokens = torch::cat({semantic, text, history, readout}, 1);
  c.positions =
      torch::cat({patches->patch_pos, zeros3(T), batch.history.index({Slice(), Slice(), Slice(0, 3)}), zeros3(1)}, 1);
  c.has = torch::cat({patches->patch_has, none(T), torch::ones({B, H}, semantic.options()), none(1)}, 1);
  c.points = batch.points;
  if (config_.target_pointer)
    c.target = PointTarget(batch.points, text, history, batch.history.index({Slice(), Slice(), Slice(0, 3)}));
  return c;
}

VelocityOutput Flow2ActNetImpl::Velocity(const Context& context, const torch::Tensor& z, const torch::Tensor& r,
                                         const torch::Tensor& t, const std::vector<double>& radii) {
  const int64_t B = z.size(0);
  const auto position = z.index({Slice(), Slice(0, 3)});
  const PointGroups groups = GroupPoints(context.points, position, radii, config_.geo_tokens, config_.group_size);
  auto [geo, geo_pos] = point_encoder_->forward(context.points, groups.centres, groups.groups);

  const auto time = TimeEmbedding(r, t);                      // [B, D]
  const auto action = (action_proj_(z) + time).unsqueeze(1);  // [B, 1, D]
  const int64_t S = context.semantic;
  const auto rest = [&](const torch::Tensor& x) { return x.index({Slice(), Slice(S, torch::indexing::None)}); };
  const auto head = [&](const torch::Tensor& x) { return x.index({Slice(), Slice(0, S)}); };
  const auto tokens = torch::cat({head(context.tokens), geo, rest(context.tokens), action}, 1);
  auto positions = torch::cat({head(context.positions), geo_pos, rest(context.positions), position.unsqueeze(1)}, 1);
  // relative_spatial: every spatial term is of the offset from where the noisy action is (smooth in z, so the
  // MeanFlow JVP sees it; only the crop is piecewise constant).
  if (config_.relative_spatial) positions = positions - position.unsqueeze(1);
  const auto ones = torch::ones({B, geo.size(1)}, z.options());
  const auto has = torch::cat({head(context.has), ones, rest(context.has), torch::ones({B, 1}, z.options())}, 1);

  const auto fused = fusion_->forward(tokens, positions, has);
  const int64_t L = fused.size(1);
  VelocityOutput out;
  std::vector<torch::Tensor> head_inputs{fused.select(1, L - 1), time, z};
  // target_pointer: the noisy action's offset from the pointer's target, detached (model.h).
  const torch::Tensor from_target = context.target.defined() ? position - context.target.detach() : torch::Tensor();
  if (from_target.defined()) head_inputs.push_back(from_target);
  out.u = velocity_head_->forward(torch::cat(head_inputs, -1));
  if (config_.pointer_residual) {
    // The straight path from the target to the noise has velocity (z - target) / t at every (r, t), so the head
    // learns only a correction, at any number of steps. Below t = 0.05 the factor stops growing (every sampler up
    // to 20 steps evaluates at t >= 0.05), so a pointer off by d costs the head at most 20 d near the data.
    const auto rate = 1.0 / torch::clamp_min(t, kPointerResidualMinTime).unsqueeze(-1);
    const auto prior = from_target * rate;
    out.u = out.u + torch::cat({prior, torch::zeros({B, kActionDim - 3}, z.options())}, -1);
  }
  return out;
}

torch::Tensor Flow2ActNetImpl::ObservationLogits(const Context& context) {
  const auto fused = fusion_->forward(context.tokens, context.positions, context.has);
  return binary_head_->forward(fused.select(1, fused.size(1) - 1));
}

}  // namespace mjbench::flow2act
