// The episode runner on reach_target: the oracle solves it, random does not, and a policy that
// throws, returns NaN or overruns its time fails only its episode, with the reason recorded.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "benchmark/episode_runner.h"
#include "policy/registry.h"

namespace mjbench::benchmark {
namespace {

// A test policy: misbehaves as its "mode" option says on the step given by "at", else reaches up.
class Misbehaving : public policy::Policy {
 public:
  explicit Misbehaving(std::string mode) : mode_(std::move(mode)) {}
  std::string name() const override { return "misbehaving"; }
  bool uses_images() const override { return mode_ == "images"; }
  void Reset(const policy::TaskDescription& d) override {
    step_ = 0;
    description_ = d;
  }
  planner::KeyframeAction Act(const sim::Observation& o) override {
    ++step_;
    if (mode_ == "throw") throw std::runtime_error("no idea");
    planner::KeyframeAction a;
    a.position = o.low_dim.gripper_position + sim::Vec3(0.02, 0, -0.03);
    a.orientation = o.low_dim.gripper_orientation;
    if (mode_ == "nan") a.position.x() = std::nan("");
    if (mode_ == "slow" && step_ == 1) std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    if (mode_ == "images") {
      if (o.cameras.size() != description_.cameras.size()) throw std::runtime_error("wrong number of cameras");
      if (o.cameras[0].rgb.size() != 3u * description_.image_width * description_.image_height) {
        throw std::runtime_error("wrong image size");
      }
    }
    return a;
  }

