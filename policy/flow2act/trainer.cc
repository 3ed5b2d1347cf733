#include "policy/flow2act/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <future>
#include <regex>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "policy/flow2act/backbone.h"
#include "policy/flow2act/points.h"
#include "policy/flow2act/train_api.h"
#include "results/output_file.h"
#include "sim/random.h"
#include "tasks/demo.h"

namespace fs = std::filesystem;

namespace mjbench::flow2act {
namespace {

using torch::indexing::Slice;

FlowObjectiveOptions ObjectiveOptions(const ObjectiveConfig& o) {
  FlowObjectiveOptions f;
  f.time_distribution = o.time_distribution == "uniform" ? TimeDistribution::kUniform : TimeDistribution::kLogitNormal;
  f.time_mean = o.time_mean;
  f.time_std = o.time_std;
  f.fraction_r_equals_t = o.fraction_r_equals_t;
  f.fraction_r_zero = o.fraction_r_zero;
  f.adaptive_p = o.adaptive_p;
  f.adaptive_c = o.adaptive_c;
  f.flow_matching_time_mean = o.flow_matching_time_mean;
  f.flow_matching_time_std = o.flow_matching_time_std;
  return f;
}

std::vector<double> RadiiFor(const ModelConfig& model, const torch::Tensor& t, bool drs_active) {
  const auto values = t.detach().to(torch::kFloat64).contiguous();
  std::vector<double> radii(values.numel());
  for (int64_t i = 0; i < values.numel(); ++i) radii[i] = DrsRadius(model, values.data_ptr<double>()[i], drs_active);
  return radii;
}

// Episode files in numeric order (episode2 before episode10).
std::vector<std::string> EpisodeFiles(const std::string& dir) {
  std::vector<std::pair<long, std::string>> files;
  const std::regex name("episode([0-9]+)\\.h5");
  for (const auto& entry : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string file = entry.path().filename().string();
    if (std::regex_match(file, m, name)) files.push_back({std::stol(m[1]), entry.path().string()});
  }
  std::sort(files.begin(), files.end());
  std::vector<std::string> out;
  for (auto& f : files) out.push_back(f.second);
  return out;
}

void ApplyLearningRate(torch::optim::Optimizer& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
}

// The files a run writes into its folder.
constexpr const char* kRunFiles[] = {"checkpoint.pt", "loss.csv", "config.json"};

// A fresh run must not overwrite another run's checkpoint and loss curve; a resumed run needs the
// checkpoint it continues. Checked before any demo is loaded or any file written.
void CheckRunFolder(const std::string& dir, bool resume) {
  const std::string checkpoint = dir + "/checkpoint.pt";
  if (resume) {
    if (!fs::exists(checkpoint)) throw std::runtime_error("train --resume: no checkpoint at " + checkpoint);
    return;
  }
  std::string found;
  for (const char* name : kRunFiles) {
    if (fs::exists(dir + "/" + name)) found += (found.empty() ? "" : ", ") + std::string(name);
  }
  if (found.empty()) return;
  if (fs::exists(checkpoint)) {
    throw std::runtime_error("train: " + dir + " already holds a run (" + found +
                             "); pass --resume to continue it, or choose another --out folder");
  }
  throw std::runtime_error("train: " + dir + " holds " + found +
                           " of a run stopped before its first checkpoint (nothing to resume); remove them, or "
                           "choose another --out folder");
}

// The loss curve of a run: on resume, rows past the checkpoint's step are dropped (they will be
// redone); a row is labelled with the number of steps done, so row `step` is the checkpoint's own
// and stays. Rewritten whole (a crash leaves the old curve), then appended to row by row.
void StartLossCurve(const std::string& path, int64_t step) {
  std::string text = "step,loss,flow_loss,flow_error,open_bce,ignore_bce,lr,drs_active,samples_per_s\n";
  if (step > 0 && fs::exists(path)) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    for (int row = 2; std::getline(in, line); ++row) {
      int64_t row_step = -1;
      try {
        row_step = std::stoll(line.substr(0, line.find(',')));
      } catch (const std::exception&) {
        throw std::runtime_error("train --resume: " + path + ":" + std::to_string(row) + ": '" + line.substr(0, 40) +
                                 "' does not start with a step number");
      }
      if (row_step <= step) text += line + "\n";
    }
  }
  results::WriteFileAtomically(path, text);
}

}  // namespace

