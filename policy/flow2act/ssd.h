// SG-SSD token fusion (Flow2Act Section III-D): stacked Mamba-2 blocks whose SSD input is spatially
// grounded (Eq. 9: h_t = A_t h_{t-1} + B_t (x_t + lambda * Phi(p_t))) with Mamba-2's gated output
// norm (Eq. 10), plus the Table V "w/o SSD" ablation: a hand-written bidirectional transformer.
//
// The SSD scan is CAUSAL, left to right: token t reads tokens 0..t only. The policy therefore places
// the noisy-action token LAST in the sequence so that it reads every other token (its output is the
// one the action head uses). The attention fusion is bidirectional and has no such constraint.
//
// Every op here has a forward-mode AD rule in libtorch 1.13 (MeanFlow takes a JVP through the fusion):
// no cdist, no logcumsumexp; segment sums are cumsums with a -inf mask applied before exp.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mjbench::flow2act {

// Shapes: Bt batch, L tokens, H heads, P headdim, N state size. x [Bt,L,H,P]; dt [Bt,L,H] (positive,
// already softplus'd); A [H] (negative); B, C [Bt,L,N] (one group). Recurrence, h_0 = 0:
//   h_t = exp(dt_t * A) h_{t-1} + dt_t * (B_t outer x_t),   y_t = C_t . h_t      -> y [Bt,L,H,P]
// (no D skip here: the block adds D * x). Throws std::invalid_argument on inconsistent shapes.
torch::Tensor SsdScanNaive(const torch::Tensor& x, const torch::Tensor& dt, const torch::Tensor& A,
                           const torch::Tensor& B, const torch::Tensor& C);

// Mamba-2's chunked SSD algorithm (ssd_minimal): within-chunk decay L = exp(segsum(dt A)), diagonal
// blocks by contraction, chunk end states, inter-chunk recurrence on the states, state-to-output.
// L need not be a multiple of chunk (the tail is zero-padded with dt = 0 and cut off). Same result
// as SsdScanNaive to rounding.
torch::Tensor SsdScanChunked(const torch::Tensor& x, const torch::Tensor& dt, const torch::Tensor& A,
                             const torch::Tensor& B, const torch::Tensor& C, int64_t chunk);

struct FusionOptions {
  std::string kind = "ssd";  // "ssd" (SG-SSD) or "attention" (Table V "w/o SSD")
  int64_t d_model = 128;
  int64_t layers = 2;
  // ssd
  int64_t d_state = 32;
  int64_t headdim = 32;
  int64_t expand = 2;
  int64_t d_conv = 4;
  int64_t chunk = 64;
  bool spatial_injection = true;  // Eq. 9; false = plain Mamba-2
  bool naive_scan = false;        // tests: the recurrence instead of the chunked scan
  // attention
  int64_t heads = 4;
  int64_t mlp_ratio = 4;
  // Phi: Fourier octaves per coordinate (frequencies pi * 2^k, k < fourier_octaves).
  int64_t fourier_octaves = 6;
};

// Throws std::invalid_argument (one line, naming the value) on a bad kind or inconsistent sizes.
void ValidateFusionOptions(const FusionOptions& options);

// RMSNorm over the last dimension: x * rsqrt(mean(x^2) + eps) * weight (weight initialised to 1).
class RmsNorm : public torch::nn::Module {
 public:
  explicit RmsNorm(int64_t dim, double eps = 1e-5);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::Tensor weight_;
  double eps_;
};

// Phi: R^3 -> R^out, the learnable spatial operator of Eq. 9. Fixed Fourier features of the
// normalised point, [p, sin(pi 2^k p), cos(pi 2^k p)] for k < octaves, then one Linear layer.
// Why: a Linear map of raw p can only express a plane per channel, so the state could not tell
// "near this point" from "far along this axis"; the Fourier basis (NeRF-style) lets the learnable
// Linear express localised and periodic spatial patterns from wavelength 2 (the whole [-1,1]
// workspace) down to 2^(1-octaves) (~3 cm of a ~1 m workspace at 6 octaves), and it is cheaper and
// easier to condition than an MLP of equal reach. The frequencies are fixed, so positions enter
// only through sin/cos/identity: all have forward-AD rules.
class SpatialEncoding : public torch::nn::Module {
 public:
  SpatialEncoding(int64_t out_dim, int64_t octaves);
  // positions [..., 3] -> [..., out_dim]
  torch::Tensor forward(const torch::Tensor& positions);

