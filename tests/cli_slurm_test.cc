// `--slurm` without a Slurm cluster: the job array script `--print` writes (run here the way Slurm
// runs an array task, with SLURM_ARRAY_TASK_ID set), the refusals of bad Slurm options, demos'
// shards and resume, and `mjbench status` on records without a submission. The real cluster run
// is tests/slurm_cluster_test.py (ctest: slurm_cluster). About 15 s.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/cli_run.h"

namespace {

namespace fs = std::filesystem;
using mjbench::testing::Mjbench;
using mjbench::testing::Output;
using mjbench::testing::Shell;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int Lines(const fs::path& p) {
  std::ifstream in(p);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

class SlurmCli : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) / ("mjbench_slurm_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    protocol_ = (root_ / "two.json").string();
    std::ofstream(protocol_) << R"({"name": "two", "description": "reach_target x 2", "tasks": ["reach_target"],
      "cameras": ["front"], "observation": ["rgb"], "image_size": 32, "train_demos": 1, "eval_episodes": 2,
      "seeds": 1, "episode_length": 25, "variations": "all"})";
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;
  std::string protocol_;
};

TEST_F(SlurmCli, PrintedScriptRunsEachShardAsAnArrayTaskWould) {
  const fs::path out = root_ / "out";
  const Output o = Mjbench("sweep --protocol " + protocol_ + " --policy oracle --out " + out.string() +
                           " --slurm --shards 2 --print --partition cpu --time 2:00:00 --cpus-per-task 3"
                           " --sbatch-line=--mem=2G --sbatch-line '#SBATCH --exclusive'");
  ASSERT_EQ(o.status, 0) << o.text;
  const std::string script = Read(out / "slurm" / "sweep.sbatch");
  EXPECT_NE(o.text.find(script), std::string::npos) << "--print prints the script it wrote";
  for (const std::string& line : std::vector<std::string>{
           "#SBATCH --array=0-1\n", "#SBATCH --cpus-per-task=3\n", "#SBATCH --partition=cpu\n",
           "#SBATCH --time=2:00:00\n", "#SBATCH --mem=2G\n", "#SBATCH --exclusive\n",
           "#SBATCH --chdir=" + fs::current_path().string() + "\n",
           "#SBATCH --output=" + out.string() + "/slurm/sweep-%A_%a.out\n",
           "'--policy=oracle' '--out=" + out.string() + "' '--workers=3' --shard \"${SLURM_ARRAY_TASK_ID}/2\"\n"}) {
    EXPECT_NE(script.find(line), std::string::npos) << line << " not in\n" << script;
  }
  EXPECT_FALSE(fs::exists(out / "slurm" / "submissions.jsonl")) << "--print submits nothing";

  // Each array task runs its shard into the one folder.
  for (int task = 0; task < 2; ++task) {
    const Output r = Shell("SLURM_ARRAY_TASK_ID=" + std::to_string(task) + " bash " +
                           (out / "slurm" / "sweep.sbatch").string() + " 2>&1");
    ASSERT_EQ(r.status, 0) << r.text;
    EXPECT_NE(r.text.find("(shard " + std::to_string(task) + "/2): 1 episodes planned"), std::string::npos) << r.text;
  }
  EXPECT_EQ(Lines(out / "records-0of2.jsonl"), 1);
  EXPECT_EQ(Lines(out / "records-1of2.jsonl"), 1);

  const Output status = Mjbench("status " + out.string());
  ASSERT_EQ(status.status, 0) << status.text;
  EXPECT_NE(status.text.find("no Slurm submission recorded"), std::string::npos) << status.text;
  const size_t row = status.text.find("records-1of2.jsonl");
  ASSERT_NE(row, std::string::npos) << status.text;
  const std::string line = status.text.substr(row, status.text.find('\n', row) - row);
  EXPECT_NE(line.find(" 1 "), std::string::npos) << line;
  EXPECT_NE(line.find("not running"), std::string::npos) << line;
}

TEST_F(SlurmCli, RefusesWhatSbatchCouldNotRunWithTheReason) {
  const std::string sweep = "sweep --protocol " + protocol_ + " --policy oracle --out " + (root_ / "o").string();
  const struct {
    std::string args, message;
  } cases[] = {
      {" --slurm", "--slurm needs --shards N"},
      {" --slurm --shards 2 --sbatch-line mem=2G", "--sbatch-line 'mem=2G': expected an sbatch option"},
      {" --slurm --shards 2 --time 1h", "--time '1h': expected a Slurm time limit"},
  };
  for (const auto& c : cases) {
    const Output o = Mjbench(sweep + c.args);
    EXPECT_NE(o.status, 0) << c.args;
    EXPECT_NE(o.text.find(c.message), std::string::npos) << c.args << ": " << o.text;
  }
  // Without Slurm's client commands the script is still written, and the message says so.
  const Output o = Shell("PATH=/nonexistent " + std::string(MJBENCH_CLI) + " " + sweep + " --slurm --shards 2 2>&1");
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("sbatch is not on PATH"), std::string::npos) << o.text;
  EXPECT_TRUE(fs::exists(root_ / "o" / "slurm" / "sweep.sbatch"));
}

TEST_F(SlurmCli, DemosShardsResumeAndRefuseOtherImages) {
  const std::string demos =
      "demos --task reach_target --episodes 3 --cameras front --out " + (root_ / "demos").string() + " --size ";
  const fs::path dir = root_ / "demos" / "reach_target" / "train";
  Output o = Mjbench(demos + "32 --shard 1/2");
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_FALSE(fs::exists(dir / "episode0.h5"));
  EXPECT_TRUE(fs::exists(dir / "episode1.h5"));
  EXPECT_FALSE(fs::exists(dir / "episode2.h5"));
  const auto written = fs::last_write_time(dir / "episode1.h5");
  o = Mjbench(demos + "32");
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("wrote 2 demos of reach_target"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("1 already there, kept"), std::string::npos) << o.text;
  EXPECT_EQ(fs::last_write_time(dir / "episode1.h5"), written) << "a resume rewrote a demo it had";
  o = Mjbench(demos + "48");
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("was recorded with size 32"), std::string::npos) << o.text;
}

}  // namespace
