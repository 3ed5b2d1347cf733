// Off-screen rendering: depth, masks, point clouds and camera models against known geometry.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "sim/example_scene.h"
#include "sim/renderer.h"
#include "sim/scene.h"
#include "sim/simulation.h"

namespace mjbench::sim {
namespace {

// A static box of known pose and size on the table. On the left of the table every camera but
// the right shoulder sees it whole; that one sees it on the right (the arm hides the other side).
constexpr double kBoxHalfX = 0.06, kBoxHalfY = 0.04, kBoxHalfZ = 0.05, kBoxYaw = 0.3;
const Vec3 kBoxLeft(0.42, 0.20, TableGeometry::kTopZ + kBoxHalfZ);
const Vec3 kBoxRight(0.42, -0.20, TableGeometry::kTopZ + kBoxHalfZ);

Vec3 BoxCentreFor(const std::string& camera) { return camera == "right_shoulder" ? kBoxRight : kBoxLeft; }

std::unique_ptr<Scene> BoxScene(const Vec3& centre, int size = 128) {
  SceneOptions options;
  options.image_width = options.image_height = size;
  SceneBuilder builder(options);
  Body box;
  box.name = "probe_box";
  box.pos = centre;
  box.quat = Quat(Eigen::AngleAxisd(kBoxYaw, Vec3::UnitZ()));
  Geom g;
  g.name = "probe_box_geom";
  g.type = GeomType::kBox;
  g.size = Vec3(kBoxHalfX, kBoxHalfY, kBoxHalfZ);
  g.rgba = {0.9, 0.2, 0.2, 1};
  g.conaffinity = 3;
  box.geoms.push_back(g);
  builder.AddBody(box);
  return builder.Build();
}

TEST(RenderTest, BackProjectedTopFaceIsWhereTheBoxIs) {
  for (const std::string& camera : AllCameraNames()) {
    SCOPED_TRACE(camera);
    const Vec3 kBoxCentre = BoxCentreFor(camera);
    auto scene = BoxScene(kBoxCentre);
    Simulation sim(*scene);
    RenderOptions options;
    options.cameras = {camera};
    Renderer renderer(*scene, options);
    const int box_id = scene->BodyId("probe_box");
    const double top = kBoxCentre.z() + kBoxHalfZ;
    const Eigen::Matrix3d R_box = Eigen::AngleAxisd(kBoxYaw, Vec3::UnitZ()).toRotationMatrix();
    const CameraFrame f = renderer.Render(sim.data()).at(0);
    int top_pixels = 0;
    Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
    // The footprint of one pixel at this distance bounds how close edges can come to the corners.
    const double distance = (kBoxCentre - f.camera.extrinsics.topRightCorner<3, 1>()).norm();
    const double pixel = distance / f.camera.fx;
    for (size_t i = 0; i < f.pixels(); ++i) {
      if (f.mask[i] != box_id) continue;
      const Vec3 p(f.points[3 * i], f.points[3 * i + 1], f.points[3 * i + 2]);
      const Vec3 local = R_box.transpose() * (p - kBoxCentre);
      // Every box pixel lies on the box surface.
      EXPECT_LT(std::abs(local.x()), kBoxHalfX + 0.002);
      EXPECT_LT(std::abs(local.y()), kBoxHalfY + 0.002);
      EXPECT_LT(std::abs(local.z()), kBoxHalfZ + 0.002);
      if (std::abs(local.z() - kBoxHalfZ) < 0.004 && std::abs(local.x()) < kBoxHalfX - 0.004 &&
          std::abs(local.y()) < kBoxHalfY - 0.004) {
        ++top_pixels;
        EXPECT_NEAR(p.z(), top, 0.002);
        lo = lo.cwiseMin(local.head<2>());
        hi = hi.cwiseMax(local.head<2>());
      }
    }
    ASSERT_GT(top_pixels, 10);
    // The top face spans the box's extent: its corners are where the box's corners are.
    EXPECT_NEAR(lo.x(), -kBoxHalfX, 2 * pixel + 0.004);
    EXPECT_NEAR(hi.x(), kBoxHalfX, 2 * pixel + 0.004);
    EXPECT_NEAR(lo.y(), -kBoxHalfY, 2 * pixel + 0.004);
    EXPECT_NEAR(hi.y(), kBoxHalfY, 2 * pixel + 0.004);
  }
}

TEST(RenderTest, IntrinsicsGiveRlbenchFieldsOfView) {
  auto scene = BoxScene(kBoxLeft);
  Simulation sim(*scene);
  RenderOptions options;
  options.cameras = AllCameraNames();
  Renderer renderer(*scene, options);
  for (const std::string& name : AllCameraNames()) {
    const CameraModel c = renderer.Camera(sim.data(), name);
    const double fov = 2.0 * std::atan(0.5 * c.height / c.fy) * 180.0 / M_PI;
    EXPECT_NEAR(fov, name == "wrist" ? 60.0 : 40.0, 1e-9) << name;
    if (name != "wrist") {
      EXPECT_NEAR(c.fx, 175.839, 1e-3) << name;  // RLBench's |focal| at 128 px
    }
    // Extrinsics are a rotation and the optical axis looks where RLBench's cameras look.
    const Eigen::Matrix3d R = c.extrinsics.topLeftCorner<3, 3>();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  }
  const CameraModel front = renderer.Camera(sim.data(), "front");
  EXPECT_LT((front.extrinsics.block<3, 1>(0, 2) - Vec3(-0.906, 0, -0.423).normalized()).norm(), 1e-3);
  EXPECT_LT((front.extrinsics.block<3, 1>(0, 3) - Vec3(1.35, 0, 1.58)).norm(), 1e-9);
  const CameraModel wrist = renderer.Camera(sim.data(), "wrist");
  EXPECT_LT((wrist.extrinsics.block<3, 1>(0, 3) - Vec3(0.305, -0.006, 1.573)).norm(), 1e-3);
  EXPECT_LT((wrist.extrinsics.block<3, 1>(0, 2) - Vec3(0.154, 0, -0.988).normalized()).norm(), 1e-3);
}

TEST(RenderTest, MaskLabelsTheBoxAtItsProjection) {
  for (const std::string& camera : AllCameraNames()) {
    SCOPED_TRACE(camera);
    auto scene = BoxScene(BoxCentreFor(camera));
    Simulation sim(*scene);
    RenderOptions options;
    options.cameras = {camera};
    Renderer renderer(*scene, options);
    const int box_id = scene->BodyId("probe_box");
    const Vec3 top_centre = BoxCentreFor(camera) + Vec3(0, 0, kBoxHalfZ);
    const CameraFrame f = renderer.Render(sim.data()).at(0);
    const Eigen::Matrix4d world_to_cam = f.camera.extrinsics.inverse();
    const Eigen::Vector4d pc = world_to_cam * top_centre.homogeneous();
    ASSERT_GT(pc.z(), 0.0);
    const int u = static_cast<int>(std::floor(f.camera.fx * pc.x() / pc.z() + f.camera.cx));
    const int v = static_cast<int>(std::floor(f.camera.fy * pc.y() / pc.z() + f.camera.cy));
    ASSERT_TRUE(u >= 0 && u < f.camera.width && v >= 0 && v < f.camera.height);
    EXPECT_EQ(f.mask[static_cast<size_t>(v) * f.camera.width + u], box_id);
    EXPECT_EQ(scene->BodyName(box_id), "probe_box");
    // RGB there is the box's red.
    const uint8_t* rgb = &f.rgb[3 * (static_cast<size_t>(v) * f.camera.width + u)];
    EXPECT_GT(rgb[0], 2 * rgb[1]);
  }
}

TEST(RenderTest, SameSeedSameImagesBitForBit) {
  auto render = [](uint64_t seed) {
    SceneBuilder builder;
    AddExampleBlocks(builder, seed);
    auto scene = builder.Build();
    Simulation sim(*scene);
    Renderer renderer(*scene);
    return renderer.Render(sim.data());
  };
  const auto a = render(7), b = render(7), c = render(8);
  ASSERT_EQ(a.size(), 4u);
  bool any_difference = false;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].rgb, b[k].rgb);
    EXPECT_EQ(std::memcmp(a[k].depth.data(), b[k].depth.data(), a[k].depth.size() * sizeof(float)), 0);
    EXPECT_EQ(a[k].mask, b[k].mask);
    any_difference |= a[k].rgb != c[k].rgb;
  }
  EXPECT_TRUE(any_difference) << "a different seed should move the blocks";
}

