// Tests of policy/flow2act/meanflow.h: the JVP against finite differences, one-pass against two-pass parameter
// gradients, the objectives on fields whose answer is known in closed form, the samplers, determinism,
// argument checks, and a 2-D conditional toy where MeanFlow's one step is compared with flow matching's.
#include "policy/flow2act/meanflow.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace mjbench::flow2act {
namespace {

// torch at one thread (more oversubscribes the 2-core machines).
class OneThreadEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { torch::set_num_threads(1); }
};
[[maybe_unused]] const auto* const kOneThread = ::testing::AddGlobalTestEnvironment(new OneThreadEnvironment);

// A small MLP u(z, r, t | class): input (z, t, t - r, class embedding) as MeanFlow's official code feeds the
// times, SiLU hidden layers, a LayerNorm after the first (so the JVP crosses a normalisation).
struct TimeMlpImpl : torch::nn::Module {
  TimeMlpImpl(int64_t dim, int64_t width, int64_t classes, int64_t embed = 16, int64_t fourier = 0)
      : fourier_(fourier) {
    const int64_t in = dim + 2 + 4 * fourier + (classes > 0 ? embed : 0);
    if (classes > 0) embedding = register_module("embedding", torch::nn::Embedding(classes, embed));
    first = register_module("first", torch::nn::Linear(in, width));
    norm = register_module("norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({width})));
    second = register_module("second", torch::nn::Linear(width, width));
    third = register_module("third", torch::nn::Linear(width, width));
    out = register_module("out", torch::nn::Linear(width, dim));
  }

  torch::Tensor forward(const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t,
                        const torch::Tensor& label = {}) {
    std::vector<torch::Tensor> inputs = {z, t.unsqueeze(1), (t - r).unsqueeze(1)};
    for (int64_t k = 0; k < fourier_; ++k) {
      const double f = M_PI * std::pow(2.0, static_cast<double>(k));
      inputs.push_back(torch::sin(f * t).unsqueeze(1));
      inputs.push_back(torch::cos(f * t).unsqueeze(1));
      inputs.push_back(torch::sin(f * (t - r)).unsqueeze(1));
      inputs.push_back(torch::cos(f * (t - r)).unsqueeze(1));
    }
    if (!embedding.is_empty()) inputs.push_back(embedding->forward(label));
    torch::Tensor h = first->forward(torch::cat(inputs, 1));
    h = torch::silu(norm->forward(h));
    h = torch::silu(second->forward(h));
    h = torch::silu(third->forward(h));
    return out->forward(h);
  }

  torch::nn::Embedding embedding{nullptr};
  torch::nn::Linear first{nullptr}, second{nullptr}, third{nullptr}, out{nullptr};
  torch::nn::LayerNorm norm{nullptr};
  int64_t fourier_ = 0;
};
TORCH_MODULE(TimeMlp);

double MaxAbs(const torch::Tensor& tensor) { return tensor.abs().max().item<double>(); }
double RelativeError(const torch::Tensor& value, const torch::Tensor& reference) {
  return MaxAbs(value - reference) / std::max(MaxAbs(reference), 1e-300);
}

torch::TensorOptions F64() { return torch::TensorOptions(torch::kDouble); }

// Expects `call` to throw std::invalid_argument whose message contains `needle`.
template <typename Call>
void ExpectInvalid(Call call, const std::string& needle) {
  try {
    call();
    ADD_FAILURE() << "no exception; expected one naming '" << needle << "'";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find(needle), std::string::npos)
        << "message '" << error.what() << "' does not name '" << needle << "'";
  }
}

// No forward-AD level is left open: a fresh one gets index 0.
void ExpectNoOpenDualLevel() {
  const uint64_t level = torch::autograd::forward_ad::enter_dual_level();
  torch::autograd::forward_ad::exit_dual_level(level);
  EXPECT_EQ(level, 0u);
}

