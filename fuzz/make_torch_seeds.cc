// Writes the binary seed inputs of the checkpoint target (fuzz/corpus/checkpoint/): a checkpoint of
// a tiny network, one whose format string is another, one without its EMA weights, and a truncated
// copy. Run once; the files are committed. Usage: fuzz_make_torch_seeds DIR
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "policy/flow2act/checkpoint.h"

namespace {

using namespace mjbench::flow2act;

Checkpoint Tiny() {
  Checkpoint c;
  ModelConfig& m = c.config.model;
  m.image_size = 16;
  m.scratch_channels = {2, 2, 2, 2};
  m.d_model = 8;
  m.fusion.layers = 1;
  m.fusion.d_state = 4;
  m.fusion.headdim = 4;
  m.fusion.expand = 1;
  m.fusion.chunk = 8;
  m.points = 16;
  m.geo_tokens = 4;
  m.group_size = 2;
  m.text_max_tokens = 4;
  m.head_hidden = 8;
  c.config.train.steps = 10;
  c.vocab.words = {"<pad>", "<unk>", "reach", "target"};
  c.step = 3;
  c.total_steps = 10;
  c.tasks = "reach_target";
  return c;
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_make_torch_seeds DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  std::filesystem::create_directories(dir);
  torch::manual_seed(0);
  const Checkpoint meta = Tiny();
  Flow2ActNet model = MakeNetwork(meta), ema = MakeNetwork(meta);
  SaveCheckpoint(dir + "/tiny.pt", meta, model, ema, nullptr);
  {
    torch::serialize::OutputArchive a;
    a.write("format", c10::IValue(std::string("mjbench-flow2act-0")));
    a.write("config", c10::IValue(std::string("{}")));
    a.save_to(dir + "/other_format.pt");
  }
  {
    torch::serialize::OutputArchive a, m;
    a.write("format", c10::IValue(std::string(kCheckpointFormat)));
    a.write("config", c10::IValue(ToJson(meta.config).dump()));
    a.write("vocab", c10::IValue(std::string("<pad>\n<unk>\n")));
    a.write("tasks", c10::IValue(std::string("reach_target")));
    a.write("workspace", torch::zeros({6}, torch::kFloat64));
    a.write("step", torch::tensor({int64_t{1}, int64_t{2}}));
    a.write("model", m);
    a.save_to(dir + "/no_ema.pt");
  }
  const std::string bytes = Slurp(dir + "/tiny.pt");
  std::ofstream(dir + "/truncated.pt", std::ios::binary) << bytes.substr(0, 4096);
  std::cout << "wrote the checkpoint seeds into " << dir << " (tiny.pt: " << bytes.size() << " bytes)\n";
  return 0;
}
