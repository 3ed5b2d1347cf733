// Episode videos through OpenCV's VideoWriter (FFmpeg backend): every video camera side by side,
// scaled up to at least kMinPanelHeight pixels (nearest neighbour, so the pixels are the ones the
// cameras rendered), with the camera names on the panels and a caption strip under them holding
// the instruction, the keyframe action being executed and the simulated time. One frame per
// control tick, at the control rate, so the video plays in real time.
//
// Codec: H.264 in MP4 ('avc1'; Debian's FFmpeg encodes it with libx264), which every browser
// plays. Where the backend cannot open it, VP9 in WebM ('VP90'), which Chrome, Firefox, Edge and
// Safari 14+ play; the writer says which one it used (codec(), extension()).
//
//   EpisodeVideoWriter video("OUT/videos/.partial-123", {"front", "wrist"}, 128, 128, 20.0);
//   video.AddFrame({&front_rgb, &wrist_rgb}, {"close the red jar", 3, 25, 1.25});
//   video.Close();  // checks that the file holds every frame written
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "benchmark/record.h"

namespace mjbench::benchmark {

// Which episodes --video records.
enum class VideoEpisodes {
  kNone,      // no video
  kAll,       // "all": every episode (`--video` alone)
  kFailures,  // "failures": failed episodes only (recorded into the partial file, deleted on success)
};
// "all" | "failures"; throws std::invalid_argument naming the value and the expected ones.
VideoEpisodes ParseVideoEpisodes(const std::string& text);
const char* VideoEpisodesName(VideoEpisodes episodes);  // "none", "all", "failures"

// The file stem shared by an episode's video and thumbnail: what identifies the episode in its
// folder, without the outcome: <method>[-<option><value>...]_<task>_v<var>_ep<k>[_s<seed index>]
// [_<setting>][_b<base seed>] (characters other than letters, digits, '-' and '.' in the method
// and options become '-').
std::string EpisodeMediaStem(const EpisodeRecord& record);
// The thumbnail of an episode's first observation (the first video camera's first frame, as
// rendered), relative to the records folder: videos/<stem>.png. Written for every episode run
// with --video, also the successes that --video failures keeps no video of.
std::string ThumbnailPath(const EpisodeRecord& record);

// One video codec the writer may use.
struct VideoCodec {
  std::string fourcc;     // four characters
  std::string extension;  // of the container, with its dot
};
// H.264 in MP4, then VP9 in WebM.
const std::vector<VideoCodec>& BrowserVideoCodecs();

// What the caption strip says.
struct VideoCaption {
  std::string instruction;
  int keyframe = 0;  // the keyframe action being executed, from 1; 0: before the first one
  int episode_length = 0;
  double time_s = 0;  // simulated time since the episode started
};

class EpisodeVideoWriter {
 public:
  // Panels come out at least this tall: 128-pixel renders are too small to read a caption on.
  static constexpr int kMinPanelHeight = 256;

  // Opens path_stem + the first codec's extension that the backend opens. Each camera renders
  // image_width x image_height RGB. Throws std::invalid_argument for no cameras or a non-positive
  // size or rate, std::runtime_error naming the path and the codecs tried if none opens.
  EpisodeVideoWriter(const std::string& path_stem, std::vector<std::string> cameras, int image_width, int image_height,
                     double fps, const std::vector<VideoCodec>& codecs = BrowserVideoCodecs());
  ~EpisodeVideoWriter();
  EpisodeVideoWriter(const EpisodeVideoWriter&) = delete;
  EpisodeVideoWriter& operator=(const EpisodeVideoWriter&) = delete;

  // One frame: the cameras' RGB images (height x width x 3, top row first), in the order of the
  // constructor's cameras. Throws std::invalid_argument for a wrong count or size.
  void AddFrame(const std::vector<const std::vector<uint8_t>*>& rgb, const VideoCaption& caption);
  // Finishes the file and reads its header back: throws std::runtime_error naming the path if it
  // cannot be read or does not hold every frame written (a full disk, a killed encoder).
  void Close();

  const std::string& path() const { return path_; }
  const std::string& codec() const { return codec_.fourcc; }
  const std::string& extension() const { return codec_.extension; }
  int frames() const { return frames_; }
  int width() const { return width_; }    // of a frame, even (H.264's 4:2:0 needs it)
  int height() const { return height_; }  // panels plus the caption strip, even
  double fps() const { return fps_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<std::string> cameras_;
  std::string path_;
  VideoCodec codec_;
  int image_width_, image_height_, scale_ = 1;
  int width_ = 0, height_ = 0;
  double fps_;
  int frames_ = 0;
};

// Writes an RGB image (height x width x 3, top row first) as a PNG, replacing `path` atomically;
// throws std::runtime_error naming the path if it cannot be encoded or written.
void WriteRgbPng(const std::string& path, const std::vector<uint8_t>& rgb, int width, int height);

}  // namespace mjbench::benchmark