 private:
  int64_t octaves_;
  torch::nn::Linear proj_{nullptr};
};

// One pre-norm Mamba-2 block with the spatial injection: out = tokens + Mixer(RMSNorm(tokens)).
class Mamba2Block : public torch::nn::Module {
 public:
  explicit Mamba2Block(const FusionOptions& options);
  torch::Tensor forward(const torch::Tensor& tokens, const torch::Tensor& positions, const torch::Tensor& has_position);
  void set_naive_scan(bool naive) { naive_scan_ = naive; }

 private:
  int64_t d_model_, d_inner_, d_state_, heads_, headdim_, d_conv_, chunk_;
  bool spatial_injection_, naive_scan_;
  std::shared_ptr<RmsNorm> norm_;
  torch::nn::Linear in_proj_{nullptr};
  torch::nn::Conv1d conv_{nullptr};
  torch::Tensor dt_bias_, A_log_, D_;
  std::shared_ptr<SpatialEncoding> phi_;
  torch::Tensor lambda_;
  std::shared_ptr<RmsNorm> gate_norm_;
  torch::nn::Linear out_proj_{nullptr};
};

// tokens [Bt,L,D]; positions [Bt,L,3] in normalised workspace coordinates ([-1,1]); has_position
// [Bt,L] float 0/1 (1 where the token has a 3D point). Returns fused tokens [Bt,L,D] (after a final
// norm). Throws std::invalid_argument on mismatched input shapes.
class TokenFusion : public torch::nn::Module {
 public:
  virtual torch::Tensor forward(const torch::Tensor& tokens, const torch::Tensor& positions,
                                const torch::Tensor& has_position) = 0;
};

// SG-SSD: `layers` Mamba2Blocks, then RMSNorm.
class SsdFusion : public TokenFusion {
 public:
  explicit SsdFusion(const FusionOptions& options);
  torch::Tensor forward(const torch::Tensor& tokens, const torch::Tensor& positions,
                        const torch::Tensor& has_position) override;
  void set_naive_scan(bool naive);

 private:
  int64_t d_model_;
  std::vector<std::shared_ptr<Mamba2Block>> blocks_;
  std::shared_ptr<RmsNorm> final_norm_;
};

// "w/o SSD": tokens + lambda * Phi(p) * has_position once (skipped when spatial_injection = false), then `layers`
// pre-norm transformer encoder layers (RMSNorm, full bidirectional multi-head self-attention, RMSNorm, GELU MLP), then
// RMSNorm. The norms are RMSNorm as in the SSD stack so the ablation changes only the mixer.
class AttentionFusion : public TokenFusion {
 public:
  explicit AttentionFusion(const FusionOptions& options);
  torch::Tensor forward(const torch::Tensor& tokens, const torch::Tensor& positions,
                        const torch::Tensor& has_position) override;

 private:
  struct Layer {
    std::shared_ptr<RmsNorm> norm1, norm2;
    torch::nn::Linear qkv{nullptr}, proj{nullptr}, fc1{nullptr}, fc2{nullptr};
  };
  int64_t d_model_, heads_;
  std::shared_ptr<SpatialEncoding> phi_;
  torch::Tensor lambda_;
  std::vector<Layer> layers_;
  std::shared_ptr<RmsNorm> final_norm_;
};

// Validates and builds the fusion named by options.kind (parameters in float32; callers seed with
// torch::manual_seed for a deterministic init and move with .to()).
std::shared_ptr<TokenFusion> MakeFusion(const FusionOptions& options);

}  // namespace mjbench::flow2act