namespace {

// One pass of the frozen backbone over every sample's images, in chunks (the cache row of sample i
// is i).
void CacheBackboneFeatures(DemoSet& set, const ModelConfig& model) {
  FrozenBackbone backbone(model);
  const int64_t S = model.image_size;
  const int64_t N = static_cast<int64_t>(set.samples.size());
  constexpr int64_t kChunk = 16;
  std::vector<torch::Tensor> parts;
  for (int64_t begin = 0; begin < N; begin += kChunk) {
    const int64_t end = std::min(N, begin + kChunk);
    std::vector<torch::Tensor> images;
    for (int64_t i = begin; i < end; ++i) {
      images.push_back(ImagesOf(set.samples[i], S));
      set.samples[i].feature_index = i;
    }
    const torch::Tensor rgb = torch::stack(images);  // [chunk, C, 3, S, S]
    parts.push_back(backbone.Features(rgb));
  }
  set.features = torch::cat(parts, 0);
}

}  // namespace

DemoSet LoadDemoSet(const std::string& dir, const std::vector<std::string>& tasks, const ModelConfig& model,
                    int max_demos, const std::string& split) {
  DemoSet set;
  set.tasks = tasks;
  for (size_t t = 0; t < tasks.size(); ++t) {
    const std::string& task = tasks[t];
    const std::string folder = dir + "/" + task + "/" + split;
    if (!fs::is_directory(folder)) {
      throw std::runtime_error("demos: no folder '" + folder + "' (make them with: mjbench demos --task " + task +
                               " --split " + split + " --out " + dir + ")");
    }
    std::vector<std::string> files = EpisodeFiles(folder);
    if (files.empty()) throw std::runtime_error("demos: '" + folder + "' holds no episodeN.h5 files");
    if (max_demos >= 0 && static_cast<int>(files.size()) > max_demos) files.resize(max_demos);
    for (const std::string& file : files) {
      const tasks::Demo demo = tasks::ReadDemo(file);
      ++set.demos;
      std::vector<GripperPose> poses;
      for (size_t k = 0; k < demo.actions.size(); ++k) {
        poses.push_back(PoseOf(demo.keyframes[k].low_dim));
        RawSample s;
        try {
          s = SampleFromObservation(demo.keyframes[k], model, poses, demo.instructions);
        } catch (const std::invalid_argument& e) {
          throw std::runtime_error("demos: " + file + ": " + e.what());
        }
        s.action = demo.actions[k];
        set.samples.push_back(std::move(s));
        set.sample_task.push_back(static_cast<int>(t));
        set.sample_keyframe.push_back(static_cast<int>(k));
      }
    }
  }
  if (model.backbone != "scratch") CacheBackboneFeatures(set, model);
  return set;
}

StepLoss BatchLoss(Flow2ActNet& model, const Flow2ActConfig& config, const Batch& batch, bool drs_active,
                   at::Generator& generator) {
  const Context context = model->EncodeContext(batch, batch.backbone);
  VelocityOutput last;
  const VelocityField field = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
    last = model->Velocity(context, z, r, t, RadiiFor(config.model, t, drs_active));
    return last.u;
  };
  const FlowObjectiveOptions objective = ObjectiveOptions(config.objective);
  const FlowLoss flow = config.model.head == "meanflow" ? MeanFlowLoss(field, batch.action, objective, generator)
                                                        : FlowMatchingLoss(field, batch.action, objective, generator);
  const auto open_bce = torch::binary_cross_entropy_with_logits(last.logits.select(1, 0), batch.open);
  const auto ignore_bce = torch::binary_cross_entropy_with_logits(last.logits.select(1, 1), batch.ignore_collisions);
  StepLoss out;
  out.total =
      flow.loss + config.objective.open_weight * open_bce + config.objective.ignore_collisions_weight * ignore_bce;
  out.flow = flow.loss.item<double>();
  out.flow_error = flow.raw_error.mean().item<double>();
  out.open_bce = open_bce.item<double>();
  out.ignore_bce = ignore_bce.item<double>();
  return out;
}

