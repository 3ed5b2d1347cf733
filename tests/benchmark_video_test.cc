// Episode videos (benchmark/video.h): written with OpenCV's FFmpeg backend and read back with
// cv::VideoCapture, frame count, size, rate and the pixels of each panel; the codec fallback; bad
// input; the --video values; thumbnails.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "benchmark/video.h"

namespace mjbench::benchmark {
namespace {

namespace fs = std::filesystem;

class VideoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("mjbench_video_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// A flat image of one colour.
std::vector<uint8_t> Flat(int width, int height, uint8_t r, uint8_t g, uint8_t b) {
  std::vector<uint8_t> rgb(static_cast<size_t>(width) * height * 3);
  for (size_t i = 0; i < rgb.size(); i += 3) {
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
  return rgb;
}

TEST_F(VideoTest, Mp4ReadsBackWithEveryFrameItsSizeAndRate) {
  // 64x48 renders: scaled 6x (the smallest factor reaching 256 rows) to 384x288 per panel.
  EpisodeVideoWriter video((dir_ / "episode").string(), {"front", "wrist"}, 64, 48, 20.0);
  EXPECT_EQ(video.codec(), "avc1");  // H.264: Debian's FFmpeg has libx264
  EXPECT_EQ(video.path(), (dir_ / "episode.mp4").string());
  EXPECT_EQ(video.width(), 2 * 384);
  EXPECT_EQ(video.height() % 2, 0);
  EXPECT_GT(video.height(), 288);
  const int frames = 30;
  for (int i = 0; i < frames; ++i) {
    // Front goes from dark to bright red, wrist stays blue: each panel must come back where it was put.
    const std::vector<uint8_t> front = Flat(64, 48, static_cast<uint8_t>(i * 8), 0, 0);
    const std::vector<uint8_t> wrist = Flat(64, 48, 0, 0, 200);
    video.AddFrame({&front, &wrist}, {"close the red jar", i / 10 + (i > 0 ? 1 : 0), 25, i * 0.05});
  }
  EXPECT_EQ(video.frames(), frames);
  video.Close();

  cv::VideoCapture in(video.path(), cv::CAP_FFMPEG);
  ASSERT_TRUE(in.isOpened());
  EXPECT_EQ(in.get(cv::CAP_PROP_FRAME_COUNT), frames);
  EXPECT_EQ(in.get(cv::CAP_PROP_FRAME_WIDTH), video.width());
  EXPECT_EQ(in.get(cv::CAP_PROP_FRAME_HEIGHT), video.height());
  EXPECT_DOUBLE_EQ(in.get(cv::CAP_PROP_FPS), 20.0);
  int decoded = 0;
  for (cv::Mat f; in.read(f); ++decoded) {
    ASSERT_EQ(f.cols, video.width());
    // Middle of each panel, away from the camera label (BGR, lossy: a tolerance).
    const cv::Vec3b front = f.at<cv::Vec3b>(144, 192), wrist = f.at<cv::Vec3b>(144, 384 + 192);
    EXPECT_NEAR(front[2], decoded * 8, 12) << "frame " << decoded;
    EXPECT_NEAR(front[0], 0, 12);
    EXPECT_NEAR(wrist[0], 200, 12);
    EXPECT_NEAR(wrist[2], 0, 12);
    // The caption strip holds text: bright pixels under the panels.
    const cv::Mat caption = f(cv::Rect(0, 288, f.cols, f.rows - 288));
    cv::Mat gray;
    cv::cvtColor(caption, gray, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(gray > 160), 50) << "frame " << decoded;
  }
  EXPECT_EQ(decoded, frames);
}

TEST_F(VideoTest, FallsBackToTheNextCodecTheBackendOpens) {
  const std::vector<VideoCodec> codecs = {{"zzzz", ".mp4"}, {"VP90", ".webm"}};
  EpisodeVideoWriter video((dir_ / "episode").string(), {"front"}, 32, 32, 20.0, codecs);
  EXPECT_EQ(video.codec(), "VP90");
  EXPECT_EQ(video.extension(), ".webm");
  const std::vector<uint8_t> rgb = Flat(32, 32, 10, 200, 10);
  for (int i = 0; i < 5; ++i) video.AddFrame({&rgb}, {"reach the target", i, 25, i * 0.05});
  video.Close();
  cv::VideoCapture in(video.path(), cv::CAP_FFMPEG);
  ASSERT_TRUE(in.isOpened());
  int decoded = 0;
  for (cv::Mat f; in.read(f);) ++decoded;
  EXPECT_EQ(decoded, 5);
  EXPECT_FALSE(fs::exists(dir_ / "episode.mp4"));
}

TEST_F(VideoTest, BadInputIsRefusedNamingWhatIsWrong) {
  EXPECT_THROW(EpisodeVideoWriter((dir_ / "a").string(), {}, 32, 32, 20.0), std::invalid_argument);
  EXPECT_THROW(EpisodeVideoWriter((dir_ / "a").string(), {"front"}, 0, 32, 20.0), std::invalid_argument);
  EXPECT_THROW(EpisodeVideoWriter((dir_ / "a").string(), {"front"}, 32, 32, 0.0), std::invalid_argument);
  try {
    EpisodeVideoWriter((dir_ / "no_such_folder" / "a").string(), {"front"}, 32, 32, 20.0);
    ADD_FAILURE() << "opened a video in a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_folder"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("avc1"), std::string::npos) << e.what();
  }
  EpisodeVideoWriter video((dir_ / "b").string(), {"front", "wrist"}, 32, 32, 20.0);
  const std::vector<uint8_t> rgb = Flat(32, 32, 1, 2, 3), small = Flat(16, 16, 1, 2, 3);
  EXPECT_THROW(video.AddFrame({&rgb}, {}), std::invalid_argument);
  EXPECT_THROW(video.AddFrame({&rgb, &small}, {}), std::invalid_argument);
  EXPECT_EQ(video.frames(), 0);
}

TEST(VideoEpisodesTest, ParsesAllAndFailuresAndNamesAnythingElse) {
  EXPECT_EQ(ParseVideoEpisodes("all"), VideoEpisodes::kAll);
  EXPECT_EQ(ParseVideoEpisodes("failures"), VideoEpisodes::kFailures);
  EXPECT_STREQ(VideoEpisodesName(VideoEpisodes::kFailures), "failures");
  try {
    ParseVideoEpisodes("failed");
    ADD_FAILURE() << "'failed' parsed";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "--video 'failed': expected 'all' (every episode, the default) or 'failures'");
  }
}

TEST(VideoEpisodesTest, MediaNamesIdentifyTheEpisodeWithoutItsOutcome) {
  EpisodeRecord r;
  r.task = "close_jar";
  r.variation = 3;
  r.episode = 7;
  r.method = r.policy = "oracle";
  EXPECT_EQ(EpisodeMediaStem(r), "oracle_close_jar_v3_ep7");
  EXPECT_EQ(ThumbnailPath(r), "videos/oracle_close_jar_v3_ep7.png");
  r.seed_index = 2;
  r.setting = "mo_color";
  r.base_seed = 5;
  EXPECT_EQ(EpisodeMediaStem(r), "oracle_close_jar_v3_ep7_s2_mo_color_b5");
  // Two methods, or one with other options, into one folder: files of their own.
  r.method = "flow2act (ours)";
  r.policy_options = {{"nfe", "2"}};
  EXPECT_EQ(EpisodeMediaStem(r), "flow2act--ours--nfe2_close_jar_v3_ep7_s2_mo_color_b5");
}

TEST_F(VideoTest, ThumbnailIsAPngOfTheImage) {
  std::vector<uint8_t> rgb = Flat(8, 4, 250, 20, 30);
  const std::string path = (dir_ / "t.png").string();
  WriteRgbPng(path, rgb, 8, 4);
  const cv::Mat png = cv::imread(path);
  ASSERT_EQ(png.cols, 8);
  ASSERT_EQ(png.rows, 4);
  EXPECT_EQ(png.at<cv::Vec3b>(1, 1), cv::Vec3b(30, 20, 250));  // BGR
  EXPECT_THROW(WriteRgbPng(path, rgb, 8, 5), std::invalid_argument);
  EXPECT_THROW(WriteRgbPng((dir_ / "missing" / "t.png").string(), rgb, 8, 4), std::runtime_error);
}

}  // namespace
}  // namespace mjbench::benchmark
