// PNG files for camera frames: RGB8, depth as 16-bit millimetres, masks as 16-bit body ids.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mjbench::sim {

void WritePngRgb(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);
void WritePngGray16(const std::string& path, int width, int height, const std::vector<uint16_t>& values);

struct PngImage {
  int width = 0;
  int height = 0;
  int channels = 0;
  int bit_depth = 0;
  std::vector<uint16_t> samples;  // row-major, channels interleaved
};
PngImage ReadPng(const std::string& path);

// Depth in metres -> millimetres, clamped to [0, 65535]; masks -> uint16 ids.
std::vector<uint16_t> DepthToMillimetres(const std::vector<float>& depth);
std::vector<uint16_t> MaskToUint16(const std::vector<int32_t>& mask);

}  // namespace mjbench::sim
