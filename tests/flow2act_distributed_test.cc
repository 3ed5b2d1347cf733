// Data-parallel training (issue 20 item 3) through the mjbench binary: two ranks with 8 samples each train
// the network that one process with the whole batch of 16 trains (to floating-point rounding), through both
// rendezvous (--nproc's FileStore, --srun's TCPStore) and across a resume; and bad rank counts are one-line
// errors. Observations are real: close_jar demos recorded by `mjbench demos`.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "policy/flow2act/checkpoint.h"
#include "policy/flow2act/config.h"
#include "policy/flow2act/trainer.h"
#include "tests/cli_run.h"
#include "tests/flow2act_test_util.h"

namespace mjbench::flow2act {
namespace {

namespace fs = std::filesystem;
using testing::Mjbench;
using testing::Shell;

std::string TempDir(const std::string& name) { return test_util::FreshTempDir("mjbench_flow2act_ddp", name); }

// A small network with every part (scratch CNN, point encoder, text, SSD, heads), batch 16, the switch to
// DRS inside the run, augmentation on: every per-sample draw the trainer makes is exercised.
Flow2ActConfig TinyConfig() {
  Flow2ActConfig c = test_util::TinyConfig("tiny_ddp");
  c.model.curriculum_fraction = 0.5;
  c.train.steps = 4;
  c.train.batch = 16;
  c.train.warmup = 1;
  c.train.loader_threads = 1;
  return c;
}

const std::string& DemoDir() {
  static const std::string dir = [] {
    const std::string d = TempDir("demos");
    const auto out = Mjbench("demos --task close_jar --episodes 2 --cameras front --out " + d);
    EXPECT_EQ(out.status, 0) << out.text;
    return d;
  }();
  return dir;
}

std::string WriteConfig(const Flow2ActConfig& config, const std::string& dir) {
  const std::string path = dir + "/config_in.json";
  std::ofstream(path) << ToJson(config).dump(2) << "\n";
  return path;
}

// A TCP port nothing listens on now (the kernel's pick for port 0).
int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t size = sizeof address;
  ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &size);
  ::close(fd);
  return ntohs(address.sin_port);
}

// loss.csv's loss column, one entry per row.
std::vector<double> Losses(const std::string& run) {
  std::ifstream in(run + "/loss.csv");
  std::vector<double> out;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string step, loss;
    std::getline(row, step, ',');
    std::getline(row, loss, ',');
    out.push_back(std::stod(loss));
  }
  return out;
}

// ||a - b|| over all parameters (as one vector), and the largest |a - b| of any one.
struct Difference {
  double norm = 0;
  double largest = 0;
};
Difference Compare(Flow2ActNet& a, Flow2ActNet& b) {
  const auto pa = a->parameters(), pb = b->parameters();
  EXPECT_EQ(pa.size(), pb.size());
  Difference d;
  for (size_t i = 0; i < std::min(pa.size(), pb.size()); ++i) {
    const torch::Tensor delta = (pa[i] - pb[i]).to(torch::kDouble);
    d.norm += delta.pow(2).sum().item<double>();
    d.largest = std::max(d.largest, delta.abs().max().item<double>());
  }
  d.norm = std::sqrt(d.norm);
  return d;
}

