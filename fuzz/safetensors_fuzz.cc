// libFuzzer target: a safetensors file's bytes (flow2act::ParseSafetensorsHeader on the file in
// memory: the length field, the header's JSON and every entry's validation, which ReadSafetensors
// runs before it reads any tensor). Built without libtorch. A malformed file must give
// std::runtime_error; any other exception, a crash or a sanitizer report is a bug, and so is a
// header that passes but does not tile the data section.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "policy/flow2act/safetensors_header.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace mjbench::flow2act;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    const SafetensorsHeader header = ParseSafetensorsHeader(bytes, "fuzz.safetensors");
    if (header.data_offset + header.data_size != size) __builtin_trap();
    uint64_t covered = 0;
    for (const auto& [name, entry] : header.tensors) {
      const uint64_t element = SafetensorsDtypeSize(entry.dtype);
      uint64_t numel = 1;
      for (const int64_t d : entry.shape) numel *= static_cast<uint64_t>(d);
      if (element == 0 || entry.begin > entry.end || entry.end > header.data_size ||
          entry.end - entry.begin != numel * element) {
        __builtin_trap();
      }
      covered += entry.end - entry.begin;
    }
    if (covered != header.data_size) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
