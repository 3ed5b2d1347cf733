#include "policy/flow2act/safetensors_header.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace mjbench::flow2act {
namespace {

static_assert(std::endian::native == std::endian::little,
              "safetensors stores little-endian data; this reader copies bytes as they are");

// The reference implementation refuses headers above 100 MB; so do we (a corrupt length field
// would otherwise make us allocate whatever it says).
constexpr uint64_t kMaxHeaderBytes = 100'000'000;

// ---------------------------------------------------------------------------------------------
// A small JSON reader: enough of RFC 8259 for any header (objects, arrays, strings with escapes,
// numbers kept as their text, true/false/null). Duplicate object keys are an error, as they
// would make the header ambiguous.

struct Json {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  Type type = Type::kNull;
  bool boolean = false;
  std::string text;  // a string's value or a number's literal
  std::vector<Json> items;
  // In file order. (Not std::pair<std::string, Json>: clang 14 in C++20 cannot instantiate that
  // inside Json's own definition.)
  struct Member;
  std::vector<Member> members;
};

struct Json::Member {
  std::string key;
  Json value;
};

const char* TypeName(Json::Type type) {
  switch (type) {
    case Json::Type::kNull:
      return "null";
    case Json::Type::kBool:
      return "a boolean";
    case Json::Type::kNumber:
      return "a number";
    case Json::Type::kString:
      return "a string";
    case Json::Type::kArray:
      return "an array";
    case Json::Type::kObject:
      return "an object";
  }
  return "?";
}

class JsonParser {
 public:
  explicit JsonParser(const std::string& text) : s_(text) {}

  Json ParseDocument() {
    SkipSpace();
    Json value = ParseValue(0);
    SkipSpace();
    if (pos_ != s_.size()) Fail("unexpected characters after the JSON value");
    return value;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error(what + " at byte " + std::to_string(pos_) + " of the header");
  }