TEST(Flow2ActDistributed, TwoRanksOfEightTrainWhatOneProcessOfSixteenTrains) {
  const Flow2ActConfig config = TinyConfig();
  const std::string dir = TempDir("runs");
  const std::string config_path = WriteConfig(config, dir);
  const std::string common = "train --task close_jar --demos " + DemoDir() + " --config " + config_path + " --quiet";

  const std::string single = dir + "/single";
  const auto one = Mjbench(common + " --out " + single);
  ASSERT_EQ(one.status, 0) << one.text;
  EXPECT_NE(one.text.find("with 1 rank x 1 thread"), std::string::npos) << one.text;

  // Two ranks through --nproc (FileStore) for two steps, then two srun-style ranks (TCPStore on a free port,
  // Gloo on the loopback interface) resume the run to its end.
  const std::string split = dir + "/split";
  const auto first_half = Mjbench(common + " --out " + split + " --nproc 2 --stop-after 2");
  ASSERT_EQ(first_half.status, 0) << first_half.text;
  EXPECT_NE(first_half.text.find("with 2 ranks x 1 thread"), std::string::npos) << first_half.text;
  EXPECT_EQ(LoadCheckpoint(split + "/checkpoint.pt").meta.step, 2);
  const std::string env = "GLOO_SOCKET_IFNAME=lo MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(FreePort()) +
                          " SLURM_NTASKS=2 SLURM_PROCID=";
  const std::string resume = std::string(MJBENCH_CLI) + " " + common + " --out " + split + " --srun --resume";
  const auto second_half = Shell(env + "1 " + resume + " > " + dir + "/rank1.log 2>&1 & other=$!; " + env + "0 " +
                                 resume + " 2>&1; echo \"rank 0 status $?\"; wait $other; echo \"rank 1 status $?\"");
  std::ifstream rank1_log(dir + "/rank1.log");
  const std::string rank1_text((std::istreambuf_iterator<char>(rank1_log)), std::istreambuf_iterator<char>());
  ASSERT_NE(second_half.text.find("rank 0 status 0"), std::string::npos) << second_half.text << rank1_text;
  ASSERT_NE(second_half.text.find("rank 1 status 0"), std::string::npos) << second_half.text << rank1_text;
  EXPECT_EQ(rank1_text, "");  // rank 1 prints nothing: one report per run

  LoadedCheckpoint a = LoadCheckpoint(single + "/checkpoint.pt");
  LoadedCheckpoint b = LoadCheckpoint(split + "/checkpoint.pt");
  ASSERT_EQ(a.meta.step, 4);
  ASSERT_EQ(b.meta.step, 4);
  // How far training moved the weights (the scale the difference is measured against): the initial weights
  // are the seeded initialisation Train makes.
  const DemoSet demos = LoadDemoSet(DemoDir(), {"close_jar"}, config.model);
  torch::manual_seed(config.train.seed);
  Flow2ActNet initial = MakeNetwork(NewRunMeta(config, demos, config.train.steps));
  const Difference moved = Compare(a.model, initial);
  const Difference model = Compare(a.model, b.model);
  const Difference ema = Compare(a.ema, b.ema);
  std::printf(
      "training moved the weights by %.3e (largest %.3e); two ranks differ from one process by %.3e (largest "
      "%.3e), the EMA by %.3e (largest %.3e)\n",
      moved.norm, moved.largest, model.norm, model.largest, ema.norm, ema.largest);
  EXPECT_GT(moved.norm, 1e-2);
  // Rounding: the halves' sums and matrix products round differently, and Adam divides each gradient by its
  // own magnitude, so a weight whose gradient is near 0 (near Adam's epsilon) moves by an amount the rounding
  // decides; such weights are few. Data, noise or dropout that differed between the runs would move every
  // weight differently, by the order of the whole update.
  EXPECT_LT(model.norm, 1e-3 * moved.norm);
  EXPECT_LT(ema.norm, 1e-3 * moved.norm);
  EXPECT_LT(model.largest, 0.05 * moved.largest);

  // Rank 0 alone wrote the loss curve: each step once, the means over the global batch.
  const std::vector<double> la = Losses(single), lb = Losses(split);
  ASSERT_EQ(la.size(), 4u);
  ASSERT_EQ(lb.size(), 4u);
  for (size_t i = 0; i < la.size(); ++i) EXPECT_NEAR(lb[i], la[i], 1e-4 * std::abs(la[i])) << "step " << i + 1;
}

TEST(Flow2ActDistributed, RankCountsThatCannotWorkAreOneLineErrors) {
  const std::string dir = TempDir("errors");
  const std::string config_path = WriteConfig(TinyConfig(), dir);
  const std::string common =
      "train --task close_jar --demos " + dir + " --config " + config_path + " --quiet --out " + dir + "/run";
  const auto uneven = Mjbench(common + " --nproc 3");
  EXPECT_NE(uneven.status, 0);
  EXPECT_NE(uneven.text.find("train.batch 16 of " + config_path + " cannot be split evenly over --nproc 3"),
            std::string::npos)
      << uneven.text;
  const auto outside =
      Shell("env -u SLURM_NTASKS -u SLURM_PROCID " + std::string(MJBENCH_CLI) + " " + common + " --srun 2>&1");
  EXPECT_NE(outside.status, 0);
  EXPECT_NE(outside.text.find("SLURM_NTASKS is not set (run under srun)"), std::string::npos) << outside.text;
  const auto no_master = Shell("env -u MASTER_ADDR SLURM_NTASKS=2 SLURM_PROCID=0 " + std::string(MJBENCH_CLI) + " " +
                               common + " --srun 2>&1");
  EXPECT_NE(no_master.status, 0);
  EXPECT_NE(no_master.text.find("MASTER_ADDR is not set"), std::string::npos) << no_master.text;
  EXPECT_FALSE(fs::exists(dir + "/run"));  // nothing written
}

}  // namespace
}  // namespace mjbench::flow2act