TEST(MeanFlowTimes, SortedLogitNormalWithExactFractionEqual) {
  auto generator = at::detail::createCPUGenerator(3);
  FlowObjectiveOptions options;
  options.fraction_r_equals_t = 0.3;
  const int64_t batch = 1000;
  const FlowTimes times = SampleMeanFlowTimes(batch, options, generator, F64());
  ASSERT_EQ(times.r.sizes(), torch::IntArrayRef({batch}));
  EXPECT_EQ(times.t.scalar_type(), torch::kDouble);
  EXPECT_TRUE((times.r <= times.t).all().item<bool>());
  EXPECT_TRUE(((times.r > 0) & (times.t < 1)).all().item<bool>());
  EXPECT_EQ((times.r == times.t).sum().item<int64_t>(), 300);
  // The r = t rows are spread over the batch, not the first ones.
  EXPECT_LT((times.r.slice(0, 0, 300) == times.t.slice(0, 0, 300)).sum().item<int64_t>(), 200);

  // Without the r = t subset, {r, t} together are the two logit-normal draws: logit has the options' moments.
  options.fraction_r_equals_t = 0.0;
  options.time_mean = -0.4;
  options.time_std = 1.0;
  const FlowTimes sorted = SampleMeanFlowTimes(20000, options, generator, F64());
  const torch::Tensor both = torch::logit(torch::cat({sorted.r, sorted.t}));
  EXPECT_NEAR(both.mean().item<double>(), -0.4, 0.03);
  EXPECT_NEAR(both.std().item<double>(), 1.0, 0.03);
  EXPECT_TRUE((sorted.r < sorted.t).all().item<bool>());

  options.flow_matching_time_mean = 0.5;
  options.flow_matching_time_std = 0.5;
  const torch::Tensor fm = torch::logit(SampleFlowMatchingTimes(20000, options, generator, F64()));
  EXPECT_NEAR(fm.mean().item<double>(), 0.5, 0.02);
  EXPECT_NEAR(fm.std().item<double>(), 0.5, 0.02);
}

TEST(MeanFlowTimes, UniformWithSubsetsFromZero) {
  auto generator = at::detail::createCPUGenerator(5);
  FlowObjectiveOptions options;
  options.time_distribution = TimeDistribution::kUniform;
  options.fraction_r_equals_t = 0.5;
  options.fraction_r_zero = 0.25;
  const FlowTimes times = SampleMeanFlowTimes(1000, options, generator, F64());
  const torch::Tensor from_zero = times.r == 0;
  EXPECT_EQ(from_zero.sum().item<int64_t>(), 250);
  EXPECT_EQ((times.r == times.t).sum().item<int64_t>(), 500);  // disjoint from the r = 0 subset
  EXPECT_TRUE((times.r <= times.t).all().item<bool>());
  EXPECT_TRUE((times.t > 0).all().item<bool>());
  // The r = 0 rows are spread over the batch too, and their t spans (0, 1): the larger of two uniforms.
  EXPECT_LT(from_zero.slice(0, 0, 250).sum().item<int64_t>(), 150);
  const torch::Tensor t_from_zero = times.t.masked_select(from_zero);
  EXPECT_GT(t_from_zero.max().item<double>(), 0.95);
  EXPECT_LT(t_from_zero.min().item<double>(), 0.2);

  // Without the subsets, {r, t} are two uniform draws: mean 1/2, variance 1/12.
  options.fraction_r_equals_t = 0.0;
  options.fraction_r_zero = 0.0;
  const FlowTimes sorted = SampleMeanFlowTimes(20000, options, generator, F64());
  const torch::Tensor both = torch::cat({sorted.r, sorted.t});
  EXPECT_NEAR(both.mean().item<double>(), 0.5, 0.01);
  EXPECT_NEAR(both.var().item<double>(), 1.0 / 12.0, 0.003);
  EXPECT_NEAR(sorted.t.mean().item<double>(), 2.0 / 3.0, 0.01);  // the larger of two uniforms
  const torch::Tensor fm = SampleFlowMatchingTimes(20000, options, generator, F64());
  EXPECT_NEAR(fm.mean().item<double>(), 0.5, 0.01);
  EXPECT_GT((fm > 0.95).sum().item<int64_t>(), 800);  // t near 1, where sampling starts, is not rare

  options.fraction_r_equals_t = 0.8;
  options.fraction_r_zero = 0.3;
  ExpectInvalid([&] { SampleMeanFlowTimes(4, options, generator); }, "fraction_r_zero = 0.3");
}

