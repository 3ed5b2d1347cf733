#include "benchmark/checkpoint_hash.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

namespace mjbench::benchmark {
namespace {

constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ull;
constexpr uint64_t kFnvPrime = 0x100000001b3ull;

void Mix(uint64_t& h, const void* data, size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) h = (h ^ bytes[i]) * kFnvPrime;
}

std::string Hex(uint64_t h) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

uint32_t Le16(const std::string& b, size_t at) {
  return static_cast<uint32_t>(static_cast<unsigned char>(b[at])) |
         static_cast<uint32_t>(static_cast<unsigned char>(b[at + 1])) << 8;
}
uint32_t Le32(const std::string& b, size_t at) { return Le16(b, at) | Le16(b, at + 2) << 16; }

struct ZipEntry {
  std::string name;
  uint32_t crc32 = 0;
  uint32_t size = 0;
};

// The entries of a zip archive's central directory; false when `bytes` is not a zip archive this
// reader can walk (no end record, zip64 sizes, a directory running past the file).
bool ReadZipEntries(const std::string& bytes, std::vector<ZipEntry>& entries) {
  constexpr size_t kEndSize = 22, kEntrySize = 46;
  if (bytes.size() < kEndSize || bytes.compare(0, 4, "PK\x03\x04") != 0) return false;
  // The end-of-central-directory record is the last 22 bytes plus a comment of up to 64 KiB.
  size_t end = std::string::npos;
  const size_t lowest = bytes.size() > kEndSize + 0xffff ? bytes.size() - kEndSize - 0xffff : 0;
  for (size_t at = bytes.size() - kEndSize + 1; at-- > lowest;) {
    if (bytes.compare(at, 4, "PK\x05\x06") == 0) {
      end = at;
      break;
    }
  }
  if (end == std::string::npos) return false;
  const uint32_t count = Le16(bytes, end + 10);
  const uint32_t offset = Le32(bytes, end + 16);
  if (count == 0xffff || offset == 0xffffffffu) return false;  // zip64: hash the bytes
  size_t at = offset;
  for (uint32_t i = 0; i < count; ++i) {
    if (at + kEntrySize > end || bytes.compare(at, 4, "PK\x01\x02") != 0) return false;
    const size_t name_length = Le16(bytes, at + 28), extra = Le16(bytes, at + 30), comment = Le16(bytes, at + 32);
    if (at + kEntrySize + name_length > end) return false;
    ZipEntry e;
    e.crc32 = Le32(bytes, at + 16);
    e.size = Le32(bytes, at + 24);
    e.name = bytes.substr(at + kEntrySize, name_length);
    const size_t slash = e.name.find('/');
    if (slash != std::string::npos) e.name.erase(0, slash + 1);  // libtorch's folder is the file's name
    entries.push_back(std::move(e));
    at += kEntrySize + name_length + extra + comment;
  }
  return true;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read checkpoint " + path);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("cannot read checkpoint " + path);
  return bytes;
}

std::string BytesHash(const std::string& bytes) {
  uint64_t h = kFnvOffset;
  Mix(h, bytes.data(), bytes.size());
  return Hex(h);
}

}  // namespace

std::string CheckpointHash(const std::string& path) {
  const std::string bytes = ReadFile(path);
  std::vector<ZipEntry> entries;
  if (!ReadZipEntries(bytes, entries)) return BytesHash(bytes);
  std::sort(entries.begin(), entries.end(), [](const ZipEntry& a, const ZipEntry& b) { return a.name < b.name; });
  uint64_t h = kFnvOffset;
  for (const ZipEntry& e : entries) {
    Mix(h, e.name.data(), e.name.size() + 1);  // with its terminating NUL, so names cannot run together
    Mix(h, &e.crc32, sizeof e.crc32);
    Mix(h, &e.size, sizeof e.size);
  }
  return "zip-" + Hex(h);
}

std::string FileHash(const std::string& path) { return BytesHash(ReadFile(path)); }

bool RecordedHashMatches(const std::string& recorded, const std::string& current,
                         const std::function<std::string()>& file_hash) {
  if (recorded == current) return true;
  if (recorded.rfind("zip-", 0) == 0 || current.rfind("zip-", 0) != 0) return false;
  return recorded == file_hash();
}

}  // namespace mjbench::benchmark
