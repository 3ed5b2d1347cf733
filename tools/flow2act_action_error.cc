// How far a trained checkpoint's actions are from the expert's, offline, on recorded demos: the
// diagnostic between "the loss went down" and "the sweep's success rate". Run it on the training
// demos and on held-out ones (`mjbench demos --split test` records the sweep's test scenes) to tell
// under-fitting from failing to generalise. Prints figures; asserts nothing.
//
//   flow2act_action_error [--drs-global-above T] [--samples CSV] CHECKPOINT DEMOS_DIR SPLIT NFE TASK...
//
// --samples CSV also writes one row per sample (task, keyframe, instruction, the expert's, the
// predicted and the pointer's positions in metres, the expert's orientation): what the means hide,
// say where a task's wrong answers are (experiments/flow2act_cpu_levers/turn_tap_midpoint.py).
//
// --drs-global-above T evaluates the same weights with FlowRAM's rule (model.drs_global_at_high_noise,
// the crop global above noise level T) whatever the checkpoint was trained with: how much of a
// one-step policy's error is the DRS crop at t = 1.
//
// Per task and keyframe index: mean position error (cm), the fraction within 1 and 2 cm, mean
// rotation error (deg), how often the gripper-open and ignore-collisions flags match, and for scale
// the position error of a blind guess: the mean expert position of that task and keyframe over the
// same demos (a network that ignores the scene does no better than this). Each
// action is sampled from the keyframe's observation and the expert's gripper history, the way the
// flow2act policy samples it in an episode (EMA weights, no augmentation, noise seeded per sample).
// A checkpoint with model.target_pointer adds a column: how far the pointer's target is from the
// expert's position (cm), the pointer's own error before the flow.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "policy/flow2act/backbone.h"
#include "policy/flow2act/checkpoint.h"
#include "policy/flow2act/trainer.h"

using namespace mjbench;
using namespace mjbench::flow2act;

namespace {

struct ErrorSums {
  int n = 0;
  double position_cm = 0, rotation_deg = 0;
  int within_1cm = 0, within_2cm = 0, open_match = 0, ignore_match = 0;
  double pointer_cm = 0;
  bool has_pointer = false;
  std::vector<sim::Vec3> expert_positions;
  void Add(const planner::KeyframeAction& predicted, const planner::KeyframeAction& expert) {
    const double d = 100 * (predicted.position - expert.position).norm();
    ++n;
    expert_positions.push_back(expert.position);
    position_cm += d;
    within_1cm += d <= 1.0;
    within_2cm += d <= 2.0;
    rotation_deg += predicted.orientation.normalized().angularDistance(expert.orientation.normalized()) * 180 / M_PI;
    open_match += predicted.gripper_open == expert.gripper_open;
    ignore_match += predicted.ignore_collisions == expert.ignore_collisions;
  }
  double BlindGuessCm() const {
    sim::Vec3 mean = sim::Vec3::Zero();
    for (const sim::Vec3& p : expert_positions) mean += p / static_cast<double>(n);
    double sum = 0;
    for (const sim::Vec3& p : expert_positions) sum += 100 * (p - mean).norm();
    return sum / n;
  }
  void Print(const std::string& label) const {
    std::printf("  %-10s %4d %8.2f %6.0f%% %6.0f%% %8.1f %6.0f%% %6.0f%% %8.2f", label.c_str(), n, position_cm / n,
                100.0 * within_1cm / n, 100.0 * within_2cm / n, rotation_deg / n, 100.0 * open_match / n,
                100.0 * ignore_match / n, BlindGuessCm());
    if (has_pointer) std::printf(" %8.2f", pointer_cm / n);
    std::printf("\n");
  }
};

}  // namespace