  void SkipSpace() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r')) {
      ++pos_;
    }
  }

  bool Consume(char c) {
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }

  void Expect(char c) {
    if (!Consume(c)) Fail(std::string("expected '") + c + "'");
  }

  Json ParseValue(int depth) {
    if (depth > 64) Fail("JSON nested too deeply");
    if (pos_ >= s_.size()) Fail("unexpected end of the header");
    const char c = s_[pos_];
    Json value;
    if (c == '{') {
      value.type = Json::Type::kObject;
      ++pos_;
      SkipSpace();
      if (Consume('}')) return value;
      while (true) {
        SkipSpace();
        if (pos_ >= s_.size() || s_[pos_] != '"') Fail("expected a string key");
        std::string key = ParseString();
        for (const auto& [existing, unused] : value.members) {
          if (existing == key) Fail("duplicate key \"" + key + "\"");
        }
        SkipSpace();
        Expect(':');
        SkipSpace();
        Json member = ParseValue(depth + 1);
        value.members.push_back({std::move(key), std::move(member)});
        SkipSpace();
        if (Consume('}')) return value;
        Expect(',');
      }
    }
    if (c == '[') {
      value.type = Json::Type::kArray;
      ++pos_;
      SkipSpace();
      if (Consume(']')) return value;
      while (true) {
        SkipSpace();
        value.items.push_back(ParseValue(depth + 1));
        SkipSpace();
        if (Consume(']')) return value;
        Expect(',');
      }
    }
    if (c == '"') {
      value.type = Json::Type::kString;
      value.text = ParseString();
      return value;
    }
    if (c == '-' || (c >= '0' && c <= '9')) {
      value.type = Json::Type::kNumber;
      value.text = ParseNumber();
      return value;
    }
    if (s_.compare(pos_, 4, "true") == 0) {
      pos_ += 4;
      value.type = Json::Type::kBool;
      value.boolean = true;
      return value;
    }
    if (s_.compare(pos_, 5, "false") == 0) {
      pos_ += 5;
      value.type = Json::Type::kBool;
      return value;
    }
    if (s_.compare(pos_, 4, "null") == 0) {
      pos_ += 4;
      return value;
    }
    Fail(std::string("unexpected character '") + c + "'");
  }

  static bool IsDigit(char c) { return c >= '0' && c <= '9'; }

  std::string ParseNumber() {
    const size_t start = pos_;
    Consume('-');
    if (Consume('0')) {
      // a leading zero stands alone
    } else if (pos_ < s_.size() && IsDigit(s_[pos_]) && s_[pos_] != '0') {
      while (pos_ < s_.size() && IsDigit(s_[pos_])) ++pos_;
    } else {
      Fail("malformed number");
    }
    if (Consume('.')) {
      if (pos_ >= s_.size() || !IsDigit(s_[pos_])) Fail("malformed number");
      while (pos_ < s_.size() && IsDigit(s_[pos_])) ++pos_;
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      ++pos_;
      if (!Consume('+')) Consume('-');
      if (pos_ >= s_.size() || !IsDigit(s_[pos_])) Fail("malformed number");
      while (pos_ < s_.size() && IsDigit(s_[pos_])) ++pos_;
    }
    return s_.substr(start, pos_ - start);
  }

  unsigned ParseHex4() {
    if (pos_ + 4 > s_.size()) Fail("truncated \\u escape");
    unsigned value = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = s_[pos_++];
      value <<= 4;
      if (h >= '0' && h <= '9') {
        value |= static_cast<unsigned>(h - '0');
      } else if (h >= 'a' && h <= 'f') {
        value |= static_cast<unsigned>(h - 'a' + 10);
      } else if (h >= 'A' && h <= 'F') {
        value |= static_cast<unsigned>(h - 'A' + 10);
      } else {
        Fail("bad hex digit in \\u escape");
      }
    }
    return value;
  }

  static void AppendUtf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::string ParseString() {
    Expect('"');
    std::string out;
    while (true) {
      if (pos_ >= s_.size()) Fail("unterminated string");
      const char c = s_[pos_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) Fail("control character inside a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= s_.size()) Fail("unterminated string");
      const char e = s_[pos_++];
      switch (e) {
        case '"':
          out += '"';
          break;
        case '\\':
          out += '\\';
          break;
        case '/':
          out += '/';
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          unsigned cp = ParseHex4();
          if (cp >= 0xD800 && cp <= 0xDBFF) {
            if (s_.compare(pos_, 2, "\\u") != 0) Fail("unpaired surrogate in \\u escape");
            pos_ += 2;
            const unsigned low = ParseHex4();
            if (low < 0xDC00 || low > 0xDFFF) Fail("unpaired surrogate in \\u escape");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
          } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
            Fail("unpaired surrogate in \\u escape");
          }
          AppendUtf8(out, cp);
          break;
        }
        default:
          Fail(std::string("bad escape '\\") + e + "'");
      }
    }
  }

  const std::string& s_;
  size_t pos_ = 0;
};

struct DtypeInfo {
  const char* name;
  uint64_t size;
};

// The dtypes read into tensors (safetensors.cc maps each to its torch type).
constexpr DtypeInfo kDtypes[] = {
    {"F64", 8}, {"F32", 4}, {"F16", 2}, {"BF16", 2}, {"I64", 8},
    {"I32", 4}, {"I16", 2}, {"I8", 1},  {"U8", 1},   {"BOOL", 1},
};

// Names the format defines that libtorch 1.13 has no tensor type for.
constexpr const char* kUnsupportedDtypes[] = {"U16",     "U32",     "U64", "F8_E4M3", "F8_E5M2", "F8_E8M0",
                                              "F6_E2M3", "F6_E3M2", "F4",  "C64",     "C128"};

const DtypeInfo* FindDtype(const std::string& name) {
  for (const auto& info : kDtypes) {
    if (name == info.name) return &info;
  }
  return nullptr;
}

std::string SupportedList() {
  std::string out;
  for (const auto& info : kDtypes) {
    if (!out.empty()) out += ", ";
    out += info.name;
  }
  return out;
}

