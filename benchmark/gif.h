// Animated GIF89a files, written by hand: a fixed 256-entry palette (a 6x7x6 colour cube, the
// last four entries black), one LZW-compressed full frame per AddFrame, looping forever.
// Frames stream to the file as they come; nothing is kept in memory but the current frame.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace mjbench::benchmark {

// The palette index of a colour: the nearest level per channel of the 6x7x6 cube.
uint8_t GifPaletteIndex(uint8_t r, uint8_t g, uint8_t b);
// The palette as 256 RGB triples.
std::vector<uint8_t> GifPalette();
// LZW code stream of GIF image data (minimum code size 8), without the sub-block framing.
std::vector<uint8_t> GifLzwEncode(const std::vector<uint8_t>& indices);

class GifWriter {
 public:
  // Throws std::runtime_error if the file cannot be created. delay in 1/100 s per frame.
  GifWriter(const std::string& path, int width, int height, int delay_centiseconds = 5);
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  // rgb: height x width x 3 bytes, row-major from the top row.
  void AddFrame(const std::vector<uint8_t>& rgb);
  // Writes the trailer and closes the file; throws std::runtime_error on an I/O error.
  void Close();
  int frames() const { return frames_; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  int width_, height_, delay_;
  int frames_ = 0;
};

}  // namespace mjbench::benchmark
