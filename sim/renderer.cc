#include "sim/renderer.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>

#include "sim/mujoco_guard.h"

namespace mjbench::sim {

Renderer::Renderer(const Scene& scene, RenderOptions options) : scene_(scene), options_(std::move(options)) {
  const mjModel* m = scene_.model();
  width_ = m->vis.global.offwidth;
  height_ = m->vis.global.offheight;
  for (const std::string& c : options_.cameras) scene_.CameraId(c);  // validates names
  gl_ = std::make_unique<GlContext>(width_, height_);

  mjv_defaultScene(&vscene_);
  mjr_defaultContext(&context_);
  mjv_defaultOption(&vopt_);
  mjv_defaultCamera(&vcam_);
  // The pretty profile (figures, videos) turns on shadows, anti-aliasing and MuJoCo's default
  // tessellation. Those quality settings are read from the model only while the render context
  // is made, so that context is made from a copy of the model that has them.
  std::unique_ptr<mjModel, void (*)(mjModel*)> pretty(nullptr, mj_deleteModel);
  if (options_.profile == RenderProfile::kPretty) {
    RunGuarded([&] { pretty.reset(mj_copyModel(nullptr, m)); });
    pretty->vis.quality.shadowsize = 2048;
    pretty->vis.quality.offsamples = 4;
    pretty->vis.quality.numslices = 28;
    pretty->vis.quality.numstacks = 16;
    pretty->vis.quality.numquads = 4;
  }
  const mjModel* context_model = pretty ? pretty.get() : m;
  RunGuarded([&] {
    mjv_makeScene(m, &vscene_, 4000);
    mjr_makeContext(context_model, &context_, mjFONTSCALE_50);
    mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  });
  if (context_.currentBuffer != mjFB_OFFSCREEN) throw std::runtime_error("the off-screen framebuffer is not available");
  vscene_.flags[mjRND_SHADOW] = options_.profile == RenderProfile::kPretty ? 1 : 0;
  vscene_.flags[mjRND_SKYBOX] = 0;
  vscene_.flags[mjRND_REFLECTION] = options_.profile == RenderProfile::kPretty ? 1 : 0;

  geom_body_.assign(m->geom_bodyid, m->geom_bodyid + m->ngeom);
  texture_revisions_.assign(static_cast<size_t>(m->ntex), 0);
  UploadChangedTextures();  // the context was made from the model's images; later edits are uploads
  rgb_buffer_.resize(static_cast<size_t>(width_) * height_ * 3);
  seg_buffer_.resize(static_cast<size_t>(width_) * height_ * 3);
  depth_buffer_.resize(static_cast<size_t>(width_) * height_);
}

Renderer::~Renderer() {
  gl_->MakeCurrent();
  mjr_freeContext(&context_);
  mjv_freeScene(&vscene_);
}

CameraModel Renderer::Camera(const mjData* d, const std::string& name) const {
  const mjModel* m = scene_.model();
  const int id = scene_.CameraId(name);
  CameraModel c;
  c.name = name;
  c.width = width_;
  c.height = height_;
  c.fovy_deg = m->cam_fovy[id];
  c.fy = 0.5 * height_ / std::tan(0.5 * c.fovy_deg * M_PI / 180.0);
  c.fx = c.fy;  // square pixels: MuJoCo derives the horizontal field from the aspect ratio
  c.cx = 0.5 * width_;
  c.cy = 0.5 * height_;
  c.near = m->vis.map.znear * m->stat.extent;
  c.far = m->vis.map.zfar * m->stat.extent;
  // MuJoCo cameras look along -z with +y up; flip y and z for the OpenCV convention.
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R(i, j) = d->cam_xmat[9 * id + 3 * i + j];
  }
  R.col(1) *= -1.0;
  R.col(2) *= -1.0;
  c.extrinsics.setIdentity();
  c.extrinsics.topLeftCorner<3, 3>() = R;
  c.extrinsics.topRightCorner<3, 1>() =
      Eigen::Vector3d(d->cam_xpos[3 * id], d->cam_xpos[3 * id + 1], d->cam_xpos[3 * id + 2]);
  return c;
}

void Renderer::UploadChangedTextures() {
  const mjModel* m = scene_.model();
  for (int t = 0; t < m->ntex; ++t) {
    const uint64_t revision = scene_.texture_revision(t);
    if (revision == texture_revisions_[static_cast<size_t>(t)]) continue;
    RunGuarded([&] { mjr_uploadTexture(m, &context_, t); });
    texture_revisions_[static_cast<size_t>(t)] = revision;
  }
}

std::vector<CameraFrame> Renderer::Render(mjData* data) {
  gl_->MakeCurrent();
  UploadChangedTextures();
  std::vector<CameraFrame> frames(options_.cameras.size());
  const mjModel* m = scene_.model();
  // Geometry is gathered once per observation; each camera only moves the viewpoint.
  vcam_.type = mjCAMERA_FIXED;
  vcam_.fixedcamid = scene_.CameraId(options_.cameras.empty() ? "front" : options_.cameras[0]);
  RunGuarded([&] { mjv_updateScene(m, data, &vopt_, nullptr, &vcam_, mjCAT_ALL, &vscene_); });
  for (size_t i = 0; i < options_.cameras.size(); ++i) {
    RenderOne(data, scene_.CameraId(options_.cameras[i]), frames[i]);
    frames[i].camera = Camera(data, options_.cameras[i]);
  }
  return frames;
}