TEST(RenderTest, RendersAtOtherSizes) {
  auto scene = BoxScene(kBoxLeft, 64);
  Simulation sim(*scene);
  Renderer renderer(*scene);
  const auto frames = renderer.Render(sim.data());
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(frames[0].rgb.size(), 64u * 64u * 3u);
  EXPECT_EQ(frames[0].camera.fx, 32.0 / std::tan(20.0 * M_PI / 180.0));
}

}  // namespace
}  // namespace mjbench::sim

namespace mjbench::sim {
namespace {

// Mean colour and pixel count of the probe box in a frame.
struct BoxPixels {
  int count = 0;
  Eigen::Vector3d mean_rgb = Eigen::Vector3d::Zero();
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
};
BoxPixels ProbeBoxPixels(const CameraFrame& f, int box_id) {
  BoxPixels out;
  for (size_t i = 0; i < f.pixels(); ++i) {
    if (f.mask[i] != box_id) continue;
    ++out.count;
    for (int c = 0; c < 3; ++c) out.mean_rgb[c] += f.rgb[3 * i + c];
    out.centroid += Eigen::Vector2d(static_cast<double>(i % f.camera.width), static_cast<double>(i / f.camera.width));
  }
  if (out.count > 0) {
    out.mean_rgb /= out.count;
    out.centroid /= out.count;
  }
  return out;
}

double MeanBrightness(const CameraFrame& f) {
  double sum = 0;
  for (uint8_t v : f.rgb) sum += v;
  return sum / static_cast<double>(f.rgb.size());
}

// Each per-episode edit changes what it claims, seen in the model and in a render, and
// RestoreCompiled() gives back the compiled scene bit for bit.
TEST(SceneEditTest, EditsChangeWhatTheyClaimAndRestoreBitForBit) {
  auto scene = BoxScene(kBoxLeft);
  Simulation sim(*scene);
  RenderOptions options;
  options.cameras = {"front"};
  Renderer renderer(*scene, options);
  const int body = scene->BodyId("probe_box");
  const int geom = scene->GeomId("probe_box_geom");
  const mjModel* m = scene->model();
  auto render = [&] {
    sim.Forward();
    return renderer.Render(sim.data()).at(0);
  };
  const CameraFrame compiled = render();
  const BoxPixels before = ProbeBoxPixels(compiled, body);
  ASSERT_GT(before.count, 50);
  const uint64_t revision = scene->revision();

  // Colour: the box turns from red to blue.
  scene->SetGeomRgba(geom, {0.1, 0.2, 0.9, 1});
  const BoxPixels blue = ProbeBoxPixels(render(), body);
  EXPECT_GT(blue.mean_rgb[2], blue.mean_rgb[0] + 50);
  EXPECT_GT(before.mean_rgb[0], before.mean_rgb[2] + 50);
  EXPECT_FLOAT_EQ(m->geom_rgba[4 * geom + 2], 0.9f);

  // Size: a box twice as large covers more pixels; the bounding radius follows.
  scene->SetGeomSize(geom, 2 * Vec3(kBoxHalfX, kBoxHalfY, kBoxHalfZ));
  EXPECT_NEAR(m->geom_rbound[geom], 2 * Vec3(kBoxHalfX, kBoxHalfY, kBoxHalfZ).norm(), 1e-12);
  const BoxPixels big = ProbeBoxPixels(render(), body);
  EXPECT_GT(big.count, 2 * before.count);
  EXPECT_GT(scene->revision(), revision);

  // Pose: the box moves across the image.
  scene->SetStaticBodyPose(body, kBoxLeft + Vec3(0, -0.25, 0), Quat::Identity());
  const BoxPixels moved = ProbeBoxPixels(render(), body);
  EXPECT_GT((moved.centroid - big.centroid).norm(), 5.0);

  // Friction and mass read back; inertia scales with the mass.
  scene->SetGeomFriction(geom, Vec3(0.3, 0.01, 0.001));
  EXPECT_DOUBLE_EQ(m->geom_friction[3 * geom], 0.3);
  const int priority = m->geom_priority[geom];
  scene->SetGeomPriority(geom, priority + 1);
  EXPECT_EQ(m->geom_priority[geom], priority + 1);
  const double mass = m->body_mass[body], inertia = m->body_inertia[3 * body];
  scene->SetBodyMass(body, 2 * mass);
  EXPECT_DOUBLE_EQ(m->body_mass[body], 2 * mass);
  EXPECT_NEAR(m->body_inertia[3 * body], 2 * inertia, 1e-15);

  // Light: a darker light gives a darker image.
  ASSERT_GT(m->nlight, 0);
  const double bright = MeanBrightness(render());
  const float specular = m->light_specular[0];
  for (int l = 0; l < m->nlight; ++l) scene->SetLightDiffuse(l, {0.05, 0.05, 0.05});
  EXPECT_LT(MeanBrightness(render()), bright - 5);
  scene->SetLightSpecular(0, {0.7, 0.7, 0.7});
  EXPECT_FLOAT_EQ(m->light_specular[0], 0.7f);

  // Camera pose: the extrinsics follow the camera.
  const int cam = scene->CameraId("front");
  const Vec3 cam_pos(m->cam_pos[3 * cam], m->cam_pos[3 * cam + 1], m->cam_pos[3 * cam + 2]);
  const Quat cam_quat(m->cam_quat[4 * cam], m->cam_quat[4 * cam + 1], m->cam_quat[4 * cam + 2],
                      m->cam_quat[4 * cam + 3]);
  scene->SetCameraPose(cam, cam_pos + Vec3(0, 0.1, 0), cam_quat);
  const CameraFrame shifted = render();
  EXPECT_NEAR(
      (shifted.camera.extrinsics.topRightCorner<3, 1>() - compiled.camera.extrinsics.topRightCorner<3, 1>()).norm(),
      0.1, 1e-9);

  // Material: a geom shown with a material takes the material's colour.
  if (m->nmat > 0) {
    scene->SetMaterialRgba(0, {0.0, 1.0, 0.0, 1});
    scene->SetGeomMaterial(geom, 0);
    EXPECT_EQ(m->geom_matid[geom], 0);
  }

  // Bad ids and values are refused with what was wrong.
  EXPECT_THROW(scene->SetGeomRgba(m->ngeom, {1, 1, 1, 1}), std::out_of_range);
  EXPECT_THROW(scene->SetBodyMass(body, -1.0), std::invalid_argument);
  EXPECT_THROW(scene->SetStaticBodyPose(0, Vec3(NAN, 0, 0), Quat::Identity()), std::invalid_argument);

  // Restored: the same model values and the same image, bit for bit.
  scene->RestoreCompiled();
  EXPECT_DOUBLE_EQ(m->body_mass[body], mass);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * geom], kBoxHalfX);
  EXPECT_EQ(m->geom_priority[geom], priority);
  EXPECT_EQ(m->light_specular[0], specular);
  const CameraFrame restored = render();
  EXPECT_EQ(restored.rgb, compiled.rgb);
  EXPECT_EQ(restored.depth, compiled.depth);
  EXPECT_EQ(restored.mask, compiled.mask);
}

}  // namespace
}  // namespace mjbench::sim
