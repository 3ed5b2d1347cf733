// The header of a safetensors file (safetensors.h describes the format): parsed and validated
// without libtorch, so that the header reader builds (and is fuzzed, fuzz/) in a build without it.
// safetensors.h reads the tensors on top of it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace mjbench::flow2act {

// One header entry, as stored (offsets relative to the data section).
struct SafetensorsEntry {
  std::string dtype;           // "F32", "BF16", ...
  std::vector<int64_t> shape;  // [] for a scalar
  uint64_t begin = 0;
  uint64_t end = 0;
};

// The parsed and validated header of a file, without the data.
struct SafetensorsHeader {
  std::map<std::string, SafetensorsEntry> tensors;
  std::map<std::string, std::string> metadata;
  uint64_t data_offset = 0;  // where the data section starts in the file (8 + N)
  uint64_t data_size = 0;    // its length in bytes
};

// Bytes per element of a dtype the reader takes (F64, F32, F16, BF16, I64, I32, I16, I8, U8, BOOL);
// 0 for any other name.
uint64_t SafetensorsDtypeSize(const std::string& dtype);

// Returns the bytes [offset, offset + count) of the file, or throws std::runtime_error.
using SafetensorsByteReader = std::function<std::string(uint64_t offset, uint64_t count)>;

// Parses and validates the header of a file of `file_size` bytes read through `read` (the length
// field, then the header it announces; no tensor data). Throws std::runtime_error naming `path` and
// what is wrong (the errors ReadSafetensors lists in safetensors.h).
SafetensorsHeader ParseSafetensorsHeader(uint64_t file_size, const SafetensorsByteReader& read,
                                         const std::string& path);
// The same on a whole file's bytes in memory.
SafetensorsHeader ParseSafetensorsHeader(std::string_view bytes, const std::string& path);

}  // namespace mjbench::flow2act
