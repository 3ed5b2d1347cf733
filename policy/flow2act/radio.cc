#include "policy/flow2act/radio.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "policy/flow2act/safetensors.h"

namespace mjbench::flow2act {
namespace {

// OpenAI CLIP's normalisation, RADIO's default input conditioner (the checkpoint stores it too).
constexpr double kClipMean[3] = {0.48145466, 0.4578275, 0.40821073};
constexpr double kClipStd[3] = {0.26862954, 0.26130258, 0.27577711};

std::string Shape(const torch::Tensor& t) {
  std::string out = "[";
  for (int64_t i = 0; i < t.dim(); ++i) {
    if (i) out += ", ";
    out += std::to_string(t.size(i));
  }
  return out + "]";
}

std::string Join(const std::vector<int64_t>& values) {
  std::string out;
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) out += ",";
    out += std::to_string(values[i]);
  }
  return out;
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("RadioOptions: " + what);
}

// ----- metadata ("radio.*" entries written by scripts/convert_radio.py) -------------------------

[[noreturn]] void MetadataError(const std::string& path, const std::string& key, const std::string& what) {
  throw std::runtime_error("RADIO weights '" + path + "': metadata '" + key + "' " + what);
}

int64_t ParseInt(const std::string& path, const std::string& key, const std::string& text) {
  int64_t value = 0;
  const char* last = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), last, value);
  if (ec != std::errc() || ptr != last) MetadataError(path, key, "= '" + text + "' is not an integer");
  return value;
}

bool ParseBool(const std::string& path, const std::string& key, const std::string& text) {
  if (text == "true" || text == "1") return true;
  if (text == "false" || text == "0") return false;
  MetadataError(path, key, "= '" + text + "' is not true/false");
}

double ParseDouble(const std::string& path, const std::string& key, const std::string& text) {
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  double value = 0;
  in >> value;
  if (!in || !in.eof() || !std::isfinite(value)) {
    MetadataError(path, key, "= '" + text + "' is not a number");
  }
  return value;
}