 private:
  std::string mode_;
  int step_ = 0;
  policy::TaskDescription description_;
};

class RunnerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    policy::RegisterPolicy({"misbehaving", "test policy", {"mode"}, [](const policy::PolicyConfig& c) {
                              return std::make_unique<Misbehaving>(c.options.GetString("mode", ""));
                            }});
  }
  RunnerOptions Options(const std::string& policy, const std::string& mode = "") {
    RunnerOptions o;
    o.policy = policy;
    if (!mode.empty()) o.policy_options = {{"mode", mode}};
    o.episode_length = 3;
    o.cameras = {"front"};
    o.image_size = 32;
    o.act_timeout_s = 0.5;
    o.out_dir = dir_;
    return o;
  }
  EpisodeSpec Spec(int episode) {
    EpisodeSpec s;
    s.protocol = "runner_test";
    s.task = "reach_target";
    s.episode = episode;
    return s;
  }
  void SetUp() override {
    dir_ = ::testing::TempDir() + "/mjbench_runner_" + std::to_string(::getpid());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(RunnerTest, OracleSolvesAndRecordsAreDeterministic) {
  EpisodeRunner runner(Options("oracle"));
  std::vector<std::string> first;
  for (int k = 0; k < 3; ++k) {
    const EpisodeRecord r = runner.Run(Spec(k));
    EXPECT_TRUE(r.success) << r.failure << ": " << r.failure_detail;
    EXPECT_EQ(r.failure, Failure::kNone);
    EXPECT_GE(r.steps, 1);
    EXPECT_FALSE(r.instruction.empty());
    EXPECT_GT(r.timings.sim_s, 0);
    EXPECT_GE(r.timings.wall_s, r.timings.reset_s);
    EXPECT_EQ(r.seed % 2, 1u);  // a test-split seed
    nlohmann::json j = ToJson(r);
    j.erase("timings");
    first.push_back(j.dump());
  }
  // Again, in another order, on a fresh runner: the same records.
  EpisodeRunner again(Options("oracle"));
  for (int k = 2; k >= 0; --k) {
    nlohmann::json j = ToJson(again.Run(Spec(k)));
    j.erase("timings");
    EXPECT_EQ(j.dump(), first[static_cast<size_t>(k)]);
  }
}

TEST_F(RunnerTest, RandomFailsWithAReason) {
  EpisodeRunner runner(Options("random"));
  for (int k = 0; k < 3; ++k) {
    // Three random actions cannot stack two blocks (they can pass the tool through a target of
    // reach_target, whose success volume is RLBench's 0.1 m cylinder).
    EpisodeSpec spec = Spec(k);
    spec.task = "stack_blocks";
    const EpisodeRecord r = runner.Run(spec);
    EXPECT_FALSE(r.success);
    EXPECT_NE(r.failure, Failure::kNone);
    EXPECT_FALSE(r.action_status.empty());
  }
}

TEST_F(RunnerTest, ThrowingPolicyFailsItsEpisode) {
  EpisodeRunner runner(Options("misbehaving", "throw"));
  const EpisodeRecord r = runner.Run(Spec(0));
  EXPECT_EQ(r.failure, Failure::kPolicyError);
  EXPECT_NE(r.failure_detail.find("no idea"), std::string::npos) << r.failure_detail;
  EXPECT_EQ(r.steps, 0);
}

TEST_F(RunnerTest, NanActionFailsItsEpisode) {
  EpisodeRunner runner(Options("misbehaving", "nan"));
  const EpisodeRecord r = runner.Run(Spec(0));
  EXPECT_EQ(r.failure, Failure::kPolicyNan);
  EXPECT_NE(r.failure_detail.find("nan"), std::string::npos) << r.failure_detail;
}

TEST_F(RunnerTest, SlowPolicyTimesOutAndTheNextEpisodeRuns) {
  EpisodeRunner runner(Options("misbehaving", "slow"));
  const EpisodeRecord r = runner.Run(Spec(0));
  EXPECT_EQ(r.failure, Failure::kPolicyTimeout);
  EXPECT_GE(r.timings.policy_ms_max, 500);
  EXPECT_EQ(runner.abandoned_calls(), 1);
  RunnerOptions no_limit = Options("misbehaving", "slow");
  no_limit.act_timeout_s = 0;
  EpisodeRunner patient(no_limit);
  const EpisodeRecord p = patient.Run(Spec(1));
  EXPECT_NE(p.failure, Failure::kPolicyTimeout);
  // The runner that gave up builds a new policy and carries on.
  const EpisodeRecord next = runner.Run(Spec(1));
  EXPECT_EQ(next.failure, Failure::kPolicyTimeout);  // its first Act sleeps again
  EXPECT_EQ(runner.abandoned_calls(), 2);
}

TEST_F(RunnerTest, PolicyWithImagesGetsTheProtocolsCameras) {
  RunnerOptions o = Options("misbehaving", "images");
  o.cameras = {"front", "wrist"};
  EpisodeRunner runner(o);
  const EpisodeRecord r = runner.Run(Spec(0));
  EXPECT_NE(r.failure, Failure::kPolicyError) << r.failure_detail;
  EXPECT_EQ(r.steps, 3);
  EXPECT_EQ(r.failure, Failure::kMaxSteps);
  EXPECT_GT(r.timings.render_ms_mean, 0);
}

// The videos' frames are read back with OpenCV (benchmark_video_test.cc tests the writer itself).
TEST_F(RunnerTest, VideoIsAnMp4OfTheVideoCamerasAtTheControlRate) {
  RunnerOptions o = Options("oracle");
  o.video = VideoEpisodes::kAll;
  o.video_cameras = {"front", "wrist"};
  EpisodeRunner runner(o);
  const EpisodeRecord r = runner.Run(Spec(0));
  ASSERT_TRUE(r.success) << r.failure_detail;
  EXPECT_EQ(r.failure_detail, "");
  const std::string expected = "videos/oracle_reach_target_v" + std::to_string(r.variation) + "_ep0_success.mp4";
  EXPECT_EQ(r.video, expected);
  cv::VideoCapture video(dir_ + "/" + expected, cv::CAP_FFMPEG);
  ASSERT_TRUE(video.isOpened());
  // 32-pixel renders scaled 8x to 256, two side by side, over the caption strip.
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_WIDTH), 2 * 256);
  EXPECT_GT(video.get(cv::CAP_PROP_FRAME_HEIGHT), 256);
  EXPECT_DOUBLE_EQ(video.get(cv::CAP_PROP_FPS), 20);  // one frame per 50 ms control tick
  // The first frame, then one per tick of simulated time: the video lasts as long as the episode.
  const double frames = video.get(cv::CAP_PROP_FRAME_COUNT);
  EXPECT_EQ(frames, 1 + std::round(r.timings.sim_s / 0.05)) << "simulated " << r.timings.sim_s << " s";
  int decoded = 0;
  for (cv::Mat f; video.read(f);) ++decoded;
  EXPECT_EQ(decoded, frames);
  // The thumbnail is the first camera's first frame as rendered.
  const cv::Mat thumbnail = cv::imread(dir_ + "/" + ThumbnailPath(r));
  EXPECT_EQ(thumbnail.cols, 32);
  EXPECT_EQ(thumbnail.rows, 32);
  // Nothing else left behind (the partial file was renamed).
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir_ + "/videos")) files.push_back(e.path().filename());
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files,
            (std::vector<std::string>{"oracle_reach_target_v" + std::to_string(r.variation) + "_ep0.png",
                                      "oracle_reach_target_v" + std::to_string(r.variation) + "_ep0_success.mp4"}));
}

