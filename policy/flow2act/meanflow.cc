#include "policy/flow2act/meanflow.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mjbench::flow2act {
namespace {

std::string Shape(const torch::Tensor& tensor) {
  if (!tensor.defined()) return "undefined";
  std::ostringstream out;
  out << tensor.sizes();
  return out.str();
}

[[noreturn]] void Fail(const std::string& message) { throw std::invalid_argument(message); }

void CheckBatched(const char* function, const char* name, const torch::Tensor& tensor) {
  if (!tensor.defined() || tensor.dim() < 2 || tensor.size(0) < 1 || !tensor.is_floating_point()) {
    Fail(std::string(function) + ": " + name + " must be a floating-point tensor [B, ...] with B >= 1, got " +
         Shape(tensor));
  }
}

void CheckLike(const char* function, const char* name, const torch::Tensor& tensor, const char* like_name,
               const torch::Tensor& like) {
  if (!tensor.defined() || tensor.sizes() != like.sizes() || tensor.scalar_type() != like.scalar_type()) {
    Fail(std::string(function) + ": " + name + " " + Shape(tensor) + " must match " + like_name + " " + Shape(like) +
         " in shape and dtype");
  }
}

void CheckTime(const char* function, const char* name, const torch::Tensor& time, const torch::Tensor& like) {
  if (!time.defined() || time.dim() != 1 || time.size(0) != like.size(0) || time.scalar_type() != like.scalar_type()) {
    Fail(std::string(function) + ": " + name + " must be [" + std::to_string(like.size(0)) + "] of the dtype of " +
         Shape(like) + ", got " + Shape(time));
  }
}

void CheckSteps(const char* function, int steps) {
  if (steps < 1) Fail(std::string(function) + ": steps must be >= 1, got " + std::to_string(steps));
}

// A field's output must have z's shape.
torch::Tensor CheckedCall(const char* function, const VelocityField& u, const torch::Tensor& z, const torch::Tensor& r,
                          const torch::Tensor& t) {
  torch::Tensor out = u(z, r, t);
  if (!out.defined() || out.sizes() != z.sizes()) {
    Fail(std::string(function) + ": the velocity field returned " + Shape(out) + " for z " + Shape(z));
  }
  return out;
}

// [B] -> [B, 1, ..., 1], broadcasting against `like` [B, ...].
torch::Tensor PerSample(const torch::Tensor& time, const torch::Tensor& like) {
  std::vector<int64_t> shape(static_cast<size_t>(like.dim()), 1);
  shape[0] = time.size(0);
  return time.view(shape);
}

// [rows, batch] times in (0, 1).
torch::Tensor DrawTimes(int64_t batch, int64_t rows, TimeDistribution distribution, double mean, double std,
                        at::Generator& generator, const torch::TensorOptions& tensor_options) {
  if (distribution == TimeDistribution::kUniform) return torch::rand({rows, batch}, generator, tensor_options);
  return torch::sigmoid(torch::randn({rows, batch}, generator, tensor_options) * std + mean);
}

void CheckBatch(const char* function, int64_t batch) {
  if (batch < 1) Fail(std::string(function) + ": batch must be >= 1, got " + std::to_string(batch));
}

// ||delta||^2 per sample, and the (optionally adaptive) weighted mean.
FlowLoss WeightedLoss(const torch::Tensor& delta, bool adaptive, const FlowObjectiveOptions& options) {
  FlowLoss result;
  const torch::Tensor error = delta.pow(2).flatten(1).sum(1);
  result.raw_error = error.detach();
  if (adaptive && options.adaptive_p != 0.0) {
    const torch::Tensor weight = (result.raw_error + options.adaptive_c).pow(-options.adaptive_p);
    result.loss = (weight * error).mean();
  } else {
    result.loss = error.mean();
  }
  return result;
}

// Enters a forward-AD level and exits it on every path. exit_dual_level only fails when a nested level is left
// open (which 1.13 refuses to enter in the first place); a destructor cannot report that, so it is swallowed.
class DualLevel {
 public:
  DualLevel() : level_(torch::autograd::forward_ad::enter_dual_level()) {}
  ~DualLevel() {
    try {
      torch::autograd::forward_ad::exit_dual_level(level_);
    } catch (...) {
    }
  }
  DualLevel(const DualLevel&) = delete;
  DualLevel& operator=(const DualLevel&) = delete;
  int64_t level() const { return static_cast<int64_t>(level_); }

 private:
  uint64_t level_;
};

}  // namespace