int main(int argc, char** argv) {
  double global_above = -1;
  std::string samples_path;
  while (argc >= 3 && (std::string(argv[1]) == "--drs-global-above" || std::string(argv[1]) == "--samples")) {
    if (std::string(argv[1]) == "--samples") {
      samples_path = argv[2];
    } else {
      char* end = nullptr;
      global_above = std::strtod(argv[2], &end);
      if (*end || !(global_above > 0 && global_above <= 1)) {
        std::fprintf(stderr, "flow2act_action_error: --drs-global-above '%s'; expected a noise level in (0, 1]\n",
                     argv[2]);
        return 2;
      }
    }
    argv[2] = argv[0];
    argv += 2;
    argc -= 2;
  }
  if (argc < 6) {
    std::fprintf(stderr, "usage: %s [--drs-global-above T] [--samples CSV] CHECKPOINT DEMOS_DIR SPLIT NFE TASK...\n",
                 argv[0]);
    return 2;
  }
  try {
    torch::set_num_threads(1);
    const std::string split = argv[3];
    const int nfe = std::atoi(argv[4]);
    if (nfe < 1) throw std::invalid_argument(std::string("NFE '") + argv[4] + "'; expected an integer >= 1");
    const std::vector<std::string> tasks(argv + 5, argv + argc);
    LoadedCheckpoint loaded = LoadCheckpoint(argv[1]);
    Flow2ActNet net = loaded.ema;
    if (global_above > 0) {  // the same weights in a network built with the rule on
      loaded.meta.config.model.drs_global_at_high_noise = true;
      loaded.meta.config.model.drs_global_above = global_above;
      net = RebuildWithWeights(loaded.meta, loaded.ema);
    }
    net->eval();
    const Checkpoint& meta = loaded.meta;
    const DemoSet demos = LoadDemoSet(argv[2], tasks, meta.config.model, -1, split);
    const auto backbone = MakeFrozenBackbone(meta.config.model);

    std::ofstream samples_csv;
    if (!samples_path.empty()) {
      samples_csv.open(samples_path);
      if (!samples_csv) throw std::runtime_error("--samples '" + samples_path + "' cannot be written");
      samples_csv << "task,keyframe,instruction,expert_x,expert_y,expert_z,predicted_x,predicted_y,predicted_z,"
                     "pointer_x,pointer_y,pointer_z,expert_qw,expert_qx,expert_qy,expert_qz\n";
      samples_csv.precision(9);
    }
    std::map<int, std::map<int, ErrorSums>> by_task_keyframe;
    for (size_t i = 0; i < demos.samples.size(); ++i) {
      const planner::KeyframeAction predicted =
          PredictAction(net, meta, backbone.get(), demos.samples[i], nfe, i, 1000 + i);
      ErrorSums& sums = by_task_keyframe[demos.sample_task[i]][demos.sample_keyframe[i]];
      sums.Add(predicted, *demos.samples[i].action);
      sim::Vec3 pointer = sim::Vec3::Constant(std::nan(""));
      if (meta.config.model.target_pointer) {
        torch::NoGradGuard no_grad;
        sim::Rng rng(i);  // PredictAction's feature seed: the same point subset
        Batch batch = Collate({Featurize(demos.samples[i], meta.config.model, meta.workspace, meta.vocab, {}, rng)});
        AttachBackboneFeatures(batch, backbone.get());
        const auto target = meta.workspace.Denormalize(net->EncodeContext(batch, batch.backbone).target)[0];
        const sim::Vec3 p(target[0].item<double>(), target[1].item<double>(), target[2].item<double>());
        sums.has_pointer = true;
        sums.pointer_cm += 100 * (p - demos.samples[i].action->position).norm();
        pointer = p;
      }
      if (samples_csv.is_open()) {
        const std::string& instruction = demos.samples[i].instructions.empty() ? "" : demos.samples[i].instructions[0];
        samples_csv << tasks[demos.sample_task[i]] << ',' << demos.sample_keyframe[i] << ",\"" << instruction << '"';
        for (const sim::Vec3& v : {demos.samples[i].action->position, predicted.position, pointer}) {
          samples_csv << ',' << v.x() << ',' << v.y() << ',' << v.z();
        }
        const sim::Quat& q = demos.samples[i].action->orientation;
        samples_csv << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z() << '\n';
      }
    }
    std::printf("checkpoint %s (%s head, %lld steps), %s demos of %s, %d NFE%s\n", argv[1],
                meta.config.model.head.c_str(), static_cast<long long>(meta.step), split.c_str(), argv[2], nfe,
                global_above > 0 ? (", DRS global above t = " + std::to_string(global_above)).c_str() : "");
    for (const auto& [t, keyframes] : by_task_keyframe) {
      std::printf("\n%s\n  %-10s %4s %8s %7s %7s %8s %7s %7s %8s%s\n", tasks[t].c_str(), "keyframe", "n", "pos cm",
                  "<=1cm", "<=2cm", "rot deg", "open", "ignore", "blind cm",
                  meta.config.model.target_pointer ? "  pointer" : "");
      for (const auto& [k, sums] : keyframes) sums.Print(std::to_string(k));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flow2act_action_error: %s\n", e.what());
    return 1;
  }
}