std::pair<torch::Tensor, torch::Tensor> SampleActions(Flow2ActNet& model, const Batch& batch, int nfe,
                                                      at::Generator& generator) {
  torch::NoGradGuard no_grad;
  const Context context = model->EncodeContext(batch, batch.backbone);
  const ModelConfig& config = model->config();
  torch::Tensor logits;
  const VelocityField field = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
    VelocityOutput out = model->Velocity(context, z, r, t, RadiiFor(config, t, /*drs_active=*/true));
    if (!logits.defined()) logits = out.logits;
    return out.u;
  };
  const int64_t B = batch.action.size(0);
  const auto noise = torch::randn({B, kActionDim}, generator, torch::kFloat32);
  const auto actions =
      config.head == "meanflow" ? SampleMeanFlow(field, noise, nfe) : SampleFlowMatching(field, noise, nfe);
  return {actions, logits};
}

planner::KeyframeAction PredictAction(Flow2ActNet& model, const Checkpoint& meta, FrozenBackbone* backbone,
                                      const RawSample& sample, int nfe, uint64_t feature_seed, uint64_t noise_seed) {
  sim::Rng rng(feature_seed);
  Batch batch = Collate({Featurize(sample, meta.config.model, meta.workspace, meta.vocab, {}, rng)});
  AttachBackboneFeatures(batch, backbone);
  auto generator = at::detail::createCPUGenerator(noise_seed);
  const auto [actions, logits] = SampleActions(model, batch, nfe, generator);
  const auto p = torch::sigmoid(logits[0]);
  return ActionFromPrediction(actions[0], p[0].item<double>() > 0.5, p[1].item<double>() > 0.5, meta.workspace);
}

Checkpoint NewRunMeta(const Flow2ActConfig& config, const std::vector<std::string>& instructions, int64_t total_steps) {
  Checkpoint meta;
  meta.config = config;
  meta.vocab = Vocabulary::FromInstructions(instructions);
  meta.workspace = DefaultWorkspace(config.model.workspace_margin);
  meta.total_steps = total_steps;
  return meta;
}

Checkpoint NewRunMeta(const Flow2ActConfig& config, const DemoSet& demos, int64_t total_steps) {
  std::vector<std::string> instructions;
  for (const RawSample& s : demos.samples)
    instructions.insert(instructions.end(), s.instructions.begin(), s.instructions.end());
  Checkpoint meta = NewRunMeta(config, instructions, total_steps);
  for (const std::string& t : demos.tasks) meta.tasks += (meta.tasks.empty() ? "" : ",") + t;
  return meta;
}

uint64_t StepSeed(uint64_t seed, int64_t step, int purpose) {
  return sim::SplitMix64(sim::SplitMix64(seed) ^ sim::SplitMix64(static_cast<uint64_t>(step) * 4 + purpose));
}

Batch MakeTrainBatch(const DemoSet& demos, const Checkpoint& meta, int64_t step) {
  const TrainConfig& train = meta.config.train;
  sim::Rng rng(StepSeed(train.seed, step, 1));
  FeaturizeOptions options;
  options.augment = true;
  options.augment_config = train.augment;
  options.random_instruction = train.augment.random_instruction;
  std::vector<Features> samples;
  const size_t n = demos.samples.size();
  for (int64_t i = 0; i < train.batch; ++i) {
    const size_t index = std::min(n - 1, static_cast<size_t>(rng.Uniform() * static_cast<double>(n)));
    samples.push_back(Featurize(demos.samples[index], meta.config.model, meta.workspace, meta.vocab, options, rng));
  }
  Batch batch = Collate(samples);
  AttachBackboneFeatures(batch, demos.features);
  return batch;
}