void ValidateFlowObjectiveOptions(const FlowObjectiveOptions& options) {
  const auto check = [](const char* name, double value, bool ok, const char* expected) {
    if (!std::isfinite(value) || !ok) {
      std::ostringstream message;
      message << "FlowObjectiveOptions: " << name << " = " << value << ", expected " << expected;
      Fail(message.str());
    }
  };
  check("time_mean", options.time_mean, true, "a finite value");
  check("time_std", options.time_std, options.time_std >= 0.0, ">= 0");
  check("fraction_r_equals_t", options.fraction_r_equals_t,
        options.fraction_r_equals_t >= 0.0 && options.fraction_r_equals_t <= 1.0, "in [0, 1]");
  check("fraction_r_zero", options.fraction_r_zero,
        options.fraction_r_zero >= 0.0 && options.fraction_r_zero + options.fraction_r_equals_t <= 1.0,
        ">= 0 with fraction_r_equals_t + fraction_r_zero <= 1");
  check("adaptive_p", options.adaptive_p, options.adaptive_p >= 0.0, ">= 0");
  check("adaptive_c", options.adaptive_c,
        options.adaptive_p == 0.0 ? options.adaptive_c >= 0.0 : options.adaptive_c > 0.0,
        "> 0 when adaptive_p > 0 (>= 0 otherwise)");
  check("flow_matching_time_mean", options.flow_matching_time_mean, true, "a finite value");
  check("flow_matching_time_std", options.flow_matching_time_std, options.flow_matching_time_std >= 0.0, ">= 0");
}

FlowTimes SampleMeanFlowTimes(int64_t batch, const FlowObjectiveOptions& options, at::Generator& generator,
                              const torch::TensorOptions& tensor_options) {
  CheckBatch("SampleMeanFlowTimes", batch);
  ValidateFlowObjectiveOptions(options);
  const torch::Tensor pair =
      DrawTimes(batch, 2, options.time_distribution, options.time_mean, options.time_std, generator, tensor_options);
  FlowTimes times{torch::minimum(pair[0], pair[1]), torch::maximum(pair[0], pair[1])};
  // Random subsets (not the first rows: batches need not be shuffled) of fixed sizes get r = t and r = 0.
  const auto count = [batch](double fraction) {
    return static_cast<int64_t>(std::llround(fraction * static_cast<double>(batch)));
  };
  const int64_t equal = count(options.fraction_r_equals_t);
  const int64_t from_zero = std::min(batch - equal, count(options.fraction_r_zero));
  const torch::Tensor order = torch::randperm(batch, generator, torch::TensorOptions(torch::kLong));
  const auto mask_of = [&](int64_t begin, int64_t end) {
    torch::Tensor mask = torch::zeros({batch}, torch::TensorOptions(torch::kBool));
    mask.index_fill_(0, order.slice(0, begin, end), true);
    return mask.to(times.t.device());
  };
  if (equal > 0) times.r = torch::where(mask_of(0, equal), times.t, times.r);
  if (from_zero > 0) times.r = torch::where(mask_of(equal, equal + from_zero), torch::zeros_like(times.r), times.r);
  return times;
}

torch::Tensor SampleFlowMatchingTimes(int64_t batch, const FlowObjectiveOptions& options, at::Generator& generator,
                                      const torch::TensorOptions& tensor_options) {
  CheckBatch("SampleFlowMatchingTimes", batch);
  ValidateFlowObjectiveOptions(options);
  return DrawTimes(batch, 1, options.time_distribution, options.flow_matching_time_mean, options.flow_matching_time_std,
                   generator, tensor_options)[0];
}

std::pair<torch::Tensor, torch::Tensor> MeanFlowJvp(const VelocityField& u, const torch::Tensor& z,
                                                    const torch::Tensor& r, const torch::Tensor& t,
                                                    const torch::Tensor& v) {
  CheckBatched("MeanFlowJvp", "z", z);
  CheckLike("MeanFlowJvp", "v", v, "z", z);
  CheckTime("MeanFlowJvp", "r", r, z);
  CheckTime("MeanFlowJvp", "t", t, z);
  torch::Tensor primal, tangent;
  {
    DualLevel level;
    // Tangents (v, 0, 1): r stays a plain tensor. _make_dual returns a view carrying the tangent, so r and t may
    // even be the same tensor.
    const torch::Tensor z_dual = at::_make_dual(z, v.detach(), level.level());
    const torch::Tensor t_dual = at::_make_dual(t, torch::ones_like(t), level.level());
    const torch::Tensor out = CheckedCall("MeanFlowJvp", u, z_dual, r, t_dual);
    std::tie(primal, tangent) = at::_unpack_dual(out, level.level());
    tangent = tangent.defined() ? tangent.detach().clone() : torch::zeros_like(primal).detach();
  }
  return {primal, tangent};
}

FlowLoss MeanFlowLossGiven(const VelocityField& u, const torch::Tensor& x, const torch::Tensor& noise,
                           const torch::Tensor& r, const torch::Tensor& t, const FlowObjectiveOptions& options) {
  ValidateFlowObjectiveOptions(options);
  CheckBatched("MeanFlowLoss", "x", x);
  CheckLike("MeanFlowLoss", "noise", noise, "x", x);
  CheckTime("MeanFlowLoss", "r", r, x);
  CheckTime("MeanFlowLoss", "t", t, x);
  const torch::Tensor t_b = PerSample(t, x);
  const torch::Tensor z = (1 - t_b) * x + t_b * noise;
  const torch::Tensor v = noise - x;
  const auto [u_pred, dudt] = MeanFlowJvp(u, z, r, t, v);
  const torch::Tensor target = (v - (t_b - PerSample(r, x)) * dudt).detach();
  return WeightedLoss(u_pred - target, /*adaptive=*/true, options);
}