TEST(MeanFlowJvp, AnalyticField) {
  auto generator = at::detail::createCPUGenerator(1);
  const torch::Tensor z = torch::randn({5, 3}, generator, F64());
  const torch::Tensor v = torch::randn({5, 3}, generator, F64());
  const torch::Tensor r = torch::rand({5}, generator, F64()) * 0.5;
  const torch::Tensor t = r + 0.4;
  // u = z t^2 + sin(r): du/dt along (v, 0, 1) = v t^2 + 2 z t.
  const VelocityField u = [](const torch::Tensor& zz, const torch::Tensor& rr, const torch::Tensor& tt) {
    return zz * tt.pow(2).unsqueeze(1) + torch::sin(rr).unsqueeze(1);
  };
  const auto [value, dudt] = MeanFlowJvp(u, z, r, t, v);
  EXPECT_LT(RelativeError(value, u(z, r, t)), 1e-15);
  EXPECT_LT(RelativeError(dudt, v * t.pow(2).unsqueeze(1) + 2 * z * t.unsqueeze(1)), 1e-14);
  EXPECT_FALSE(dudt.requires_grad());

  // r and t the same tensor: only t carries the tangent. u = z r has du/dt = v r along (v, 0, 1).
  const VelocityField zr = [](const torch::Tensor& zz, const torch::Tensor& rr, const torch::Tensor&) {
    return zz * rr.unsqueeze(1);
  };
  const auto [same_value, same_dudt] = MeanFlowJvp(zr, z, t, t, v);
  EXPECT_LT(RelativeError(same_dudt, v * t.unsqueeze(1)), 1e-15);
  // A field independent of z and t has a zero (not undefined) tangent.
  const VelocityField constant = [](const torch::Tensor& zz, const torch::Tensor&, const torch::Tensor&) {
    return torch::ones_like(zz.detach());
  };
  const auto [ones, zero] = MeanFlowJvp(constant, z, r, t, v);
  ASSERT_TRUE(zero.defined());
  EXPECT_EQ(MaxAbs(zero), 0.0);
  // The inputs are left without tangents.
  EXPECT_FALSE(z._fw_grad(0).defined());
  EXPECT_FALSE(t._fw_grad(0).defined());
  ExpectNoOpenDualLevel();
}

TEST(MeanFlowJvp, MatchesCentralFiniteDifferencesOfMlp) {
  torch::manual_seed(11);
  TimeMlp net(3, 32, 0);
  net->to(torch::kDouble);
  auto generator = at::detail::createCPUGenerator(2);
  const torch::Tensor z = torch::randn({16, 3}, generator, F64());
  const torch::Tensor v = torch::randn({16, 3}, generator, F64());
  const FlowTimes times = SampleMeanFlowTimes(16, FlowObjectiveOptions(), generator, F64());
  const VelocityField u = [&](const torch::Tensor& zz, const torch::Tensor& rr, const torch::Tensor& tt) {
    return net->forward(zz, rr, tt);
  };
  const auto [value, dudt] = MeanFlowJvp(u, z, times.r, times.t, v);
  torch::NoGradGuard no_grad;
  const double h = 1e-5;
  const torch::Tensor fd = (u(z + h * v, times.r, times.t + h) - u(z - h * v, times.r, times.t - h)) / (2 * h);
  const double error = RelativeError(dudt, fd);
  std::cout << "JVP vs central differences (h = 1e-5): relative error " << error << "\n";
  EXPECT_LT(error, 1e-7);
  EXPECT_LT(RelativeError(value, u(z, times.r, times.t)), 1e-14);
}