double LearningRate(const TrainConfig& train, int64_t step, int64_t total_steps) {
  if (step < train.warmup) return train.lr * static_cast<double>(step + 1) / static_cast<double>(train.warmup);
  const double progress = static_cast<double>(step - train.warmup) / std::max<double>(1.0, total_steps - train.warmup);
  return train.lr * 0.5 * (1.0 + std::cos(M_PI * std::min(1.0, progress)));
}

double PeakRssMiB() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  }
  return 0;
}

TrainSummary Train(const Flow2ActConfig& config, const DemoSet& demos, const TrainOptions& options) {
  if (demos.samples.empty()) throw std::runtime_error("train: no keyframe samples");
  CheckRunFolder(options.out_dir, options.resume);
  fs::create_directories(options.out_dir);
  const std::string checkpoint_path = options.out_dir + "/checkpoint.pt";
  const std::string csv_path = options.out_dir + "/loss.csv";

  Checkpoint meta;
  Flow2ActNet model{nullptr}, ema{nullptr};
  if (options.resume && fs::exists(checkpoint_path)) {
    LoadedCheckpoint loaded = LoadCheckpoint(checkpoint_path);
    meta = loaded.meta;
    model = loaded.model;
    ema = loaded.ema;
    if (ToJson(meta.config) != ToJson(config)) {
      throw std::runtime_error("train --resume: the config differs from the one in " + checkpoint_path);
    }
  } else {
    meta = NewRunMeta(config, demos, options.steps > 0 ? options.steps : config.train.steps);
    torch::manual_seed(config.train.seed);
    model = MakeNetwork(meta);
    ema = MakeNetwork(meta);
    torch::NoGradGuard no_grad;
    auto src = model->parameters();
    auto dst = ema->parameters();
    for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
  }
  for (auto& p : ema->parameters()) p.set_requires_grad(false);
  torch::optim::AdamW optimizer(model->parameters(),
                                torch::optim::AdamWOptions(config.train.lr).weight_decay(config.train.weight_decay));
  if (meta.step > 0) LoadOptimizerState(checkpoint_path, optimizer);

  // Written once the checkpoint (if resuming) has been checked against it.
  results::WriteFileAtomically(options.out_dir + "/config.json", ToJson(config).dump(2) + "\n");
  StartLossCurve(csv_path, meta.step);
  results::OutputFile csv(csv_path, results::OutputFile::Mode::kAppend);

  const int64_t total = meta.total_steps;
  std::deque<std::future<Batch>> prefetch;
  int64_t next_to_load = meta.step;
  auto load_ahead = [&]() {
    const int64_t depth = std::max(1, config.train.loader_threads);
    while (static_cast<int64_t>(prefetch.size()) < depth && next_to_load < total) {
      const int64_t s = next_to_load++;
      const auto policy = config.train.loader_threads > 0 ? std::launch::async : std::launch::deferred;
      prefetch.push_back(std::async(policy, [&demos, &meta, s]() { return MakeTrainBatch(demos, meta, s); }));
    }
  };

  TrainSummary summary;
  const int64_t first_step = meta.step;
  const auto start = std::chrono::steady_clock::now();
  auto interval_start = start;
  int64_t interval_samples = 0;
  double last_loss = 0;
  model->train();
  for (int64_t step = meta.step; step < total; ++step) {
    load_ahead();
    Batch batch = prefetch.front().get();
    prefetch.pop_front();
    load_ahead();
    auto generator = at::detail::createCPUGenerator(StepSeed(config.train.seed, step, 2));
    const bool drs_active = DrsActiveAtStep(config.model, step, total);
    const StepLoss loss = BatchLoss(model, config, batch, drs_active, generator);
    if (!std::isfinite(loss.total.item<double>())) {
      throw std::runtime_error("train: loss is not finite at step " + std::to_string(step) +
                               " (lower train.lr or check the demos)");
    }
    const double lr = LearningRate(config.train, step, total);
    ApplyLearningRate(optimizer, lr);
    optimizer.zero_grad();
    loss.total.backward();
    if (config.train.grad_clip > 0) torch::nn::utils::clip_grad_norm_(model->parameters(), config.train.grad_clip);
    optimizer.step();
    {
      // EMA with a warm start, so early checkpoints are not dominated by the random initialisation.
      torch::NoGradGuard no_grad;
      const double decay = std::min(config.train.ema_decay, (1.0 + step) / (10.0 + step));
      auto src = model->parameters();
      auto dst = ema->parameters();
      for (size_t i = 0; i < src.size(); ++i) dst[i].mul_(decay).add_(src[i], 1.0 - decay);
    }
    meta.step = step + 1;
    last_loss = loss.total.item<double>();
    interval_samples += config.train.batch;
    const bool log = meta.step % config.train.log_every == 0 || meta.step == total;
    if (log) {
      const auto now = std::chrono::steady_clock::now();
      const double dt = std::chrono::duration<double>(now - interval_start).count();
      const double rate = interval_samples / std::max(dt, 1e-9);
      interval_start = now;
      interval_samples = 0;
      char row[256];
      std::snprintf(row, sizeof(row), "%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.3e,%d,%.1f", static_cast<long long>(meta.step),
                    last_loss, loss.flow, loss.flow_error, loss.open_bce, loss.ignore_bce, lr, drs_active ? 1 : 0,
                    rate);
      csv.Write(std::string(row) + "\n");
      if (options.progress) {
        const double elapsed = std::chrono::duration<double>(now - start).count();
        const double eta =
            elapsed / static_cast<double>(meta.step - first_step) * static_cast<double>(total - meta.step);
        std::fprintf(stderr,
                     "step %lld/%lld  loss %.4f  flow err %.4f  open %.3f  ign %.3f  lr %.2e  %s  %.1f samples/s  "
                     "ETA %.0f s\n",
                     static_cast<long long>(meta.step), static_cast<long long>(total), last_loss, loss.flow_error,
                     loss.open_bce, loss.ignore_bce, lr, drs_active ? "DRS" : "global", rate, eta);
      }
      summary.samples_per_second = rate;
    }
    const bool stop = options.stop_after >= 0 && meta.step >= options.stop_after;
    if (meta.step % config.train.checkpoint_every == 0 || meta.step == total || stop) {
      // The curve up to the checkpoint survives whatever the checkpoint survives: a resume keeps
      // those rows and redoes only the later ones.
      csv.Sync();
      SaveCheckpoint(checkpoint_path, meta, model, ema, &optimizer);
    }
    if (stop) break;
  }
  csv.Close();
  summary.steps = meta.step;
  summary.final_loss = last_loss;
  summary.peak_rss_mib = PeakRssMiB();
  summary.checkpoint = checkpoint_path;
  return summary;
}

}  // namespace mjbench::flow2act

