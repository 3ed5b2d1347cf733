// Flow2Act speed and memory on this machine (issue 6's benchmark). Prints figures; asserts nothing.
//
//   bench_flow2act [config=policy/configs/flow2act_cpu.json] [repeats=30]
//
// Inference: ms per action at batch 1 from a real front-camera observation (close_jar), for the
// MeanFlow head at 1 NFE, the flow-matching head at 1/4/16/64 NFE and the attention fusion at 1 NFE
// (random weights: speed does not depend on them). Training: samples per second of full steps
// (batch, augmentation, context, JVP loss, backward, AdamW) with a split of where the time goes,
// and the process's peak resident memory.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench/median.h"
#include "policy/flow2act/checkpoint.h"
#include "policy/flow2act/points.h"
#include "policy/flow2act/trainer.h"
#include "sim/renderer.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"

using namespace mjbench;
using namespace mjbench::flow2act;
using Clock = std::chrono::steady_clock;

namespace {

double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

double InferenceMs(const Checkpoint& meta, const RawSample& raw, int nfe, int repeats) {
  torch::manual_seed(0);
  Flow2ActNet net = MakeNetwork(meta);
  net->eval();
  std::vector<double> times;
  for (int i = 0; i < repeats + 3; ++i) {
    const auto t0 = Clock::now();
    sim::Rng rng(i);
    const Batch batch = Collate({Featurize(raw, meta.config.model, meta.workspace, meta.vocab, {}, rng)});
    auto gen = at::detail::createCPUGenerator(i);
    SampleActions(net, batch, nfe, gen);
    if (i >= 3) times.push_back(Ms(t0, Clock::now()));
  }
  return bench::Median(times);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string config_path =
      argc > 1 ? argv[1] : std::string(MJBENCH_SOURCE_DIR) + "/policy/configs/flow2act_cpu.json";
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 30;
  torch::set_num_threads(1);
  const Flow2ActConfig config = LoadConfig(config_path);

  // One real observation: close_jar's first test episode, front camera.
  tasks::TaskWorld world(tasks::MakeTask("close_jar"));
  sim::RenderOptions render;
  render.cameras = config.model.cameras;
  sim::Renderer renderer(world.scene(), render);
  world.Reset(0, tasks::EpisodeSeed("close_jar", tasks::Split::kTest, 0));
  const sim::Observation obs = sim::Observe(world.sim(), renderer);
  const std::vector<std::string> instructions = world.Instructions();
  RawSample raw = SampleFromObservation(obs, config.model, {PoseOf(obs.low_dim)}, instructions);

  std::printf("config %s: d_model %lld, %lld %s layers, %lld geometric tokens, backbone %s\n", config.name.c_str(),
              static_cast<long long>(config.model.d_model), static_cast<long long>(config.model.fusion.layers),
              config.model.fusion.kind.c_str(), static_cast<long long>(config.model.geo_tokens),
              config.model.backbone.c_str());
  std::printf("\ninference, batch 1, median of %d (ms per action, features included):\n", repeats);
  Checkpoint meanflow = NewRunMeta(config, instructions, config.train.steps);
  meanflow.config.model.head = "meanflow";
  const double mf1 = InferenceMs(meanflow, raw, 1, repeats);
  std::printf("  %-34s %8.1f\n", "MeanFlow, SG-SSD, 1 NFE", mf1);
  Checkpoint flowmatch = meanflow;
  flowmatch.config.model.head = "flowmatch";
  double fm16 = 0;
  for (int nfe : {1, 4, 16, 64}) {
    const double ms = InferenceMs(flowmatch, raw, nfe, nfe >= 16 ? std::max(5, repeats / 4) : repeats);
    if (nfe == 16) fm16 = ms;
    std::printf("  %-34s %8.1f\n", ("flow matching, SG-SSD, " + std::to_string(nfe) + " NFE").c_str(), ms);
  }
  Checkpoint attention = meanflow;
  attention.config.model.fusion.kind = "attention";
  const double att1 = InferenceMs(attention, raw, 1, repeats);
  std::printf("  %-34s %8.1f\n", "MeanFlow, attention, 1 NFE", att1);
  std::printf("  16-NFE flow matching / 1-NFE MeanFlow: %.1fx; attention / SSD: %.2fx\n", fm16 / mf1, att1 / mf1);

  // Training: a small synthetic set from the one observation (the per-step work does not depend on
  // which keyframes they are).
  DemoSet demos;
  demos.tasks = {"close_jar"};
  for (int i = 0; i < 8; ++i) {
    RawSample s = raw;
    planner::KeyframeAction a;
    a.position = obs.low_dim.gripper_position + sim::Vec3(0.01 * i, 0, -0.02 * i);
    a.orientation = obs.low_dim.gripper_orientation;
    s.action = a;
    demos.samples.push_back(s);
  }
  for (const char* head : {"meanflow", "flowmatch"}) {
    Checkpoint meta = NewRunMeta(config, instructions, config.train.steps);
    meta.config.model.head = head;
    torch::manual_seed(0);
    Flow2ActNet net = MakeNetwork(meta);
    net->train();
    torch::optim::AdamW optimizer(net->parameters(), torch::optim::AdamWOptions(1e-4));
    const int steps = std::max(6, repeats / 3);
    double batch_ms = 0, loss_ms = 0, backward_ms = 0, step_ms = 0;
    const auto start = Clock::now();
    for (int s = 0; s < steps; ++s) {
      const auto t0 = Clock::now();
      const Batch batch = MakeTrainBatch(demos, meta, s);
      const auto t1 = Clock::now();
      auto gen = at::detail::createCPUGenerator(s);
      const StepLoss loss = BatchLoss(net, meta.config, batch, /*drs_active=*/s % 2 == 1, gen);
      const auto t2 = Clock::now();
      optimizer.zero_grad();
      loss.total.backward();
      const auto t3 = Clock::now();
      optimizer.step();
      const auto t4 = Clock::now();
      batch_ms += Ms(t0, t1), loss_ms += Ms(t1, t2), backward_ms += Ms(t2, t3), step_ms += Ms(t3, t4);
    }
    const double total_s = std::chrono::duration<double>(Clock::now() - start).count();
    std::printf("\ntraining (%s head), batch %lld, %d steps, loader in the same thread:\n", head,
                static_cast<long long>(config.train.batch), steps);
    std::printf("  %.1f samples/s (%.0f ms per step: batch %.0f, forward+loss %.0f, backward %.0f, AdamW %.0f)\n",
                steps * config.train.batch / total_s, 1000 * total_s / steps, batch_ms / steps, loss_ms / steps,
                backward_ms / steps, step_ms / steps);
  }
  std::printf("\npeak resident memory: %.0f MiB\n", PeakRssMiB());
  return 0;
}
