// How many of the point encoder's geometric tokens land on an object, for a few token counts with
// and without the table plane (model.remove_table): the question of issue 23's lever b, whether the
// 64 farthest-point-sampled centres of the global view spend themselves on the table. Prints
// figures; asserts nothing.
//
//   flow2act_token_count DEMOS_DIR SPLIT TASK R G B
//
// An object point is one whose colour is within 60 (of 255, Euclidean) of (R, G, B) and that lies
// more than 1 cm above the table top (so flat targets of the same colour do not count). Counted on
// the first keyframe sample of every demo (the home pose's view), global view (no DRS crop), no
// augmentation: per configuration, the mean over demos of the centres on the object, and of the
// cloud points on it.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "policy/flow2act/points.h"
#include "policy/flow2act/trainer.h"
#include "sim/scene.h"

using namespace mjbench;
using namespace mjbench::flow2act;

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s DEMOS_DIR SPLIT TASK R G B\n", argv[0]);
    return 2;
  }
  try {
    torch::set_num_threads(1);
    float colour[3];
    for (int k = 0; k < 3; ++k) {
      char* end = nullptr;
      const long v = std::strtol(argv[4 + k], &end, 10);
      if (*end || v < 0 || v > 255)
        throw std::invalid_argument(std::string("colour component '") + argv[4 + k] + "'; expected 0..255");
      colour[k] = static_cast<float>(v) / 255.0f;
    }
    const ModelConfig base;
    const DemoSet demos = LoadDemoSet(argv[1], {argv[3]}, base, -1, argv[2]);
    const Workspace workspace = DefaultWorkspace(base.workspace_margin);
    const Vocabulary vocab = Vocabulary::FromInstructions({"x"});
    const auto on_object = [&](const float* p) {  // p: normalised xyz, then rgb in [0, 1]
      float d2 = 0;
      for (int k = 0; k < 3; ++k) d2 += (p[3 + k] - colour[k]) * (p[3 + k] - colour[k]);
      const double z = workspace.min[2] + (p[2] + 1) / 2 * (workspace.max[2] - workspace.min[2]);
      return d2 < (60.0f / 255) * (60.0f / 255) && z > sim::TableGeometry::kTopZ + 0.01;
    };
    std::printf("%s, %s demos of %s: geometric tokens (global view) centred on points of colour (%s, %s, %s)\n",
                argv[3], argv[2], argv[1], argv[4], argv[5], argv[6]);
    std::printf("  %-12s %6s %6s %14s %14s %8s\n", "table", "tokens", "demos", "tokens on obj", "points on obj",
                "points");
    for (const bool remove_table : {false, true}) {
      for (const int64_t tokens : {64, 128, 256}) {
        ModelConfig model = base;
        model.remove_table = remove_table;
        model.geo_tokens = tokens;
        double token_sum = 0, point_sum = 0;
        int n = 0;
        for (size_t i = 0; i < demos.samples.size(); ++i) {
          if (demos.sample_keyframe[i] != 0) continue;
          sim::Rng rng(i);
          const Features f = Featurize(demos.samples[i], model, workspace, vocab, {}, rng);
          const auto points = f.points.unsqueeze(0).contiguous();
          const PointGroups g = GroupPoints(points, torch::zeros({1, 3}), {kGlobalRadius}, tokens, model.group_size);
          const float* p = points.data_ptr<float>();
          for (int64_t c = 0; c < tokens; ++c) token_sum += on_object(p + 6 * g.centres[0][c].item<int64_t>());
          for (int64_t j = 0; j < model.points; ++j) point_sum += on_object(p + 6 * j);
          ++n;
        }
        std::printf("  %-12s %6lld %6d %14.2f %14.1f %8lld\n", remove_table ? "removed" : "kept",
                    static_cast<long long>(tokens), n, token_sum / n, point_sum / n,
                    static_cast<long long>(model.points));
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flow2act_token_count: %s\n", e.what());
    return 1;
  }
}
