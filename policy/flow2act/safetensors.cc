#include "policy/flow2act/safetensors.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "results/output_file.h"

namespace mjbench::flow2act {
namespace {

static_assert(std::endian::native == std::endian::little,
              "safetensors stores little-endian data; this reader copies bytes as they are");

void AppendJsonString(std::string& out, const std::string& s) {
  out += '"';
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"') {
      out += "\\\"";
    } else if (c == '\\') {
      out += "\\\\";
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned>(u));
      out += buf;
    } else {
      out += c;  // UTF-8 passes through unchanged
    }
  }
  out += '"';
}

// The torch type of each dtype the reader takes (safetensors_header.cc has their sizes).
struct DtypeType {
  const char* name;
  torch::ScalarType type;
};

constexpr DtypeType kDtypes[] = {
    {"F64", torch::kFloat64}, {"F32", torch::kFloat32}, {"F16", torch::kFloat16}, {"BF16", torch::kBFloat16},
    {"I64", torch::kInt64},   {"I32", torch::kInt32},   {"I16", torch::kInt16},   {"I8", torch::kInt8},
    {"U8", torch::kUInt8},    {"BOOL", torch::kBool},
};

const DtypeType* FindDtype(const std::string& name) {
  for (const auto& info : kDtypes) {
    if (name == info.name) return &info;
  }
  return nullptr;
}

[[noreturn]] void FileError(const std::string& path, const std::string& what) {
  throw std::runtime_error("safetensors file '" + path + "': " + what);
}

SafetensorsHeader ParseHeader(std::ifstream& in, const std::string& path) {
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  if (end < 0) FileError(path, "cannot determine the file size");
  return ParseSafetensorsHeader(
      static_cast<uint64_t>(end),
      [&](uint64_t offset, uint64_t count) {
        std::string bytes(count, '\0');
        in.seekg(static_cast<std::streamoff>(offset));
        in.read(bytes.data(), static_cast<std::streamsize>(count));
        if (!in) FileError(path, "read failed at byte " + std::to_string(offset));
        return bytes;
      },
      path);
}

std::ifstream OpenForReading(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) FileError(path, std::string("cannot open: ") + std::strerror(errno));
  return in;
}

}  // namespace

std::string SafetensorsDtypeName(torch::ScalarType type) {
  for (const auto& info : kDtypes) {
    if (info.type == type) return info.name;
  }
  throw std::invalid_argument(std::string("safetensors has no dtype for torch ") + c10::toString(type));
}

SafetensorsHeader ReadSafetensorsHeader(const std::string& path) {
  std::ifstream in = OpenForReading(path);
  return ParseHeader(in, path);
}

std::map<std::string, torch::Tensor> ReadSafetensors(const std::string& path,
                                                     std::map<std::string, std::string>* metadata) {
  std::ifstream in = OpenForReading(path);
  const SafetensorsHeader header = ParseHeader(in, path);
  std::map<std::string, torch::Tensor> out;
  for (const auto& [name, entry] : header.tensors) {
    const DtypeType* info = FindDtype(entry.dtype);
    torch::Tensor tensor = torch::empty(entry.shape, torch::TensorOptions().dtype(info->type));
    const uint64_t count = entry.end - entry.begin;
    if (count > 0) {
      in.seekg(static_cast<std::streamoff>(header.data_offset + entry.begin));
      in.read(static_cast<char*>(tensor.data_ptr()), static_cast<std::streamsize>(count));
      if (!in) FileError(path, "tensor '" + name + "': read failed");
    }
    if (info->type == torch::kBool) {
      const auto* bytes = static_cast<const uint8_t*>(tensor.data_ptr());
      for (uint64_t i = 0; i < count; ++i) {
        if (bytes[i] > 1) {
          FileError(path, "tensor '" + name + "': BOOL element " + std::to_string(i) + " has byte value " +
                              std::to_string(bytes[i]) + " (must be 0 or 1)");
        }
      }
    }
    out.emplace(name, std::move(tensor));
  }
  if (metadata) *metadata = header.metadata;
  return out;
}

void WriteSafetensors(const std::string& path, const std::map<std::string, torch::Tensor>& tensors,
                      const std::map<std::string, std::string>& metadata) {
  // Contiguous CPU copies first: they fix the byte counts and fail early on a bad dtype.
  std::vector<std::pair<const std::string*, torch::Tensor>> data;
  std::string header = "{";
  if (!metadata.empty()) {
    AppendJsonString(header, "__metadata__");
    header += ":{";
    bool first = true;
    for (const auto& [key, value] : metadata) {
      if (!first) header += ',';
      first = false;
      AppendJsonString(header, key);
      header += ':';
      AppendJsonString(header, value);
    }
    header += '}';
  }
  uint64_t offset = 0;
  for (const auto& [name, tensor] : tensors) {
    if (name == "__metadata__") {
      throw std::invalid_argument("WriteSafetensors('" + path + "'): a tensor cannot be named \"__metadata__\"");
    }
    if (!tensor.defined()) {
      throw std::invalid_argument("WriteSafetensors('" + path + "'): tensor '" + name + "' is undefined");
    }
    const std::string dtype = SafetensorsDtypeName(tensor.scalar_type());
    torch::Tensor copy = tensor.detach().to(torch::kCPU).contiguous();
    const uint64_t bytes = static_cast<uint64_t>(copy.numel()) * copy.element_size();
    if (header.size() > 1) header += ',';
    AppendJsonString(header, name);
    header += ":{\"dtype\":\"" + dtype + "\",\"shape\":[";
    for (int64_t i = 0; i < copy.dim(); ++i) {
      if (i) header += ',';
      header += std::to_string(copy.size(i));
    }
    header += "],\"data_offsets\":[" + std::to_string(offset) + "," + std::to_string(offset + bytes) + "]}";
    offset += bytes;
    data.emplace_back(&name, std::move(copy));
  }
  header += '}';
  while (header.size() % 8 != 0) header += ' ';

  // Streamed to a temporary file whose every write, fsync and close is checked, then renamed into
  // place (WriteFileAtomically's steps, without holding the whole file in memory). A device or pipe
  // at `path` is written in place, never replaced by the rename.
  const bool in_place = results::IsSpecialFile(path);
  const std::string temp = in_place ? path : path + ".tmp." + std::to_string(::getpid());
  try {
    results::OutputFile out(temp);
    const uint64_t header_size = header.size();
    char length[8];
    std::memcpy(length, &header_size, 8);
    out.Write(std::string_view(length, 8));
    out.Write(header);
    for (const auto& [name, copy] : data) {
      const auto bytes = static_cast<size_t>(copy.numel() * copy.element_size());
      if (bytes > 0) out.Write(std::string_view(static_cast<const char*>(copy.data_ptr()), bytes));
    }
    out.Sync();
    out.Close();
    if (!in_place) {
      if (::rename(temp.c_str(), path.c_str()) != 0) throw results::FileError("rename " + temp + " to", path);
      results::SyncParentFolder(path);
    }
  } catch (const std::runtime_error& e) {
    if (!in_place) ::unlink(temp.c_str());
    FileError(path, e.what());
  }
}

}  // namespace mjbench::flow2act
