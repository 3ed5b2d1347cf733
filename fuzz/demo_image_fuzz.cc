// libFuzzer target: a demonstration file's raw bytes (tasks::ReadDemoImage: the HDF5 file image
// opened in memory with HDF5's core driver, then the reader ReadDemo uses). A malformed file must
// give std::runtime_error; any other exception, a crash or a sanitizer report is a bug. Mutated
// bytes mostly exercise libhdf5's own decoder, which (1.10.8, Debian 12) reads out of bounds on
// some corrupt files within seconds: this target runs only when named (scripts/fuzz.sh 60
// demo_image); demo_fuzz.cc fuzzes the reader's checks on well-formed files.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "tasks/demo.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string image(reinterpret_cast<const char*>(data), size);
  try {
    const mjbench::tasks::Demo demo = mjbench::tasks::ReadDemoImage(image, "fuzz.h5");
    // What a read demo promises (tasks/demo.h): K actions, K+1 keyframes, every frame's images
    // sized by its camera, keyframe ticks inside the dense trajectory.
    if (demo.keyframes.size() != demo.actions.size() + 1) __builtin_trap();
    if (demo.keyframe_ticks.size() != demo.actions.size()) __builtin_trap();
    for (const int tick : demo.keyframe_ticks) {
      if (tick < 0 || static_cast<size_t>(tick) >= demo.dense.size()) __builtin_trap();
    }
    for (const mjbench::sim::Observation& o : demo.keyframes) {
      for (const mjbench::sim::CameraFrame& f : o.cameras) {
        const size_t px = static_cast<size_t>(f.camera.width) * static_cast<size_t>(f.camera.height);
        if (f.rgb.size() != 3 * px || f.depth.size() != px || f.mask.size() != px || f.points.size() != 3 * px) {
          __builtin_trap();
        }
      }
    }
  } catch (const std::runtime_error&) {
  }
  return 0;
}
