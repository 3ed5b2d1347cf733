// RADIOv2.5's vision transformer (Flow2Act Section III-C, the agglomerative backbone Phi_agg of
// Eq. 7), re-created in libtorch so that it loads NVIDIA's weights converted to safetensors by
// scripts/convert_radio.py (docs/radio.md: how to get them, the key names, the licence).
//
// Structure, as NVlabs/RADIO builds it around timm's VisionTransformer with CPE enabled:
//   input conditioner   x = (image - mean) / std, image RGB in [0, 1] (OpenAI CLIP mean/std)
//   patch generator     16x16x3 patches flattened channel-major (c, y, x), a bias-free linear
//                       embedder, plus the CPE position embedding: stored at a max_grid x max_grid
//                       grid (2048 px / 16), used as-is at that grid, else bilinearly resized
//                       (align_corners=false) to the square max(rows, cols) and cropped to the top-
//                       left rows x cols; then num_cls_tokens CLS tokens (one per teacher) and
//                       num_registers register tokens are prepended
//   depth timm blocks   x += attn(LN1(x)); x += mlp(LN2(x)); LayerNorm eps 1e-6, qkv with bias,
//                       exact-erf GELU (LayerScale, if a checkpoint has it, is folded by the converter)
//   final norm          RADIO replaces timm's final LayerNorm by Identity unless the training run
//                       set model_norm; final_norm says which (the converter records it)
//   outputs             summary = the CLS tokens at summary_idxs, concatenated (RADIOv2.5-B: 3 of its
//                       4 teachers have a summary, SAM has none -> 3 x 768 = 2304); patch features =
//                       the tokens after the CLS and register tokens, as a [dim, rows, cols] map,
//                       optionally through RADIO's feature normalizer ((f - mean) tx^T, PHI-S), which
//                       later checkpoints may carry (the converter exports it when it is not identity).
// Evaluation-only CPE: RADIO's random position-embedding crops during its own training are not
// reproduced (the policy uses the backbone frozen). fp32 throughout.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mjbench::flow2act {

// Defaults: RADIOv2.5-B (timm vit_base_patch16_224; cpe_max_size 2048; teachers DFN CLIP, SigLIP,
// DINOv2, SAM with cls_token_per_teacher; register_multiple 8 -> 8 - 4 % 8 = 4 registers).
struct RadioOptions {
  int64_t patch_size = 16;
  int64_t dim = 768;
  int64_t depth = 12;
  int64_t heads = 12;
  int64_t mlp_ratio = 4;
  int64_t num_cls_tokens = 4;                     // CLS tokens in the checkpoint (one per teacher)
  int64_t num_registers = 4;                      // register tokens after them (dropped from every output)
  int64_t max_grid = 128;                         // the CPE grid stored in the checkpoint: 2048 / patch_size
  std::vector<int64_t> summary_idxs = {0, 1, 2};  // CLS tokens forming the summary, in order
  bool final_norm = false;                        // a LayerNorm after the last block
  double layer_norm_eps = 1e-6;
  // CPE resize convention: current RADIO code uses false; releases before mid-2024 used true.
  bool cpe_align_corners = false;
  bool feature_normalizer = false;  // apply (f - mean) tx^T to the patch features

  // Throws std::invalid_argument naming the first bad value (dim % heads, indices out of range...).
  void Validate() const;
  int64_t num_skip() const { return num_cls_tokens + num_registers; }
  int64_t summary_dim() const { return static_cast<int64_t>(summary_idxs.size()) * dim; }
};

// The options a converted file was written for (scripts/convert_radio.py stores them in the
// safetensors metadata under "radio.*"). Throws std::runtime_error naming the file and the first
// missing or malformed entry.
RadioOptions ReadRadioOptions(const std::string& safetensors_path);
// The metadata ReadRadioOptions reads back ("radio.dim" -> "768", ...).
std::map<std::string, std::string> RadioMetadata(const RadioOptions& options);

struct RadioOutput {
  torch::Tensor summary;   // [Bt, summary_idxs.size() * dim]
  torch::Tensor features;  // [Bt, dim, H / patch, W / patch]
};

namespace radio_detail {

// Submodules, public only so that the module tree (and so the key names) is visible here.
class InputConditionerImpl : public torch::nn::Module {
 public:
  InputConditionerImpl();
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor norm_mean, norm_std;  // buffers [3, 1, 1]
};
TORCH_MODULE(InputConditioner);

class ClsTokenImpl : public torch::nn::Module {
 public:
  ClsTokenImpl(int64_t count, int64_t dim);
  torch::Tensor token;  // parameter [num_cls_tokens + num_registers, dim]
};
TORCH_MODULE(ClsToken);

class PatchGeneratorImpl : public torch::nn::Module {
 public:
  explicit PatchGeneratorImpl(const RadioOptions& options);
  // [Bt, 3, H, W] conditioned image -> [Bt, num_skip + rows * cols, dim] tokens.
  torch::Tensor forward(const torch::Tensor& x);
  // The position embedding for a rows x cols grid: [1, rows * cols, dim], row-major.
  torch::Tensor PositionEmbedding(int64_t rows, int64_t cols) const;