TEST_F(RunnerTest, VideoFailuresKeepsTheVideosOfFailedEpisodesOnly) {
  RunnerOptions o = Options("oracle");
  o.video = VideoEpisodes::kFailures;
  EpisodeRunner oracle(o);
  const EpisodeRecord solved = oracle.Run(Spec(0));
  ASSERT_TRUE(solved.success);
  EXPECT_EQ(solved.video, "");
  EXPECT_EQ(solved.failure_detail, "");
  o.policy = "misbehaving";
  o.policy_options = {{"mode", ""}};
  EpisodeRunner failing(o);
  const EpisodeRecord failed = failing.Run(Spec(1));
  ASSERT_EQ(failed.failure, Failure::kMaxSteps);
  ASSERT_FALSE(failed.video.empty());
  EXPECT_TRUE(failed.video.ends_with("_ep1_fail.mp4")) << failed.video;
  EXPECT_GT(cv::VideoCapture(dir_ + "/" + failed.video, cv::CAP_FFMPEG).get(cv::CAP_PROP_FRAME_COUNT), 1);
  // Both episodes keep their thumbnail; the success's video was deleted.
  std::vector<std::string> files, expected = {ThumbnailPath(solved), ThumbnailPath(failed), failed.video};
  for (const auto& e : std::filesystem::directory_iterator(dir_ + "/videos"))
    files.push_back("videos/" + e.path().filename().string());
  std::sort(files.begin(), files.end());
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(files, expected);
}

// A policy that cannot use the evaluation's observations stops the run at its first episode
// (SetupError, which a sweep reports and stops on) with the policy's reason, no record made.
class NeedsWrist : public Misbehaving {
 public:
  NeedsWrist() : Misbehaving("") {}
  std::string Incompatibility(const policy::ObservationSpec& spec) const override {
    if (std::find(spec.cameras.begin(), spec.cameras.end(), "wrist") == spec.cameras.end()) {
      return "needs_wrist: reads the wrist camera";
    }
    return spec.image_width == 32 ? "" : "needs_wrist: trained on 32x32";
  }
};

TEST_F(RunnerTest, IncompatiblePolicyIsRefusedBeforeItsFirstEpisode) {
  policy::RegisterPolicy(
      {"needs_wrist", "test policy", {}, [](const policy::PolicyConfig&) { return std::make_unique<NeedsWrist>(); }});
  auto expect_refused = [&](const RunnerOptions& o, const std::string& reason) {
    EpisodeRunner runner(o);
    try {
      runner.Run(Spec(0));
      ADD_FAILURE() << "ran an episode";
    } catch (const SetupError& e) {
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
  };
  RunnerOptions o = Options("needs_wrist");
  expect_refused(o, "reads the wrist camera");
  o.cameras = {"front", "wrist"};
  o.image_size = 64;
  expect_refused(o, "trained on 32x32");
  o.image_size = 32;
  EpisodeRunner runner(o);
  EXPECT_EQ(runner.Run(Spec(0)).failure, Failure::kMaxSteps);
}

TEST_F(RunnerTest, UnknownPolicyOrOptionFailsAtConstruction) {
  EXPECT_THROW(EpisodeRunner(Options("perfect")), std::invalid_argument);
  RunnerOptions o = Options("oracle");
  o.policy_options = {{"temperature", "2"}};
  EXPECT_THROW(EpisodeRunner{o}, std::invalid_argument);
}

}  // namespace
}  // namespace mjbench::benchmark
