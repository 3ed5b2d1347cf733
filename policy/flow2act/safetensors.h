// Reader and writer for the safetensors format (huggingface/safetensors), the file format in which
// mjbench takes pretrained weights (docs/radio.md). Layout of a file:
//
//   bytes [0, 8)        N, the header length, unsigned 64-bit little-endian
//   bytes [8, 8 + N)    the header: a UTF-8 JSON object, possibly padded at the end with spaces
//                         {"NAME": {"dtype": "F32", "shape": [2, 3], "data_offsets": [BEGIN, END]},
//                          ..., "__metadata__": {"key": "value", ...}}   (metadata optional)
//   bytes [8 + N, EOF)  the data section: each tensor's bytes, row-major, little-endian, at
//                       [BEGIN, END) relative to the start of this section
//
// Reading is strict, like the reference implementation: END - BEGIN must equal the element count
// times the dtype size, offsets must lie inside the data section, and the tensors must cover the
// data section exactly (no overlaps, no holes, nothing after the last tensor).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "policy/flow2act/safetensors_header.h"

namespace mjbench::flow2act {

// Reads every tensor (F64, F32, F16, BF16, I64, I32, I16, I8, U8, BOOL) into a CPU tensor of that
// dtype. `metadata`, when given, receives the "__metadata__" map (empty when the file has none).
// Throws std::runtime_error naming the file and what is wrong: cannot open, truncated, header not
// JSON or not of the format, unknown or unsupported dtype, offsets outside the data, byte count !=
// shape x dtype size, overlapping tensors or bytes owned by no tensor, a BOOL byte other than 0/1.
std::map<std::string, torch::Tensor> ReadSafetensors(const std::string& path,
                                                     std::map<std::string, std::string>* metadata = nullptr);

// Reads and validates only the header (cheap: no tensor data is read). Same errors as above.
SafetensorsHeader ReadSafetensorsHeader(const std::string& path);

// Writes contiguous CPU copies of `tensors`, keys in sorted order and data in that order, with the
// string `metadata` (written only when non-empty); the header is padded with spaces to a multiple
// of 8 bytes. Atomic: the bytes go to a temporary file next to `path`, renamed over it at the end.
// Throws std::invalid_argument for a dtype the format lacks (complex, quantized) or a key named
// "__metadata__", std::runtime_error (naming the file) when writing fails.
void WriteSafetensors(const std::string& path, const std::map<std::string, torch::Tensor>& tensors,
                      const std::map<std::string, std::string>& metadata = {});

// The format's name of a torch dtype ("F32" for kFloat, ...); throws std::invalid_argument when the
// format has none.
std::string SafetensorsDtypeName(torch::ScalarType type);

}  // namespace mjbench::flow2act