  torch::nn::Linear embedder{nullptr};
  torch::Tensor pos_embed;  // parameter [1, max_grid^2, dim]
  ClsToken cls_token{nullptr};

 private:
  int64_t patch_size_, dim_, max_grid_;
  bool align_corners_;
};
TORCH_MODULE(PatchGenerator);

class AttentionImpl : public torch::nn::Module {
 public:
  AttentionImpl(int64_t dim, int64_t heads);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear qkv{nullptr}, proj{nullptr};

 private:
  int64_t heads_;
};
TORCH_MODULE(Attention);

class MlpImpl : public torch::nn::Module {
 public:
  MlpImpl(int64_t dim, int64_t hidden);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::Linear fc1{nullptr}, fc2{nullptr};
};
TORCH_MODULE(Mlp);

class BlockImpl : public torch::nn::Module {
 public:
  explicit BlockImpl(const RadioOptions& options);
  torch::Tensor forward(const torch::Tensor& x);
  torch::nn::LayerNorm norm1{nullptr}, norm2{nullptr};
  Attention attn{nullptr};
  Mlp mlp{nullptr};
};
TORCH_MODULE(Block);

class FeatureNormalizerImpl : public torch::nn::Module {
 public:
  explicit FeatureNormalizerImpl(int64_t dim);
  torch::Tensor forward(const torch::Tensor& x);  // [..., dim]
  torch::Tensor mean, tx;                         // buffers [dim], [dim, dim] (zeros, identity)
};
TORCH_MODULE(FeatureNormalizer);

}  // namespace radio_detail

class RadioVitImpl : public torch::nn::Module {
 public:
  // Random initialisation (timm's: N(0, 0.02) linear weights, zero biases, N(0, dim^-1/2) position
  // embedding and tokens); LoadRadioWeights replaces every value.
  explicit RadioVitImpl(RadioOptions options = {});

  // images [Bt, 3, H, W], floating, RGB in [0, 1], H and W positive multiples of patch_size (else
  // std::invalid_argument naming the size) -> patch features [Bt, dim, H / patch, W / patch].
  torch::Tensor forward(const torch::Tensor& images);
  // -> [Bt, summary_idxs.size() * dim].
  torch::Tensor summary(const torch::Tensor& images);
  // Both from one pass.
  RadioOutput Encode(const torch::Tensor& images);
  // Every token after the blocks (and the final norm): [Bt, num_skip + rows * cols, dim].
  torch::Tensor Tokens(const torch::Tensor& images);
  // The tokens entering the first block (conditioning, patch embedding, position embedding,
  // CLS/register tokens): [Bt, num_skip + rows * cols, dim].
  torch::Tensor Embed(const torch::Tensor& images);

  const RadioOptions& options() const { return options_; }

  radio_detail::InputConditioner input_conditioner{nullptr};
  radio_detail::PatchGenerator patch_generator{nullptr};
  torch::nn::ModuleList blocks{nullptr};
  torch::nn::LayerNorm norm{nullptr};                           // null unless options.final_norm
  radio_detail::FeatureNormalizer feature_normalizer{nullptr};  // null unless options.feature_normalizer
  torch::Tensor summary_idxs;                                   // buffer, int64 [summary_idxs.size()]

 private:
  void CheckImages(const torch::Tensor& images) const;
  RadioOptions options_;
};
TORCH_MODULE(RadioVit);

// Every parameter and buffer of `model` by its key (the names documented in docs/radio.md, e.g.
// "patch_generator.pos_embed", "blocks.3.attn.qkv.weight").
std::map<std::string, torch::Tensor> RadioStateDict(const RadioVit& model);

// Loads strictly: every parameter and buffer must be in the file with the exact shape, and the
// file may hold nothing else. A missing key, a wrong shape, an unexpected key, a non-floating
// tensor for a floating parameter (or the reverse) or summary_idxs out of range throws
// std::runtime_error with one line naming the key and the expected and found shapes; nothing is
// copied then. Floating tensors of any precision (F32, F16, BF16, F64) are converted to fp32.
// A file's "radio.*" metadata, when present, must agree with model->options().
void LoadRadioWeights(RadioVit& model, const std::string& safetensors_path);
// Writes every tensor of `model` and its options as metadata: a file LoadRadioWeights accepts.
void SaveRadioWeights(const RadioVit& model, const std::string& safetensors_path);

}  // namespace mjbench::flow2act