CameraFrame Renderer::RenderCamera(mjData* data, const std::string& camera) {
  gl_->MakeCurrent();
  UploadChangedTextures();
  const mjModel* m = scene_.model();
  vcam_.type = mjCAMERA_FIXED;
  vcam_.fixedcamid = scene_.CameraId(camera);
  RunGuarded([&] { mjv_updateScene(m, data, &vopt_, nullptr, &vcam_, mjCAT_ALL, &vscene_); });
  CameraFrame f;
  RenderOne(data, vcam_.fixedcamid, f);
  f.camera = Camera(data, camera);
  return f;
}

void Renderer::RenderOne(mjData* data, int camera_id, CameraFrame& frame) {
  const mjModel* m = scene_.model();
  const mjrRect viewport = {0, 0, width_, height_};
  vcam_.type = mjCAMERA_FIXED;
  vcam_.fixedcamid = camera_id;
  const size_t n = static_cast<size_t>(width_) * height_;
  const CameraModel cam = Camera(data, mj_id2name(m, mjOBJ_CAMERA, camera_id));
  const bool want_depth = options_.depth || options_.point_cloud;
  RunGuarded([&] {
    mjv_updateCamera(m, data, &vcam_, &vscene_);
    if (options_.rgb || want_depth) {
      vscene_.flags[mjRND_SEGMENT] = 0;
      vscene_.flags[mjRND_IDCOLOR] = 0;
      mjr_render(viewport, &vscene_, &context_);
      mjr_readPixels(options_.rgb ? rgb_buffer_.data() : nullptr, want_depth ? depth_buffer_.data() : nullptr, viewport,
                     &context_);
    }
    if (options_.mask) {
      // Segmentation pass: flat colours that encode scene-geom index + 1.
      vscene_.flags[mjRND_SEGMENT] = 1;
      vscene_.flags[mjRND_IDCOLOR] = 1;
      mjr_render(viewport, &vscene_, &context_);
      mjr_readPixels(seg_buffer_.data(), nullptr, viewport, &context_);
      vscene_.flags[mjRND_SEGMENT] = 0;
      vscene_.flags[mjRND_IDCOLOR] = 0;
    }
  });

  // OpenGL rows start at the bottom; images start at the top.
  auto src_row = [&](int y) { return static_cast<size_t>(height_ - 1 - y) * width_; };
  if (options_.rgb) {
    frame.rgb.resize(3 * n);
    for (int y = 0; y < height_; ++y) {
      std::memcpy(&frame.rgb[3 * static_cast<size_t>(y) * width_], &rgb_buffer_[3 * src_row(y)], 3 * width_);
    }
  }
  if (want_depth) {
    // Perspective z-buffer value b in [0, 1] -> distance along the optical axis.
    const double znear = cam.near, zfar = cam.far;
    frame.depth.resize(n);
    for (int y = 0; y < height_; ++y) {
      for (int x = 0; x < width_; ++x) {
        const double b = depth_buffer_[src_row(y) + x];
        frame.depth[static_cast<size_t>(y) * width_ + x] =
            static_cast<float>(znear * zfar / (zfar - b * (zfar - znear)));
      }
    }
  }
  if (options_.mask) {
    frame.mask.resize(n);
    for (int y = 0; y < height_; ++y) {
      for (int x = 0; x < width_; ++x) {
        const unsigned char* p = &seg_buffer_[3 * (src_row(y) + x)];
        const int segid = (p[0] | (p[1] << 8) | (p[2] << 16)) - 1;
        int body = 0;
        if (segid >= 0 && segid < vscene_.ngeom) {
          const mjvGeom& g = vscene_.geoms[segid];
          if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && g.objid < m->ngeom) body = geom_body_[g.objid];
        }
        frame.mask[static_cast<size_t>(y) * width_ + x] = body;
      }
    }
  }
  if (options_.point_cloud) {
    frame.points.resize(3 * n);
    const Eigen::Matrix3d R = cam.extrinsics.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = cam.extrinsics.topRightCorner<3, 1>();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int y = 0; y < height_; ++y) {
      for (int x = 0; x < width_; ++x) {
        const size_t i = static_cast<size_t>(y) * width_ + x;
        const double dz = frame.depth[i];
        if (dz >= cam.far * 0.999) {
          frame.points[3 * i] = frame.points[3 * i + 1] = frame.points[3 * i + 2] = nan;
          continue;
        }
        const Eigen::Vector3d pc((x + 0.5 - cam.cx) * dz / cam.fx, (y + 0.5 - cam.cy) * dz / cam.fy, dz);
        const Eigen::Vector3d pw = R * pc + t;
        for (int k = 0; k < 3; ++k) frame.points[3 * i + k] = static_cast<float>(pw[k]);
      }
    }
  }
  if (!options_.depth) frame.depth.clear();
}

}  // namespace mjbench::sim