TEST(MeanFlowJvp, ExitsTheDualLevelWhenTheFieldThrows) {
  const torch::Tensor z = torch::zeros({2, 2}, F64());
  const torch::Tensor time = torch::full({2}, 0.5, F64());
  const VelocityField throwing = [](const torch::Tensor&, const torch::Tensor&, const torch::Tensor&) -> torch::Tensor {
    throw std::runtime_error("field failed");
  };
  EXPECT_THROW(MeanFlowJvp(throwing, z, time, time, z), std::runtime_error);
  ExpectNoOpenDualLevel();
  const VelocityField wrong_shape = [](const torch::Tensor& zz, const torch::Tensor&, const torch::Tensor&) {
    return zz.sum(1);
  };
  ExpectInvalid([&] { MeanFlowJvp(wrong_shape, z, time, time, z); }, "returned [2]");
  ExpectNoOpenDualLevel();
  const VelocityField identity = [](const torch::Tensor& zz, const torch::Tensor&, const torch::Tensor&) { return zz; };
  const auto [value, dudt] = MeanFlowJvp(identity, z, time, time, z + 1);
  EXPECT_EQ(MaxAbs(dudt - 1), 0.0);
}

// Reference for the one-pass loss: a plain forward gives u, a separate JVP pass gives du/dt.
torch::Tensor TwoPassMeanFlowLoss(const VelocityField& u, const torch::Tensor& x, const torch::Tensor& e,
                                  const torch::Tensor& r, const torch::Tensor& t, const FlowObjectiveOptions& options) {
  const torch::Tensor tb = t.unsqueeze(1), rb = r.unsqueeze(1);
  const torch::Tensor z = (1 - tb) * x + tb * e, v = e - x;
  torch::Tensor dudt;
  {
    torch::NoGradGuard no_grad;  // forward AD does not need grad mode
    dudt = MeanFlowJvp(u, z, r, t, v).second;
  }
  const torch::Tensor target = v - (tb - rb) * dudt;
  const torch::Tensor error = (u(z, r, t) - target).pow(2).sum(1);
  if (options.adaptive_p == 0.0) return error.mean();
  return (error / (error.detach() + options.adaptive_c).pow(options.adaptive_p)).mean();
}

TEST(MeanFlowLoss, OnePassParameterGradientsEqualTwoPass) {
  torch::manual_seed(5);
  TimeMlp net(4, 32, 0);
  net->to(torch::kDouble);
  const VelocityField u = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
    return net->forward(z, r, t);
  };
  auto generator = at::detail::createCPUGenerator(9);
  const torch::Tensor x = torch::randn({64, 4}, generator, F64()) * 2 + 1;
  const torch::Tensor e = torch::randn({64, 4}, generator, F64());
  const FlowTimes times = SampleMeanFlowTimes(64, FlowObjectiveOptions(), generator, F64());
  for (const double p : {1.0, 0.5, 0.0}) {
    FlowObjectiveOptions options;
    options.adaptive_p = p;
    net->zero_grad();
    const FlowLoss one = MeanFlowLossGiven(u, x, e, times.r, times.t, options);
    one.loss.backward();
    std::vector<torch::Tensor> one_grads;
    for (const auto& parameter : net->parameters()) one_grads.push_back(parameter.grad().clone());
    net->zero_grad();
    const torch::Tensor two = TwoPassMeanFlowLoss(u, x, e, times.r, times.t, options);
    two.backward();
    EXPECT_LT(std::abs(one.loss.item<double>() - two.item<double>()), 1e-12 * std::abs(two.item<double>()));
    EXPECT_FALSE(one.raw_error.requires_grad());
    EXPECT_EQ(one.raw_error.sizes(), torch::IntArrayRef({64}));
    double worst = 0.0;
    const auto parameters = net->parameters();
    for (size_t i = 0; i < parameters.size(); ++i) {
      worst = std::max(worst, RelativeError(one_grads[i], parameters[i].grad()));
    }
    std::cout << "one-pass vs two-pass parameter gradients, p = " << p << ": max relative difference " << worst << "\n";
    EXPECT_LT(worst, 1e-10) << "p = " << p;
  }
}

