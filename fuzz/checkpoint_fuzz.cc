// libFuzzer target: a Flow2Act checkpoint's bytes (flow2act::LoadCheckpointBytes: libtorch's
// archive reader, then the checks LoadCheckpoint makes: format, config, vocabulary, workspace, step
// and every tensor's shape against the config's network). Needs libtorch, so it is built only in a
// build with it (scripts/fuzz.sh checkpoint: build-fuzz-torch/). A malformed file must give
// std::runtime_error; any other exception, a crash or a sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "policy/flow2act/checkpoint.h"

#if defined(__GNUC__) && !defined(__clang__)
// GCC's -fsanitize-coverage=trace-cmp also traces float comparisons, which libFuzzer has no hooks
// for: they count for nothing.
extern "C" void __sanitizer_cov_trace_cmpf(float, float) {}
extern "C" void __sanitizer_cov_trace_cmpd(double, double) {}
#endif

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  torch::set_num_threads(1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const mjbench::flow2act::LoadedCheckpoint c = mjbench::flow2act::LoadCheckpointBytes(bytes, "fuzz.pt");
    if (!c.model || !c.ema) __builtin_trap();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
