#include "policy/flow2act/ssd.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace mjbench::flow2act {
namespace {

std::string Shape(const torch::Tensor& t) {
  std::ostringstream out;
  out << t.sizes();
  return out.str();
}

[[noreturn]] void Fail(const std::string& message) { throw std::invalid_argument(message); }

void CheckScanInputs(const char* who, const torch::Tensor& x, const torch::Tensor& dt, const torch::Tensor& A,
                     const torch::Tensor& B, const torch::Tensor& C) {
  const std::string name(who);
  if (x.dim() != 4) Fail(name + ": x must be [Bt,L,H,P], got " + Shape(x));
  const int64_t bt = x.size(0), l = x.size(1), h = x.size(2);
  if (dt.dim() != 3 || dt.size(0) != bt || dt.size(1) != l || dt.size(2) != h) {
    Fail(name + ": dt must be [Bt,L,H] = " + Shape(x.sum(-1)) + ", got " + Shape(dt));
  }
  if (A.dim() != 1 || A.size(0) != h) Fail(name + ": A must be [H], got " + Shape(A));
  if (B.dim() != 3 || B.size(0) != bt || B.size(1) != l) {
    Fail(name + ": B must be [Bt,L,N], got " + Shape(B));
  }
  if (C.sizes() != B.sizes()) {
    Fail(name + ": C must have B's shape " + Shape(B) + ", got " + Shape(C));
  }
}

// a [..., T] -> [..., T, T] with out[..., i, j] = sum_{j < k <= i} a_k for j <= i and -inf above
// the diagonal (so exp() gives the lower-triangular decay matrix). The masked cumsum avoids the
// cancellation of cumsum differences; the -inf goes in before exp so no inf * 0 reaches a gradient.
torch::Tensor Segsum(const torch::Tensor& a) {
  const int64_t t = a.size(-1);
  std::vector<int64_t> sizes(a.sizes().begin(), a.sizes().end());
  sizes.push_back(t);
  const auto bool_opts = torch::TensorOptions().dtype(torch::kBool).device(a.device());
  const torch::Tensor ones = torch::ones({t, t}, bool_opts);
  const torch::Tensor strictly_below = ones.tril(-1);
  const torch::Tensor on_or_below = ones.tril(0);
  torch::Tensor x = a.unsqueeze(-1).expand(sizes);  // x[..., k, j] = a_k
  x = x.masked_fill(strictly_below.logical_not(), 0.0);
  torch::Tensor sums = x.cumsum(-2);
  return sums.masked_fill(on_or_below.logical_not(), -std::numeric_limits<double>::infinity());
}

void CheckFusionInputs(const torch::Tensor& tokens, const torch::Tensor& positions, const torch::Tensor& has_position,
                       int64_t d_model) {
  if (tokens.dim() != 3 || tokens.size(2) != d_model) {
    Fail("TokenFusion: tokens must be [Bt,L," + std::to_string(d_model) + "], got " + Shape(tokens));
  }
  const int64_t bt = tokens.size(0), l = tokens.size(1);
  if (positions.dim() != 3 || positions.size(0) != bt || positions.size(1) != l || positions.size(2) != 3) {
    Fail("TokenFusion: positions must be [Bt,L,3], got " + Shape(positions) + " for tokens " + Shape(tokens));
  }
  if (has_position.dim() != 2 || has_position.size(0) != bt || has_position.size(1) != l) {
    Fail("TokenFusion: has_position must be [Bt,L], got " + Shape(has_position) + " for tokens " + Shape(tokens));
  }
}

void Positive(const char* field, int64_t value) {
  if (value <= 0) {
    Fail(std::string("FusionOptions: ") + field + " must be positive, got " + std::to_string(value));
  }
}

constexpr double kPi = 3.14159265358979323846;

void ValidateCommon(const FusionOptions& o) {
  Positive("d_model", o.d_model);
  Positive("layers", o.layers);
  if (o.fourier_octaves < 0) {
    Fail("FusionOptions: fourier_octaves must be >= 0, got " + std::to_string(o.fourier_octaves));
  }
}

void ValidateSsd(const FusionOptions& o) {
  ValidateCommon(o);
  Positive("d_state", o.d_state);
  Positive("headdim", o.headdim);
  Positive("expand", o.expand);
  Positive("d_conv", o.d_conv);
  Positive("chunk", o.chunk);
  if ((o.d_model * o.expand) % o.headdim != 0) {
    Fail("FusionOptions: d_model*expand = " + std::to_string(o.d_model * o.expand) +
         " is not divisible by headdim = " + std::to_string(o.headdim));
  }
}

void ValidateAttention(const FusionOptions& o) {
  ValidateCommon(o);
  Positive("heads", o.heads);
  Positive("mlp_ratio", o.mlp_ratio);
  if (o.d_model % o.heads != 0) {
    Fail("FusionOptions: d_model = " + std::to_string(o.d_model) +
         " is not divisible by heads = " + std::to_string(o.heads));
  }
}

}  // namespace