// A point mass at mu: every path is straight, u(z, r, t) = v(z, t) = (z - mu) / t, so both losses vanish and
// every sampler lands on mu whatever its step count.
TEST(FlowObjectives, PointMassFieldIsExact) {
  const torch::Tensor mu = torch::tensor({0.7, -1.3, 2.0}, F64());
  const VelocityField u = [&](const torch::Tensor& z, const torch::Tensor&, const torch::Tensor& t) {
    return (z - mu) / t.unsqueeze(1);
  };
  const torch::Tensor x = mu.expand({128, 3}).clone();
  auto generator = at::detail::createCPUGenerator(4);
  FlowObjectiveOptions options;
  EXPECT_LT(MeanFlowLoss(u, x, options, generator).loss.item<double>(), 1e-24);
  EXPECT_LT(FlowMatchingLoss(u, x, options, generator).loss.item<double>(), 1e-24);
  const torch::Tensor noise = torch::randn({128, 3}, generator, F64());
  for (const int steps : {1, 3, 16}) {
    EXPECT_LT(MaxAbs(SampleMeanFlow(u, noise, steps) - mu), 1e-12) << steps;
    EXPECT_LT(MaxAbs(SampleFlowMatching(u, noise, steps) - mu), 1e-12) << steps;
  }
}

// Data N(0, s^2 I): the marginal flow is z_t = sigma_t xi with sigma_t^2 = (1 - t)^2 s^2 + t^2, so the exact
// average velocity is u = z (1 - sigma_r / sigma_t) / (t - r) and the instantaneous one z sigma_t' / sigma_t.
// At the exact field the expected loss gradient along u_theta = theta u vanishes; the MeanFlow target's
// (t - r) du/dt term is what makes it vanish for r < t.
TEST(FlowObjectives, GaussianExactFieldIsStationary) {
  const double s = 0.5;
  const auto sigma = [s](const torch::Tensor& time) { return torch::sqrt((1 - time).pow(2) * s * s + time.pow(2)); };
  const auto average = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
    return z * ((1 - sigma(r) / sigma(t)) / (t - r)).unsqueeze(1);
  };
  const auto instantaneous = [&](const torch::Tensor& z, const torch::Tensor& t) {
    const torch::Tensor derivative = ((t - 1) * s * s + t) / sigma(t).pow(2);
    return z * derivative.unsqueeze(1);
  };
  const int64_t batch = 200000;
  auto generator = at::detail::createCPUGenerator(21);
  const torch::Tensor x = torch::randn({batch, 2}, generator, F64()) * s;
  const torch::Tensor e = torch::randn({batch, 2}, generator, F64());
  FlowObjectiveOptions options;
  options.fraction_r_equals_t = 0.0;
  options.adaptive_p = 0.0;
  FlowTimes times = SampleMeanFlowTimes(batch, options, generator, F64());
  times.r = torch::minimum(times.r, times.t - 0.05);  // keep 1 / (t - r) tame

  const auto gradient = [&](double theta_value, bool mean_flow) {
    const torch::Tensor theta = torch::tensor(theta_value, F64().requires_grad(true));
    const VelocityField u = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
      return theta * (mean_flow ? average(z, r, t) : instantaneous(z, t));
    };
    const FlowLoss loss = mean_flow ? MeanFlowLossGiven(u, x, e, times.r, times.t, options)
                                    : FlowMatchingLossGiven(u, x, e, times.t, options);
    loss.loss.backward();
    return theta.grad().item<double>();
  };
  const double mf_exact = gradient(1.0, true), mf_off = gradient(1.2, true);
  const double fm_exact = gradient(1.0, false), fm_off = gradient(1.2, false);
  std::cout << "d loss / d theta at the exact Gaussian field: MeanFlow " << mf_exact << " (theta 1.2: " << mf_off
            << "), flow matching " << fm_exact << " (theta 1.2: " << fm_off << ")\n";
  EXPECT_LT(std::abs(mf_exact), 0.05 * std::abs(mf_off));
  EXPECT_LT(std::abs(fm_exact), 0.05 * std::abs(fm_off));
}

