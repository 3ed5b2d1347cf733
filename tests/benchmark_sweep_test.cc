// The sweep through the mjbench binary, on a small reach_target protocol: kill -9 mid-run and
// resume loses and duplicates nothing; two shards merge to the unsharded run; the same records
// give byte-identical tables; bad inputs give clear errors.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "benchmark/record.h"

namespace mjbench::benchmark {
namespace {

namespace fs = std::filesystem;

struct Output {
  int status = -1;
  std::string text;  // stdout and stderr
};

// Runs the mjbench binary with arguments (shell-quoted by the caller where needed).
Output Mjbench(const std::string& args) {
  const std::string cmd = std::string(MJBENCH_CLI) + " " + args + " 2>&1";
  Output out;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.text.append(buf, n);
  const int status = ::pclose(p);
  out.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

int Lines(const fs::path& file) {
  std::ifstream in(file);
  int n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

// key -> record without its timings (those differ from run to run)
std::map<std::string, std::string> Contents(const fs::path& dir, std::vector<std::string>* warnings = nullptr) {
  const RecordSet set = ReadRecords({dir.string()});
  if (warnings) *warnings = set.warnings;
  std::map<std::string, std::string> out;
  for (const EpisodeRecord& r : set.records) {
    nlohmann::json j = ToJson(r);
    j.erase("timings");
    out[RecordKey(r)] = j.dump();
  }
  return out;
}

class SweepTest : public ::testing::Test {
 protected:
  static constexpr int kEpisodes = 6;
  static constexpr int kSeeds = 2;

  static void SetUpTestSuite() {
    root_ = fs::path(::testing::TempDir()) / ("mjbench_sweep_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    protocol_ = (root_ / "tiny.json").string();
    std::ofstream(protocol_) << R"({"name": "tiny", "tasks": ["reach_target"], "cameras": ["front"],
      "image_size": 32, "eval_episodes": )"
                             << kEpisodes << R"(, "seeds": )" << kSeeds << R"(, "episode_length": 3})";
    // The reference: one uninterrupted run with two workers.
    baseline_ = new Output(Mjbench("sweep --protocol " + protocol_ + " --policy random --workers 2 --out " +
                                   (root_ / "baseline").string()));
  }
  static void TearDownTestSuite() {
    delete baseline_;
    fs::remove_all(root_);
  }

  static fs::path root_;
  static std::string protocol_;
  static Output* baseline_;
};

fs::path SweepTest::root_;
std::string SweepTest::protocol_;
Output* SweepTest::baseline_ = nullptr;

TEST_F(SweepTest, CompletesWithEveryEpisodeOnce) {
  ASSERT_EQ(baseline_->status, 0) << baseline_->text;
  std::vector<std::string> warnings;
  const auto records = Contents(root_ / "baseline", &warnings);
  EXPECT_EQ(records.size(), static_cast<size_t>(kEpisodes * kSeeds));
  EXPECT_TRUE(warnings.empty());
  EXPECT_EQ(Lines(root_ / "baseline" / RecordsFileName(0, 1)), kEpisodes * kSeeds);
  // Running it again finds everything done.
  const Output again =
      Mjbench("sweep --protocol " + protocol_ + " --policy random --workers 2 --out " + (root_ / "baseline").string());
  EXPECT_EQ(again.status, 0) << again.text;
  EXPECT_NE(again.text.find("already recorded"), std::string::npos) << again.text;
  EXPECT_EQ(Lines(root_ / "baseline" / RecordsFileName(0, 1)), kEpisodes * kSeeds);
}

TEST_F(SweepTest, KilledSweepResumesWithoutLossOrDuplicates) {
  // More and longer episodes than the baseline's, so that there is a "mid-run" to kill.
  constexpr int kEpisodesHere = 30;
  const std::string episodes = std::to_string(kEpisodesHere);
  const Output reference = Mjbench("sweep --protocol " + protocol_ + " --policy oracle --workers 2 --episodes " +
                                   episodes + " --out " + (root_ / "uninterrupted").string());
  ASSERT_EQ(reference.status, 0) << reference.text;
  const fs::path dir = root_ / "killed";
  const fs::path file = dir / RecordsFileName(0, 1);
  const std::string bin = MJBENCH_CLI;
  // Kill once before anything is written and twice mid-run, then let it finish.
  for (int wanted : {0, 5, 30, -1}) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      const int log = ::open((root_ / "killed.log").c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(log, 1);
      ::dup2(log, 2);
      ::execl(bin.c_str(), bin.c_str(), "sweep", "--protocol", protocol_.c_str(), "--policy", "oracle", "--workers",
              "2", "--episodes", episodes.c_str(), "--out", dir.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    if (wanted >= 0) {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(50);
      while ((wanted == 0 ? false : Lines(file) < wanted) && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
      if (wanted == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      ::kill(pid, SIGKILL);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    if (wanted < 0) {
      ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    } else {
      ASSERT_TRUE(WIFSIGNALED(status)) << "the sweep finished before it was killed (" << wanted << ")";
    }
  }
  std::vector<std::string> warnings;
  const auto records = Contents(dir, &warnings);
  for (const std::string& w : warnings) EXPECT_EQ(w.find("duplicate"), std::string::npos) << w;
  EXPECT_EQ(Lines(file), kEpisodesHere * kSeeds);
  EXPECT_EQ(records, Contents(root_ / "uninterrupted"));
}

TEST_F(SweepTest, TwoShardsMergeToTheUnshardedRun) {
  ASSERT_EQ(baseline_->status, 0) << baseline_->text;
  const fs::path dir = root_ / "sharded";
  for (const char* shard : {"1/2", "0/2"}) {
    const Output o =
        Mjbench("sweep --protocol " + protocol_ + " --policy random --shard " + shard + " --out " + dir.string());
    ASSERT_EQ(o.status, 0) << o.text;
  }
  EXPECT_TRUE(fs::exists(dir / RecordsFileName(0, 2)));
  EXPECT_TRUE(fs::exists(dir / RecordsFileName(1, 2)));
  EXPECT_EQ(Contents(dir), Contents(root_ / "baseline"));
  // Tables depend on the records alone: the same bytes from either folder, every time.
  for (const char* format : {"md", "latex", "csv", "html"}) {
    const Output a = Mjbench("tables " + (root_ / "baseline").string() + " --format " + format);
    const Output b = Mjbench("tables " + dir.string() + " --format " + format);
    const Output c = Mjbench("tables " + dir.string() + " --format " + format);
    ASSERT_EQ(a.status, 0) << a.text;
    EXPECT_EQ(a.text, b.text);
    EXPECT_EQ(b.text, c.text);
    EXPECT_NE(a.text.find("random"), std::string::npos) << a.text;
  }
}

TEST_F(SweepTest, TablesFileAndPlotsAreWritten) {
  ASSERT_EQ(baseline_->status, 0) << baseline_->text;
  const fs::path out = root_ / "tables.md";
  const Output o = Mjbench("tables " + (root_ / "baseline").string() + " --out " + out.string() + " --plots " +
                           (root_ / "plots").string());
  ASSERT_EQ(o.status, 0) << o.text;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_TRUE(fs::exists(root_ / "plots" / "success_tiny.svg")) << o.text;
}

TEST_F(SweepTest, CorruptRecordsLineIsReportedWithItsNumberAndSkipped) {
  ASSERT_EQ(baseline_->status, 0) << baseline_->text;
  const fs::path dir = root_ / "corrupt";
  fs::create_directories(dir);
  {
    std::ifstream in(root_ / "baseline" / RecordsFileName(0, 1));
    std::ofstream out(dir / RecordsFileName(0, 1));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      out << line << "\n";
      if (++n == 2) out << "{garbage\n";
    }
  }
  const Output o = Mjbench("tables " + dir.string());
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find(RecordsFileName(0, 1) + ":3: corrupt record skipped"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("| random |"), std::string::npos) << o.text;
  // A sweep into that folder reports it too, and runs nothing again.
  const Output s = Mjbench("sweep --protocol " + protocol_ + " --policy random --out " + dir.string());
  EXPECT_EQ(s.status, 0) << s.text;
  EXPECT_NE(s.text.find(":3: corrupt record skipped"), std::string::npos) << s.text;
  EXPECT_NE(s.text.find("0 run"), std::string::npos) << s.text;
}

TEST_F(SweepTest, BadInputsGiveClearErrors) {
  const std::string out = " --out " + (root_ / "errors").string();
  const fs::path malformed = root_ / "malformed.json";
  std::ofstream(malformed) << R"({"name": "bad", "tasks": ["reach_target"] "eval_episodes": 2})";
  Output o = Mjbench("sweep --protocol " + malformed.string() + " --policy oracle" + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find(malformed.string() + ": invalid JSON"), std::string::npos) << o.text;
  EXPECT_EQ(o.text.find('\n'), o.text.size() - 1) << o.text;  // one line

  const fs::path unknown = root_ / "unknown.json";
  std::ofstream(unknown) << R"({"name": "unk", "tasks": ["reach_target", "make_coffee"], "eval_episodes": 2,
    "episode_length": 3})";
  o = Mjbench("sweep --protocol " + unknown.string() + " --policy oracle" + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("not registered: make_coffee"), std::string::npos) << o.text;

  o = Mjbench("sweep --protocol colosseum_20 --policy oracle" + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("basketball_in_hoop"), std::string::npos) << o.text;

  o = Mjbench("sweep --protocol few_shot_11 --policy oracle" + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("unknown protocol 'few_shot_11'"), std::string::npos) << o.text;

  o = Mjbench("sweep --protocol " + protocol_ + " --policy perfect" + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("unknown policy 'perfect'"), std::string::npos) << o.text;

  o = Mjbench("sweep --protocol " + protocol_ + " --policy random --policy-opt temperature=2" + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("no option 'temperature'"), std::string::npos) << o.text;

  o = Mjbench("eval --task reach_target --policy oracle --perturb MO_Color,Gravity" + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("unknown perturbation 'Gravity'"), std::string::npos) << o.text;

  o = Mjbench("eval --task make_coffee --policy oracle" + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("unknown task 'make_coffee'"), std::string::npos) << o.text;

  o = Mjbench("eval --task reach_target --variation 20 --policy oracle" + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("0..19"), std::string::npos) << o.text;

  o = Mjbench("sweep --protocol " + protocol_ + " --policy oracle --shard 2/2" + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("--shard '2/2'"), std::string::npos) << o.text;

  o = Mjbench("sweep --protocol " + protocol_ + " --policy oracle --checkpoint " + (root_ / "none.pt").string() + out);
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("none.pt does not exist"), std::string::npos) << o.text;
  EXPECT_FALSE(fs::exists(root_ / "errors" / RecordsFileName(0, 1)) &&
               Lines(root_ / "errors" / RecordsFileName(0, 1)) > 0);
}

TEST_F(SweepTest, EvalAppliesPerturbationsAndRecordsWhatTheyDrew) {
  const fs::path dir = root_ / "eval";
  const Output o = Mjbench(
      "eval --task reach_and_drag --policy oracle --episodes 2 --perturb mo_color --size 32 "
      "--cameras front --episode-length 3 --policy-opt= --out " +
      dir.string());
  // "--policy-opt=" is an empty option: rejected.
  EXPECT_NE(o.status, 0);
  // A factor the task has no objects for is refused before anything is written.
  const Output none = Mjbench(
      "eval --task reach_target --policy oracle --episodes 2 --perturb mo_color --size 32 --cameras front --out " +
      dir.string());
  EXPECT_NE(none.status, 0);
  EXPECT_NE(none.text.find("MO_Color does not apply to task reach_target"), std::string::npos) << none.text;
  EXPECT_FALSE(fs::exists(dir / RecordsFileName(0, 1)));

  const Output e = Mjbench(
      "eval --task reach_and_drag --policy oracle --episodes 2 --perturb mo_color,camera_pose --size 32 "
      "--cameras front --episode-length 3 --checkpoint " +
      protocol_ + " --out " + dir.string());
  ASSERT_EQ(e.status, 0) << e.text;
  EXPECT_NE(e.text.find("perturbed by MO_Color, Camera_Pose"), std::string::npos) << e.text;
  const RecordSet set = ReadRecords({dir.string()});
  ASSERT_EQ(set.records.size(), 2u);
  for (const EpisodeRecord& r : set.records) {
    EXPECT_EQ(r.protocol, "eval");
    EXPECT_EQ(r.setting, "mo_color+camera_pose");
    EXPECT_EQ(r.perturbations, (std::vector<std::string>{"MO_Color", "Camera_Pose"}));
    EXPECT_TRUE(r.perturbations_applied);
    ASSERT_EQ(r.perturbation_parameters.count("MO_Color"), 1u);
    EXPECT_EQ(r.perturbation_parameters.at("MO_Color").at("stick").size(), 3u);
    EXPECT_EQ(r.perturbation_parameters.at("Camera_Pose").at("front.offset").size(), 3u);
    EXPECT_EQ(r.checkpoint, protocol_);
    EXPECT_EQ(r.checkpoint_hash, FileHash(protocol_));
  }
  // Two episodes, two scenes: their draws differ.
  EXPECT_NE(set.records[0].perturbation_parameters, set.records[1].perturbation_parameters);
}

// Integer flags that are not integers in range get one short line naming the flag and the value.
TEST(CliNumbersTest, BadIntegersAreNamedInOneShortLine) {
  for (const char* args : {"eval --task turn_tap --policy oracle --out none --episodes abc",
                           "demos --task turn_tap --out none --episodes 0", "tasks check turn_tap --variation -1"}) {
    const Output o = Mjbench(args);
    EXPECT_NE(o.status, 0) << args;
    EXPECT_NE(o.text.find("expected"), std::string::npos) << args << ": " << o.text;
    EXPECT_LT(o.text.size(), 200u) << args << ": " << o.text;
    EXPECT_EQ(o.text.find('\n'), o.text.size() - 1) << args << ": " << o.text;
  }
}

// train's numbers that would read as "unset" (the config's value) are refused, not ignored.
TEST(TrainArgsTest, NonPositiveStepsAndNegativeSeedAreRefused) {
  for (const char* bad : {"--steps 0", "--steps -5", "--seed -5", "--max-demos 0"}) {
    const Output o = Mjbench(std::string("train --demos none --config none --out none --task reach_target ") + bad);
    if (o.text.find("without libtorch") != std::string::npos) GTEST_SKIP() << "a build without libtorch";
    EXPECT_NE(o.status, 0) << bad;
    const std::string flag = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_NE(o.text.find(flag), std::string::npos) << bad << ": " << o.text;
    EXPECT_EQ(o.text.find("trained"), std::string::npos) << o.text;
  }
}

TEST(TasksCheckTest, ExpertSolvesSeededEpisodes) {
  const Output o = Mjbench("tasks check reach_target --episodes 2");
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("episode 0  seed "), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("episode 1  seed "), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("reach_target (test split): 2/2 expert successes\n"), std::string::npos) << o.text;
  const Output v = Mjbench("tasks check reach_target --episodes 1 --variation 3 --split train");
  EXPECT_EQ(v.status, 0) << v.text;
  EXPECT_NE(v.text.find("variation 3  success"), std::string::npos) << v.text;
  EXPECT_NE(v.text.find("(train split): 1/1"), std::string::npos) << v.text;
}

TEST(TasksCheckTest, UnknownTaskOrVariationIsAOneLineError) {
  Output o = Mjbench("tasks check make_coffee");
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("unknown task 'make_coffee'"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("reach_target"), std::string::npos) << o.text;  // lists the registered ones
  EXPECT_EQ(o.text.find('\n'), o.text.size() - 1) << o.text;
  o = Mjbench("tasks check reach_target --variation 20");
  EXPECT_NE(o.status, 0);
  EXPECT_NE(o.text.find("0..19"), std::string::npos) << o.text;
}

}  // namespace
}  // namespace mjbench::benchmark
