#include "sim/gl_context.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>
#include <vector>

#if defined(MJBENCH_GL_EGL)
#include <EGL/egl.h>
#else
#include <GL/osmesa.h>
#endif

namespace mjbench::sim {

#if defined(MJBENCH_GL_EGL)

struct GlContext::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
};

GlContext::GlContext(int, int) : impl_(std::make_unique<Impl>()) {
  impl_->display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
  if (impl_->display == EGL_NO_DISPLAY || !eglInitialize(impl_->display, nullptr, nullptr)) {
    throw std::runtime_error(
        "EGL: no display could be initialised (build with MJBENCH_GL=osmesa on machines without a GPU)");
  }
  const EGLint attributes[] = {EGL_RED_SIZE,
                               8,
                               EGL_GREEN_SIZE,
                               8,
                               EGL_BLUE_SIZE,
                               8,
                               EGL_ALPHA_SIZE,
                               8,
                               EGL_DEPTH_SIZE,
                               24,
                               EGL_STENCIL_SIZE,
                               8,
                               EGL_SURFACE_TYPE,
                               EGL_PBUFFER_BIT,
                               EGL_RENDERABLE_TYPE,
                               EGL_OPENGL_BIT,
                               EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (!eglChooseConfig(impl_->display, attributes, &config, 1, &count) || count < 1) {
    throw std::runtime_error("EGL: no RGBA8/depth24 pbuffer configuration");
  }
  eglBindAPI(EGL_OPENGL_API);
  impl_->context = eglCreateContext(impl_->display, config, EGL_NO_CONTEXT, nullptr);
  if (impl_->context == EGL_NO_CONTEXT) throw std::runtime_error("EGL: context creation failed");
  MakeCurrent();
}

GlContext::~GlContext() {
  eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(impl_->display, impl_->context);
  eglTerminate(impl_->display);
}

void GlContext::MakeCurrent() {
  if (!eglMakeCurrent(impl_->display, EGL_NO_SURFACE, EGL_NO_SURFACE, impl_->context)) {
    throw std::runtime_error("EGL: eglMakeCurrent failed (surfaceless contexts unsupported?)");
  }
}

const char* GlContext::BackendName() { return "egl"; }

#else

struct GlContext::Impl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;
  int width = 0;
  int height = 0;
};

GlContext::GlContext(int width, int height) : impl_(std::make_unique<Impl>()) {
  // llvmpipe's raster threads cost more than they save on 128 px images and would oversubscribe
  // the cores that parallel workers use; rasterise in the calling thread unless the user chose.
  setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
  impl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (impl_->context == nullptr) throw std::runtime_error("OSMesa: context creation failed");
  // MuJoCo renders into its own framebuffer object; the window buffer only needs to exist.
  impl_->width = std::max(width, 1);
  impl_->height = std::max(height, 1);
  impl_->buffer.resize(static_cast<size_t>(impl_->width) * impl_->height * 4);
  MakeCurrent();
}

GlContext::~GlContext() {
  if (impl_->context != nullptr) OSMesaDestroyContext(impl_->context);
}

void GlContext::MakeCurrent() {
  if (!OSMesaMakeCurrent(impl_->context, impl_->buffer.data(), GL_UNSIGNED_BYTE, impl_->width, impl_->height)) {
    throw std::runtime_error("OSMesa: OSMesaMakeCurrent failed");
  }
}

const char* GlContext::BackendName() { return "osmesa"; }

#endif

}  // namespace mjbench::sim