TEST(FlowObjectives, SameSeedGivesBitIdenticalLosses) {
  torch::manual_seed(8);
  TimeMlp net(2, 16, 3);
  const torch::Tensor label = torch::arange(32, torch::kLong) % 3;
  const VelocityField u = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
    return net->forward(z, r, t, label);
  };
  const torch::Tensor x = torch::randn({32, 2});
  const auto run = [&](uint64_t seed, bool mean_flow) {
    auto generator = at::detail::createCPUGenerator(seed);
    return mean_flow ? MeanFlowLoss(u, x, FlowObjectiveOptions(), generator)
                     : FlowMatchingLoss(u, x, FlowObjectiveOptions(), generator);
  };
  for (const bool mean_flow : {true, false}) {
    const FlowLoss a = run(42, mean_flow), b = run(42, mean_flow), c = run(43, mean_flow);
    EXPECT_TRUE(torch::equal(a.loss, b.loss)) << mean_flow;
    EXPECT_TRUE(torch::equal(a.raw_error, b.raw_error)) << mean_flow;
    EXPECT_FALSE(torch::equal(a.loss, c.loss)) << mean_flow;
  }
}

TEST(FlowSamplers, OneStepIsExactlyTheUpdateAndStepsAreUniform) {
  auto generator = at::detail::createCPUGenerator(6);
  const torch::Tensor noise = torch::randn({7, 2}, generator);
  std::vector<std::pair<float, float>> calls;
  const VelocityField u = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
    calls.emplace_back(r[0].item<float>(), t[0].item<float>());
    return torch::sin(3 * z) * t.unsqueeze(1) + torch::cos(z) * r.unsqueeze(1) + 0.3;
  };
  const torch::Tensor zeros = torch::zeros({7}), ones = torch::ones({7});
  EXPECT_TRUE(torch::equal(SampleMeanFlow(u, noise, 1), noise - u(noise, zeros, ones)));
  EXPECT_TRUE(torch::equal(SampleFlowMatching(u, noise, 1), noise - u(noise, ones, ones)));

  calls.clear();
  SampleMeanFlow(u, noise, 4);
  const std::vector<std::pair<float, float>> intervals = {{0.75f, 1.f}, {0.5f, 0.75f}, {0.25f, 0.5f}, {0.f, 0.25f}};
  EXPECT_EQ(calls, intervals);
  calls.clear();
  SampleFlowMatching(u, noise, 4);
  const std::vector<std::pair<float, float>> euler = {{1.f, 1.f}, {0.75f, 0.75f}, {0.5f, 0.5f}, {0.25f, 0.25f}};
  EXPECT_EQ(calls, euler);
}

TEST(FlowObjectives, InvalidArgumentsThrow) {
  const VelocityField u = [](const torch::Tensor& z, const torch::Tensor&, const torch::Tensor&) { return z; };
  const torch::Tensor x = torch::zeros({4, 2});
  auto generator = at::detail::createCPUGenerator(1);
  ExpectInvalid([&] { SampleMeanFlow(u, x, 0); }, "steps must be >= 1, got 0");
  ExpectInvalid([&] { SampleFlowMatching(u, x, -2); }, "got -2");
  FlowObjectiveOptions options;
  options.fraction_r_equals_t = 1.5;
  ExpectInvalid([&] { MeanFlowLoss(u, x, options, generator); }, "fraction_r_equals_t = 1.5");
  options.fraction_r_equals_t = -0.1;
  ExpectInvalid([&] { SampleMeanFlowTimes(4, options, generator); }, "fraction_r_equals_t = -0.1");
  options = FlowObjectiveOptions();
  options.adaptive_p = -1;
  ExpectInvalid([&] { FlowMatchingLoss(u, x, options, generator); }, "adaptive_p = -1");
  options = FlowObjectiveOptions();
  options.adaptive_c = 0;
  ExpectInvalid([&] { MeanFlowLoss(u, x, options, generator); }, "adaptive_c = 0");
  options = FlowObjectiveOptions();
  options.time_std = std::nan("");
  ExpectInvalid([&] { MeanFlowLoss(u, x, options, generator); }, "time_std");
  options = FlowObjectiveOptions();
  ExpectInvalid([&] { SampleMeanFlowTimes(0, options, generator); }, "batch must be >= 1, got 0");
  const torch::Tensor half = torch::full({4}, 0.5);
  ExpectInvalid([&] { MeanFlowLossGiven(u, x, torch::zeros({4, 3}), half, half, options); }, "[4, 3]");
  ExpectInvalid([&] { MeanFlowLossGiven(u, x, x, torch::full({3}, 0.5), half, options); }, "r must be [4]");
  ExpectInvalid([&] { FlowMatchingLossGiven(u, x, x, half.to(torch::kDouble), options); }, "t must be [4]");
  ExpectInvalid([&] { MeanFlowJvp(u, x, half, half, torch::zeros({4, 1})); }, "v [4, 1]");
  ExpectInvalid([&] { MeanFlowLoss(u, torch::zeros({4}), options, generator); }, "x must be");
  const VelocityField flat = [](const torch::Tensor& z, const torch::Tensor&, const torch::Tensor&) {
    return z.flatten();
  };
  ExpectInvalid([&] { SampleMeanFlow(flat, x, 1); }, "returned [8]");
  ExpectInvalid([&] { FlowMatchingLoss(flat, x, options, generator); }, "returned [8]");
  ExpectInvalid([&] { EnergyDistance(torch::zeros({3, 2}), torch::zeros({3, 3})); }, "[3, 3]");
  ExpectNoOpenDualLevel();
}