torch::Tensor SsdScanNaive(const torch::Tensor& x, const torch::Tensor& dt, const torch::Tensor& A,
                           const torch::Tensor& B, const torch::Tensor& C) {
  CheckScanInputs("SsdScanNaive", x, dt, A, B, C);
  const int64_t bt = x.size(0), l = x.size(1), h = x.size(2), p = x.size(3), n = B.size(2);
  torch::Tensor state = torch::zeros({bt, h, p, n}, x.options());
  std::vector<torch::Tensor> ys;
  ys.reserve(static_cast<size_t>(l));
  for (int64_t t = 0; t < l; ++t) {
    const torch::Tensor dt_t = dt.select(1, t);                                    // [Bt,H]
    const torch::Tensor decay = torch::exp(dt_t * A).unsqueeze(-1).unsqueeze(-1);  // [Bt,H,1,1]
    const torch::Tensor input =
        (dt_t.unsqueeze(-1) * x.select(1, t)).unsqueeze(-1) * B.select(1, t).unsqueeze(1).unsqueeze(1);  // [Bt,H,P,N]
    state = decay * state + input;
    ys.push_back((state * C.select(1, t).unsqueeze(1).unsqueeze(1)).sum(-1));  // [Bt,H,P]
  }
  return torch::stack(ys, 1);
}

torch::Tensor SsdScanChunked(const torch::Tensor& x_in, const torch::Tensor& dt_in, const torch::Tensor& A,
                             const torch::Tensor& B_in, const torch::Tensor& C_in, int64_t chunk) {
  CheckScanInputs("SsdScanChunked", x_in, dt_in, A, B_in, C_in);
  if (chunk <= 0) Fail("SsdScanChunked: chunk must be positive, got " + std::to_string(chunk));
  const int64_t bt = x_in.size(0), l = x_in.size(1), h = x_in.size(2), p = x_in.size(3);
  const int64_t n = B_in.size(2);
  const int64_t chunks = (l + chunk - 1) / chunk;
  const int64_t pad = chunks * chunk - l;
  torch::Tensor x = x_in, dt = dt_in, B = B_in, C = C_in;
  if (pad > 0) {  // dt = 0 in the tail: no decay, no input, and the tail is cut off at the end
    x = torch::constant_pad_nd(x, {0, 0, 0, 0, 0, pad});
    dt = torch::constant_pad_nd(dt, {0, 0, 0, pad});
    B = torch::constant_pad_nd(B, {0, 0, 0, pad});
    C = torch::constant_pad_nd(C, {0, 0, 0, pad});
  }
  // Discretised input dt * x and log-decay dt * A, split into chunks.
  const torch::Tensor xs = (x * dt.unsqueeze(-1)).reshape({bt, chunks, chunk, h, p});      // b c l h p
  const torch::Tensor a = (dt * A).reshape({bt, chunks, chunk, h}).permute({0, 3, 1, 2});  // b h c l
  const torch::Tensor bc = B.reshape({bt, chunks, chunk, n});
  const torch::Tensor cc = C.reshape({bt, chunks, chunk, n});
  const torch::Tensor a_cumsum = a.cumsum(-1);  // b h c l

  // 1. Diagonal blocks: the within-chunk output, y_l = sum_{s<=l} C_l.B_s exp(a_{s+1..l}) xs_s.
  const torch::Tensor decay_within = torch::exp(Segsum(a));             // b h c l s
  const torch::Tensor cb = torch::einsum("bcln,bcsn->bcls", {cc, bc});  // b c l s
  const torch::Tensor y_diag = torch::einsum("bhcls,bcshp->bclhp", {cb.unsqueeze(1) * decay_within, xs});

  // 2. Each chunk's end state from its own inputs (zero initial state).
  const torch::Tensor decay_to_end = torch::exp(a_cumsum.narrow(-1, chunk - 1, 1) - a_cumsum);  // b h c l
  const torch::Tensor states =
      torch::einsum("bcln,bclhp->bchpn", {bc, xs * decay_to_end.permute({0, 2, 3, 1}).unsqueeze(-1)});

  // 3. Inter-chunk recurrence: the state entering chunk c, from all earlier chunks' end states.
  const torch::Tensor with_initial = torch::cat({torch::zeros_like(states.narrow(1, 0, 1)), states}, 1);  // b c+1 h p n
  const torch::Tensor chunk_decay =
      torch::exp(Segsum(torch::constant_pad_nd(a_cumsum.select(-1, chunk - 1), {1, 0})));  // b h c+1 c+1
  const torch::Tensor entering = torch::einsum("bhzc,bchpn->bzhpn", {chunk_decay, with_initial}).narrow(1, 0, chunks);

  // 4. State to output: the entering state decayed to position l within its chunk, read by C_l.
  const torch::Tensor y_off =
      torch::einsum("bcln,bchpn->bclhp", {cc, entering}) * torch::exp(a_cumsum).permute({0, 2, 3, 1}).unsqueeze(-1);

  return (y_diag + y_off).reshape({bt, chunks * chunk, h, p}).narrow(1, 0, l);
}

