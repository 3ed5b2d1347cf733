// The hash records keep of a policy's checkpoint, so that a resume can tell whether the episodes
// recorded in a folder were evaluated with the same weights.
//
// A checkpoint that is a zip archive (libtorch's format) is hashed over its entries, not its
// bytes: each entry's name (without the archive's top folder, which libtorch derives from the
// file name), CRC-32 and size, in name order. The same weights saved under another name, or
// repacked with the entries in another order, hash the same. Any other file is hashed over its
// bytes. Both are FNV-1a 64; an archive's hash is written "zip-<16 hex digits>", a file's
// "<16 hex digits>" (what records held before archives were hashed by entry).
#pragma once

#include <functional>
#include <string>

namespace mjbench::benchmark {

// Throws std::runtime_error naming the file when it cannot be read.
std::string CheckpointHash(const std::string& path);
// FNV-1a 64 of a file's bytes as 16 hex digits; throws std::runtime_error naming the file.
std::string FileHash(const std::string& path);
// Whether a hash found in a record names the checkpoint whose CheckpointHash is `current`: a
// record written before archives were hashed by entry holds the file's byte hash, which
// `file_hash` gives (FileHash of the checkpoint; called only for such a record, so that a caller
// comparing many records can compute it once).
bool RecordedHashMatches(const std::string& recorded, const std::string& current,
                         const std::function<std::string()>& file_hash);

}  // namespace mjbench::benchmark
