// The video encoder plugin's interface (benchmark/video_encoder.cc, built as the shared module
// mjbench_video_encoder): OpenCV's videoio with its FFmpeg and GStreamer stack is over 200 shared
// libraries, which the dynamic loader would otherwise map and relocate at the start of every
// mjbench process and test binary (about half a second each here) although only --video uses
// them. video.cc loads the module with dlopen the first time a video is opened.
//
// A plain C table so that nothing but these functions crosses the module boundary.
#pragma once

#include <cstdint>

extern "C" {

struct MjbenchVideoEncoderApi {
  int version;  // kMjbenchVideoEncoderVersion
  // An encoder writing `path` with the four-character codec at `fps`, frames of width x height
  // BGR; null if the FFmpeg backend cannot open it.
  void* (*open)(const char* path, const char* fourcc, double fps, int width, int height);
  // One frame: height rows of width x 3 bytes (BGR), top row first.
  void (*write)(void* encoder, const uint8_t* bgr);
  // Finishes the file and frees the encoder.
  void (*close)(void* encoder);
  // The frame count in the file's header and its codec (four characters and a NUL into
  // fourcc_out); -1 if the file cannot be opened.
  long (*count_frames)(const char* path, char* fourcc_out);
};

constexpr int kMjbenchVideoEncoderVersion = 1;

// The module's one exported symbol.
const MjbenchVideoEncoderApi* mjbench_video_encoder_api();
}
