#include "benchmark/video.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "benchmark/video_encoder.h"
#include "sim/image_io.h"
#include "sim/plugin_module.h"

namespace mjbench::benchmark {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.45;
constexpr int kLineHeight = 18;     // pixels per caption line
constexpr int kCaptionLines = 3;    // two for the instruction, one for keyframe and time
constexpr int kCaptionPadding = 6;  // above the first line and below the last

int CaptionHeight() { return kCaptionLines * kLineHeight + 2 * kCaptionPadding; }

int TextWidth(const std::string& text) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, kFontScale, 1, &baseline).width;
}

// The text cut to fit `width` pixels, ending in "..." when cut.
std::string Fit(const std::string& text, int width) {
  if (TextWidth(text) <= width) return text;
  std::string cut = text;
  while (!cut.empty() && TextWidth(cut + "...") > width) cut.pop_back();
  return cut + "...";
}

// The instruction over at most `lines` lines of `width` pixels, wrapped at spaces.
std::vector<std::string> Wrap(const std::string& text, int width, int lines) {
  std::vector<std::string> out;
  std::string line;
  size_t at = 0;
  while (at < text.size()) {
    size_t end = text.find(' ', at);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(at, end - at);
    at = end + 1;
    const std::string longer = line.empty() ? word : line + " " + word;
    if (TextWidth(longer) <= width || line.empty()) {
      line = longer;
      continue;
    }
    out.push_back(line);
    line = word;
    if (static_cast<int>(out.size()) == lines - 1) {
      // The last line takes the rest of the text, cut to fit.
      if (at < text.size()) line.append(1, ' ').append(text, at, std::string::npos);
      at = text.size();
    }
  }
  if (!line.empty()) out.push_back(line);
  for (std::string& l : out) l = Fit(l, width);
  return out;
}

// The encoder module (video_encoder.h), loaded once, the first time a video is opened; it stays
// loaded for the life of the process (OpenCV's FFmpeg stack does not unload cleanly).
const MjbenchVideoEncoderApi& VideoEncoder() {
  return sim::LoadPluginModule<MjbenchVideoEncoderApi>(MJBENCH_VIDEO_ENCODER_MODULE, "mjbench_video_encoder_api",
                                                       kMjbenchVideoEncoderVersion, "the video encoder module",
                                                       "mjbench_video_encoder");
}

}  // namespace

VideoEpisodes ParseVideoEpisodes(const std::string& text) {
  if (text == "all") return VideoEpisodes::kAll;
  if (text == "failures") return VideoEpisodes::kFailures;
  throw std::invalid_argument("--video '" + text + "': expected 'all' (every episode, the default) or 'failures'");
}

const char* VideoEpisodesName(VideoEpisodes episodes) {
  switch (episodes) {
    case VideoEpisodes::kNone:
      return "none";
    case VideoEpisodes::kAll:
      return "all";
    case VideoEpisodes::kFailures:
      return "failures";
  }
  return "none";
}

std::string EpisodeMediaStem(const EpisodeRecord& r) {
  // The method (and its options) first: two methods evaluated into one folder keep their own files.
  auto file_safe = [](std::string s) {
    for (char& c : s) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.') c = '-';
    }
    return s;
  };
  std::string name = file_safe(r.method.empty() ? r.policy : r.method);
  for (const auto& [key, value] : r.policy_options) {
    name += '-';  // appended apart: GCC 12 warns falsely (-Wrestrict) about "-" + std::string here
    name += file_safe(key + value);
  }
  name += "_" + r.task + "_v" + std::to_string(r.variation) + "_ep" + std::to_string(r.episode);
  if (r.seed_index > 0) name += "_s" + std::to_string(r.seed_index);
  if (!r.setting.empty()) name += "_" + r.setting;
  if (r.base_seed != 0) name += "_b" + std::to_string(r.base_seed);
  return name;
}

std::string ThumbnailPath(const EpisodeRecord& record) { return "videos/" + EpisodeMediaStem(record) + ".png"; }

const std::vector<VideoCodec>& BrowserVideoCodecs() {
  static const std::vector<VideoCodec> codecs = {{"avc1", ".mp4"}, {"VP90", ".webm"}};
  return codecs;
}

struct EpisodeVideoWriter::Impl {
  const MjbenchVideoEncoderApi* encoder_api = nullptr;
  void* encoder = nullptr;  // open until Close()
  cv::Mat frame;            // BGR, reused for every frame
  ~Impl() {
    if (encoder) encoder_api->close(encoder);
  }
};

EpisodeVideoWriter::EpisodeVideoWriter(const std::string& path_stem, std::vector<std::string> cameras, int image_width,
                                       int image_height, double fps, const std::vector<VideoCodec>& codecs)
    : impl_(std::make_unique<Impl>()),
      cameras_(std::move(cameras)),
      image_width_(image_width),
      image_height_(image_height),
      fps_(fps) {
  if (cameras_.empty()) throw std::invalid_argument("a video needs at least one camera");
  if (image_width <= 0 || image_height <= 0 || !(fps > 0)) {
    throw std::invalid_argument("video of " + std::to_string(image_width) + "x" + std::to_string(image_height) +
                                " images at " + std::to_string(fps) + " fps: expected a positive size and rate");
  }
  scale_ = std::max(1, (kMinPanelHeight + image_height - 1) / image_height);
  const int panels_width = static_cast<int>(cameras_.size()) * image_width * scale_;
  width_ = panels_width + panels_width % 2;
  const int content_height = image_height * scale_ + CaptionHeight();
  height_ = content_height + content_height % 2;
  impl_->frame = cv::Mat(height_, width_, CV_8UC3, cv::Scalar(0, 0, 0));
  impl_->encoder_api = &VideoEncoder();
  std::string tried;
  for (const VideoCodec& c : codecs) {
    if (c.fourcc.size() != 4) throw std::invalid_argument("video codec '" + c.fourcc + "': expected four characters");
    const std::string path = path_stem + c.extension;
    impl_->encoder = impl_->encoder_api->open(path.c_str(), c.fourcc.c_str(), fps, width_, height_);
    if (impl_->encoder) {
      path_ = path;
      codec_ = c;
      return;
    }
    tried += (tried.empty() ? "" : ", ") + c.fourcc + " (" + c.extension + ")";
  }
  throw std::runtime_error("cannot write a video at " + path_stem + ".*: OpenCV's FFmpeg backend opened none of " +
                           (tried.empty() ? std::string("no codecs") : tried));
}

