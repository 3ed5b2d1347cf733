#include "sim/image_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include <png.h>

namespace mjbench::sim {
namespace {

struct FileCloser {
  void operator()(FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};

void WritePng(const std::string& path, int width, int height, int color_type, int bit_depth,
              const std::vector<png_bytep>& rows) {
  std::unique_ptr<FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) throw std::runtime_error("cannot write '" + path + "'");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("libpng failed writing '" + path + "'");
  }
  png_init_io(png, file.get());
  png_set_IHDR(png, info, width, height, bit_depth, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bit_depth == 16) png_set_swap(png);  // our samples are little-endian in memory
  png_write_image(png, const_cast<png_bytepp>(rows.data()));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  // The last buffered bytes reach the file only at fclose: a full disk shows there.
  FILE* f = file.release();
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) {
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno ? errno : EIO));
  }
}

}  // namespace

void WritePngRgb(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb) {
  if (rgb.size() != static_cast<size_t>(width) * height * 3)
    throw std::invalid_argument("RGB buffer size mismatch for " + path);
  std::vector<png_bytep> rows(height);
  for (int y = 0; y < height; ++y) rows[y] = const_cast<png_bytep>(&rgb[3 * static_cast<size_t>(y) * width]);
  WritePng(path, width, height, PNG_COLOR_TYPE_RGB, 8, rows);
}

void WritePngGray16(const std::string& path, int width, int height, const std::vector<uint16_t>& values) {
  if (values.size() != static_cast<size_t>(width) * height)
    throw std::invalid_argument("image buffer size mismatch for " + path);
  std::vector<png_bytep> rows(height);
  for (int y = 0; y < height; ++y) {
    rows[y] = reinterpret_cast<png_bytep>(const_cast<uint16_t*>(&values[static_cast<size_t>(y) * width]));
  }
  WritePng(path, width, height, PNG_COLOR_TYPE_GRAY, 16, rows);
}

PngImage ReadPng(const std::string& path) {
  std::unique_ptr<FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw std::runtime_error("cannot read '" + path + "'");
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw std::runtime_error("'" + path + "' is not a readable PNG");
  }
  png_init_io(png, file.get());
  png_read_info(png, info);
  PngImage img;
  img.width = static_cast<int>(png_get_image_width(png, info));
  img.height = static_cast<int>(png_get_image_height(png, info));
  img.channels = png_get_channels(png, info);
  img.bit_depth = png_get_bit_depth(png, info);
  if (img.bit_depth == 16) png_set_swap(png);
  png_read_update_info(png, info);
  const size_t rowbytes = png_get_rowbytes(png, info);
  std::vector<uint8_t> raw(rowbytes * img.height);
  std::vector<png_bytep> rows(img.height);
  for (int y = 0; y < img.height; ++y) rows[y] = &raw[y * rowbytes];
  png_read_image(png, rows.data());
  png_destroy_read_struct(&png, &info, nullptr);
  const size_t n = static_cast<size_t>(img.width) * img.height * img.channels;
  img.samples.resize(n);
  for (size_t i = 0; i < n; ++i) {
    img.samples[i] = img.bit_depth == 16 ? reinterpret_cast<const uint16_t*>(raw.data())[i] : raw[i];
  }
  return img;
}

std::vector<uint16_t> DepthToMillimetres(const std::vector<float>& depth) {
  std::vector<uint16_t> mm(depth.size());
  for (size_t i = 0; i < depth.size(); ++i) {
    const double v = std::isfinite(depth[i]) ? std::round(depth[i] * 1000.0) : 65535.0;
    mm[i] = static_cast<uint16_t>(std::clamp(v, 0.0, 65535.0));
  }
  return mm;
}

std::vector<uint16_t> MaskToUint16(const std::vector<int32_t>& mask) {
  std::vector<uint16_t> out(mask.size());
  for (size_t i = 0; i < mask.size(); ++i) out[i] = static_cast<uint16_t>(std::clamp(mask[i], 0, 65535));
  return out;
}

}  // namespace mjbench::sim
