// libFuzzer target: one records line, read as ReadRecords reads each (benchmark::ParseRecordLine:
// JSON parse, then RecordFromJson). A corrupt line must give std::invalid_argument; any other
// exception, a crash or a sanitizer report is a bug. A record that parses must survive a round trip
// (serialised and read back, the same bytes and the same key).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "benchmark/record.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace mjbench::benchmark;
  const std::string line(reinterpret_cast<const char*>(data), size);
  EpisodeRecord record;
  try {
    record = ParseRecordLine(line);
  } catch (const std::invalid_argument&) {
    return 0;
  }
  const std::string serialized = SerializeRecord(record);
  const std::string key = RecordKey(record);
  const EpisodeRecord back = ParseRecordLine(serialized.substr(0, serialized.size() - 1));
  if (SerializeRecord(back) != serialized || RecordKey(back) != key) __builtin_trap();
  return 0;
}
