// The video encoder plugin (benchmark/video_encoder.h): OpenCV's VideoWriter and VideoCapture on
// the FFmpeg backend, behind a C table. Built as a shared module, loaded only when a video is
// written.
#include "benchmark/video_encoder.h"

#include <cmath>
#include <memory>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace {

struct Encoder {
  cv::VideoWriter writer;
  int width = 0, height = 0;
};

void* Open(const char* path, const char* fourcc, double fps, int width, int height) {
  auto encoder = std::make_unique<Encoder>();
  encoder->width = width;
  encoder->height = height;
  const int code = cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]);
  if (!encoder->writer.open(path, cv::CAP_FFMPEG, code, fps, cv::Size(width, height), true)) return nullptr;
  return encoder.release();
}

void Write(void* handle, const uint8_t* bgr) {
  auto* encoder = static_cast<Encoder*>(handle);
  const cv::Mat frame(encoder->height, encoder->width, CV_8UC3, const_cast<uint8_t*>(bgr));
  encoder->writer.write(frame);
}

void Close(void* handle) {
  std::unique_ptr<Encoder> encoder(static_cast<Encoder*>(handle));
  encoder->writer.release();
}

long CountFrames(const char* path, char* fourcc_out) {
  cv::VideoCapture check(path, cv::CAP_FFMPEG);
  if (!check.isOpened()) return -1;
  const int fourcc = static_cast<int>(check.get(cv::CAP_PROP_FOURCC));
  for (int i = 0; i < 4; ++i) fourcc_out[i] = static_cast<char>((fourcc >> (8 * i)) & 0xff);
  fourcc_out[4] = '\0';
  return std::lround(check.get(cv::CAP_PROP_FRAME_COUNT));
}

const MjbenchVideoEncoderApi kApi = {kMjbenchVideoEncoderVersion, Open, Write, Close, CountFrames};

}  // namespace

extern "C" __attribute__((visibility("default"))) const MjbenchVideoEncoderApi* mjbench_video_encoder_api() {
  return &kApi;
}