void ValidateFusionOptions(const FusionOptions& o) {
  if (o.kind == "ssd") {
    ValidateSsd(o);
  } else if (o.kind == "attention") {
    ValidateAttention(o);
  } else {
    Fail("FusionOptions: unknown kind '" + o.kind + "' (expected 'ssd' or 'attention')");
  }
}

// ---------------------------------------------------------------------------------------------

RmsNorm::RmsNorm(int64_t dim, double eps) : eps_(eps) { weight_ = register_parameter("weight", torch::ones({dim})); }

torch::Tensor RmsNorm::forward(const torch::Tensor& x) {
  return x * torch::rsqrt(x.pow(2).mean(-1, /*keepdim=*/true) + eps_) * weight_;
}

SpatialEncoding::SpatialEncoding(int64_t out_dim, int64_t octaves) : octaves_(octaves) {
  proj_ = register_module("proj", torch::nn::Linear(3 + 6 * octaves, out_dim));
}

torch::Tensor SpatialEncoding::forward(const torch::Tensor& positions) {
  if (octaves_ == 0) return proj_->forward(positions);
  const torch::Tensor freqs = kPi * torch::pow(2.0, torch::arange(octaves_, positions.options()));  // [K]
  const torch::Tensor angles = (positions.unsqueeze(-1) * freqs).flatten(-2);                       // [..., 3K]
  return proj_->forward(torch::cat({positions, torch::sin(angles), torch::cos(angles)}, -1));
}

// ---------------------------------------------------------------------------------------------

