#include "benchmark/gif.h"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace mjbench::benchmark {
namespace {

constexpr int kMinCodeSize = 8;
constexpr uint32_t kClear = 256;
constexpr uint32_t kEnd = 257;
constexpr uint32_t kMaxCode = 4095;

// Packs variable-width codes least significant bit first, as GIF wants them.
class BitWriter {
 public:
  explicit BitWriter(std::vector<uint8_t>& out) : out_(out) {}
  void Write(uint32_t code, int bits) {
    buffer_ |= static_cast<uint64_t>(code) << count_;
    count_ += bits;
    while (count_ >= 8) {
      out_.push_back(static_cast<uint8_t>(buffer_ & 0xFF));
      buffer_ >>= 8;
      count_ -= 8;
    }
  }
  void Flush() {
    if (count_ > 0) out_.push_back(static_cast<uint8_t>(buffer_ & 0xFF));
    buffer_ = 0;
    count_ = 0;
  }

 private:
  std::vector<uint8_t>& out_;
  uint64_t buffer_ = 0;
  int count_ = 0;
};

// The LZW dictionary: (prefix code, next byte) -> code, open addressing over 8192 slots.
class Dictionary {
 public:
  void Clear() { keys_.fill(0); }
  // Returns the code or -1.
  int Find(uint32_t prefix, uint8_t c) const {
    const uint32_t key = Key(prefix, c);
    for (uint32_t i = Hash(key);; i = (i + 1) & (kSlots - 1)) {
      if (keys_[i] == key) return codes_[i];
      if (keys_[i] == 0) return -1;
    }
  }
  void Insert(uint32_t prefix, uint8_t c, uint16_t code) {
    const uint32_t key = Key(prefix, c);
    uint32_t i = Hash(key);
    while (keys_[i] != 0) i = (i + 1) & (kSlots - 1);
    keys_[i] = key;
    codes_[i] = code;
  }

 private:
  static constexpr uint32_t kSlots = 8192;
  static uint32_t Key(uint32_t prefix, uint8_t c) { return ((prefix << 8) | c) + 1; }
  static uint32_t Hash(uint32_t key) { return (key * 2654435761u) >> 19; }
  std::array<uint32_t, kSlots> keys_{};
  std::array<uint16_t, kSlots> codes_{};
};

void Put16(std::FILE* f, int v) {
  std::fputc(v & 0xFF, f);
  std::fputc((v >> 8) & 0xFF, f);
}

}  // namespace

uint8_t GifPaletteIndex(uint8_t r, uint8_t g, uint8_t b) {
  const int ri = (r * 5 + 127) / 255, gi = (g * 6 + 127) / 255, bi = (b * 5 + 127) / 255;
  return static_cast<uint8_t>((ri * 7 + gi) * 6 + bi);
}

std::vector<uint8_t> GifPalette() {
  std::vector<uint8_t> p(256 * 3, 0);
  for (int ri = 0; ri < 6; ++ri) {
    for (int gi = 0; gi < 7; ++gi) {
      for (int bi = 0; bi < 6; ++bi) {
        const int i = (ri * 7 + gi) * 6 + bi;
        p[3 * i] = static_cast<uint8_t>(ri * 255 / 5);
        p[3 * i + 1] = static_cast<uint8_t>(gi * 255 / 6);
        p[3 * i + 2] = static_cast<uint8_t>(bi * 255 / 5);
      }
    }
  }
  return p;
}