EpisodeVideoWriter::~EpisodeVideoWriter() = default;

void EpisodeVideoWriter::AddFrame(const std::vector<const std::vector<uint8_t>*>& rgb, const VideoCaption& caption) {
  if (!impl_->encoder) throw std::logic_error("video " + path_ + " is closed");
  if (rgb.size() != cameras_.size()) {
    throw std::invalid_argument("video frame with " + std::to_string(rgb.size()) + " images; expected " +
                                std::to_string(cameras_.size()) + " (one per camera)");
  }
  cv::Mat& frame = impl_->frame;
  frame.setTo(cv::Scalar(32, 32, 32));
  const int panel_w = image_width_ * scale_, panel_h = image_height_ * scale_;
  const size_t bytes = static_cast<size_t>(image_width_) * static_cast<size_t>(image_height_) * 3;
  for (size_t i = 0; i < rgb.size(); ++i) {
    if (!rgb[i] || rgb[i]->size() != bytes) {
      throw std::invalid_argument("video frame: camera " + cameras_[i] + "'s image has " +
                                  std::to_string(rgb[i] ? rgb[i]->size() : 0) + " bytes; expected " +
                                  std::to_string(bytes));
    }
    // OpenCV wants BGR; the renderer gives RGB.
    const cv::Mat source(image_height_, image_width_, CV_8UC3, const_cast<uint8_t*>(rgb[i]->data()));
    cv::Mat panel = frame(cv::Rect(static_cast<int>(i) * panel_w, 0, panel_w, panel_h));
    cv::Mat bgr;
    cv::cvtColor(source, bgr, cv::COLOR_RGB2BGR);
    cv::resize(bgr, panel, panel.size(), 0, 0, cv::INTER_NEAREST);
    int baseline = 0;
    const cv::Size label = cv::getTextSize(cameras_[i], kFont, kFontScale, 1, &baseline);
    cv::rectangle(panel, cv::Rect(0, 0, label.width + 8, label.height + baseline + 6), cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(panel, cameras_[i], cv::Point(4, label.height + 3), kFont, kFontScale, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
  }
  const int text_width = width_ - 2 * kCaptionPadding;
  std::vector<std::string> lines = Wrap(caption.instruction, text_width, kCaptionLines - 1);
  lines.resize(kCaptionLines - 1);
  char status[128];
  if (caption.keyframe > 0) {
    std::snprintf(status, sizeof status, "keyframe %d/%d   t %.2f s", caption.keyframe, caption.episode_length,
                  caption.time_s);
  } else {
    std::snprintf(status, sizeof status, "initial state (0/%d)   t %.2f s", caption.episode_length, caption.time_s);
  }
  lines.push_back(Fit(status, text_width));
  for (size_t l = 0; l < lines.size(); ++l) {
    const int y = panel_h + kCaptionPadding + kLineHeight * (static_cast<int>(l) + 1) - 5;
    const cv::Scalar colour = l + 1 == lines.size() ? cv::Scalar(120, 220, 255) : cv::Scalar(255, 255, 255);
    cv::putText(frame, lines[l], cv::Point(kCaptionPadding, y), kFont, kFontScale, colour, 1, cv::LINE_AA);
  }
  impl_->encoder_api->write(impl_->encoder, frame.ptr<uint8_t>());
  ++frames_;
}

void EpisodeVideoWriter::Close() {
  if (!impl_->encoder) return;
  impl_->encoder_api->close(impl_->encoder);
  impl_->encoder = nullptr;
  // VideoWriter::write reports nothing: read the header back to know that the file is whole.
  char fourcc[5] = {};
  const long count = impl_->encoder_api->count_frames(path_.c_str(), fourcc);
  if (count < 0) throw std::runtime_error("cannot read back the video " + path_);
  if (count != frames_) {
    throw std::runtime_error("video " + path_ + " holds " + std::to_string(count) + " frames of the " +
                             std::to_string(frames_) + " written (codec " + fourcc + ")");
  }
}

void WriteRgbPng(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height) {
  if (width <= 0 || height <= 0 || rgb.size() != static_cast<size_t>(width) * static_cast<size_t>(height) * 3) {
    throw std::invalid_argument("PNG " + path + ": " + std::to_string(rgb.size()) + " bytes for a " +
                                std::to_string(width) + "x" + std::to_string(height) + " RGB image");
  }
  // Written beside the path and renamed over it, so a reader never sees half a file.
  const std::string partial = path + ".tmp";
  sim::WritePngRgb(partial, width, height, rgb);
  std::error_code error;
  std::filesystem::rename(partial, path, error);
  if (error) {
    std::filesystem::remove(partial, error);
    throw std::runtime_error("cannot write the PNG " + path + ": " + error.message());
  }
}

}  // namespace mjbench::benchmark