std::vector<int64_t> ParseList(const std::string& path, const std::string& key, const std::string& text) {
  std::vector<int64_t> out;
  if (text.empty()) return out;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    out.push_back(ParseInt(path, key, text.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// Applies every "radio.*" entry present in `metadata` to `options`; returns the keys it found.
std::set<std::string> ApplyMetadata(const std::map<std::string, std::string>& metadata, const std::string& path,
                                    RadioOptions& options) {
  std::set<std::string> found;
  const auto get = [&](const char* key, const std::function<void(const std::string&)>& set) {
    const auto it = metadata.find(key);
    if (it == metadata.end()) return;
    set(it->second);
    found.insert(key);
  };
  const auto integer = [&](const char* key, int64_t& field) {
    get(key, [&](const std::string& v) { field = ParseInt(path, key, v); });
  };
  integer("radio.patch_size", options.patch_size);
  integer("radio.dim", options.dim);
  integer("radio.depth", options.depth);
  integer("radio.heads", options.heads);
  integer("radio.mlp_ratio", options.mlp_ratio);
  integer("radio.num_cls_tokens", options.num_cls_tokens);
  integer("radio.num_registers", options.num_registers);
  integer("radio.max_grid", options.max_grid);
  get("radio.summary_idxs",
      [&](const std::string& v) { options.summary_idxs = ParseList(path, "radio.summary_idxs", v); });
  get("radio.final_norm", [&](const std::string& v) { options.final_norm = ParseBool(path, "radio.final_norm", v); });
  get("radio.layer_norm_eps",
      [&](const std::string& v) { options.layer_norm_eps = ParseDouble(path, "radio.layer_norm_eps", v); });
  get("radio.cpe_align_corners",
      [&](const std::string& v) { options.cpe_align_corners = ParseBool(path, "radio.cpe_align_corners", v); });
  get("radio.feature_normalizer",
      [&](const std::string& v) { options.feature_normalizer = ParseBool(path, "radio.feature_normalizer", v); });
  return found;
}

constexpr const char* kMetadataKeys[] = {
    "radio.patch_size",
    "radio.dim",
    "radio.depth",
    "radio.heads",
    "radio.mlp_ratio",
    "radio.num_cls_tokens",
    "radio.num_registers",
    "radio.max_grid",
    "radio.summary_idxs",
    "radio.final_norm",
    "radio.layer_norm_eps",
    "radio.cpe_align_corners",
    "radio.feature_normalizer",
};

void InitLinear(torch::nn::Linear& linear) {
  torch::NoGradGuard no_grad;
  linear->weight.normal_(0.0, 0.02);
  if (linear->bias.defined()) linear->bias.zero_();
}

}  // namespace

void RadioOptions::Validate() const {
  Require(patch_size > 0, "patch_size " + std::to_string(patch_size) + " must be positive");
  Require(dim > 0, "dim " + std::to_string(dim) + " must be positive");
  Require(depth >= 0, "depth " + std::to_string(depth) + " must be >= 0");
  Require(heads > 0 && dim % heads == 0,
          "heads " + std::to_string(heads) + " must be positive and divide dim " + std::to_string(dim));
  Require(mlp_ratio > 0, "mlp_ratio " + std::to_string(mlp_ratio) + " must be positive");
  Require(num_cls_tokens > 0, "num_cls_tokens " + std::to_string(num_cls_tokens) + " must be positive");
  Require(num_registers >= 0, "num_registers " + std::to_string(num_registers) + " must be >= 0");
  Require(max_grid > 0, "max_grid " + std::to_string(max_grid) + " must be positive");
  Require(!summary_idxs.empty(), "summary_idxs must not be empty");
  for (const int64_t i : summary_idxs) {
    Require(i >= 0 && i < num_cls_tokens, "summary_idxs entry " + std::to_string(i) + " outside [0, num_cls_tokens " +
                                              std::to_string(num_cls_tokens) + ")");
  }
  Require(layer_norm_eps > 0, "layer_norm_eps must be positive");
}

RadioOptions ReadRadioOptions(const std::string& safetensors_path) {
  const SafetensorsHeader header = ReadSafetensorsHeader(safetensors_path);
  RadioOptions options;
  const std::set<std::string> found = ApplyMetadata(header.metadata, safetensors_path, options);
  for (const char* key : kMetadataKeys) {
    if (!found.count(key)) {
      MetadataError(safetensors_path, key, "is missing (was the file written by scripts/convert_radio.py?)");
    }
  }
  try {
    options.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("RADIO weights '" + safetensors_path + "': " + e.what());
  }
  return options;
}

namespace radio_detail {

InputConditionerImpl::InputConditionerImpl() {
  norm_mean = register_buffer(
      "norm_mean",
      torch::tensor({kClipMean[0], kClipMean[1], kClipMean[2]}, torch::dtype(torch::kFloat32)).view({3, 1, 1}));
  norm_std = register_buffer(
      "norm_std",
      torch::tensor({kClipStd[0], kClipStd[1], kClipStd[2]}, torch::dtype(torch::kFloat32)).view({3, 1, 1}));
}

torch::Tensor InputConditionerImpl::forward(const torch::Tensor& x) { return (x - norm_mean) / norm_std; }

ClsTokenImpl::ClsTokenImpl(int64_t count, int64_t dim) {
  token = register_parameter("token", torch::randn({count, dim}) / std::sqrt(double(dim)));
}

PatchGeneratorImpl::PatchGeneratorImpl(const RadioOptions& options)
    : patch_size_(options.patch_size),
      dim_(options.dim),
      max_grid_(options.max_grid),
      align_corners_(options.cpe_align_corners) {
  embedder = register_module(
      "embedder", torch::nn::Linear(torch::nn::LinearOptions(3 * patch_size_ * patch_size_, dim_).bias(false)));
  InitLinear(embedder);
  pos_embed = register_parameter("pos_embed", torch::randn({1, max_grid_ * max_grid_, dim_}) / std::sqrt(double(dim_)));
  cls_token = register_module("cls_token", ClsToken(options.num_skip(), dim_));
}

torch::Tensor PatchGeneratorImpl::PositionEmbedding(int64_t rows, int64_t cols) const {
  if (rows == max_grid_ && cols == max_grid_) return pos_embed;
  // [1, M*M, D] -> [1, D, M, M]; resize to the square max(rows, cols), keep the top-left window.
  torch::Tensor grid = pos_embed.reshape({1, max_grid_, max_grid_, dim_}).permute({0, 3, 1, 2});
  const int64_t side = std::max(rows, cols);
  if (side != max_grid_) {
    namespace F = torch::nn::functional;
    grid = F::interpolate(grid, F::InterpolateFuncOptions()
                                    .size(std::vector<int64_t>{side, side})
                                    .mode(torch::kBilinear)
                                    .align_corners(align_corners_));
  }
  grid = grid.slice(2, 0, rows).slice(3, 0, cols);
  return grid.flatten(2).permute({0, 2, 1});
}

torch::Tensor PatchGeneratorImpl::forward(const torch::Tensor& x) {
  const int64_t b = x.size(0);
  const int64_t rows = x.size(2) / patch_size_;
  const int64_t cols = x.size(3) / patch_size_;
  const int64_t p = patch_size_;
  // [B, 3, rows*p, cols*p] -> [B, rows*cols, 3*p*p], each patch flattened as (c, y, x).
  torch::Tensor patches =
      x.reshape({b, 3, rows, p, cols, p}).permute({0, 2, 4, 1, 3, 5}).reshape({b, rows * cols, 3 * p * p});
  torch::Tensor tokens = embedder(patches) + PositionEmbedding(rows, cols);
  torch::Tensor prefix = cls_token->token.unsqueeze(0).expand({b, -1, -1});
  return torch::cat({prefix, tokens}, 1);
}

AttentionImpl::AttentionImpl(int64_t dim, int64_t heads) : heads_(heads) {
  qkv = register_module("qkv", torch::nn::Linear(dim, 3 * dim));
  proj = register_module("proj", torch::nn::Linear(dim, dim));
  InitLinear(qkv);
  InitLinear(proj);
}

torch::Tensor AttentionImpl::forward(const torch::Tensor& x) {
  const int64_t b = x.size(0), n = x.size(1), c = x.size(2);
  const int64_t head_dim = c / heads_;
  // [B, N, 3C] -> [3, B, heads, N, head_dim]
  torch::Tensor packed = qkv(x).reshape({b, n, 3, heads_, head_dim}).permute({2, 0, 3, 1, 4});
  torch::Tensor q = packed[0] * (1.0 / std::sqrt(double(head_dim)));
  torch::Tensor k = packed[1];
  torch::Tensor v = packed[2];
  torch::Tensor weights = torch::softmax(torch::matmul(q, k.transpose(-2, -1)), -1);
  torch::Tensor out = torch::matmul(weights, v).transpose(1, 2).reshape({b, n, c});
  return proj(out);
}

MlpImpl::MlpImpl(int64_t dim, int64_t hidden) {
  fc1 = register_module("fc1", torch::nn::Linear(dim, hidden));
  fc2 = register_module("fc2", torch::nn::Linear(hidden, dim));
  InitLinear(fc1);
  InitLinear(fc2);
}

torch::Tensor MlpImpl::forward(const torch::Tensor& x) { return fc2(torch::gelu(fc1(x))); }

BlockImpl::BlockImpl(const RadioOptions& options) {
  const auto ln = torch::nn::LayerNormOptions({options.dim}).eps(options.layer_norm_eps);
  norm1 = register_module("norm1", torch::nn::LayerNorm(ln));
  attn = register_module("attn", Attention(options.dim, options.heads));
  norm2 = register_module("norm2", torch::nn::LayerNorm(ln));
  mlp = register_module("mlp", Mlp(options.dim, options.dim * options.mlp_ratio));
}

torch::Tensor BlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor h = x + attn(norm1(x));
  return h + mlp(norm2(h));
}

FeatureNormalizerImpl::FeatureNormalizerImpl(int64_t dim) {
  mean = register_buffer("mean", torch::zeros({dim}));
  tx = register_buffer("tx", torch::eye(dim));
}

torch::Tensor FeatureNormalizerImpl::forward(const torch::Tensor& x) { return torch::matmul(x - mean, tx.t()); }

}  // namespace radio_detail

RadioVitImpl::RadioVitImpl(RadioOptions options) : options_(std::move(options)) {
  options_.Validate();
  input_conditioner = register_module("input_conditioner", radio_detail::InputConditioner());
  patch_generator = register_module("patch_generator", radio_detail::PatchGenerator(options_));
  blocks = register_module("blocks", torch::nn::ModuleList());
  for (int64_t i = 0; i < options_.depth; ++i) blocks->push_back(radio_detail::Block(options_));
  if (options_.final_norm) {
    norm = register_module(
        "norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({options_.dim}).eps(options_.layer_norm_eps)));
  }
  if (options_.feature_normalizer) {
    feature_normalizer = register_module("feature_normalizer", radio_detail::FeatureNormalizer(options_.dim));
  }
  summary_idxs = register_buffer("summary_idxs", torch::tensor(options_.summary_idxs, torch::dtype(torch::kInt64)));
}

void RadioVitImpl::CheckImages(const torch::Tensor& images) const {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument("RadioVit: images " + Shape(images) + ": " + what);
  };
  if (!images.defined()) throw std::invalid_argument("RadioVit: images undefined");
  if (images.dim() != 4 || images.size(1) != 3) fail("expected [Bt, 3, H, W]");
  if (!images.is_floating_point()) fail("expected a floating dtype (RGB in [0, 1])");
  const int64_t h = images.size(2), w = images.size(3), p = options_.patch_size;
  if (h <= 0 || w <= 0 || h % p != 0 || w % p != 0) {
    fail("size " + std::to_string(h) + "x" + std::to_string(w) +
         " (HxW) must be positive multiples of the patch size " + std::to_string(p));
  }
}

torch::Tensor RadioVitImpl::Embed(const torch::Tensor& images) {
  CheckImages(images);
  const torch::Tensor x = images.to(patch_generator->pos_embed.options());
  return patch_generator(input_conditioner(x));
}

torch::Tensor RadioVitImpl::Tokens(const torch::Tensor& images) {
  torch::Tensor x = Embed(images);
  for (const auto& block : *blocks) x = block->as<radio_detail::Block>()->forward(x);
  if (norm) x = norm(x);
  return x;
}

RadioOutput RadioVitImpl::Encode(const torch::Tensor& images) {
  const torch::Tensor tokens = Tokens(images);
  const int64_t b = tokens.size(0);
  const int64_t rows = images.size(2) / options_.patch_size;
  const int64_t cols = images.size(3) / options_.patch_size;
  RadioOutput out;
  out.summary = tokens.index_select(1, summary_idxs).reshape({b, -1});
  torch::Tensor patches = tokens.slice(1, options_.num_skip());
  if (feature_normalizer) patches = feature_normalizer(patches);
  out.features = patches.reshape({b, rows, cols, options_.dim}).permute({0, 3, 1, 2}).contiguous();
  return out;
}

torch::Tensor RadioVitImpl::forward(const torch::Tensor& images) { return Encode(images).features; }

torch::Tensor RadioVitImpl::summary(const torch::Tensor& images) { return Encode(images).summary; }

std::map<std::string, torch::Tensor> RadioStateDict(const RadioVit& model) {
  std::map<std::string, torch::Tensor> out;
  for (const auto& item : model->named_parameters(/*recurse=*/true)) out[item.key()] = item.value();
  for (const auto& item : model->named_buffers(/*recurse=*/true)) out[item.key()] = item.value();
  return out;
}

void LoadRadioWeights(RadioVit& model, const std::string& safetensors_path) {
  std::map<std::string, std::string> metadata;
  const std::map<std::string, torch::Tensor> file = ReadSafetensors(safetensors_path, &metadata);
  const std::string where = "RADIO weights '" + safetensors_path + "': ";

  // Options the shapes cannot reveal (final norm, eps, CPE convention...) must agree with the
  // file's metadata where it has any.
  RadioOptions from_file = model->options();
  const std::set<std::string> found = ApplyMetadata(metadata, safetensors_path, from_file);
  const RadioOptions& mine = model->options();
  const auto check = [&](const char* key, bool same, const std::string& file_value, const std::string& model_value) {
    if (found.count(key) && !same) {
      throw std::runtime_error(where + "metadata " + key + " = " + file_value + " but the model has " + model_value +
                               " (build it from ReadRadioOptions(path))");
    }
  };
  const auto b2s = [](bool v) { return std::string(v ? "true" : "false"); };
  check("radio.final_norm", from_file.final_norm == mine.final_norm, b2s(from_file.final_norm), b2s(mine.final_norm));
  check("radio.cpe_align_corners", from_file.cpe_align_corners == mine.cpe_align_corners,
        b2s(from_file.cpe_align_corners), b2s(mine.cpe_align_corners));
  check("radio.layer_norm_eps",
        std::abs(from_file.layer_norm_eps - mine.layer_norm_eps) <= 1e-12 * mine.layer_norm_eps + 1e-15,
        std::to_string(from_file.layer_norm_eps), std::to_string(mine.layer_norm_eps));
  check("radio.feature_normalizer", from_file.feature_normalizer == mine.feature_normalizer,
        b2s(from_file.feature_normalizer), b2s(mine.feature_normalizer));
  check("radio.heads", from_file.heads == mine.heads, std::to_string(from_file.heads), std::to_string(mine.heads));
  check("radio.num_cls_tokens", from_file.num_cls_tokens == mine.num_cls_tokens,
        std::to_string(from_file.num_cls_tokens), std::to_string(mine.num_cls_tokens));
  check("radio.num_registers", from_file.num_registers == mine.num_registers, std::to_string(from_file.num_registers),
        std::to_string(mine.num_registers));

  // Every check before any copy, so that a failed load leaves the model as it was.
  const std::map<std::string, torch::Tensor> expected = RadioStateDict(model);
  for (const auto& [key, target] : expected) {
    const auto it = file.find(key);
    if (it == file.end()) {
      throw std::runtime_error(where + "missing key '" + key + "' (expected shape " + Shape(target) + ", found none)");
    }
    const torch::Tensor& source = it->second;
    if (source.sizes() != target.sizes()) {
      throw std::runtime_error(where + "key '" + key + "': expected shape " + Shape(target) + ", found " +
                               Shape(source));
    }
    if (target.is_floating_point() != source.is_floating_point() || source.scalar_type() == torch::kBool) {
      throw std::runtime_error(where + "key '" + key + "' (shape " + Shape(source) + "): expected " +
                               (target.is_floating_point() ? "a floating" : "an integer") + " dtype, found " +
                               SafetensorsDtypeName(source.scalar_type()));
    }
  }
  for (const auto& [key, source] : file) {
    if (!expected.count(key)) {
      throw std::runtime_error(where + "unexpected key '" + key + "' (shape " + Shape(source) +
                               ", expected none: not a parameter or buffer of this RadioVit)");
    }
  }
  const torch::Tensor idxs = file.at("summary_idxs").to(torch::kInt64);
  const std::vector<int64_t> values(idxs.data_ptr<int64_t>(), idxs.data_ptr<int64_t>() + idxs.numel());
  if (values != mine.summary_idxs) {
    throw std::runtime_error(where + "key 'summary_idxs': expected values [" + Join(mine.summary_idxs) + "], found [" +
                             Join(values) + "] (build the model from ReadRadioOptions(path))");
  }

  torch::NoGradGuard no_grad;
  for (const auto& [key, target] : expected) {
    torch::Tensor t = target;  // shares storage with the module's tensor
    t.copy_(file.at(key).to(target.scalar_type()));
  }
}

std::map<std::string, std::string> RadioMetadata(const RadioOptions& o) {
  std::string idxs;
  for (size_t i = 0; i < o.summary_idxs.size(); ++i) {
    if (i) idxs += ',';
    idxs += std::to_string(o.summary_idxs[i]);
  }
  char eps[32];
  const auto end = std::to_chars(eps, eps + sizeof(eps), o.layer_norm_eps).ptr;  // shortest exact form
  const auto flag = [](bool b) { return std::string(b ? "true" : "false"); };
  return {{"radio.patch_size", std::to_string(o.patch_size)},
          {"radio.dim", std::to_string(o.dim)},
          {"radio.depth", std::to_string(o.depth)},
          {"radio.heads", std::to_string(o.heads)},
          {"radio.mlp_ratio", std::to_string(o.mlp_ratio)},
          {"radio.num_cls_tokens", std::to_string(o.num_cls_tokens)},
          {"radio.num_registers", std::to_string(o.num_registers)},
          {"radio.max_grid", std::to_string(o.max_grid)},
          {"radio.summary_idxs", idxs},
          {"radio.final_norm", flag(o.final_norm)},
          {"radio.layer_norm_eps", std::string(eps, end)},
          {"radio.cpe_align_corners", flag(o.cpe_align_corners)},
          {"radio.feature_normalizer", flag(o.feature_normalizer)}};
}

void SaveRadioWeights(const RadioVit& model, const std::string& safetensors_path) {
  WriteSafetensors(safetensors_path, RadioStateDict(model), RadioMetadata(model->options()));
}

}  // namespace mjbench::flow2act
