#include "policy/flow2act/trainer.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <future>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "policy/flow2act/backbone.h"
#include "policy/flow2act/distributed.h"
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
  std::string text = "step,loss,flow_loss,flow_error,open_bce,ignore_bce,lr,drs_active,samples_per_s,pointer_error\n";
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
                   at::Generator& generator, const BatchSlice& slice) {
  const Context context = model->EncodeContext(batch, batch.backbone);
  const VelocityField field = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
    return model->Velocity(context, z, r, t, RadiiFor(config.model, t, drs_active)).u;
  };
  const FlowObjectiveOptions objective = ObjectiveOptions(config.objective);
  // The draws of MeanFlowLoss / FlowMatchingLoss (noise, then times), made for the whole global batch so that
  // a sample's draws do not depend on how the batch is split; with the whole batch this is those functions.
  const torch::Tensor& x = batch.action;
  const int64_t rows = x.size(0);
  const int64_t global = slice.global < 0 ? rows : slice.global;
  if (slice.first < 0 || slice.first + rows > global) {
    throw std::invalid_argument("BatchLoss: rows [" + std::to_string(slice.first) + ", " +
                                std::to_string(slice.first + rows) + ") are not inside a global batch of " +
                                std::to_string(global));
  }
  const auto mine = [&](const torch::Tensor& all) { return all.slice(0, slice.first, slice.first + rows); };
  const torch::Tensor noise = torch::randn({global, x.size(1)}, generator, x.options());
  FlowLoss flow;
  if (config.model.head == "meanflow") {
    const FlowTimes times = SampleMeanFlowTimes(global, objective, generator, x.options());
    flow = MeanFlowLossGiven(field, x, mine(noise), mine(times.r), mine(times.t), objective);
  } else {
    const torch::Tensor t = SampleFlowMatchingTimes(global, objective, generator, x.options());
    flow = FlowMatchingLossGiven(field, x, mine(noise), mine(t), objective);
  }
  // The binary heads read the observation only (model.h), as at inference: never a DRS crop at the sampled t.
  const torch::Tensor logits = model->ObservationLogits(context);
  const auto open_bce = torch::binary_cross_entropy_with_logits(logits.select(1, 0), batch.open);
  const auto ignore_bce = torch::binary_cross_entropy_with_logits(logits.select(1, 1), batch.ignore_collisions);
  StepLoss out;
  out.total =
      flow.loss + config.objective.open_weight * open_bce + config.objective.ignore_collisions_weight * ignore_bce;
  if (context.target.defined()) {
    // The pointer is trained toward the keyframe's position only by this term (the head reads it detached).
    const auto distance =
        (context.target - x.index({torch::indexing::Slice(), torch::indexing::Slice(0, 3)})).pow(2).sum(-1);
    out.total = out.total + config.objective.pointer_weight * distance.mean();
    out.pointer_error = distance.sqrt().mean().item<double>();
  }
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
  const VelocityField field = [&](const torch::Tensor& z, const torch::Tensor& r, const torch::Tensor& t) {
    return model->Velocity(context, z, r, t, RadiiFor(config, t, /*drs_active=*/true)).u;
  };
  const int64_t B = batch.action.size(0);
  const auto noise = torch::randn({B, kActionDim}, generator, torch::kFloat32);
  const auto actions =
      config.head == "meanflow" ? SampleMeanFlow(field, noise, nfe) : SampleFlowMatching(field, noise, nfe);
  return {actions, model->ObservationLogits(context)};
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

namespace {

// Fisher-Yates over 0..n-1 with a generator seeded by (seed, epoch).
std::vector<size_t> EpochPermutation(uint64_t seed, int64_t epoch, size_t n) {
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  sim::Rng rng(StepSeed(seed, epoch, 3));
  for (size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.Below(i)]);
  return order;
}

}  // namespace

size_t TrainSampleIndex(uint64_t seed, int64_t position, size_t n) {
  const int64_t count = static_cast<int64_t>(n);
  return EpochPermutation(seed, position / count, n)[static_cast<size_t>(position % count)];
}

