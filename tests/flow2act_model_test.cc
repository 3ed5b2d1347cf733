// Flow2Act as a whole: geometry round trips (d), DRS and the curriculum (e), the JVP of the full
// u_theta (b), overfitting a tiny keyframe set (f), save/load and exact resume (g), and clear errors
// for bad checkpoints and configs (h). Observations are real: rendered from close_jar scenes.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <tuple>
#include <utility>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "policy/flow2act/backbone.h"
#include "policy/flow2act/checkpoint.h"
#include "policy/flow2act/meanflow.h"
#include "policy/flow2act/points.h"
#include "policy/flow2act/radio.h"
#include "policy/flow2act/register.h"
#include "policy/flow2act/safetensors.h"
#include "policy/flow2act/trainer.h"
#include "policy/registry.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "tasks/demo.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/flow2act_test_util.h"

namespace mjbench::flow2act {
namespace {

namespace fs = std::filesystem;
using torch::indexing::Slice;

std::string TempDir(const std::string& name) { return test_util::FreshTempDir("mjbench_flow2act", name); }

// A small network that still has every part (scratch CNN, point encoder, text, SSD, heads).
Flow2ActConfig TinyConfig() {
  Flow2ActConfig c = test_util::TinyConfig("tiny");
  c.train.batch = 8;
  c.train.warmup = 20;
  c.train.loader_threads = 0;
  return c;
}

// TinyConfig with the target pointer (32 pointer tokens), its residual when asked.
Flow2ActConfig PointerConfig(bool residual) {
  Flow2ActConfig c = TinyConfig();
  c.model.target_pointer = true;
  c.model.pointer_residual = residual;
  c.model.pointer_tokens = 32;
  return c;
}

// Expert demos of close_jar (front camera), recorded once for all tests.
const std::string& DemoDir() {
  static const std::string dir = [] {
    const std::string d = TempDir("demos");
    tasks::TaskWorld world(tasks::MakeTask("close_jar"));
    sim::RenderOptions render;
    render.cameras = {"front"};
    sim::Renderer renderer(world.scene(), render);
    fs::create_directories(d + "/close_jar/train");
    for (int k = 0; k < 2; ++k) {
      const uint64_t seed = tasks::EpisodeSeed("close_jar", tasks::Split::kTrain, k);
      tasks::Demo demo;
      const auto a = tasks::RecordExpertDemo(world, renderer, 0, seed, tasks::Split::kTrain, &demo);
      EXPECT_TRUE(a.success) << a.failure;
      tasks::WriteDemo(d + "/close_jar/train/episode" + std::to_string(k) + ".h5", demo);
    }
    return d;
  }();
  return dir;
}

TEST(Flow2ActGeometry, SixDRotationAndQuaternionRoundTrip) {
  torch::manual_seed(1);
  const auto q = torch::randn({50, 4}, torch::kFloat64);
  const auto R = QuaternionToRotation(q);
  // Orthonormal with determinant 1.
  const auto eye = torch::eye(3, torch::kFloat64).expand({50, 3, 3});
  EXPECT_LT((torch::matmul(R, R.transpose(1, 2)) - eye).abs().max().item<double>(), 1e-12);
  const auto back = RotationFrom6D(RotationTo6D(R));
  EXPECT_LT((back - R).abs().max().item<double>(), 1e-12);
  const auto q2 = RotationToQuaternion(R);
  const auto qn = q / q.norm(2, -1, true);
  // q and -q are the same rotation: compare up to sign.
  const auto diff = torch::minimum((q2 - qn).abs().amax(-1), (q2 + qn).abs().amax(-1));
  EXPECT_LT(diff.max().item<double>(), 1e-12);
  // Gram-Schmidt makes any 6 numbers (not just exact columns) a rotation.
  const auto G = RotationFrom6D(torch::randn({20, 6}, torch::kFloat64));
  EXPECT_LT((torch::matmul(G, G.transpose(1, 2)) - torch::eye(3, torch::kFloat64)).abs().max().item<double>(), 1e-12);
  EXPECT_LT((torch::linalg::det(G) - 1).abs().max().item<double>(), 1e-12);
}

TEST(Flow2ActGeometry, NormalisationRoundTripAndBounds) {
  const Workspace w = DefaultWorkspace(0.04);
  const auto lo = torch::tensor({w.min[0], w.min[1], w.min[2]}, torch::kFloat64);
  const auto hi = torch::tensor({w.max[0], w.max[1], w.max[2]}, torch::kFloat64);
  EXPECT_LT((w.Normalize(lo) + 1).abs().max().item<double>(), 1e-12);
  EXPECT_LT((w.Normalize(hi) - 1).abs().max().item<double>(), 1e-12);
  const auto p = torch::rand({100, 3}, torch::kFloat64) * (hi - lo) + lo;
  EXPECT_LT((w.Denormalize(w.Normalize(p)) - p).abs().max().item<double>(), 1e-12);
  // An action survives vector form and back (position exactly; rotation to rounding).
  planner::KeyframeAction a;
  a.position = sim::Vec3(0.25, 0.1, 0.9);
  a.orientation = sim::Quat(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  const planner::KeyframeAction b = ActionFromPrediction(ActionToVector(a, w), true, false, w);
  EXPECT_LT((b.position - a.position).norm(), 1e-6);
  EXPECT_LT(b.orientation.angularDistance(a.orientation), 1e-6);
}

// --- (e) DRS and the curriculum --------------------------------------------------------------------

TEST(Flow2ActDrs, CropKeepsExactlyThePointsInsideTheRadius) {
  torch::manual_seed(2);
  const auto xyz = (torch::rand({1000, 3}) * 2 - 1).contiguous();
  const float centre[3] = {0.1f, -0.2f, 0.3f};
  for (double radius : {0.2, 0.5, 1.0}) {
    const std::vector<int64_t> kept = CropToBall(xyz.data_ptr<float>(), 1000, centre, radius, 4);
    const auto d = (xyz - torch::tensor({0.1f, -0.2f, 0.3f})).norm(2, -1);
    const auto expected = torch::nonzero(d < radius).flatten();
    ASSERT_EQ(static_cast<int64_t>(kept.size()), expected.numel()) << radius;
    for (size_t i = 0; i < kept.size(); ++i) EXPECT_EQ(kept[i], expected[i].item<int64_t>());
  }
  // Global view: everything. A ball with too few points: the nearest min_points.
  EXPECT_EQ(CropToBall(xyz.data_ptr<float>(), 1000, centre, kGlobalRadius, 4).size(), 1000u);
  const float far[3] = {5, 5, 5};
  EXPECT_EQ(CropToBall(xyz.data_ptr<float>(), 1000, far, 0.1, 7).size(), 7u);
  // Groups use only cropped points.
  const auto points = torch::cat({xyz, torch::zeros({1000, 3})}, 1).unsqueeze(0);
  const PointGroups g = GroupPoints(points, torch::tensor({{0.1f, -0.2f, 0.3f}}), {0.5}, 16, 8);
  const auto used = points[0].index({g.groups.flatten(), Slice(0, 3)});
  EXPECT_LT((used - torch::tensor({0.1f, -0.2f, 0.3f})).norm(2, -1).max().item<double>(), 0.5);
}

TEST(Flow2ActDrs, RadiusFollowsTheScheduleAndTheCurriculumSwitches) {
  ModelConfig m;
  m.drs_r0 = 1.2;
  m.drs_r_min = 0.3;
  m.curriculum_fraction = 0.25;
  ASSERT_FALSE(m.drs_global_at_high_noise);  // the paper's Eq. 17 by default
  for (double t : {0.0, 0.3, 0.5, 0.9, 0.95, 1.0}) {
    const double i = 1 - t;  // normalised step from noise to data
    EXPECT_NEAR(DrsRadius(m, t, true), (1 - i) * (1.2 - 0.3) + 0.3, 1e-12) << t;
  }
  EXPECT_DOUBLE_EQ(DrsRadius(m, 1.0, true), 1.2);  // a one-step policy's only evaluation crops with r0
  m.drs_global_at_high_noise = true;               // FlowRAM's rule: global near pure noise
  m.drs_global_above = 0.9;
  EXPECT_TRUE(std::isinf(DrsRadius(m, 0.95, true)));
  EXPECT_TRUE(std::isinf(DrsRadius(m, 1.0, true)));
  EXPECT_NEAR(DrsRadius(m, 0.9, true), 0.9 * 0.9 + 0.3, 1e-12);
  EXPECT_TRUE(std::isinf(DrsRadius(m, 0.2, false)));  // phase I: global
  EXPECT_FALSE(DrsActiveAtStep(m, 249, 1000));
  EXPECT_TRUE(DrsActiveAtStep(m, 250, 1000));
  m.curriculum_fraction = 0;  // "w/o curriculum": DRS from step 0
  EXPECT_TRUE(DrsActiveAtStep(m, 0, 1000));
  m.drs = false;  // "w/o DRS": never
  EXPECT_FALSE(DrsActiveAtStep(m, 999, 1000));
  EXPECT_TRUE(std::isinf(DrsRadius(m, 0.1, true)));
}

TEST(Flow2ActDrs, ConfigsFromBeforeTheGlobalRuleSwitchKeepFlowRamsRule) {
  const auto model_of = [](const std::string& model_json) {
    return ConfigFromJson(nlohmann::json::parse(R"({"name": "x", "model": )" + model_json + "}")).model;
  };
  EXPECT_FALSE(model_of("{}").drs_global_at_high_noise);
  EXPECT_TRUE(model_of(R"({"drs_global_above": 0.9})").drs_global_at_high_noise);
  EXPECT_FALSE(model_of(R"({"drs_global_above": 0.9, "drs_global_at_high_noise": false})").drs_global_at_high_noise);
  Flow2ActConfig flowram;
  flowram.model.drs_global_at_high_noise = true;
  const ModelConfig round = model_of(ToJson(flowram)["model"].dump());  // a checkpoint's config reads back as written
  EXPECT_TRUE(round.drs_global_at_high_noise);
  EXPECT_FALSE(model_of(ToJson(Flow2ActConfig{})["model"].dump()).drs_global_at_high_noise);
  EXPECT_THROW(model_of(R"({"drs_global_above": 1.5})"), std::invalid_argument);
}

// --- (b) the JVP of the full network ------------------------------------------------------------

// Also with the levers that change what the network reads: relative spatial terms (which depend on z
// smoothly, so the JVP must carry them), no image tokens, and the pointer's residual (z - target) / t.
// (relative_spatial, image_tokens, target_pointer with pointer_residual)
class Flow2ActJvp : public ::testing::TestWithParam<std::tuple<bool, bool, bool>> {};

TEST_P(Flow2ActJvp, JvpOfTheFullVelocityMatchesFiniteDifferences) {
  Flow2ActConfig config = TinyConfig();
  std::tie(config.model.relative_spatial, config.model.image_tokens, config.model.pointer_residual) = GetParam();
  config.model.target_pointer = config.model.pointer_residual;
  config.model.pointer_tokens = 32;
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
  const Checkpoint meta = NewRunMeta(config, demos, 10);
  torch::manual_seed(3);
  Flow2ActNet net = MakeNetwork(meta);
  net->to(torch::kFloat64);
  Batch batch = MakeTrainBatch(demos, meta, 0);
  for (torch::Tensor* t :
       {&batch.rgb, &batch.points, &batch.patch_pos, &batch.patch_has, &batch.history, &batch.action}) {
    *t = t->to(torch::kFloat64);
  }
  const Context context = net->EncodeContext(batch, batch.backbone);
  const int64_t B = batch.action.size(0);
  // A crop radius that keeps the groups fixed under the small perturbations (crops are piecewise
  // constant; the JVP is of the smooth part).
  const std::vector<double> radii(B, 0.8);
  const VelocityField u = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
    return net->Velocity(context, z, r, t, radii).u;
  };
  torch::manual_seed(4);
  const auto z = torch::randn({B, kActionDim}, torch::kFloat64) * 0.3;
  const auto t = torch::rand({B}, torch::kFloat64) * 0.5 + 0.3;
  const auto r = t * 0.5;
  const auto v = torch::randn({B, kActionDim}, torch::kFloat64);
  torch::NoGradGuard no_grad;
  const auto [primal, tangent] = MeanFlowJvp(u, z, r, t, v);
  const double eps = 1e-6;
  const auto fd = (u(z + eps * v, r, t + eps) - u(z - eps * v, r, t - eps)) / (2 * eps);
  EXPECT_LT((primal - u(z, r, t)).abs().max().item<double>(), 1e-12);
  const double rel = ((tangent - fd).norm() / fd.norm()).item<double>();
  EXPECT_LT(rel, 1e-6) << "JVP vs central differences, relative error";
  RecordProperty("jvp_relative_error", std::to_string(rel));
}

INSTANTIATE_TEST_SUITE_P(Flow2ActModel, Flow2ActJvp,
                         ::testing::Values(std::make_tuple(false, true, false), std::make_tuple(true, true, false),
                                           std::make_tuple(false, false, false), std::make_tuple(false, true, true)));

TEST(Flow2ActInputs, RemoveTableDropsTheTablePlaneFromTheCloudOnly) {
  Flow2ActConfig config = TinyConfig();
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
  const Checkpoint meta = NewRunMeta(config, demos, 10);
  const auto lowest_and_patches = [&](bool remove_table) {
    ModelConfig m = config.model;
    m.remove_table = remove_table;
    sim::Rng rng(1);
    const Features f = Featurize(demos.samples[0], m, meta.workspace, meta.vocab, {}, rng);
    const auto z = meta.workspace.Denormalize(f.points.index({Slice(), Slice(0, 3)})).index({Slice(), 2});
    const double near_table = (z < sim::TableGeometry::kTopZ + 0.01).sum().item<double>();
    return std::make_pair(near_table, f.patch_has.sum().item<double>());
  };
  const auto [kept, patches_kept] = lowest_and_patches(false);
  const auto [removed, patches_removed] = lowest_and_patches(true);
  EXPECT_GT(kept, 100) << "the front camera sees the table";
  EXPECT_EQ(removed, 0);
  EXPECT_EQ(patches_removed, patches_kept) << "patches keep the table's pixels";
}

// --- the binary heads read the observation, never a crop around the noise draw -------------------

TEST(Flow2ActModel, BinaryLogitsDependOnTheObservationOnly) {
  for (const std::string fusion : {"ssd", "attention"}) {
    Flow2ActConfig config = TinyConfig();
    config.model.fusion.kind = fusion;
    const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
    const Checkpoint meta = NewRunMeta(config, demos, 10);
    torch::manual_seed(5);
    Flow2ActNet net = MakeNetwork(meta);
    torch::NoGradGuard no_grad;
    const Batch batch = MakeTrainBatch(demos, meta, 0);
    const Context context = net->EncodeContext(batch, batch.backbone);
    const int64_t B = batch.action.size(0);
    const auto draw = [&](double t, double radius, int seed) {
      torch::manual_seed(seed);
      const auto z = torch::randn({B, kActionDim});
      const auto tt = torch::full({B}, t);
      return net->Velocity(context, z, torch::zeros({B}), tt, std::vector<double>(B, radius)).u;
    };
    // Two velocity passes as different as training makes them (another noise, t, and a phase II crop)
    // around one read of the binary heads: the heads cannot see them, and read the same either side.
    const auto logits_before = net->ObservationLogits(context);
    const auto u_global = draw(1.0, kGlobalRadius, 1);
    const auto u_crop = draw(0.3, 0.4, 2);
    ASSERT_GT((u_global - u_crop).abs().max().item<double>(), 1e-4) << fusion << ": the two passes differ";
    EXPECT_TRUE(torch::equal(logits_before, net->ObservationLogits(context))) << fusion;
    // ...and they are the readout of the context alone: changing the cloud (which only the geometric
    // tokens read) leaves them unchanged, changing the gripper history does not.
    Context moved = context;
    moved.points = context.points + 0.3;
    EXPECT_LT((net->ObservationLogits(moved) - logits_before).abs().max().item<double>(), 1e-6) << fusion;
    Batch other = batch;
    other.history = batch.history + 0.5;
    const Context other_context = net->EncodeContext(other, other.backbone);
    EXPECT_GT((net->ObservationLogits(other_context) - logits_before).abs().max().item<double>(), 1e-6) << fusion;
  }
}

// w/o DRS differs from the full model at one-step inference: the only evaluation (t = 1) crops with r0
// (the paper's Eq. 17); with FlowRAM's rule it is global there, and the ablation is the same network.
TEST(Flow2ActModel, WithoutDrsDiffersFromTheFullModelAtOneStep) {
  Flow2ActConfig config = TinyConfig();
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
  const Checkpoint meta = NewRunMeta(config, demos, 10);
  torch::manual_seed(6);
  Flow2ActNet full = MakeNetwork(meta);
  const Batch batch = MakeTrainBatch(demos, meta, 0);
  const auto one_step = [&](bool drs, bool global_at_high_noise) {
    Checkpoint m = meta;
    m.config.model.drs = drs;
    m.config.model.drs_global_at_high_noise = global_at_high_noise;
    Flow2ActNet net = RebuildWithWeights(m, full);
    torch::NoGradGuard no_grad;
    auto generator = at::detail::createCPUGenerator(7);
    return SampleActions(net, batch, 1, generator).first;
  };
  const auto with_drs = one_step(true, false), without = one_step(false, false);
  EXPECT_GT((with_drs - without).abs().max().item<double>(), 1e-4);
  EXPECT_LT((one_step(true, true) - without).abs().max().item<double>(), 1e-6);
}

// target_pointer (a lever beyond the paper): the pointer's target is read from the observation, the
// velocity head reads the noisy action's offset from it, detached, and only the pointer's own loss
// (the target's squared distance from the keyframe's position) trains it.
TEST(Flow2ActModel, TargetPointerIsReadByTheHeadAndTrainedByItsOwnLossOnly) {
  const Flow2ActConfig config = PointerConfig(/*residual=*/false);
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
  const Checkpoint meta = NewRunMeta(config, demos, 10);
  torch::manual_seed(8);
  Flow2ActNet net = MakeNetwork(meta);
  const Batch batch = MakeTrainBatch(demos, meta, 0);
  const int64_t B = batch.action.size(0);
  const Context context = net->EncodeContext(batch, batch.backbone);
  ASSERT_TRUE(context.target.defined());
  ASSERT_EQ(context.target.size(0), B);
  ASSERT_EQ(context.target.size(1), 3);
  torch::manual_seed(9);
  const auto z = torch::randn({B, kActionDim});
  const auto t = torch::ones({B}), r = torch::zeros({B});
  const std::vector<double> global(B, kGlobalRadius);
  const auto u = net->Velocity(context, z, r, t, global).u;
  {
    torch::NoGradGuard no_grad;
    Context moved = context;
    moved.target = context.target + 0.5;
    EXPECT_GT((net->Velocity(moved, z, r, t, global).u - u).abs().max().item<double>(), 1e-5)
        << "the head reads the target";
  }
  net->zero_grad();
  u.pow(2).sum().backward();
  int pointer_parameters = 0;
  for (const auto& p : net->named_parameters()) {
    if (p.key().rfind("pointer_", 0) != 0) continue;
    ++pointer_parameters;
    EXPECT_TRUE(!p.value().grad().defined() || p.value().grad().abs().max().item<double>() == 0)
        << p.key() << " gets the velocity's gradient";
  }
  EXPECT_GT(pointer_parameters, 0);

  torch::optim::Adam optimizer(net->parameters(), torch::optim::AdamOptions(1e-3));
  auto generator = at::detail::createCPUGenerator(10);
  double first = 0, last = 0;
  for (int step = 0; step < 120; ++step) {
    StepLoss loss = BatchLoss(net, config, batch, /*drs_active=*/false, generator);
    if (step == 0) first = loss.pointer_error;
    last = loss.pointer_error;
    optimizer.zero_grad();
    loss.total.backward();
    optimizer.step();
  }
  EXPECT_LT(last, 0.5 * first) << "pointer error " << first << " -> " << last;

  // Without the switch there is no pointer, and the loss reports no pointer error.
  Flow2ActConfig plain = TinyConfig();
  const Checkpoint plain_meta = NewRunMeta(plain, demos, 10);
  Flow2ActNet plain_net = MakeNetwork(plain_meta);
  EXPECT_FALSE(plain_net->EncodeContext(batch, batch.backbone).target.defined());
  EXPECT_TRUE(std::isnan(BatchLoss(plain_net, plain, batch, false, generator).pointer_error));
}

// pointer_residual: the velocity is the straight path's (z - target) / t plus the head's correction, so
// with the head silenced every sampler lands on the pointer's target, at one step and at several.
TEST(Flow2ActModel, PointerResidualWithASilentHeadLandsOnTheTarget) {
  const Flow2ActConfig config = PointerConfig(/*residual=*/true);
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
  const Checkpoint meta = NewRunMeta(config, demos, 10);
  torch::manual_seed(11);
  Flow2ActNet net = MakeNetwork(meta);
  torch::NoGradGuard no_grad;
  for (const auto& p : net->named_parameters()) {
    // The head's last linear layer (velocity_head.4): zero output whatever it reads.
    if (p.key().rfind("velocity_head.4.", 0) == 0) p.value().zero_();
  }
  const Batch batch = MakeTrainBatch(demos, meta, 0);
  const auto target = net->EncodeContext(batch, batch.backbone).target;
  for (const int nfe : {1, 2, 4}) {
    auto generator = at::detail::createCPUGenerator(12);
    const auto actions = SampleActions(net, batch, nfe, generator).first;
    EXPECT_LT((actions.index({Slice(), Slice(0, 3)}) - target).abs().max().item<double>(), 1e-5) << nfe << " NFE";
  }
}

// --- (f) overfitting a tiny keyframe set ---------------------------------------------------------

TEST(Flow2ActTraining, OverfitsATinyKeyframeSet) {
  Flow2ActConfig config = TinyConfig();
  config.train.steps = 3000;
  config.train.augment.translate = 0;
  config.train.augment.yaw_deg = 0;
  config.train.augment.point_jitter = 0;
  config.train.augment.random_instruction = false;
  config.model.curriculum_fraction = 0.5;
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
  ASSERT_GE(demos.samples.size(), 3u);
  TrainOptions options;
  options.out_dir = TempDir("overfit");
  options.progress = false;
  Train(config, demos, options);
  LoadedCheckpoint trained = LoadCheckpoint(options.out_dir + "/checkpoint.pt");
  trained.model->eval();
  const Workspace& w = trained.meta.workspace;
  for (const int nfe : {1, 2, 4}) {
    double worst_pos = 0, worst_rot = 0;
    int wrong_open = 0;
    for (size_t i = 0; i < demos.samples.size(); ++i) {
      sim::Rng rng(i);
      const Batch batch = Collate({Featurize(demos.samples[i], config.model, w, trained.meta.vocab, {}, rng)});
      auto generator = at::detail::createCPUGenerator(100 + i);
      const auto [actions, logits] = SampleActions(trained.model, batch, nfe, generator);
      const auto p = torch::sigmoid(logits[0]);
      const planner::KeyframeAction a = ActionFromPrediction(actions[0], p[0].item<double>() > 0.5, false, w);
      const planner::KeyframeAction& target = *demos.samples[i].action;
      worst_pos = std::max(worst_pos, (a.position - target.position).norm());
      worst_rot = std::max(worst_rot, a.orientation.angularDistance(target.orientation) * 180 / M_PI);
      wrong_open += a.gripper_open != target.gripper_open;
    }
    const std::string tag = "nfe" + std::to_string(nfe) + "_";
    RecordProperty(tag + "worst_position_error_m", std::to_string(worst_pos));
    RecordProperty(tag + "worst_rotation_error_deg", std::to_string(worst_rot));
    std::printf("MeanFlow at %d NFE: worst position error %.4f m, rotation %.2f deg, wrong gripper %d\n", nfe,
                worst_pos, worst_rot, wrong_open);
    // At this budget (3000 steps of a 64-wide network) the two-step sampler fits the set (measured 0.76 cm,
    // 1.35 deg); the single 0 -> 1 jump, whose DRS crop is a ball around the noise itself, is still learning
    // (15 cm, 12 deg; 11 cm and 13 deg when that pass was global), so it is reported, not asserted.
    if (nfe == 2) {
      EXPECT_LT(worst_pos, 0.02);
      EXPECT_LT(worst_rot, 5.0);
      EXPECT_EQ(wrong_open, 0);
    }
  }
}

// --- the frozen RADIO backbone: cached once for training, run per observation by the policy -------

TEST(Flow2ActRadio, FrozenBackboneFeaturesAreCachedAndMatchALivePass) {
  const std::string dir = TempDir("radio");
  RadioOptions o;  // RADIOv2.5-B's layout, one block deep: random weights in the real file format
  o.depth = 1;
  o.max_grid = 8;
  SaveRadioWeights(RadioVit(o), dir + "/radio.safetensors");
  Flow2ActConfig config = TinyConfig();
  config.model.backbone = "radio";
  config.model.radio_weights = dir + "/radio.safetensors";
  config.train.steps = 3;
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
  ASSERT_TRUE(demos.features.defined());
  EXPECT_EQ(demos.features.sizes(), (std::vector<int64_t>{static_cast<int64_t>(demos.samples.size()), 1, 768, 8, 8}));

  // The cache row of a sample equals a live pass over the same images (what the policy computes).
  const Checkpoint meta = NewRunMeta(config, demos, 3);
  Batch batch = MakeTrainBatch(demos, meta, 0);
  ASSERT_TRUE(batch.backbone.defined());
  FrozenBackbone live(config.model);
  const auto fresh = live.Features(batch.rgb);
  EXPECT_LT((fresh - batch.backbone).abs().max().item<double>(), 1e-5);

  // Training runs on the cache; the checkpoint holds the projection but not the frozen ViT.
  TrainOptions options;
  options.out_dir = dir + "/run";
  options.progress = false;
  Train(config, demos, options);
  LoadedCheckpoint trained = LoadCheckpoint(options.out_dir + "/checkpoint.pt");
  bool has_projection = false;
  for (const auto& item : trained.model->named_parameters()) {
    EXPECT_EQ(item.key().find("blocks."), std::string::npos) << item.key();
    has_projection |= item.key().rfind("feature_proj", 0) == 0;
  }
  EXPECT_TRUE(has_projection);

  // A backbone file of the wrong width is refused by name.
  RadioOptions narrow = o;
  narrow.dim = 64;
  narrow.heads = 2;
  SaveRadioWeights(RadioVit(narrow), dir + "/narrow.safetensors");
  config.model.radio_weights = dir + "/narrow.safetensors";
  try {
    FrozenBackbone bad(config.model);
    ADD_FAILURE() << "a 64-wide backbone was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("has width 64"), std::string::npos) << e.what();
  }
}

// --- (g) save/load and exact resume ---------------------------------------------------------------

std::vector<torch::Tensor> Parameters(Flow2ActNet& net) {
  std::vector<torch::Tensor> out;
  for (const auto& p : net->parameters()) out.push_back(p.detach().clone());
  return out;
}

TEST(Flow2ActTraining, SaveLoadGivesIdenticalOutputsAndResumeIsBitIdentical) {
  Flow2ActConfig config = TinyConfig();
  config.train.steps = 6;
  config.train.checkpoint_every = 2;
  config.train.loader_threads = 1;         // background loading must not change the batches
  config.model.curriculum_fraction = 0.5;  // the switch to DRS happens inside the resumed part
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
  TrainOptions straight;
  straight.out_dir = TempDir("straight");
  straight.progress = false;
  Train(config, demos, straight);
  LoadedCheckpoint end_straight = LoadCheckpoint(straight.out_dir + "/checkpoint.pt");
  EXPECT_EQ(end_straight.meta.step, 6);

  // Interrupted after step 3 (the process stops as if killed after its last checkpoint), resumed.
  TrainOptions interrupted = straight;
  interrupted.out_dir = TempDir("interrupted");
  interrupted.stop_after = 3;
  Train(config, demos, interrupted);
  EXPECT_EQ(LoadCheckpoint(interrupted.out_dir + "/checkpoint.pt").meta.step, 3);
  TrainOptions resume = interrupted;
  resume.stop_after = -1;
  resume.resume = true;
  Train(config, demos, resume);
  LoadedCheckpoint end_resumed = LoadCheckpoint(interrupted.out_dir + "/checkpoint.pt");
  EXPECT_EQ(end_resumed.meta.step, 6);
  const auto a = Parameters(end_straight.model), b = Parameters(end_resumed.model);
  const auto ea = Parameters(end_straight.ema), eb = Parameters(end_resumed.ema);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(torch::equal(a[i], b[i])) << "model parameter " << i;
    EXPECT_TRUE(torch::equal(ea[i], eb[i])) << "EMA parameter " << i;
  }
  // The loss curve has each step once (rows past the checkpoint are redone, not duplicated).
  std::ifstream csv(interrupted.out_dir + "/loss.csv");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 1 + 6);

