// MeanFlow and flow-matching objectives and samplers (the paper's Section III-E, Algorithms 1-2), independent
// of the network. MeanFlow's conventions throughout: t = 1 is noise, t = 0 is data,
//
//   z_t = (1 - t) x + t e,  e ~ N(0, I),  v = e - x,
//   u(z_t, r, t) = average velocity over [r, t],  z_r = z_t - (t - r) u(z_t, r, t).
//
// MeanFlow trains u against u_tgt = v - (t - r) du/dt (du/dt a forward-mode JVP along (v, 0, 1) on (z, r, t)).
// Flow matching (the "w/o MeanFlow" ablation) calls the same network with r = t, so that u(z, t, t) is the
// instantaneous velocity, trains it against v and samples with Euler steps.
//
// Shapes: x, z, e, v are [B, ...] (the batch first; [B, D] for actions); r and t are [B]. All random draws go
// through the caller's generator, so the same seed gives bit-identical losses.
//
// Forward-mode AD levels are process-global in libtorch 1.13 and cannot nest: do not run two MeanFlow losses
// (or JVPs) concurrently from different threads, and do not call MeanFlowJvp from inside a velocity field.
#pragma once

#include <cstdint>
#include <functional>
#include <utility>

#include <torch/torch.h>

namespace mjbench::flow2act {

// The network: average velocity u(z [B, ...], r [B], t [B]) -> [B, ...] (z's shape); the caller closes over
// the condition.
using VelocityField =
    std::function<torch::Tensor(const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t)>;

// How times are drawn: logit-normal (MeanFlow's and FlowRAM's choice for their budgets) or uniform on (0, 1).
// Logit-normal rarely lands near t = 1, the time one-step and few-step sampling start from.
enum class TimeDistribution { kLogitNormal, kUniform };

struct FlowObjectiveOptions {
  TimeDistribution time_distribution = TimeDistribution::kLogitNormal;
  // MeanFlow's (r, t): two draws (logit-normal(time_mean, time_std) or uniform), sorted so that r <= t; then a
  // random subset of round(fraction_r_equals_t * B) samples gets r = t (plain flow matching inside MeanFlow) and a
  // disjoint one of round(fraction_r_zero * B) samples gets r = 0 (t kept): intervals that start at the data,
  // the family u(z, 0, t) that one-step sampling evaluates at t = 1. The MeanFlow identity is a differential
  // equation in t, so u(., 0, 1) is pinned down only by training r = 0 along a range of t; training (0, 1)
  // alone leaves it free (measured: a 5-keyframe overfit went from 11 cm to 89 cm at one step).
  double time_mean = -0.4, time_std = 1.0;
  double fraction_r_equals_t = 0.5;
  double fraction_r_zero = 0.0;
  // Adaptive loss weight w = 1 / stopgrad(||delta||^2 + c)^p per sample; p = 0 turns it off. c > 0 when p > 0.
  double adaptive_p = 1.0, adaptive_c = 1e-3;
  // Flow matching's t ~ logit-normal(flow_matching_time_mean, flow_matching_time_std) (FlowRAM: (0, 1)), or
  // uniform.
  double flow_matching_time_mean = 0.0, flow_matching_time_std = 1.0;
  // Whether flow matching uses the adaptive weight too (off: plain squared error, as FlowRAM).
  bool flow_matching_adaptive = false;
};

// Throws std::invalid_argument naming the first bad option (non-finite, negative std or p, fraction outside
// [0, 1] or fractions summing past 1, c <= 0 with p > 0).
void ValidateFlowObjectiveOptions(const FlowObjectiveOptions& options);

struct FlowLoss {
  torch::Tensor loss;       // scalar to backprop: mean over the batch of w * raw_error
  torch::Tensor raw_error;  // [B] squared error ||delta||^2 (summed over the non-batch dims) before weighting,
                            // detached (for logging)
};

struct FlowTimes {
  torch::Tensor r;  // [B], r <= t
  torch::Tensor t;  // [B]
};

// MeanFlow's (r, t) draw (see FlowObjectiveOptions), in `tensor_options`' dtype. Draw order: a [2, B] normal
// (or uniform), then a permutation of B whose first entries choose the r = t subset and the next the r = 0 one.
FlowTimes SampleMeanFlowTimes(int64_t batch, const FlowObjectiveOptions& options, at::Generator& generator,
                              const torch::TensorOptions& tensor_options = torch::kFloat);
// Flow matching's t ~ logit-normal(flow_matching_time_mean, flow_matching_time_std) or uniform, [B].
torch::Tensor SampleFlowMatchingTimes(int64_t batch, const FlowObjectiveOptions& options, at::Generator& generator,
                                      const torch::TensorOptions& tensor_options = torch::kFloat);

// The JVP alone: (u(z, r, t), du/dt along (v, 0, 1)), in one forward-mode pass with grad mode as the caller has
// it. The first is the dual's primal (backprop through it); the second its tangent, detached (zeros when u does
// not depend on z or t). The dual level is exited on every path, also when the field throws.
std::pair<torch::Tensor, torch::Tensor> MeanFlowJvp(const VelocityField& u, const torch::Tensor& z,
                                                    const torch::Tensor& r, const torch::Tensor& t,
                                                    const torch::Tensor& v);

// MeanFlow loss (Algorithm 1 with the adaptive weight): draws e ~ N(0, I) (x's shape), then (r, t) with
// SampleMeanFlowTimes, then evaluates MeanFlowLossGiven.
FlowLoss MeanFlowLoss(const VelocityField& u, const torch::Tensor& x, const FlowObjectiveOptions& options,
                      at::Generator& generator);
// The same with the draws given: noise e like x, r and t [B] with r <= t not checked.
FlowLoss MeanFlowLossGiven(const VelocityField& u, const torch::Tensor& x, const torch::Tensor& noise,
                           const torch::Tensor& r, const torch::Tensor& t, const FlowObjectiveOptions& options);

// Flow-matching loss ||u(z_t, t, t) - v||^2: draws e ~ N(0, I), then t with SampleFlowMatchingTimes.
FlowLoss FlowMatchingLoss(const VelocityField& u, const torch::Tensor& x, const FlowObjectiveOptions& options,
                          at::Generator& generator);
FlowLoss FlowMatchingLossGiven(const VelocityField& u, const torch::Tensor& x, const torch::Tensor& noise,
                               const torch::Tensor& t, const FlowObjectiveOptions& options);

// Samplers from noise e (t = 1) to data (t = 0); they run in the caller's grad mode (wrap inference in
// torch::NoGradGuard). MeanFlow: `steps` uniform intervals, z <- z - (t - r) u(z, r, t); steps = 1 is
// Algorithm 2, x = e - u(e, 0, 1). Flow matching: `steps` Euler steps z <- z - h u(z, t, t), h = 1 / steps.
torch::Tensor SampleMeanFlow(const VelocityField& u, const torch::Tensor& noise, int steps);
torch::Tensor SampleFlowMatching(const VelocityField& u, const torch::Tensor& noise, int steps);

// Energy distance 2 E|X - Y| - E|X - X'| - E|Y - Y'| between sample sets a [n, D] and b [m, D], as the
// V-statistic (all pairs, so >= 0, with a positive bias of order E|X - X'| (1/n + 1/m) for equal
// distributions), computed in double on detached values.
double EnergyDistance(const torch::Tensor& a, const torch::Tensor& b);

}  // namespace mjbench::flow2act
