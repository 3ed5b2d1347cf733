// SG-SSD token fusion (policy/flow2act/ssd.h): the chunked scan against the recurrence, the whole
// stack on both scans, the spatial injection, causality, forward-mode JVPs and option checking.
// Everything in fp64.
#include "policy/flow2act/ssd.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <tuple>

namespace mjbench::flow2act {
namespace {

const torch::TensorOptions kF64 = torch::TensorOptions().dtype(torch::kFloat64);

double MaxAbsDiff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

// Per-token max |a - b| over batch and channels: [L].
torch::Tensor TokenDiff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().amax({0, 2}); }

struct ScanInputs {
  torch::Tensor x, dt, A, B, C;
};

ScanInputs RandomScanInputs(int64_t bt, int64_t l, int64_t h, int64_t p, int64_t n) {
  ScanInputs in;
  in.x = torch::randn({bt, l, h, p}, kF64);
  in.dt = torch::softplus(torch::randn({bt, l, h}, kF64) - 1.0);
  in.A = -torch::empty({h}, kF64).uniform_(0.5, 4.0);
  in.B = torch::randn({bt, l, n}, kF64);
  in.C = torch::randn({bt, l, n}, kF64);
  return in;
}

FusionOptions SmallSsd() {
  FusionOptions o;
  o.kind = "ssd";
  o.d_model = 16;
  o.layers = 2;
  o.d_state = 8;
  o.headdim = 8;  // d_inner 32, 4 heads
  o.expand = 2;
  o.d_conv = 4;
  o.chunk = 4;  // L = 11 spans three chunks, the last one partial
  return o;
}

FusionOptions SmallAttention() {
  FusionOptions o;
  o.kind = "attention";
  o.d_model = 16;
  o.layers = 2;
  o.heads = 4;
  o.mlp_ratio = 2;
  return o;
}

std::shared_ptr<TokenFusion> Build(const FusionOptions& o, uint64_t seed = 7) {
  torch::manual_seed(seed);
  auto fusion = MakeFusion(o);
  fusion->to(torch::kFloat64);
  return fusion;
}

struct Inputs {
  torch::Tensor tokens, positions, has_position;
};

Inputs RandomInputs(int64_t bt, int64_t l, int64_t d) {
  Inputs in;
  in.tokens = torch::randn({bt, l, d}, kF64);
  in.positions = torch::empty({bt, l, 3}, kF64).uniform_(-1.0, 1.0);
  in.has_position = torch::ones({bt, l}, kF64);
  return in;
}

torch::Tensor Forward(TokenFusion& fusion, const Inputs& in) {
  torch::NoGradGuard no_grad;
  return fusion.forward(in.tokens, in.positions, in.has_position);
}

void CopyParameters(torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  const auto source = from.named_parameters();
  auto target = to.named_parameters();
  ASSERT_EQ(source.size(), target.size());
  for (const auto& item : source) target[item.key()].copy_(item.value());
}

template <typename F>
std::string InvalidArgumentMessage(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<nothing thrown>";
}

// 1 ------------------------------------------------------------------------------------------

TEST(SsdScan, ChunkedEqualsRecurrence) {
  torch::manual_seed(1);
  const std::tuple<int64_t, int64_t> cases[] = {{16, 4}, {13, 4}, {3, 8}, {7, 1}, {64, 64}, {65, 16}, {1, 4}, {40, 7}};
  double worst = 0.0;
  for (const auto& [l, chunk] : cases) {
    const ScanInputs in = RandomScanInputs(/*bt=*/2, l, /*h=*/3, /*p=*/4, /*n=*/5);
    const torch::Tensor naive = SsdScanNaive(in.x, in.dt, in.A, in.B, in.C);
    const torch::Tensor chunked = SsdScanChunked(in.x, in.dt, in.A, in.B, in.C, chunk);
    ASSERT_EQ(chunked.sizes(), in.x.sizes());
    const double diff = MaxAbsDiff(naive, chunked);
    EXPECT_LT(diff, 1e-10) << "L " << l << " chunk " << chunk;
    worst = std::max(worst, diff);
  }
  std::printf("chunked vs naive scan: max abs diff %.3g\n", worst);
}

TEST(SsdScan, RecurrenceByHand) {
  // One head, P = N = 1: h_t = exp(dt A) h_{t-1} + dt B x, y = C h.
  const torch::Tensor x = torch::tensor({1.0, 2.0, -1.0}, kF64).reshape({1, 3, 1, 1});
  const torch::Tensor dt = torch::tensor({0.5, 0.25, 1.0}, kF64).reshape({1, 3, 1});
  const torch::Tensor A = torch::tensor({-2.0}, kF64);
  const torch::Tensor B = torch::tensor({1.0, 3.0, 2.0}, kF64).reshape({1, 3, 1});
  const torch::Tensor C = torch::tensor({2.0, 1.0, 0.5}, kF64).reshape({1, 3, 1});
  double h = 0.0;
  const double xs[] = {1.0, 2.0, -1.0}, dts[] = {0.5, 0.25, 1.0}, bs[] = {1.0, 3.0, 2.0}, cs[] = {2.0, 1.0, 0.5};
  const torch::Tensor y = SsdScanChunked(x, dt, A, B, C, 2).flatten();
  for (int t = 0; t < 3; ++t) {
    h = std::exp(dts[t] * -2.0) * h + dts[t] * bs[t] * xs[t];
    EXPECT_NEAR(y[t].item<double>(), cs[t] * h, 1e-14);
  }
}

// 2 ------------------------------------------------------------------------------------------

TEST(SsdFusionTest, NaiveAndChunkedStacksAgree) {
  for (bool injection : {true, false}) {
    FusionOptions o = SmallSsd();
    o.spatial_injection = injection;
    auto chunked = Build(o, 3);
    o.naive_scan = true;
    auto naive = Build(o, 11);  // different init, then the chunked stack's weights copied in
    {
      // Initial dt is 1e-3..1e-1; push it to ~1.3 so the scan's decay and inputs matter.
      torch::NoGradGuard no_grad;
      for (auto& item : chunked->named_parameters()) {
        if (item.key().find("dt_bias") != std::string::npos) item.value().fill_(1.0);
      }
    }
    CopyParameters(*chunked, *naive);
    torch::manual_seed(5);
    Inputs in = RandomInputs(2, 11, o.d_model);
    in.has_position = torch::bernoulli(torch::full({2, 11}, 0.5, kF64));
    const torch::Tensor a = Forward(*chunked, in);
    const torch::Tensor b = Forward(*naive, in);
    ASSERT_EQ(a.sizes(), in.tokens.sizes());
    const double diff = MaxAbsDiff(a, b);
    EXPECT_LT(diff, 1e-10) << "spatial_injection " << injection;
    std::printf("stack naive vs chunked (injection %d): max abs diff %.3g\n", injection, diff);

    // The same through the set_naive_scan switch on one module.
    auto* ssd = dynamic_cast<SsdFusion*>(chunked.get());
    ASSERT_NE(ssd, nullptr);
    ssd->set_naive_scan(true);
    EXPECT_LT(MaxAbsDiff(Forward(*chunked, in), a), 1e-10);
  }
}

// 3 ------------------------------------------------------------------------------------------

TEST(SsdFusionTest, SpatialInjection) {
  const int64_t l = 11, first = 4;
  const FusionOptions o = SmallSsd();
  auto fusion = Build(o);
  torch::manual_seed(9);
  Inputs in = RandomInputs(2, l, o.d_model);
  in.has_position.narrow(1, 0, first).zero_();  // tokens 0..3 have no point (e.g. text)
  in.has_position[0][7] = 0.0;                  // a point-less token after a positioned one
  Inputs moved = in;
  moved.positions = torch::empty_like(in.positions).uniform_(-1.0, 1.0);

  const torch::Tensor out = Forward(*fusion, in), out_moved = Forward(*fusion, moved);
  const torch::Tensor diff = TokenDiff(out, out_moved);
  for (int64_t i = 0; i < first; ++i) EXPECT_EQ(diff[i].item<double>(), 0.0) << "token " << i;
  for (int64_t i = first; i < l; ++i) EXPECT_GT(diff[i].item<double>(), 1e-6) << "token " << i;
  // Batch row 0, token 7 has no point of its own, yet reads the earlier points through the state.
  EXPECT_GT(MaxAbsDiff(out[0][7], out_moved[0][7]), 1e-6);

  // No token with a point: positions are ignored exactly.
  Inputs none = in, none_moved = moved;
  none.has_position = torch::zeros_like(in.has_position);
  none_moved.has_position = none.has_position;
  EXPECT_EQ(MaxAbsDiff(Forward(*fusion, none), Forward(*fusion, none_moved)), 0.0);

  // Plain Mamba-2: positions have no effect at all.
  FusionOptions plain = o;
  plain.spatial_injection = false;
  auto mamba = Build(plain);
  EXPECT_EQ(MaxAbsDiff(Forward(*mamba, in), Forward(*mamba, moved)), 0.0);
  EXPECT_EQ(mamba->named_parameters().size() + 3 * 2, fusion->named_parameters().size())
      << "each block drops phi.proj.weight, phi.proj.bias and lambda";
}

TEST(AttentionFusionTest, SpatialInjection) {
  const FusionOptions o = SmallAttention();
  auto fusion = Build(o);
  torch::manual_seed(9);
  Inputs in = RandomInputs(2, 9, o.d_model);
  in.has_position.narrow(1, 0, 3).zero_();
  Inputs moved = in;
  moved.positions = torch::empty_like(in.positions).uniform_(-1.0, 1.0);
  // Bidirectional: every token, with a point or not, sees the moved points.
  const torch::Tensor diff = TokenDiff(Forward(*fusion, in), Forward(*fusion, moved));
  EXPECT_GT(diff.min().item<double>(), 1e-6);
  Inputs none = in, none_moved = moved;
  none.has_position = torch::zeros_like(in.has_position);
  none_moved.has_position = none.has_position;
  EXPECT_EQ(MaxAbsDiff(Forward(*fusion, none), Forward(*fusion, none_moved)), 0.0);
}

// 4 ------------------------------------------------------------------------------------------

TEST(SsdFusionTest, Causal) {
  const int64_t l = 11, j = 5;
  for (bool naive : {false, true}) {
    FusionOptions o = SmallSsd();
    o.naive_scan = naive;
    auto fusion = Build(o);
    torch::manual_seed(13);
    const Inputs in = RandomInputs(2, l, o.d_model);
    const torch::Tensor base = Forward(*fusion, in);

    Inputs later = in;
    later.tokens = in.tokens.clone();
    later.tokens.select(1, j).add_(torch::randn({2, o.d_model}, kF64));
    const torch::Tensor diff = TokenDiff(base, Forward(*fusion, later));
    for (int64_t i = 0; i < j; ++i) {
      EXPECT_EQ(diff[i].item<double>(), 0.0) << "token " << i << " naive " << naive;
    }
    for (int64_t i = j; i < l; ++i) EXPECT_GT(diff[i].item<double>(), 1e-8) << "token " << i;

    Inputs first = in;
    first.tokens = in.tokens.clone();
    first.tokens.select(1, 0).add_(torch::randn({2, o.d_model}, kF64));
    const torch::Tensor last_diff = TokenDiff(base, Forward(*fusion, first));
    EXPECT_GT(last_diff[l - 1].item<double>(), 1e-8) << "the last token reads the first";
  }
}

// 5 ------------------------------------------------------------------------------------------

// Forward-mode JVP of fusion(tokens) along `tangent`, and the central difference, eps 1e-6.
void ExpectJvpMatchesDifferences(TokenFusion& fusion, const Inputs& in, const char* label) {
  torch::manual_seed(17);
  const torch::Tensor tangent = torch::randn_like(in.tokens);

  const uint64_t level = torch::autograd::forward_ad::enter_dual_level();
  const torch::Tensor dual = at::_make_dual(in.tokens, tangent, static_cast<int64_t>(level));
  const torch::Tensor out = fusion.forward(dual, in.positions, in.has_position);
  const torch::Tensor jvp = std::get<1>(at::_unpack_dual(out, static_cast<int64_t>(level))).detach().clone();
  torch::autograd::forward_ad::exit_dual_level(level);
  ASSERT_TRUE(jvp.defined()) << label;

  const double eps = 1e-6;
  torch::NoGradGuard no_grad;
  const torch::Tensor plus = fusion.forward(in.tokens + eps * tangent, in.positions, in.has_position);
  const torch::Tensor minus = fusion.forward(in.tokens - eps * tangent, in.positions, in.has_position);
  const torch::Tensor fd = (plus - minus) / (2.0 * eps);
  const double relative = ((jvp - fd).norm() / fd.norm()).item<double>();
  EXPECT_LT(relative, 1e-6) << label;
  std::printf("JVP vs central differences (%s): relative %.3g\n", label, relative);
}

TEST(FusionJvp, MatchesFiniteDifferences) {
  {
    auto fusion = Build(SmallSsd());
    torch::manual_seed(21);
    Inputs in = RandomInputs(2, 11, 16);
    in.has_position = torch::bernoulli(torch::full({2, 11}, 0.5, kF64));
    ExpectJvpMatchesDifferences(*fusion, in, "ssd chunked");
    dynamic_cast<SsdFusion&>(*fusion).set_naive_scan(true);
    ExpectJvpMatchesDifferences(*fusion, in, "ssd naive");
  }
  {
    auto fusion = Build(SmallAttention());
    torch::manual_seed(21);
    Inputs in = RandomInputs(2, 9, 16);
    in.has_position = torch::bernoulli(torch::full({2, 9}, 0.5, kF64));
    ExpectJvpMatchesDifferences(*fusion, in, "attention");
  }
}

// 6 ------------------------------------------------------------------------------------------

TEST(FusionOptionsTest, BadOptionsNameTheValue) {
  FusionOptions o = SmallSsd();
  o.kind = "lstm";
  EXPECT_THROW(MakeFusion(o), std::invalid_argument);
  EXPECT_NE(InvalidArgumentMessage([&] { MakeFusion(o); }).find("'lstm'"), std::string::npos);

  o = SmallSsd();
  o.d_model = 100;
  o.headdim = 64;  // d_inner 200
  EXPECT_THROW(MakeFusion(o), std::invalid_argument);
  std::string message = InvalidArgumentMessage([&] { MakeFusion(o); });
  EXPECT_NE(message.find("200"), std::string::npos) << message;
  EXPECT_NE(message.find("64"), std::string::npos) << message;

  o = SmallSsd();
  o.chunk = 0;
  message = InvalidArgumentMessage([&] { MakeFusion(o); });
  EXPECT_NE(message.find("chunk"), std::string::npos) << message;

  o = SmallSsd();
  o.layers = -2;
  message = InvalidArgumentMessage([&] { MakeFusion(o); });
  EXPECT_NE(message.find("layers must be positive, got -2"), std::string::npos) << message;

  o = SmallAttention();
  o.heads = 3;
  message = InvalidArgumentMessage([&] { MakeFusion(o); });
  EXPECT_NE(message.find("heads = 3"), std::string::npos) << message;

  for (const std::string& kind : {std::string("ssd"), std::string("attention")}) {
    FusionOptions ok = kind == "ssd" ? SmallSsd() : SmallAttention();
    EXPECT_NO_THROW(ValidateFusionOptions(ok));
    auto fusion = Build(ok);
    const Inputs in = RandomInputs(1, 5, 16);
    message = InvalidArgumentMessage([&] {
      fusion->forward(torch::randn({1, 5, 12}, kF64), in.positions, in.has_position);
    });
    EXPECT_NE(message.find("[1, 5, 12]"), std::string::npos) << message;
    message =
        InvalidArgumentMessage([&] { fusion->forward(in.tokens, in.positions.narrow(2, 0, 2), in.has_position); });
    EXPECT_NE(message.find("positions"), std::string::npos) << message;
  }

  const ScanInputs in = RandomScanInputs(1, 4, 2, 3, 2);
  message = InvalidArgumentMessage([&] { SsdScanChunked(in.x, in.dt, torch::ones({3}, kF64), in.B, in.C, 2); });
  EXPECT_NE(message.find("[3]"), std::string::npos) << message;
  message = InvalidArgumentMessage([&] { SsdScanChunked(in.x, in.dt, in.A, in.B, in.C, 0); });
  EXPECT_NE(message.find("got 0"), std::string::npos) << message;
}

// Timing (not an assertion): ./flow2act_ssd_test --gtest_also_run_disabled_tests
//   --gtest_filter='*Timing*'
TEST(FusionTiming, DISABLED_PrintForwardTime) {
  for (const std::string& kind : {std::string("ssd"), std::string("attention")}) {
    FusionOptions o;  // defaults: 2 layers, d_model 128
    o.kind = kind;
    torch::manual_seed(0);
    auto fusion = MakeFusion(o);
    const torch::Tensor tokens = torch::randn({1, 400, 128});
    const torch::Tensor positions = torch::rand({1, 400, 3}) * 2 - 1;
    const torch::Tensor has = torch::ones({1, 400});
    torch::NoGradGuard no_grad;
    for (int i = 0; i < 3; ++i) fusion->forward(tokens, positions, has);
    const int reps = 20;
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < reps; ++i) fusion->forward(tokens, positions, has);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / reps;
    std::printf("%s fusion forward, Bt=1 L=400 d_model=128 float32, %d threads: %.2f ms\n", kind.c_str(),
                torch::get_num_threads(), ms);
  }
}

}  // namespace
}  // namespace mjbench::flow2act
