// Off-screen RGB, metric depth, body-id masks and point clouds from the scene's cameras.
//
// One Renderer per process (or thread) owns a GL context and MuJoCo's render context. The fast
// profile (default) has no shadows and no multisampling: on llvmpipe those cost 10-40x
// (measured; README.md), and RLBench's OpenGL renderer that PerAct's data uses has no shadows either.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "sim/camera_frame.h"
#include "sim/gl_context.h"
#include "sim/scene.h"

namespace mjbench::sim {

enum class RenderProfile { kFast, kPretty };

struct RenderOptions {
  std::vector<std::string> cameras = DefaultCameraNames();
  RenderProfile profile = RenderProfile::kFast;
  bool rgb = true;
  bool depth = true;
  bool mask = true;
  bool point_cloud = true;
};

class Renderer {
 public:
  // Image size comes from the scene (SceneOptions::image_width/height).
  Renderer(const Scene& scene, RenderOptions options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderOptions& options() const { return options_; }
  // Renders every configured camera for the current state of `data` (mj_forward already run).
  std::vector<CameraFrame> Render(mjData* data);
  CameraFrame RenderCamera(mjData* data, const std::string& camera);
  // The camera model alone (intrinsics, extrinsics) for the current state.
  CameraModel Camera(const mjData* data, const std::string& camera) const;

 private:
  void RenderOne(mjData* data, int camera_id, CameraFrame& frame);
  // Uploads the textures whose images the scene changed since this renderer last saw them.
  void UploadChangedTextures();

  const Scene& scene_;
  RenderOptions options_;
  int width_ = 0;
  int height_ = 0;
  std::unique_ptr<GlContext> gl_;
  mjvScene vscene_;
  mjrContext context_;
  mjvOption vopt_;
  mjvCamera vcam_;
  std::vector<int> geom_body_;               // geom id -> body id
  std::vector<uint64_t> texture_revisions_;  // per texture, as last uploaded
  std::vector<unsigned char> rgb_buffer_;
  std::vector<unsigned char> seg_buffer_;
  std::vector<float> depth_buffer_;
};

}  // namespace mjbench::sim