std::vector<uint8_t> GifLzwEncode(const std::vector<uint8_t>& indices) {
  std::vector<uint8_t> out;
  BitWriter bits(out);
  Dictionary dict;
  int code_size = kMinCodeSize + 1;
  uint32_t last_code = kEnd;  // the highest code assigned so far
  bits.Write(kClear, code_size);
  if (indices.empty()) {
    bits.Write(kEnd, code_size);
    bits.Flush();
    return out;
  }
  uint32_t prefix = indices[0];
  for (size_t i = 1; i < indices.size(); ++i) {
    const uint8_t c = indices[i];
    const int found = dict.Find(prefix, c);
    if (found >= 0) {
      prefix = static_cast<uint32_t>(found);
      continue;
    }
    bits.Write(prefix, code_size);
    dict.Insert(prefix, c, static_cast<uint16_t>(++last_code));
    // The decoder adds the same entry one code later and widens when its next free code needs
    // another bit; widening here once the assigned code reaches 2^size keeps the two in step.
    if (last_code >= (1u << code_size) && code_size < 12) ++code_size;
    if (last_code == kMaxCode) {
      bits.Write(kClear, code_size);
      dict.Clear();
      code_size = kMinCodeSize + 1;
      last_code = kEnd;
    }
    prefix = c;
  }
  bits.Write(prefix, code_size);
  // Reading that last code, the decoder adds an entry (last_code + 1) and may widen before the end code.
  if (last_code != kEnd && last_code + 1 >= (1u << code_size) && code_size < 12) ++code_size;
  bits.Write(kEnd, code_size);
  bits.Flush();
  return out;
}

GifWriter::GifWriter(const std::string& path, int width, int height, int delay_centiseconds)
    : path_(path), width_(width), height_(height), delay_(delay_centiseconds) {
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535) {
    throw std::invalid_argument("GIF size " + std::to_string(width) + "x" + std::to_string(height) + " is invalid");
  }
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot create " + path);
  std::fwrite("GIF89a", 1, 6, file_);
  Put16(file_, width_);
  Put16(file_, height_);
  std::fputc(0xF7, file_);  // global colour table of 256 entries, 8 bits per primary
  std::fputc(0, file_);     // background colour
  std::fputc(0, file_);     // square pixels
  const std::vector<uint8_t> palette = GifPalette();
  std::fwrite(palette.data(), 1, palette.size(), file_);
  // NETSCAPE2.0 application extension: loop forever.
  const uint8_t loop[] = {0x21, 0xFF, 0x0B, 'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0', 0x03, 0x01, 0, 0, 0};
  std::fwrite(loop, 1, sizeof loop, file_);
}

GifWriter::~GifWriter() {
  try {
    Close();
  } catch (const std::exception&) {
    // A destructor cannot report; Close() is the place to see I/O errors.
  }
}

void GifWriter::AddFrame(const std::vector<uint8_t>& rgb) {
  if (!file_) throw std::logic_error("GIF " + path_ + " is already closed");
  const size_t pixels = static_cast<size_t>(width_) * height_;
  if (rgb.size() != 3 * pixels) throw std::invalid_argument("GIF frame has the wrong size for " + path_);
  std::vector<uint8_t> indices(pixels);
  for (size_t i = 0; i < pixels; ++i) indices[i] = GifPaletteIndex(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
  // Graphic control extension (frame delay, no transparency), image descriptor, image data.
  const uint8_t control[] = {
      0x21, 0xF9, 0x04, 0x04, static_cast<uint8_t>(delay_ & 0xFF), static_cast<uint8_t>((delay_ >> 8) & 0xFF), 0, 0};
  std::fwrite(control, 1, sizeof control, file_);
  std::fputc(0x2C, file_);
  Put16(file_, 0);
  Put16(file_, 0);
  Put16(file_, width_);
  Put16(file_, height_);
  std::fputc(0, file_);  // no local colour table, not interlaced
  std::fputc(kMinCodeSize, file_);
  const std::vector<uint8_t> data = GifLzwEncode(indices);
  for (size_t i = 0; i < data.size(); i += 255) {
    const size_t n = std::min<size_t>(255, data.size() - i);
    std::fputc(static_cast<int>(n), file_);
    std::fwrite(data.data() + i, 1, n, file_);
  }
  std::fputc(0, file_);
  ++frames_;
}

void GifWriter::Close() {
  if (!file_) return;
  std::fputc(0x3B, file_);
  const bool failed = std::ferror(file_) != 0;
  const bool close_failed = std::fclose(file_) != 0;
  file_ = nullptr;
  if (failed || close_failed) throw std::runtime_error("cannot write " + path_);
}

}  // namespace mjbench::benchmark