TEST(EnergyDistance, ZeroForIdenticalSetsAndKnownForShiftedPoints) {
  const torch::Tensor a = torch::tensor({{0.0, 0.0}, {1.0, 0.0}}, F64());
  EXPECT_NEAR(EnergyDistance(a, a), 0.0, 1e-15);
  // Single points at distance 5: 2 * 5 - 0 - 0.
  EXPECT_NEAR(EnergyDistance(torch::tensor({{0.0, 0.0}}), torch::tensor({{3.0, 4.0}})), 10.0, 1e-12);
  // {0, 1} vs {0}: 2 * 0.5 - 0.5 - 0.
  EXPECT_NEAR(EnergyDistance(a, torch::tensor({{0.0, 0.0}}, F64())), 0.5, 1e-15);
}

// ---- 2-D conditional toy -----------------------------------------------------------------------------------

// Three classes, each a mixture of 2 or 3 tight Gaussians (std 0.1) at class-dependent places.
class ToyData {
 public:
  ToyData() {
    const float nan = std::nanf("");
    centers_ = torch::tensor({-1.0f, 0.8f, 1.0f, 0.8f, nan, nan,       // class 0: two modes
                              -1.2f, -0.8f, 0.0f, -0.8f, 1.2f, -0.8f,  // class 1: three in a row
                              0.0f, 1.2f, -1.0f, -0.6f, 1.0f, -0.6f})  // class 2: a triangle
                   .view({3, 3, 2});
    modes_ = torch::tensor({2.0f, 3.0f, 3.0f});
  }

  // x [n, 2] of the given classes [n].
  torch::Tensor Sample(const torch::Tensor& label, at::Generator& generator) const {
    const int64_t n = label.size(0);
    const torch::Tensor mode =
        (torch::rand({n}, generator) * modes_.index_select(0, label)).floor().to(torch::kLong).clamp_max(2);
    const torch::Tensor center = centers_.index({label, mode});
    return center + 0.1f * torch::randn({n, 2}, generator);
  }

 private:
  torch::Tensor centers_, modes_;
};

struct ToyRun {
  TimeMlp net{nullptr};
  double seconds = 0.0;
};