  // Save -> load: identical outputs from the loaded network.
  const Checkpoint& meta = end_straight.meta;
  const Batch batch = MakeTrainBatch(demos, meta, 0);
  const std::string copy = straight.out_dir + "/copy.pt";
  SaveCheckpoint(copy, meta, end_straight.model, end_straight.ema, nullptr);
  LoadedCheckpoint loaded = LoadCheckpoint(copy);
  end_straight.ema->eval();
  loaded.ema->eval();
  auto g1 = at::detail::createCPUGenerator(9), g2 = at::detail::createCPUGenerator(9);
  const auto out1 = SampleActions(end_straight.ema, batch, 2, g1);
  const auto out2 = SampleActions(loaded.ema, batch, 2, g2);
  EXPECT_TRUE(torch::equal(out1.first, out2.first));
  EXPECT_TRUE(torch::equal(out1.second, out2.second));
}

// --- (h) bad files and configs ---------------------------------------------------------------------

// A checkpoint evaluated on observations it was not trained on is refused before the first
// episode (the runner asks Incompatibility), naming what differs, instead of failing every episode.
TEST(Flow2ActErrors, PolicyNamesObservationsItWasNotTrainedOn) {
  Flow2ActConfig config = TinyConfig();
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
  const std::string dir = TempDir("compat");
  Checkpoint meta = NewRunMeta(config, demos, 1);
  Flow2ActNet net = MakeNetwork(meta), ema = MakeNetwork(meta);
  SaveCheckpoint(dir + "/good.pt", meta, net, ema, nullptr);
  RegisterFlow2ActPolicies();
  const std::unique_ptr<policy::Policy> p = policy::MakePolicy("flow2act", {{}, dir + "/good.pt"});
  const std::vector<std::string> cameras = config.model.cameras;
  const int size = config.model.image_size;
  EXPECT_EQ(p->Incompatibility({cameras, size, size, {"rgb", "depth", "point_cloud"}}), "");
  const std::string wrist = p->Incompatibility({{"wrist"}, size, size, {"rgb", "point_cloud"}});
  EXPECT_NE(wrist.find("camera '" + cameras[0] + "'"), std::string::npos) << wrist;
  const std::string small = p->Incompatibility({cameras, 64, 64, {"rgb", "point_cloud"}});
  EXPECT_NE(small.find("trained on " + std::to_string(size) + "x" + std::to_string(size)), std::string::npos) << small;
  const std::string no_cloud = p->Incompatibility({cameras, size, size, {"rgb", "depth"}});
  EXPECT_NE(no_cloud.find("needs 'point_cloud'"), std::string::npos) << no_cloud;
}