FlowLoss MeanFlowLoss(const VelocityField& u, const torch::Tensor& x, const FlowObjectiveOptions& options,
                      at::Generator& generator) {
  ValidateFlowObjectiveOptions(options);
  CheckBatched("MeanFlowLoss", "x", x);
  const torch::Tensor noise = torch::randn(x.sizes(), generator, x.options());
  const FlowTimes times = SampleMeanFlowTimes(x.size(0), options, generator, x.options());
  return MeanFlowLossGiven(u, x, noise, times.r, times.t, options);
}

FlowLoss FlowMatchingLossGiven(const VelocityField& u, const torch::Tensor& x, const torch::Tensor& noise,
                               const torch::Tensor& t, const FlowObjectiveOptions& options) {
  ValidateFlowObjectiveOptions(options);
  CheckBatched("FlowMatchingLoss", "x", x);
  CheckLike("FlowMatchingLoss", "noise", noise, "x", x);
  CheckTime("FlowMatchingLoss", "t", t, x);
  const torch::Tensor t_b = PerSample(t, x);
  const torch::Tensor z = (1 - t_b) * x + t_b * noise;
  const torch::Tensor velocity = CheckedCall("FlowMatchingLoss", u, z, t, t);
  return WeightedLoss(velocity - (noise - x).detach(), options.flow_matching_adaptive, options);
}

FlowLoss FlowMatchingLoss(const VelocityField& u, const torch::Tensor& x, const FlowObjectiveOptions& options,
                          at::Generator& generator) {
  ValidateFlowObjectiveOptions(options);
  CheckBatched("FlowMatchingLoss", "x", x);
  const torch::Tensor noise = torch::randn(x.sizes(), generator, x.options());
  const torch::Tensor t = SampleFlowMatchingTimes(x.size(0), options, generator, x.options());
  return FlowMatchingLossGiven(u, x, noise, t, options);
}

torch::Tensor SampleMeanFlow(const VelocityField& u, const torch::Tensor& noise, int steps) {
  CheckSteps("SampleMeanFlow", steps);
  CheckBatched("SampleMeanFlow", "noise", noise);
  const int64_t batch = noise.size(0);
  torch::Tensor z = noise;
  for (int i = 0; i < steps; ++i) {
    // Interval [r, t] = [(steps - i - 1) / steps, (steps - i) / steps]; steps = 1 gives exactly [0, 1].
    const double t = static_cast<double>(steps - i) / steps;
    const double r = static_cast<double>(steps - i - 1) / steps;
    const torch::Tensor r_tensor = torch::full({batch}, r, noise.options());
    const torch::Tensor t_tensor = torch::full({batch}, t, noise.options());
    const torch::Tensor average = CheckedCall("SampleMeanFlow", u, z, r_tensor, t_tensor);
    z = z - (t - r) * average;  // (t - r) = 1 multiplies exactly: steps = 1 is e - u(e, 0, 1) bit for bit
  }
  return z;
}

torch::Tensor SampleFlowMatching(const VelocityField& u, const torch::Tensor& noise, int steps) {
  CheckSteps("SampleFlowMatching", steps);
  CheckBatched("SampleFlowMatching", "noise", noise);
  const int64_t batch = noise.size(0);
  torch::Tensor z = noise;
  for (int i = 0; i < steps; ++i) {
    const double t = static_cast<double>(steps - i) / steps;
    const double next = static_cast<double>(steps - i - 1) / steps;
    const torch::Tensor t_tensor = torch::full({batch}, t, noise.options());
    const torch::Tensor velocity = CheckedCall("SampleFlowMatching", u, z, t_tensor, t_tensor);
    z = z - (t - next) * velocity;
  }
  return z;
}

double EnergyDistance(const torch::Tensor& a, const torch::Tensor& b) {
  if (!a.defined() || !b.defined() || a.dim() != 2 || b.dim() != 2 || a.size(0) < 1 || b.size(0) < 1 ||
      a.size(1) != b.size(1)) {
    Fail("EnergyDistance: expected sample sets [n, D] and [m, D] with n, m >= 1, got " + Shape(a) + " and " + Shape(b));
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor x = a.detach().to(torch::kDouble);
  const torch::Tensor y = b.detach().to(torch::kDouble);
  // compute_mode 2: exact differences, not the |x|^2 + |y|^2 - 2xy shortcut (whose diagonal is not exactly 0).
  const auto mean_distance = [](const torch::Tensor& p, const torch::Tensor& q) {
    return torch::cdist(p, q, 2.0, 2).mean().item<double>();
  };
  return 2.0 * mean_distance(x, y) - mean_distance(x, x) - mean_distance(y, y);
}

}  // namespace mjbench::flow2act
