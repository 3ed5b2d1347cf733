// An off-screen OpenGL context for MuJoCo's renderer: OSMesa (any machine) or EGL (GPU),
// chosen when mjbench is built (MJBENCH_GL), since MuJoCo 2.2 binds whichever GL it finds first.
#pragma once

#include <memory>
#include <string>

namespace mjbench::sim {

class GlContext {
 public:
  // Creates and makes current a context able to render width x height; throws on failure.
  GlContext(int width, int height);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void MakeCurrent();
  static const char* BackendName();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mjbench::sim