namespace mjbench::flow2act {

TrainReport RunTraining(const TrainRequest& request) {
  const auto start = std::chrono::steady_clock::now();
  CheckRunFolder(request.out_dir, request.resume);
  Flow2ActConfig config = LoadConfig(request.config_path);
  if (request.seed >= 0) config.train.seed = static_cast<uint64_t>(request.seed);
  torch::set_num_threads(1);  // one torch thread on 2 cores: more only slows OpenBLAS down
  const DemoSet demos = LoadDemoSet(request.demos_dir, request.tasks, config.model, request.max_demos);
  TrainOptions options;
  options.out_dir = request.out_dir;
  options.steps = request.steps;
  options.resume = request.resume;
  options.progress = request.progress;
  const TrainSummary s = Train(config, demos, options);
  TrainReport r;
  r.steps = s.steps;
  for (const std::string& t : demos.tasks) r.tasks += (r.tasks.empty() ? "" : ",") + t;
  r.demos = demos.demos;
  r.samples = static_cast<int>(demos.samples.size());
  r.final_loss = s.final_loss;
  r.samples_per_second = s.samples_per_second;
  r.peak_rss_mib = s.peak_rss_mib;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.checkpoint = s.checkpoint;
  return r;
}

}  // namespace mjbench::flow2act