std::string ShapeString(const std::vector<int64_t>& shape) {
  std::string out = "[";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) out += ", ";
    out += std::to_string(shape[i]);
  }
  return out + "]";
}

[[noreturn]] void FileError(const std::string& path, const std::string& what) {
  throw std::runtime_error("safetensors file '" + path + "': " + what);
}

uint64_t ParseUint(const Json& value, const std::string& path, const std::string& where) {
  if (value.type != Json::Type::kNumber) {
    FileError(path, where + " must be a non-negative integer, found " + TypeName(value.type));
  }
  uint64_t out = 0;
  const char* first = value.text.data();
  const char* last = first + value.text.size();
  const auto [ptr, ec] = std::from_chars(first, last, out);
  if (ec != std::errc() || ptr != last) {
    FileError(path, where + " must be a non-negative integer, found " + value.text);
  }
  return out;
}

}  // namespace

uint64_t SafetensorsDtypeSize(const std::string& dtype) {
  const DtypeInfo* info = FindDtype(dtype);
  return info ? info->size : 0;
}

SafetensorsHeader ParseSafetensorsHeader(uint64_t file_size, const SafetensorsByteReader& read,
                                         const std::string& path) {
  if (file_size < 8) {
    FileError(path, "truncated: " + std::to_string(file_size) + " bytes, too short for the 8-byte header length");
  }
  const std::string length_bytes = read(0, 8);
  uint64_t header_size = 0;
  std::memcpy(&header_size, length_bytes.data(), 8);
  if (header_size > file_size - 8) {
    FileError(path, "truncated: the header length field says " + std::to_string(header_size) + " bytes but only " +
                        std::to_string(file_size - 8) + " follow it");
  }
  if (header_size > kMaxHeaderBytes) {
    FileError(path, "header length " + std::to_string(header_size) + " exceeds the format's " +
                        std::to_string(kMaxHeaderBytes) + "-byte limit");
  }
  const std::string header_text = read(8, header_size);

  Json root;
  try {
    root = JsonParser(header_text).ParseDocument();
  } catch (const std::runtime_error& e) {
    FileError(path, std::string("header is not valid JSON: ") + e.what());
  }
  if (root.type != Json::Type::kObject) {
    FileError(path, std::string("header must be a JSON object, found ") + TypeName(root.type));
  }

  SafetensorsHeader header;
  header.data_offset = 8 + header_size;
  header.data_size = file_size - header.data_offset;

  for (const auto& [name, value] : root.members) {
    if (name == "__metadata__") {
      if (value.type != Json::Type::kObject) {
        FileError(path, std::string("\"__metadata__\" must be an object, found ") + TypeName(value.type));
      }
      for (const auto& [key, item] : value.members) {
        if (item.type != Json::Type::kString) {
          FileError(path, "metadata \"" + key + "\" must be a string, found " + TypeName(item.type));
        }
        header.metadata[key] = item.text;
      }
      continue;
    }
    const std::string where = "tensor '" + name + "'";
    if (value.type != Json::Type::kObject) {
      FileError(path, where + " must be described by an object, found " + TypeName(value.type));
    }
    const Json* dtype = nullptr;
    const Json* shape = nullptr;
    const Json* offsets = nullptr;
    for (const auto& [field, item] : value.members) {
      if (field == "dtype") {
        dtype = &item;
      } else if (field == "shape") {
        shape = &item;
      } else if (field == "data_offsets") {
        offsets = &item;
      } else {
        FileError(path, where + " has unknown field \"" + field + "\"");
      }
    }
    if (!dtype || !shape || !offsets) {
      FileError(path, where + " lacks " +
                          std::string(!dtype   ? "\"dtype\""
                                      : !shape ? "\"shape\""
                                               : "\"data_offsets\""));
    }
    SafetensorsEntry entry;
    if (dtype->type != Json::Type::kString) {
      FileError(path, where + ": \"dtype\" must be a string, found " + TypeName(dtype->type));
    }
    entry.dtype = dtype->text;
    const DtypeInfo* info = FindDtype(entry.dtype);
    if (!info) {
      const bool known = std::any_of(std::begin(kUnsupportedDtypes), std::end(kUnsupportedDtypes),
                                     [&](const char* n) { return entry.dtype == n; });
      FileError(path,
                where + ": " +
                    (known ? "dtype '" + entry.dtype + "' is not supported" : "unknown dtype '" + entry.dtype + "'") +
                    " (supported: " + SupportedList() + ")");
    }
    if (shape->type != Json::Type::kArray) {
      FileError(path, where + ": \"shape\" must be an array, found " + TypeName(shape->type));
    }
    // Element count with an overflow guard: a dimension or product past 2^62 cannot be a file.
    uint64_t numel = 1;
    constexpr uint64_t kLimit = uint64_t{1} << 62;
    for (size_t i = 0; i < shape->items.size(); ++i) {
      const uint64_t d = ParseUint(shape->items[i], path, where + ": shape entry " + std::to_string(i));
      if (d > kLimit || (d != 0 && numel > kLimit / d)) {
        FileError(path, where + ": shape is too large");
      }
      numel *= d;
      entry.shape.push_back(static_cast<int64_t>(d));
    }
    if (offsets->type != Json::Type::kArray || offsets->items.size() != 2) {
      FileError(path, where + ": \"data_offsets\" must be an array [BEGIN, END]");
    }
    entry.begin = ParseUint(offsets->items[0], path, where + ": data_offsets[0]");
    entry.end = ParseUint(offsets->items[1], path, where + ": data_offsets[1]");
    const std::string span = "data_offsets [" + std::to_string(entry.begin) + ", " + std::to_string(entry.end) + "]";
    if (entry.begin > entry.end || entry.end > header.data_size) {
      FileError(path, where + ": " + span + " lie outside the data section of " + std::to_string(header.data_size) +
                          " bytes" + (entry.end > header.data_size ? " (file truncated?)" : ""));
    }
    if (numel > kLimit / info->size || entry.end - entry.begin != numel * info->size) {
      FileError(path, where + ": " + span + " hold " + std::to_string(entry.end - entry.begin) + " bytes but shape " +
                          ShapeString(entry.shape) + " x " + entry.dtype + " needs " +
                          std::to_string(numel * info->size));
    }
    header.tensors.emplace(name, std::move(entry));
  }

  // The tensors must tile the data section: sorted by offset, each begins where the previous ends.
  std::vector<std::pair<uint64_t, const std::string*>> order;
  for (const auto& [name, entry] : header.tensors) order.emplace_back(entry.begin, &name);
  std::sort(order.begin(), order.end(), [&](const auto& a, const auto& b) {
    const auto& ea = header.tensors.at(*a.second);
    const auto& eb = header.tensors.at(*b.second);
    return ea.begin != eb.begin ? ea.begin < eb.begin : ea.end < eb.end;
  });
  uint64_t cursor = 0;
  const std::string* previous = nullptr;
  for (const auto& [begin, name] : order) {
    const auto& entry = header.tensors.at(*name);
    if (entry.begin < cursor) {
      FileError(path, "tensors '" + *previous + "' and '" + *name + "' overlap in the data section");
    }
    if (entry.begin > cursor) {
      FileError(path, "data bytes [" + std::to_string(cursor) + ", " + std::to_string(entry.begin) +
                          ") belong to no tensor (before '" + *name + "')");
    }
    cursor = entry.end;
    previous = name;
  }
  if (cursor != header.data_size) {
    FileError(path, "data bytes [" + std::to_string(cursor) + ", " + std::to_string(header.data_size) +
                        ") after the last tensor belong to no tensor");
  }
  return header;
}

SafetensorsHeader ParseSafetensorsHeader(std::string_view bytes, const std::string& path) {
  return ParseSafetensorsHeader(
      bytes.size(),
      [&](uint64_t offset, uint64_t count) {
        // The callers stay inside the file: 8 bytes of a file of 8 or more, then the header it holds.
        return std::string(bytes.substr(offset, count));
      },
      path);
}

}  // namespace mjbench::flow2act