Mamba2Block::Mamba2Block(const FusionOptions& o)
    : d_model_((ValidateSsd(o), o.d_model)),  // validated before heads_ divides by headdim
      d_inner_(o.d_model * o.expand),
      d_state_(o.d_state),
      heads_(o.d_model * o.expand / o.headdim),
      headdim_(o.headdim),
      d_conv_(o.d_conv),
      chunk_(o.chunk),
      spatial_injection_(o.spatial_injection),
      naive_scan_(o.naive_scan) {
  const int64_t conv_dim = d_inner_ + 2 * d_state_;
  norm_ = register_module("norm", std::make_shared<RmsNorm>(d_model_));
  in_proj_ = register_module(
      "in_proj",
      torch::nn::Linear(torch::nn::LinearOptions(d_model_, 2 * d_inner_ + 2 * d_state_ + heads_).bias(false)));
  conv_ = register_module(
      "conv",
      torch::nn::Conv1d(
          torch::nn::Conv1dOptions(conv_dim, conv_dim, d_conv_).groups(conv_dim).padding(d_conv_ - 1).bias(true)));
  {
    torch::NoGradGuard no_grad;
    // dt ~ log-uniform in [1e-3, 1e-1] (floored at 1e-4 as Mamba-2 does); the bias is its inverse
    // softplus, so softplus(0 + dt_bias) starts at that dt.
    const double dt_min = 1e-3, dt_max = 1e-1;
    torch::Tensor dt =
        torch::exp(torch::rand({heads_}) * (std::log(dt_max) - std::log(dt_min)) + std::log(dt_min)).clamp_min(1e-4);
    dt_bias_ = register_parameter("dt_bias", dt + torch::log(-torch::expm1(-dt)));
    // A = -exp(A_log), A ~ uniform(1, 16) per head.
    A_log_ = register_parameter("A_log", torch::log(torch::empty({heads_}).uniform_(1.0, 16.0)));
    D_ = register_parameter("D", torch::ones({heads_}));
  }
  if (spatial_injection_) {
    phi_ = register_module("phi", std::make_shared<SpatialEncoding>(d_inner_, o.fourier_octaves));
    // lambda = 0.1: Phi's output starts at the scale of the post-SiLU x (~0.5), so the spatial prior
    // starts as a small perturbation of the content stream rather than swamping it, while both
    // lambda and Phi get a non-zero gradient from the first step (lambda = 0 would freeze Phi's).
    lambda_ = register_parameter("lambda", torch::full({1}, 0.1));
  }
  gate_norm_ = register_module("gate_norm", std::make_shared<RmsNorm>(d_inner_));
  out_proj_ = register_module("out_proj", torch::nn::Linear(torch::nn::LinearOptions(d_inner_, d_model_).bias(false)));
  {
    // Mamba's rescale_prenorm_residual: residual-branch output weights / sqrt(layers) so the
    // residual stream's variance does not grow with depth.
    torch::NoGradGuard no_grad;
    out_proj_->weight.div_(std::sqrt(static_cast<double>(o.layers)));
  }
}

torch::Tensor Mamba2Block::forward(const torch::Tensor& tokens, const torch::Tensor& positions,
                                   const torch::Tensor& has_position) {
  const int64_t bt = tokens.size(0), l = tokens.size(1);
  const torch::Tensor proj = in_proj_->forward(norm_->forward(tokens));  // [Bt,L,2di+2N+H]
  const torch::Tensor z = proj.narrow(-1, 0, d_inner_);
  const torch::Tensor xbc_raw = proj.narrow(-1, d_inner_, d_inner_ + 2 * d_state_);
  const torch::Tensor dt_raw = proj.narrow(-1, 2 * d_inner_ + 2 * d_state_, heads_);

  // Depthwise causal conv with the Conv1d's own weights, as d_conv shifted multiply-adds: output t
  // sees inputs t-d_conv+1..t only. Same result as Conv1d with padding d_conv-1 cut to the first L
  // outputs, but libtorch 1.13's grouped Conv1d takes a slow path on CPU (10 ms vs <1 ms here).
  const torch::Tensor padded = torch::constant_pad_nd(xbc_raw, {0, 0, d_conv_ - 1, 0});  // [Bt,L+k-1,Cd]
  const torch::Tensor w = conv_->weight.squeeze(1);                                      // [Cd, k]
  torch::Tensor conv_out = conv_->bias;
  for (int64_t k = 0; k < d_conv_; ++k) conv_out = conv_out + padded.narrow(1, k, l) * w.select(1, k);
  const torch::Tensor xbc = torch::silu(conv_out);
  torch::Tensor x = xbc.narrow(-1, 0, d_inner_);
  const torch::Tensor B = xbc.narrow(-1, d_inner_, d_state_);
  const torch::Tensor C = xbc.narrow(-1, d_inner_ + d_state_, d_state_);

  // Eq. 9: the SSD input is x + lambda * Phi(p) where the token has a point. Applied before the
  // scan's dt scaling, so the recurrence input is dt * B (x + lambda Phi(p)); the D skip sees the
  // grounded x too.
  if (spatial_injection_) {
    x = x + lambda_ * phi_->forward(positions) * has_position.unsqueeze(-1);
  }

  const torch::Tensor dt = torch::softplus(dt_raw + dt_bias_);  // [Bt,L,H]
  const torch::Tensor A = -torch::exp(A_log_);                  // [H]
  const torch::Tensor xh = x.reshape({bt, l, heads_, headdim_});
  const torch::Tensor scan = naive_scan_ ? SsdScanNaive(xh, dt, A, B, C) : SsdScanChunked(xh, dt, A, B, C, chunk_);
  const torch::Tensor y = (scan + D_.unsqueeze(-1) * xh).reshape({bt, l, d_inner_});

  // Eq. 10: gated RMSNorm, then back to the model width; pre-norm residual.
  return tokens + out_proj_->forward(gate_norm_->forward(y * torch::silu(z)));
}