ToyRun TrainToy(bool mean_flow, int steps, int64_t batch, const ToyData& data) {
  ToyRun run;
  torch::manual_seed(2024);  // identical initial networks for both objectives
  run.net = TimeMlp(2, 96, 3);
  const double lr = 2e-3;
  torch::optim::AdamW optimizer(run.net->parameters(), torch::optim::AdamWOptions(lr).weight_decay(0.0));
  auto data_generator = at::detail::createCPUGenerator(2031);
  auto loss_generator = at::detail::createCPUGenerator(8);
  const FlowObjectiveOptions options;  // the defaults: logit-normal(-0.4, 1), half with r = t, p = 1
  const auto start = std::chrono::steady_clock::now();
  for (int step = 0; step < steps; ++step) {
    // cosine decay to 5% of lr
    const double progress = static_cast<double>(step) / steps;
    const double current = lr * (0.05 + 0.95 * 0.5 * (1 + std::cos(M_PI * progress)));
    for (auto& group : optimizer.param_groups()) {
      static_cast<torch::optim::AdamWOptions&>(group.options()).lr(current);
    }
    const torch::Tensor label = torch::randint(0, 3, {batch}, data_generator, torch::kLong);
    const torch::Tensor x = data.Sample(label, data_generator);
    const VelocityField u = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
      return run.net->forward(z, r, t, label);
    };
    const FlowLoss loss =
        mean_flow ? MeanFlowLoss(u, x, options, loss_generator) : FlowMatchingLoss(u, x, options, loss_generator);
    optimizer.zero_grad();
    loss.loss.backward();
    optimizer.step();
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

TEST(FlowToy, MeanFlowOneStepMatchesMultimodalDataWhereFlowMatchingNeedsManySteps) {
  const ToyData data;
  const int steps = 3000;
  const int64_t batch = 256;
  const ToyRun mf = TrainToy(/*mean_flow=*/true, steps, batch, data);
  const ToyRun fm = TrainToy(/*mean_flow=*/false, steps, batch, data);

  torch::NoGradGuard no_grad;
  auto generator = at::detail::createCPUGenerator(99);
  const int64_t n = 2000;
  double mf1 = 0, fm1 = 0, fm16 = 0, baseline = 0, ignored = 0;
  for (int64_t c = 0; c < 3; ++c) {
    const torch::Tensor label = torch::full({n}, c, torch::kLong);
    const auto field = [&label](TimeMlp net) -> VelocityField {
      return [&label, net](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) mutable {
        return net->forward(z, r, t, label);
      };
    };
    const torch::Tensor noise = torch::randn({n, 2}, generator);
    const torch::Tensor reference = data.Sample(label, generator);
    const torch::Tensor other = data.Sample(label, generator);
    mf1 += EnergyDistance(SampleMeanFlow(field(mf.net), noise, 1), reference) / 3;
    fm1 += EnergyDistance(SampleFlowMatching(field(fm.net), noise, 1), reference) / 3;
    fm16 += EnergyDistance(SampleFlowMatching(field(fm.net), noise, 16), reference) / 3;
    baseline += EnergyDistance(other, reference) / 3;
    // What a sampler that ignored the condition would score: the mixture of all three classes.
    const torch::Tensor any_class = data.Sample(torch::randint(0, 3, {n}, generator, torch::kLong), generator);
    ignored += EnergyDistance(any_class, reference) / 3;
  }
  std::cout << "toy (" << steps << " AdamW steps, batch " << batch << "; training " << mf.seconds << " s MeanFlow, "
            << fm.seconds << " s flow matching)\n"
            << "energy distance vs fresh data, mean over 3 classes (n = " << n << "): MeanFlow 1-step " << mf1
            << ", FM 1-step " << fm1 << ", FM 16-step " << fm16 << ", data vs data " << baseline
            << ", condition ignored " << ignored << "\n";
  RecordProperty("train_steps", steps);
  RecordProperty("ed_meanflow_1", std::to_string(mf1));
  RecordProperty("ed_fm_1", std::to_string(fm1));
  RecordProperty("ed_fm_16", std::to_string(fm16));
  RecordProperty("ed_data_vs_data", std::to_string(baseline));
  RecordProperty("ed_condition_ignored", std::to_string(ignored));
  // Measured here: MeanFlow 1-step 0.056, FM 1-step 0.66, FM 16-step 0.007, condition ignored 0.34. One
  // MeanFlow step lands on the right class's modes (6x closer than ignoring the class, 12x closer than one
  // flow-matching step) but not yet as tightly as 16 flow-matching steps at this budget.
  EXPECT_LT(mf1, 0.25 * ignored);
  EXPECT_LT(fm16, 0.1 * ignored);
  EXPECT_GT(fm1, 5 * mf1);
}

}  // namespace
}  // namespace mjbench::flow2act
