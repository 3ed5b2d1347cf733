// Writes the binary seed inputs of the demo_image target (fuzz/corpus/demo_image/): small valid demonstration
// files made with WriteDemo (no rendering), and edge cases next to them. Run once; the files are
// committed. Usage: fuzz_make_seeds DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "tasks/demo.h"

namespace {

using namespace mjbench;

sim::LowDimState State(int dof, double t) {
  sim::LowDimState s;
  s.joint_positions = Eigen::VectorXd::Constant(dof, t);
  s.joint_velocities = Eigen::VectorXd::Zero(dof);
  s.gripper_position = sim::Vec3(0.3, 0.0, 1.0 + t);
  s.gripper_open = t < 0.5;
  s.finger_positions = {0.04, 0.04};
  return s;
}

sim::CameraFrame Frame(const std::string& name, int width, int height) {
  sim::CameraFrame f;
  f.camera.name = name;
  f.camera.width = width;
  f.camera.height = height;
  f.camera.fx = f.camera.fy = 10;
  f.camera.cx = width / 2.0;
  f.camera.cy = height / 2.0;
  f.camera.fovy_deg = 40;
  f.camera.near = 0.01;
  f.camera.far = 4;
  const size_t px = static_cast<size_t>(width) * height;
  f.rgb.assign(3 * px, 7);
  f.depth.assign(px, 1.5f);
  f.mask.assign(px, 3);
  f.points.assign(3 * px, 0.25f);
  return f;
}

// K actions, K+1 keyframes with the given cameras, 2 dense rows per action plus the first.
tasks::Demo MakeDemo(int actions, const std::vector<std::pair<int, int>>& cameras, int dof) {
  tasks::Demo d;
  d.task = "reach_target";
  d.variation = 1;
  d.seed = 42;
  d.instructions = {"reach the red target", "touch the red ball"};
  for (int k = 0; k <= actions; ++k) {
    if (k < actions) {
      planner::KeyframeAction a;
      a.position = sim::Vec3(0.3, 0.1 * k, 1.0);
      d.actions.push_back(a);
    }
    sim::Observation o;
    o.time = 0.5 * k;
    o.low_dim = State(dof, 0.1 * k);
    for (size_t c = 0; c < cameras.size(); ++c) {
      o.cameras.push_back(Frame(c == 0 ? "front" : "wrist", cameras[c].first, cameras[c].second));
    }
    d.keyframes.push_back(o);
  }
  for (int i = 0; i <= 2 * actions; ++i) {
    d.dense_time.push_back(0.05 * i);
    d.dense.push_back(State(dof, 0.05 * i));
  }
  for (int k = 1; k <= actions; ++k) d.keyframe_ticks.push_back(2 * k);
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_make_seeds DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  std::filesystem::create_directories(dir);
  tasks::WriteDemo(dir + "/one_camera.h5", MakeDemo(2, {{4, 3}}, 7));
  tasks::WriteDemo(dir + "/two_cameras.h5", MakeDemo(1, {{2, 2}, {3, 1}}, 9));
  tasks::WriteDemo(dir + "/no_action_1x1.h5", MakeDemo(0, {{1, 1}}, 2));
  // An action whose quaternion is zero (the reader let the planner's error escape without the file).
  tasks::Demo zero = MakeDemo(1, {{2, 1}}, 3);
  zero.actions[0].orientation = sim::Quat(0, 0, 0, 0);
  tasks::WriteDemo(dir + "/zero_quaternion.h5", zero);
  // A valid file cut in half (a truncated copy).
  std::ifstream in(dir + "/one_camera.h5", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir + "/truncated.h5", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  std::ofstream(dir + "/not_hdf5.h5", std::ios::binary) << "not an hdf5 file";
  std::cout << "wrote the demo seeds into " << dir << "\n";
  return 0;
}
