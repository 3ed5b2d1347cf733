// What one camera sees: images, the camera model and the world-frame point cloud.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mjbench::sim {

// Camera convention (the OpenCV one, documented in docs/conventions.md):
// extrinsics = camera-to-world 4x4; camera frame x right, y down, z forward (optical axis).
// A pixel (u, v) (column, row from the top-left corner) at depth d has camera coordinates
// ((u + 0.5 - cx) d / fx, (v + 0.5 - cy) d / fy, d).
struct CameraModel {
  std::string name;
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double fovy_deg = 0;
  double near = 0, far = 0;  // metres
  Eigen::Matrix4d extrinsics = Eigen::Matrix4d::Identity();

  Eigen::Matrix3d Intrinsics() const {
    Eigen::Matrix3d K;
    K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return K;
  }
};

struct CameraFrame {
  CameraModel camera;
  std::vector<uint8_t> rgb;   // height x width x 3, row-major from the top row
  std::vector<float> depth;   // metres along the optical axis; >= far where nothing was hit
  std::vector<int32_t> mask;  // body id per pixel (0: world / nothing); names via Scene::BodyName
  std::vector<float> points;  // height x width x 3, world frame; NaN where nothing was hit

  size_t pixels() const { return static_cast<size_t>(camera.width) * camera.height; }
};

}  // namespace mjbench::sim