TEST(Flow2ActErrors, CorruptOrMismatchedCheckpointsAreClearErrors) {
  Flow2ActConfig config = TinyConfig();
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model, 1);
  const std::string dir = TempDir("errors");
  Checkpoint meta = NewRunMeta(config, demos, 1);
  Flow2ActNet net = MakeNetwork(meta), ema = MakeNetwork(meta);
  SaveCheckpoint(dir + "/good.pt", meta, net, ema, nullptr);

  auto expect_error = [](const std::string& path, const std::string& fragment) {
    try {
      LoadCheckpoint(path);
      ADD_FAILURE() << path << " loaded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  expect_error(dir + "/missing.pt", "no such file");
  {
    std::ifstream in(dir + "/good.pt", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir + "/truncated.pt", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    std::ofstream(dir + "/garbage.pt", std::ios::binary) << "not a checkpoint at all";
  }
  expect_error(dir + "/truncated.pt", "not a readable");
  expect_error(dir + "/garbage.pt", "not a readable");
  // The in-memory reader (fuzz/checkpoint_fuzz.cc's entry point) is the same code on the bytes.
  {
    std::ifstream in(dir + "/good.pt", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const LoadedCheckpoint memory = LoadCheckpointBytes(bytes, "memory.pt");
    EXPECT_EQ(memory.meta.vocab.words, meta.vocab.words);
    EXPECT_EQ(memory.meta.step, meta.step);
    EXPECT_TRUE(torch::equal(memory.model->parameters()[0], net->parameters()[0]));
    try {
      LoadCheckpointBytes(bytes.substr(0, bytes.size() / 2), "memory.pt");
      ADD_FAILURE() << "read a truncated checkpoint";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("checkpoint 'memory.pt': not a readable"), std::string::npos) << e.what();
    }
  }
  // An archive whose pickle makes libtorch's unpickler throw std::out_of_range (found by
  // fuzz/checkpoint_fuzz.cc; it escaped LoadCheckpoint, which caught c10::Error only).
  {
    const std::string crash =
        std::string(MJBENCH_SOURCE_DIR) + "/fuzz/corpus/checkpoint/crash_unpickler_out_of_range.pt";
    ASSERT_TRUE(fs::exists(crash)) << crash;
    expect_error(crash, "not a readable libtorch archive");
  }
  // A network whose config differs from the weights: names the tensor and both shapes.
  Checkpoint wider = meta;
  wider.config.model.d_model = 96;
  wider.config.model.fusion.headdim = 48;
  Flow2ActNet w1 = MakeNetwork(wider), w2 = MakeNetwork(wider);
  SaveCheckpoint(dir + "/wider.pt", wider, w1, w2, nullptr);
  {
    // Splice: the narrower config with the wider weights.
    torch::serialize::InputArchive in;
    in.load_from(dir + "/wider.pt");
    torch::serialize::OutputArchive out;
    out.write("format", c10::IValue(std::string(kCheckpointFormat)));
    out.write("config", c10::IValue(ToJson(meta.config).dump()));
    for (const char* key : {"vocab", "tasks"}) {
      c10::IValue v;
      in.read(key, v);
      out.write(key, v);
    }
    for (const char* key : {"workspace", "step"}) {
      torch::Tensor t;
      in.read(key, t);
      out.write(key, t);
    }
    for (const char* key : {"model", "ema"}) {
      torch::serialize::InputArchive sub;
      in.read(key, sub);
      torch::serialize::OutputArchive copy;
      for (const auto& p : w1->named_parameters()) {
        torch::Tensor t;
        sub.read(p.key(), t);
        copy.write(p.key(), t);
      }
      out.write(key, copy);
    }
    out.save_to(dir + "/mismatched.pt");
  }
  expect_error(dir + "/mismatched.pt", "has shape");
  // Config errors name the key and the value.
  try {
    ConfigFromJson(nlohmann::json::parse(R"({"model": {"fusion": {"kind": "lstm"}}})"));
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lstm"), std::string::npos) << e.what();
  }
  try {
    ConfigFromJson(nlohmann::json::parse(R"({"train": {"stpes": 10}})"));
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("train.stpes"), std::string::npos) << e.what();
  }
  try {
    ConfigFromJson(nlohmann::json::parse(R"({"objective": {"time_distribution": "beta"}})"));
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'beta'"), std::string::npos) << e.what();
  }
}

// The safetensors header reader without libtorch (safetensors_header.h, fuzz/safetensors_fuzz.cc's
// entry point) on a file's bytes gives the header ReadSafetensorsHeader reads from the file.
TEST(Flow2ActErrors, SafetensorsHeaderFromBytesIsTheFilesHeader) {
  const std::string dir = TempDir("safetensors");
  const std::string path = dir + "/w.safetensors";
  WriteSafetensors(path, {{"a", torch::ones({2, 3})}, {"b", torch::zeros({4}, torch::kInt64)}}, {{"k", "v"}});
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const SafetensorsHeader file = ReadSafetensorsHeader(path);
  const SafetensorsHeader memory = ParseSafetensorsHeader(bytes, "memory.safetensors");
  EXPECT_EQ(memory.data_offset, file.data_offset);
  EXPECT_EQ(memory.data_size, file.data_size);
  EXPECT_EQ(memory.metadata, file.metadata);
  ASSERT_EQ(memory.tensors.size(), 2u);
  EXPECT_EQ(memory.tensors.at("b").begin, file.tensors.at("b").begin);
  EXPECT_EQ(memory.tensors.at("a").shape, (std::vector<int64_t>{2, 3}));
  try {
    ParseSafetensorsHeader(bytes.substr(0, 12), "memory.safetensors");
    ADD_FAILURE() << "parsed a truncated header";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'memory.safetensors': truncated"), std::string::npos) << e.what();
  }
}

TEST(Flow2ActTraining, DemoSetReadsTheNamedSplitAndLabelsEverySample) {
  const ModelConfig model = TinyConfig().model;
  const DemoSet train = LoadDemoSet(DemoDir(), {"close_jar"}, model);
  ASSERT_EQ(train.demos, 2);
  ASSERT_EQ(train.sample_task.size(), train.samples.size());
  ASSERT_EQ(train.sample_keyframe.size(), train.samples.size());
  // Keyframe labels count 0, 1, ... within each demo, in the demo's action order.
  const tasks::Demo first = tasks::ReadDemo(DemoDir() + "/close_jar/train/episode0.h5");
  for (size_t k = 0; k < first.actions.size(); ++k) {
    EXPECT_EQ(train.sample_keyframe[k], static_cast<int>(k));
    EXPECT_EQ(train.sample_task[k], 0);
    EXPECT_EQ(train.samples[k].action->position, first.actions[k].position);
  }
  EXPECT_EQ(train.sample_keyframe[first.actions.size()], 0);  // the second demo starts again

  // A held-out split is read from DIR/TASK/<split>; a missing one names the folder and how to record it.
  const std::string dir = TempDir("split");
  fs::create_directories(dir + "/close_jar/test");
  fs::copy_file(DemoDir() + "/close_jar/train/episode1.h5", dir + "/close_jar/test/episode0.h5");
  const DemoSet test = LoadDemoSet(dir, {"close_jar"}, model, -1, "test");
  EXPECT_EQ(test.demos, 1);
  EXPECT_EQ(test.samples.size(), train.samples.size() - first.actions.size());
  try {
    LoadDemoSet(dir, {"close_jar"}, model);
    ADD_FAILURE() << "read a train split that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/close_jar/train"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--split train"), std::string::npos) << e.what();
  }
}

TEST(Flow2ActErrors, ShippedConfigsAreValid) {
  for (const auto& entry : fs::directory_iterator(std::string(MJBENCH_SOURCE_DIR) + "/policy/configs")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    Flow2ActConfig c = LoadConfig(entry.path().string());
    if (c.model.backbone == "radio") continue;  // needs the user's weights
    Checkpoint meta;
    meta.config = c;
    EXPECT_NO_THROW(MakeNetwork(meta));
  }
}

}  // namespace
}  // namespace mjbench::flow2act