// ---------------------------------------------------------------------------------------------

SsdFusion::SsdFusion(const FusionOptions& o) : d_model_(o.d_model) {
  ValidateSsd(o);
  for (int64_t i = 0; i < o.layers; ++i) {
    blocks_.push_back(register_module("block" + std::to_string(i), std::make_shared<Mamba2Block>(o)));
  }
  final_norm_ = register_module("final_norm", std::make_shared<RmsNorm>(d_model_));
}

torch::Tensor SsdFusion::forward(const torch::Tensor& tokens, const torch::Tensor& positions,
                                 const torch::Tensor& has_position) {
  CheckFusionInputs(tokens, positions, has_position, d_model_);
  torch::Tensor x = tokens;
  for (const auto& block : blocks_) x = block->forward(x, positions, has_position);
  return final_norm_->forward(x);
}

void SsdFusion::set_naive_scan(bool naive) {
  for (const auto& block : blocks_) block->set_naive_scan(naive);
}

AttentionFusion::AttentionFusion(const FusionOptions& o) : d_model_(o.d_model), heads_(o.heads) {
  ValidateAttention(o);
  if (o.spatial_injection) {
    phi_ = register_module("phi", std::make_shared<SpatialEncoding>(d_model_, o.fourier_octaves));
    lambda_ = register_parameter("lambda", torch::full({1}, 0.1));  // as in Mamba2Block
  }
  const int64_t hidden = o.mlp_ratio * d_model_;
  for (int64_t i = 0; i < o.layers; ++i) {
    const std::string name = "layer" + std::to_string(i) + "_";
    Layer layer;
    layer.norm1 = register_module(name + "norm1", std::make_shared<RmsNorm>(d_model_));
    layer.qkv = register_module(name + "qkv", torch::nn::Linear(d_model_, 3 * d_model_));
    layer.proj = register_module(name + "proj", torch::nn::Linear(d_model_, d_model_));
    layer.norm2 = register_module(name + "norm2", std::make_shared<RmsNorm>(d_model_));
    layer.fc1 = register_module(name + "fc1", torch::nn::Linear(d_model_, hidden));
    layer.fc2 = register_module(name + "fc2", torch::nn::Linear(hidden, d_model_));
    layers_.push_back(std::move(layer));
  }
  final_norm_ = register_module("final_norm", std::make_shared<RmsNorm>(d_model_));
}

torch::Tensor AttentionFusion::forward(const torch::Tensor& tokens, const torch::Tensor& positions,
                                       const torch::Tensor& has_position) {
  CheckFusionInputs(tokens, positions, has_position, d_model_);
  const int64_t bt = tokens.size(0), l = tokens.size(1), head_dim = d_model_ / heads_;
  const double scale = 1.0 / std::sqrt(static_cast<double>(head_dim));
  torch::Tensor x = tokens;
  if (phi_) x = x + lambda_ * phi_->forward(positions) * has_position.unsqueeze(-1);
  for (auto& layer : layers_) {
    const torch::Tensor qkv = layer.qkv->forward(layer.norm1->forward(x))
                                  .reshape({bt, l, 3, heads_, head_dim})
                                  .permute({2, 0, 3, 1, 4});  // 3 b heads l hd
    const torch::Tensor q = qkv.select(0, 0), k = qkv.select(0, 1), v = qkv.select(0, 2);
    const torch::Tensor weights = torch::softmax(q.matmul(k.transpose(-2, -1)) * scale, -1);
    const torch::Tensor attended = weights.matmul(v).transpose(1, 2).reshape({bt, l, d_model_});
    x = x + layer.proj->forward(attended);
    x = x + layer.fc2->forward(torch::gelu(layer.fc1->forward(layer.norm2->forward(x))));
  }
  return final_norm_->forward(x);
}

std::shared_ptr<TokenFusion> MakeFusion(const FusionOptions& options) {
  ValidateFusionOptions(options);
  if (options.kind == "ssd") return std::make_shared<SsdFusion>(options);
  return std::make_shared<AttentionFusion>(options);
}

}  // namespace mjbench::flow2act