Batch MakeTrainBatch(const DemoSet& demos, const Checkpoint& meta, int64_t step, int64_t first, int64_t count) {
  const TrainConfig& train = meta.config.train;
  if (count < 0) count = train.batch - first;
  if (first < 0 || count < 1 || first + count > train.batch) {
    throw std::invalid_argument("MakeTrainBatch: places [" + std::to_string(first) + ", " +
                                std::to_string(first + count) + ") are not inside a batch of " +
                                std::to_string(train.batch));
  }
  FeaturizeOptions options;
  options.augment = true;
  options.augment_config = train.augment;
  options.random_instruction = train.augment.random_instruction;
  std::vector<Features> samples;
  const size_t n = demos.samples.size();
  const uint64_t step_seed = StepSeed(train.seed, step, 1);
  int64_t epoch = -1;
  std::vector<size_t> order;
  for (int64_t j = first; j < first + count; ++j) {
    const int64_t position = step * train.batch + j;
    if (position / static_cast<int64_t>(n) != epoch) {
      epoch = position / static_cast<int64_t>(n);
      order = EpochPermutation(train.seed, epoch, n);
    }
    const size_t index = order[static_cast<size_t>(position % static_cast<int64_t>(n))];
    sim::Rng rng(StepSeed(step_seed, j, 1));  // the place j in the global batch, whichever rank loads it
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
  DataParallel* const group = options.data_parallel;
  const int64_t world = group ? group->world_size() : 1;
  const bool root = !group || group->is_root();
  if (config.train.batch % world != 0) {
    throw std::invalid_argument("train: train.batch " + std::to_string(config.train.batch) +
                                " cannot be split evenly over " + std::to_string(world) + " ranks");
  }
  const int64_t local_batch = config.train.batch / world;
  const BatchSlice slice{config.train.batch, (group ? group->rank() : 0) * local_batch};
  CheckRunFolder(options.out_dir, options.resume);
  // Every rank has looked at the folder before rank 0 writes into it.
  if (group) group->Barrier();
  if (root) fs::create_directories(options.out_dir);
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
  if (group) {
    // The ranks start from rank 0's weights (they already agree: same seed, or the same checkpoint).
    std::vector<torch::Tensor> weights = model->parameters();
    for (const torch::Tensor& p : ema->parameters()) weights.push_back(p);
    group->BroadcastFromRoot(weights);
  }

  // Written once the checkpoint (if resuming) has been checked against it; by rank 0 only.
  std::optional<results::OutputFile> csv;
  if (root) {
    results::WriteFileAtomically(options.out_dir + "/config.json", ToJson(config).dump(2) + "\n");
    StartLossCurve(csv_path, meta.step);
    csv.emplace(csv_path, results::OutputFile::Mode::kAppend);
  }

  const int64_t total = meta.total_steps;
  std::deque<std::future<Batch>> prefetch;
  int64_t next_to_load = meta.step;
  auto load_ahead = [&]() {
    const int64_t depth = std::max(1, config.train.loader_threads);
    while (static_cast<int64_t>(prefetch.size()) < depth && next_to_load < total) {
      const int64_t s = next_to_load++;
      const auto policy = config.train.loader_threads > 0 ? std::launch::async : std::launch::deferred;
      prefetch.push_back(std::async(policy, [&demos, &meta, s, &slice, local_batch]() {
        return MakeTrainBatch(demos, meta, s, slice.first, local_batch);
      }));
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
    StepLoss loss = BatchLoss(model, config, batch, drs_active, generator, slice);
    const double lr = LearningRate(config.train, step, total);
    ApplyLearningRate(optimizer, lr);
    optimizer.zero_grad();
    loss.total.backward();
    // Means over the ranks (each rank's loss is the mean over its equal slice, so these are the means over
    // the global batch); checked after the all-reduce so that every rank stops at the same step.
    std::vector<double> stats{loss.total.item<double>(), loss.flow,         loss.flow_error, loss.open_bce,
                              loss.ignore_bce,           loss.pointer_error};
    if (group) group->AverageGradients(model->parameters(), stats);
    loss.flow = stats[1];
    loss.flow_error = stats[2];
    loss.open_bce = stats[3];
    loss.ignore_bce = stats[4];
    loss.pointer_error = stats[5];
    if (!std::isfinite(stats[0])) {
      throw std::runtime_error("train: loss is not finite at step " + std::to_string(step) +
                               " (lower train.lr or check the demos)");
    }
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
    last_loss = stats[0];
    interval_samples += config.train.batch;
    const bool log = meta.step % config.train.log_every == 0 || meta.step == total;
    if (log && root) {
      const auto now = std::chrono::steady_clock::now();
      const double dt = std::chrono::duration<double>(now - interval_start).count();
      const double rate = interval_samples / std::max(dt, 1e-9);
      interval_start = now;
      interval_samples = 0;
      char row[256];
      std::snprintf(row, sizeof(row), "%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.3e,%d,%.1f,%.6f",
                    static_cast<long long>(meta.step), last_loss, loss.flow, loss.flow_error, loss.open_bce,
                    loss.ignore_bce, lr, drs_active ? 1 : 0, rate, loss.pointer_error);
      csv->Write(std::string(row) + "\n");
      if (options.progress) {
        const double elapsed = std::chrono::duration<double>(now - start).count();
        const double eta =
            elapsed / static_cast<double>(meta.step - first_step) * static_cast<double>(total - meta.step);
        char pointer[48] = "";
        if (std::isfinite(loss.pointer_error))
          std::snprintf(pointer, sizeof(pointer), "  pointer %.3f", loss.pointer_error);
        std::fprintf(stderr,
                     "step %lld/%lld  loss %.4f  flow err %.4f  open %.3f  ign %.3f%s  lr %.2e  %s  %.1f samples/s  "
                     "ETA %.0f s\n",
                     static_cast<long long>(meta.step), static_cast<long long>(total), last_loss, loss.flow_error,
                     loss.open_bce, loss.ignore_bce, pointer, lr, drs_active ? "DRS" : "global", rate, eta);
      }
      summary.samples_per_second = rate;
    }
    const bool stop = options.stop_after >= 0 && meta.step >= options.stop_after;
    if (root && (meta.step % config.train.checkpoint_every == 0 || meta.step == total || stop)) {
      // The curve up to the checkpoint survives whatever the checkpoint survives: a resume keeps
      // those rows and redoes only the later ones.
      csv->Sync();
      SaveCheckpoint(checkpoint_path, meta, model, ema, &optimizer);
    }
    if (stop) break;
  }
  if (csv) csv->Close();
  // The other ranks end once rank 0's last checkpoint is written (a launcher may take their exit as done).
  if (group) group->Barrier();
  summary.steps = meta.step;
  summary.final_loss = last_loss;
  summary.peak_rss_mib = PeakRssMiB();
  summary.checkpoint = checkpoint_path;
  return summary;
}

}  // namespace mjbench::flow2act

namespace mjbench::flow2act {
namespace {

Flow2ActConfig RequestConfig(const TrainRequest& request) {
  Flow2ActConfig config = LoadConfig(request.config_path);
  if (request.seed >= 0) config.train.seed = static_cast<uint64_t>(request.seed);
  return config;
}

int ThreadsPerRank(const TrainRequest& request) {
  if (request.threads > 0) return request.threads;
  if (request.srun) {
    if (const char* cpus = std::getenv("SLURM_CPUS_PER_TASK")) {
      const int n = std::atoi(cpus);
      if (n > 0) return n;
    }
  }
  // Measured on 2 idle cores (docs/flow2act.md): a second torch thread in one process gains nothing (the
  // network's ops are small), a second process nearly doubles the rate; so one thread per rank, one rank per
  // core.
  return 1;
}

// One rank's training (or the only process's): joins the group, loads the demos, trains.
TrainReport RunRank(const TrainRequest& request, const DataParallelOptions& ranks) {
  const auto start = std::chrono::steady_clock::now();
  CheckRunFolder(request.out_dir, request.resume);
  const Flow2ActConfig config = RequestConfig(request);
  const int threads = ThreadsPerRank(request);
  torch::set_num_threads(threads);
  // Joined before the demos are loaded: a rank that fails to load them then stops the others at once (their
  // connections close) instead of leaving them waiting for it to join.
  DataParallel group(ranks);
  const DemoSet demos = LoadDemoSet(request.demos_dir, request.tasks, config.model, request.max_demos);
  TrainOptions options;
  options.out_dir = request.out_dir;
  options.steps = request.steps;
  options.resume = request.resume;
  options.stop_after = request.stop_after;
  options.progress = request.progress && group.is_root();
  options.data_parallel = ranks.world_size > 1 ? &group : nullptr;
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
  r.ranks = ranks.world_size;
  r.threads_per_rank = threads;
  r.is_root = group.is_root();
  return r;
}

nlohmann::json ReportToJson(const TrainReport& r) {
  return {{"steps", r.steps},
          {"tasks", r.tasks},
          {"demos", r.demos},
          {"samples", r.samples},
          {"final_loss", r.final_loss},
          {"samples_per_second", r.samples_per_second},
          {"peak_rss_mib", r.peak_rss_mib},
          {"checkpoint", r.checkpoint},
          {"threads_per_rank", r.threads_per_rank}};
}

TrainReport ReportFromJson(const nlohmann::json& j) {
  TrainReport r;
  r.steps = j.at("steps").get<int64_t>();
  r.tasks = j.at("tasks").get<std::string>();
  r.demos = j.at("demos").get<int>();
  r.samples = j.at("samples").get<int>();
  r.final_loss = j.at("final_loss").get<double>();
  r.samples_per_second = j.at("samples_per_second").get<double>();
  r.peak_rss_mib = j.at("peak_rss_mib").get<double>();
  r.checkpoint = j.at("checkpoint").get<std::string>();
  r.threads_per_rank = j.at("threads_per_rank").get<int>();
  return r;
}

std::string ExitDescription(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("signal ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

// --nproc N: forks N ranks (this process has not touched torch yet, so a fork is safe), each of which runs
// RunRank and _exits; they meet through a FileStore in a fresh temporary folder and Gloo on the loopback
// address. The first rank to fail stops the others (SIGTERM), and the error names it. Rank 0 hands its report
// back through a pipe.
TrainReport LaunchLocalRanks(const TrainRequest& request) {
  const auto start = std::chrono::steady_clock::now();
  // What every rank would refuse, refused once.
  CheckRunFolder(request.out_dir, request.resume);
  const Flow2ActConfig config = RequestConfig(request);
  if (config.train.batch % request.nproc != 0) {
    throw std::invalid_argument("train: train.batch " + std::to_string(config.train.batch) + " of " +
                                request.config_path + " cannot be split evenly over --nproc " +
                                std::to_string(request.nproc));
  }
  std::string folder = (fs::temp_directory_path() / "mjbench_train_XXXXXX").string();
  if (!::mkdtemp(folder.data())) throw std::runtime_error("train: cannot create a folder in " + folder);
  DataParallelOptions ranks;
  ranks.world_size = request.nproc;
  ranks.store_file = folder + "/store";
  ranks.host_name = "127.0.0.1";
  int report_pipe[2];
  if (::pipe(report_pipe) != 0) throw std::runtime_error("train: pipe: " + std::string(std::strerror(errno)));
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  std::vector<pid_t> children;
  for (int rank = 0; rank < request.nproc; ++rank) {
    const pid_t pid = ::fork();
    if (pid < 0) {
      for (pid_t c : children) ::kill(c, SIGTERM);
      for (pid_t c : children) ::waitpid(c, nullptr, 0);
      throw std::runtime_error("train: fork: " + std::string(std::strerror(errno)));
    }
    if (pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);  // the launcher gone (killed), the ranks go too
      if (::getppid() != parent) ::_exit(1);
      ::close(report_pipe[0]);
      int code = 0;
      try {
        DataParallelOptions mine = ranks;
        mine.rank = rank;
        const TrainReport report = RunRank(request, mine);
        if (rank == 0) {
          const std::string line = ReportToJson(report).dump() + "\n";
          if (::write(report_pipe[1], line.data(), line.size()) != static_cast<ssize_t>(line.size())) code = 1;
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "train: rank %d of %d: %s\n", rank, request.nproc, e.what());
        code = 1;
      }
      std::fflush(nullptr);
      ::_exit(code);
    }
    children.push_back(pid);
  }
  ::close(report_pipe[1]);
  // The report (under a pipe buffer's size) is read while waiting, so rank 0 never blocks on writing it.
  std::string report_text;
  std::thread reader([&] {
    char buffer[4096];
    for (ssize_t n; (n = ::read(report_pipe[0], buffer, sizeof buffer)) != 0;) {
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) break;
      report_text.append(buffer, static_cast<size_t>(n));
    }
  });
  std::string failure;
  size_t running = children.size();
  while (running > 0) {
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    const auto it = std::find(children.begin(), children.end(), pid);
    if (it == children.end()) continue;
    --running;
    const int rank = static_cast<int>(it - children.begin());
    *it = -1;
    if ((!WIFEXITED(status) || WEXITSTATUS(status) != 0) && failure.empty()) {
      failure = "train: rank " + std::to_string(rank) + " of " + std::to_string(request.nproc) + " failed (" +
                ExitDescription(status) + "); the other ranks were stopped";
      for (pid_t c : children) {
        if (c > 0) ::kill(c, SIGTERM);
      }
    }
  }
  reader.join();
  ::close(report_pipe[0]);
  std::error_code ignored;
  fs::remove_all(folder, ignored);
  if (!failure.empty()) throw std::runtime_error(failure);
  TrainReport report;
  try {
    report = ReportFromJson(nlohmann::json::parse(report_text));
  } catch (const std::exception& e) {
    throw std::runtime_error("train: rank 0 ended without its report ('" + report_text.substr(0, 80) + "')");
  }
  report.ranks = request.nproc;
  report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace

TrainReport RunTraining(const TrainRequest& request) {
  if (request.nproc < 1)
    throw std::invalid_argument("train: --nproc must be >= 1, not " + std::to_string(request.nproc));
  if (request.srun && request.nproc > 1) {
    throw std::invalid_argument("train: give --srun (one rank per Slurm task) or --nproc N (N ranks here), not both");
  }
  if (request.srun) return RunRank(request, DataParallelFromSlurmEnvironment());
  if (request.nproc > 1) return LaunchLocalRanks(request);
  return RunRank(request, DataParallelOptions{});
}

}  // namespace mjbench::flow2act
