// What the Flow2Act tests share: a fresh temporary folder, and the smallest network that still has
// every part (scratch CNN, point encoder, text, SSD, heads).
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include "policy/flow2act/config.h"

namespace mjbench::flow2act::test_util {

// An empty folder under the system's temporary one, named for the test and the process.
inline std::string FreshTempDir(const std::string& prefix, const std::string& name) {
  namespace fs = std::filesystem;
  const std::string dir =
      fs::temp_directory_path().string() + "/" + prefix + "_" + name + "_" + std::to_string(getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The tiny network, with lr 1e-3, a log line every step and no checkpoint before step 1000; each
// test sets its batch, warm-up, loader threads and steps.
inline Flow2ActConfig TinyConfig(const std::string& name) {
  Flow2ActConfig c;
  c.name = name;
  c.model.scratch_channels = {8, 16, 16, 32};
  c.model.d_model = 64;
  c.model.fusion.layers = 1;
  c.model.fusion.d_state = 16;
  c.model.fusion.headdim = 32;
  c.model.fusion.chunk = 32;
  c.model.fusion.heads = 2;
  c.model.points = 512;
  c.model.geo_tokens = 16;
  c.model.group_size = 8;
  c.model.text_max_tokens = 8;
  c.model.head_hidden = 128;
  c.train.lr = 1e-3;
  c.train.log_every = 1;
  c.train.checkpoint_every = 1000;
  return c;
}

}  // namespace mjbench::flow2act::test_util
