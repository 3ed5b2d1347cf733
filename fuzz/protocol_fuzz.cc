// libFuzzer target: a protocol file's text (benchmark::ParseProtocol). A malformed file must give
// ProtocolError; any other exception, a crash or a sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "benchmark/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const mjbench::benchmark::Protocol p = mjbench::benchmark::ParseProtocol(text, "fuzz.json");
    // What a parsed protocol promises its users (benchmark/protocol.h).
    if (p.name.empty() || p.tasks.empty() || p.cameras.empty() || p.settings.empty()) __builtin_trap();
    if (!p.scene_bounds.empty() && p.scene_bounds.size() != 6) __builtin_trap();
  } catch (const mjbench::benchmark::ProtocolError&) {
  }
  return 0;
}
