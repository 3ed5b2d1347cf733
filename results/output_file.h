// Output files whose every write, fsync and close is checked: a full disk, a read-only folder or
// /dev/full is a std::runtime_error naming the path ("cannot write PATH: No space left on device"),
// never a command that reports a file it did not write.
//
// Header-only and free of the project's libraries, so that every writer can use it (tables and
// plots, the CLI, the trainer's loss.csv/config.json/checkpoints, the demo writer).
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mjbench::results {

// "cannot <what> PATH: <strerror(errno)>"
inline std::runtime_error FileError(const std::string& what, const std::string& path, int error = errno) {
  return std::runtime_error("cannot " + what + " " + path + ": " + std::strerror(error));
}

// An open file written with unbuffered write(): each Write lands in the kernel or throws.
class OutputFile {
 public:
  enum class Mode { kTruncate, kAppend };
  explicit OutputFile(const std::string& path, Mode mode = Mode::kTruncate) : path_(path) {
    const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (mode == Mode::kAppend ? O_APPEND : O_TRUNC);
    fd_ = ::open(path.c_str(), flags, 0644);
    if (fd_ < 0) throw FileError("open", path);
  }
  ~OutputFile() {
    if (fd_ >= 0) ::close(fd_);  // only on an exception already in flight: Close() is the checked way
  }
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::string& path() const { return path_; }

  void Write(std::string_view data) {
    while (!data.empty()) {
      const ssize_t n = ::write(fd_, data.data(), data.size());
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw FileError("write", path_, n < 0 ? errno : ENOSPC);
      data.remove_prefix(static_cast<size_t>(n));
    }
  }
  // fsync: the bytes written so far survive a crash. Devices and pipes have nothing to sync (and
  // some refuse fsync with EINVAL), so only regular files are synced.
  void Sync() {
    struct stat st {};
    if (::fstat(fd_, &st) == 0 && !S_ISREG(st.st_mode)) return;
    if (::fsync(fd_) != 0) throw FileError("fsync", path_);
  }
  // Checked close (NFS and some file systems report a failed write only here).
  void Close() {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) throw FileError("close", path_);
  }

 private:
  std::string path_;
  int fd_ = -1;
};

// fsync of the folder holding `path`, so that a rename or a new file in it survives a crash.
inline void SyncParentFolder(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const std::string dir = (parent.empty() ? std::filesystem::path(".") : parent).string();
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw FileError("open folder", dir);
  const int rc = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (rc != 0) throw FileError("fsync folder", dir, error);
}

// True when `path` exists and is not a regular file (a device such as /dev/full, a pipe): such a
// path is written in place, never replaced by a rename.
inline bool IsSpecialFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);
}

// Writes `data` to `path` in place: truncated, written, synced, closed, each checked.
inline void WriteFile(const std::string& path, std::string_view data) {
  OutputFile out(path);
  out.Write(data);
  out.Sync();
  out.Close();
}

// Replaces `path` as a whole, so that a crash leaves the old file or the new one, never half of
// one: PATH.tmp is written, synced and closed, renamed over PATH, and the folder synced. A device
// or pipe (IsSpecialFile) is written in place instead.
inline void WriteFileAtomically(const std::string& path, std::string_view data) {
  if (IsSpecialFile(path)) return WriteFile(path, data);
  const std::string tmp = path + ".tmp";
  try {
    WriteFile(tmp, data);
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(tmp.c_str());
    throw FileError("rename " + tmp + " to", path, error);
  }
  SyncParentFolder(path);
}

}  // namespace mjbench::results
