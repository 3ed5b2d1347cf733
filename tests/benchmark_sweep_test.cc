// The sweep through the mjbench binary, on a small reach_target protocol: kill -9 mid-run and
// resume loses and duplicates nothing; two shards merge to the unsharded run; the same records
// give byte-identical tables; bad inputs give clear errors.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "tests/cli_run.h"

#include "benchmark/checkpoint_hash.h"
#include "benchmark/record.h"

namespace mjbench::benchmark {
namespace {

namespace fs = std::filesystem;

using mjbench::testing::Mjbench;
using mjbench::testing::Output;
using mjbench::testing::Shell;

// mjbench under a file size limit of `kib` KiB, with SIGXFSZ ignored: a write past the limit fails
// with EFBIG, the way a full disk fails with ENOSPC.
Output MjbenchWithFileLimit(int kib, const std::string& args) {
  return Shell("trap '' XFSZ; ulimit -f " + std::to_string(kib) + "; exec " + std::string(MJBENCH_CLI) + " " + args +
               " 2>&1");
}

// Starts `mjbench ARGS...` in the background, its output appended to `log`.
pid_t StartMjbench(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    const std::string bin = MJBENCH_CLI;
    argv.push_back(const_cast<char*>(bin.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// The first process found whose parent is `parent` (0 if none).
pid_t ChildOf(pid_t parent) {
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "stat");
    std::string stat;
    std::getline(in, stat);
    const size_t close = stat.rfind(')');  // the command name may hold spaces and parentheses
    if (close == std::string::npos) continue;
    std::istringstream fields(stat.substr(close + 2));
    std::string state;
    long ppid = 0;
    fields >> state >> ppid;
    if (ppid == parent) return static_cast<pid_t>(std::stol(name));
  }
  return 0;
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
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

// Write errors are errors: the tables to a full device, or plots past the file size limit, exit
// non-zero naming the path, and never print "wrote".
TEST_F(SweepTest, TablesWriteErrorsExitNonZeroNamingThePath) {
  ASSERT_EQ(baseline_->status, 0) << baseline_->text;
  const std::string records = (root_ / "baseline").string();
  Output o = Mjbench("tables " + records + " --out /dev/full");
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("cannot write /dev/full: No space left on device"), std::string::npos) << o.text;
  EXPECT_EQ(o.text.find("wrote"), std::string::npos) << o.text;
  EXPECT_EQ(o.text.find('\n'), o.text.size() - 1) << o.text;
  EXPECT_TRUE(fs::is_character_file("/dev/full"));  // written in place, not replaced by a rename

  // stdout on a full device: stderr goes to the pipe, stdout to /dev/full.
  o = Shell(std::string(MJBENCH_CLI) + " tables " + records + " 2>&1 >/dev/full");
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("cannot write the tables to standard output: No space left on device"), std::string::npos)
      << o.text;

  const fs::path plots = root_ / "plots_full";
  o = MjbenchWithFileLimit(0, "tables " + records + " --plots " + plots.string());
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("cannot write " + (plots / "success_tiny.svg").string()), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("File too large"), std::string::npos) << o.text;
  EXPECT_FALSE(fs::exists(plots / "success_tiny.svg"));
  EXPECT_FALSE(fs::exists(plots / "success_tiny.svg.tmp"));
}

// A folder is locked by the sweep writing to it: a second sweep is refused naming the holder's
// pid, and runs once the lock is released.
TEST_F(SweepTest, SecondSweepIntoALockedFolderIsRefused) {
  const fs::path dir = root_ / "locked";
  fs::create_directories(dir);
  const int fd = ::open((dir / (RecordsFileName(0, 1) + ".lock")).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const std::string pid = std::to_string(::getpid());
  ASSERT_EQ(::write(fd, (pid + "\n").data(), pid.size() + 1), static_cast<ssize_t>(pid.size() + 1));
  const std::string sweep = "sweep --protocol " + protocol_ + " --policy random --out " + dir.string();
  Output o = Mjbench(sweep);
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("records file " + (dir / RecordsFileName(0, 1)).string() + " is in use by another sweep (pid " +
                        pid + ")"),
            std::string::npos)
      << o.text;
  EXPECT_EQ(o.text.find('\n'), o.text.size() - 1) << o.text;
  EXPECT_EQ(Lines(dir / RecordsFileName(0, 1)), 0);
  // Another shard of the sweep runs beside it, into the same folder.
  o = Mjbench(sweep + " --shard 1/2");
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_GT(Lines(dir / RecordsFileName(1, 2)), 0);
  ::close(fd);  // released
  o = Mjbench(sweep);
  EXPECT_EQ(o.status, 0) << o.text;
  // It runs what the other shard did not record.
  EXPECT_EQ(Lines(dir / RecordsFileName(0, 1)) + Lines(dir / RecordsFileName(1, 2)), kEpisodes * kSeeds);
  EXPECT_EQ(ReadRecords({dir.string()}).records.size(), static_cast<size_t>(kEpisodes * kSeeds));
}

// A worker killed from outside (kill -9, the OOM killer): its episode is recorded worker_crashed
// with what killed it, the log names the worker, the signal and the episode, and a resume runs
// the episode again; the crash record moves to worker_crashes.jsonl, so tables count the
// episode once, with its real result.
TEST_F(SweepTest, WorkerKilledFromOutsideIsRecordedAndRetriedOnResume) {
  constexpr int kEpisodesHere = 15;
  const fs::path dir = root_ / "worker_killed";
  const fs::path file = dir / RecordsFileName(0, 1);
  const fs::path log = root_ / "worker_killed.log";
  const std::vector<std::string> args = {"sweep",    "--protocol", protocol_,
                                         "--policy", "oracle",     "--workers",
                                         "1",        "--episodes", std::to_string(kEpisodesHere),
                                         "--out",    dir.string()};
  const pid_t sweep = StartMjbench(args, log);
  ASSERT_GT(sweep, 0);
  struct KillUnlessReaped {
    pid_t pid;
    ~KillUnlessReaped() {
      if (pid > 0) {
        ::kill(pid, SIGKILL);
        ::waitpid(pid, nullptr, 0);
      }
    }
  } guard{sweep};  // a failed assertion must not leave a stopped sweep behind
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (Lines(file) < 1 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  // Stopped, the sweep holds its lock and its worker's episode stays in flight (what the worker
  // sends is not read until it goes on), whatever the speed of the episodes.
  ASSERT_EQ(::kill(sweep, SIGSTOP), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(sweep, &status, WUNTRACED), sweep);
  ASSERT_TRUE(WIFSTOPPED(status)) << "the sweep ended before it was stopped: " << ReadText(log);
  const pid_t worker = ChildOf(sweep);
  ASSERT_GT(worker, 0) << "no worker process found";
  ASSERT_EQ(::kill(worker, SIGKILL), 0);
  // Meanwhile a second sweep into the folder is refused, naming the first.
  std::string joined;
  for (const std::string& a : args) joined += " " + a;
  const Output second = Mjbench(joined);
  EXPECT_NE(second.status, 0) << second.text;
  EXPECT_NE(second.text.find("in use by another sweep (pid " + std::to_string(sweep) + ")"), std::string::npos)
      << second.text;
  ASSERT_EQ(::kill(sweep, SIGCONT), 0);
  ASSERT_EQ(::waitpid(sweep, &status, 0), sweep);
  guard.pid = 0;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << ReadText(log);

  const std::string text = ReadText(log);
  EXPECT_NE(text.find("worker " + std::to_string(worker) + " killed by signal 9 (Killed) during reach_target episode"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("worker -1"), std::string::npos) << text;
  RecordSet first = ReadRecords({dir.string()});
  ASSERT_EQ(first.records.size(), static_cast<size_t>(kEpisodesHere * kSeeds));
  std::string crashed_key;
  int crashed = 0;
  for (const EpisodeRecord& r : first.records) {
    if (r.failure != Failure::kWorkerCrashed) continue;
    ++crashed;
    crashed_key = RecordKey(r);
    EXPECT_NE(r.failure_detail.find("killed by signal 9"), std::string::npos) << r.failure_detail;
  }
  ASSERT_EQ(crashed, 1) << text;

  const Output resume = Mjbench(joined);
  ASSERT_EQ(resume.status, 0) << resume.text;
  EXPECT_NE(resume.text.find("running again 1 episode whose worker crashed"), std::string::npos) << resume.text;
  EXPECT_NE(resume.text.find(std::to_string(kEpisodesHere * kSeeds - 1) + " already recorded, 1 run"),
            std::string::npos)
      << resume.text;
  const RecordSet after = ReadRecords({dir.string()});
  EXPECT_TRUE(after.warnings.empty()) << after.warnings.front();
  ASSERT_EQ(after.records.size(), static_cast<size_t>(kEpisodesHere * kSeeds));
  EXPECT_EQ(Lines(file), kEpisodesHere * kSeeds);
  for (const EpisodeRecord& r : after.records) {
    EXPECT_NE(r.failure, Failure::kWorkerCrashed) << RecordKey(r);
    if (RecordKey(r) == crashed_key) {
      EXPECT_TRUE(r.success) << r.failure_detail;
    }
  }
  // The crash stays on file, out of the tables' way.
  const RecordSet history = ReadRecords({(dir / "worker_crashes.jsonl").string()});
  ASSERT_EQ(history.records.size(), 1u);
  EXPECT_EQ(RecordKey(history.records[0]), crashed_key);
  EXPECT_EQ(history.records[0].failure, Failure::kWorkerCrashed);
  // Done now: nothing runs again.
  const Output again = Mjbench(joined);
  EXPECT_EQ(again.status, 0) << again.text;
  EXPECT_NE(again.text.find("already recorded"), std::string::npos) << again.text;
  EXPECT_EQ(Lines(file), kEpisodesHere * kSeeds);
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
  // --registered-only runs the others and names what it left out.
  o = Mjbench("sweep --protocol " + unknown.string() + " --policy oracle --registered-only --out " +
              (root_ / "registered_only").string());
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("not registered, skipped (--registered-only): make_coffee"), std::string::npos) << o.text;
  EXPECT_EQ(ReadRecords({(root_ / "registered_only").string()}).records.size(), 2u);  // reach_target's two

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

// A run folder holding another run is not overwritten: without --resume train refuses before
// anything is loaded or written.
TEST(TrainArgsTest, ExistingRunFolderIsRefusedWithoutResume) {
  const fs::path run = fs::path(::testing::TempDir()) / ("mjbench_train_existing_" + std::to_string(::getpid()));
  fs::remove_all(run);
  fs::create_directories(run);
  std::ofstream(run / "checkpoint.pt") << "an earlier run's checkpoint";
  std::ofstream(run / "loss.csv") << "step,loss\n1,0.5\n";
  const std::string args = "train --task reach_target --demos none --config none --out " + run.string();
  Output o = Mjbench(args);
  if (o.text.find("without libtorch") != std::string::npos) GTEST_SKIP() << "a build without libtorch";
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("train: " + run.string() + " already holds a run (checkpoint.pt, loss.csv); pass --resume"),
            std::string::npos)
      << o.text;
  EXPECT_NE(o.text.find("choose another --out folder"), std::string::npos) << o.text;
  EXPECT_EQ(o.text.find('\n'), o.text.size() - 1) << o.text;
  EXPECT_EQ(ReadText(run / "checkpoint.pt"), "an earlier run's checkpoint");
  EXPECT_EQ(ReadText(run / "loss.csv"), "step,loss\n1,0.5\n");
  EXPECT_FALSE(fs::exists(run / "config.json"));
  // A run that stopped before its first checkpoint has nothing to resume: the message says so.
  fs::remove(run / "checkpoint.pt");
  o = Mjbench(args);
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_NE(o.text.find(run.string() + " holds loss.csv of a run stopped before its first checkpoint"),
            std::string::npos)
      << o.text;
  // --resume without a checkpoint is refused before the demos are read.
  o = Mjbench(args + " --resume");
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("train --resume: no checkpoint at " + (run / "checkpoint.pt").string()), std::string::npos)
      << o.text;
  fs::remove_all(run);
}

// The whole path on real demos and a tiny network: a run, a second run into its folder refused
// with its files untouched, --resume accepted; and write errors (past a file size limit) exit
// non-zero naming config.json or the checkpoint.
TEST(TrainArgsTest, RealRunIsNotOverwrittenAndWriteErrorsAreNamed) {
  const fs::path root = fs::path(::testing::TempDir()) / ("mjbench_train_real_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  const fs::path config = root / "tiny.json";
  std::ofstream(config) << R"({"name": "tiny", "model": {"cameras": ["front"], "image_size": 32,
    "scratch_channels": [8, 8, 16, 16], "d_model": 32, "fusion": {"layers": 1, "d_state": 16, "headdim": 16,
    "chunk": 16, "heads": 2}, "points": 128, "geo_tokens": 8, "group_size": 8, "text_max_tokens": 8,
    "head_hidden": 32}, "train": {"steps": 2, "batch": 2, "warmup": 1, "loader_threads": 0, "log_every": 1,
    "checkpoint_every": 1000}})";
  const Output demos =
      Mjbench("demos --task reach_target --episodes 1 --cameras front --size 32 --out " + (root / "demos").string());
  if (demos.text.find("without libtorch") != std::string::npos) GTEST_SKIP() << "a build without libtorch";
  ASSERT_EQ(demos.status, 0) << demos.text;
  const std::string common = "train --task reach_target --demos " + (root / "demos").string() + " --config " +
                             config.string() + " --quiet --out ";
  const fs::path run = root / "run";
  Output o = Mjbench(common + run.string());
  if (o.text.find("without libtorch") != std::string::npos) GTEST_SKIP() << "a build without libtorch";
  ASSERT_EQ(o.status, 0) << o.text;
  const std::string checkpoint = ReadText(run / "checkpoint.pt"), loss = ReadText(run / "loss.csv");
  ASSERT_FALSE(checkpoint.empty());
  EXPECT_EQ(std::count(loss.begin(), loss.end(), '\n'), 1 + 2);
  o = Mjbench(common + run.string() + " --steps 1");
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_NE(o.text.find(run.string() + " already holds a run (checkpoint.pt, loss.csv, config.json); pass --resume"),
            std::string::npos)
      << o.text;
  EXPECT_EQ(ReadText(run / "checkpoint.pt"), checkpoint);
  EXPECT_EQ(ReadText(run / "loss.csv"), loss);
  o = Mjbench(common + run.string() + " --resume");
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_EQ(ReadText(run / "loss.csv"), loss);  // already at its last step: every row kept, none added

  o = MjbenchWithFileLimit(0, common + (root / "no_space").string());
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("cannot write " + (root / "no_space" / "config.json").string()), std::string::npos) << o.text;
  EXPECT_EQ(o.text.find("trained"), std::string::npos) << o.text;
  o = MjbenchWithFileLimit(16, common + (root / "small_space").string());
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("cannot write " + (root / "small_space" / "checkpoint.pt").string()), std::string::npos)
      << o.text;
  EXPECT_FALSE(fs::exists(root / "small_space" / "checkpoint.pt"));
  fs::remove_all(root);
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
