#include "benchmark/rlbench_export.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <Eigen/Geometry>

#include "results/output_file.h"
#include "sim/image_io.h"

namespace mjbench::benchmark {
namespace {

namespace fs = std::filesystem;
using pickle::Value;

// RLBench's Observation attributes for images, per camera, in its constructor's order.
const std::vector<std::string>& RlbenchCameraOrder() {
  static const std::vector<std::string> names = {"left_shoulder", "right_shoulder", "overhead", "wrist", "front"};
  return names;
}

// a.h5 < b.h5, episode2 < episode10: digit runs compare as numbers.
bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t ei = i, ej = j;
      while (ei < a.size() && std::isdigit(static_cast<unsigned char>(a[ei]))) ++ei;
      while (ej < b.size() && std::isdigit(static_cast<unsigned char>(b[ej]))) ++ej;
      std::string da = a.substr(i, ei - i), db = b.substr(j, ej - j);
      da.erase(0, std::min(da.find_first_not_of('0'), da.size()));
      db.erase(0, std::min(db.find_first_not_of('0'), db.size()));
      if (da.size() != db.size()) return da.size() < db.size();
      if (da != db) return da < db;
      i = ei;
      j = ej;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i;
    ++j;
  }
  return a.size() - i < b.size() - j || (a.size() - i == b.size() - j && a < b);
}

std::vector<int64_t> Shape(std::initializer_list<int64_t> dims) { return dims; }

Value Vector(const Eigen::VectorXd& v) {
  return Value::Array(std::vector<double>(v.data(), v.data() + v.size()), Shape({v.size()}));
}

template <class Derived>
Value Matrix(const Eigen::MatrixBase<Derived>& m) {
  std::vector<double> values;
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) values.push_back(m(i, j));
  }
  return Value::Array(values, Shape({m.rows(), m.cols()}));
}

Value Strings(const std::vector<std::string>& strings) {
  std::vector<Value> items;
  for (const std::string& s : strings) items.push_back(Value::String(s));
  return Value::List(std::move(items));
}

// RLBench's Observation for keyframe k: images None (they are the PNGs), the robot's state, misc
// with the cameras in CoppeliaSim's convention.
Value ObservationValue(const tasks::Demo& demo, size_t k) {
  const sim::Observation& o = demo.keyframes[k];
  Value state = Value::Dict();
  for (const std::string& camera : RlbenchCameraOrder()) {
    for (const char* kind : {"_rgb", "_depth", "_mask", "_point_cloud"}) state.Set(camera + kind, Value());
  }
  const sim::LowDimState& l = o.low_dim;
  state.Set("joint_velocities", Vector(l.joint_velocities));
  state.Set("joint_positions", Vector(l.joint_positions));
  state.Set("joint_forces", Value());
  state.Set("gripper_open", Value::Float(l.gripper_open ? 1.0 : 0.0));
  const sim::Quat& q = l.gripper_orientation;
  state.Set("gripper_pose", Value::Array(std::vector<double>{l.gripper_position.x(), l.gripper_position.y(),
                                                             l.gripper_position.z(), q.x(), q.y(), q.z(), q.w()},
                                         Shape({7})));
  Eigen::Matrix4d gripper = Eigen::Matrix4d::Identity();
  gripper.topLeftCorner<3, 3>() = q.toRotationMatrix();
  gripper.topRightCorner<3, 1>() = l.gripper_position;
  state.Set("gripper_matrix", Matrix(gripper));
  state.Set("gripper_joint_positions",
            Value::Array(std::vector<double>{l.finger_positions[0], l.finger_positions[1]}, Shape({2})));
  state.Set("gripper_touch_forces", Value());
  state.Set("task_low_dim_state", Value());
  // PerAct's fork of RLBench has this field; its loader takes an action's flag from the
  // observation before the keyframe, which here is this one (the last keeps the last action's).
  const size_t action = std::min(k, demo.actions.size() - 1);
  state.Set("ignore_collisions", Value::Float(demo.actions[action].ignore_collisions ? 1.0 : 0.0));

  // CoppeliaSim's cameras: x and y turned half a turn about the optical axis, negative focal
  // lengths (docs/python.md): E diag(-1, -1, 1, 1) and K diag(-1, -1, 1) give the same pixels.
  Value misc = Value::Dict();
  for (const sim::CameraFrame& f : o.cameras) {
    const std::string& name = f.camera.name;
    const Eigen::Matrix4d extrinsics = f.camera.extrinsics * Eigen::Vector4d(-1, -1, 1, 1).asDiagonal();
    const Eigen::Matrix3d intrinsics = f.camera.Intrinsics() * Eigen::Vector3d(-1, -1, 1).asDiagonal();
    misc.Set(name + "_camera_extrinsics", Matrix(extrinsics));
    misc.Set(name + "_camera_intrinsics", Matrix(intrinsics));
    misc.Set(name + "_camera_near", Value::Float(f.camera.near));
    misc.Set(name + "_camera_far", Value::Float(f.camera.far));
  }
  misc.Set("variation_index", Value::Int(demo.variation));
  state.Set("misc", std::move(misc));
  return Value::Object("rlbench.backend.observation", "Observation", std::move(state));
}

void WritePickle(const std::string& path, const Value& value) { results::WriteFile(path, pickle::Dumps(value)); }

void CreateFolder(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw std::runtime_error("cannot create folder " + dir.string() + ": " + error.message());
}

}  // namespace

std::array<uint8_t, 3> PackDepth(float depth, double near, double far) {
  double normalised = (static_cast<double>(depth) - near) / (far - near);
  if (std::isnan(normalised)) normalised = 1.0;
  normalised = std::clamp(normalised, 0.0, 1.0);
  constexpr double kScale = 16777215.0;  // 2^24 - 1, RLBench's DEPTH_SCALE
  const uint32_t v = static_cast<uint32_t>(std::floor(normalised * kScale + 0.5));
  return {static_cast<uint8_t>(v >> 16), static_cast<uint8_t>((v >> 8) & 0xff), static_cast<uint8_t>(v & 0xff)};
}

std::array<uint8_t, 3> PackMaskId(int32_t id) {
  if (id < 0 || id > 0xffffff) {
    throw std::invalid_argument("mask id " + std::to_string(id) + " does not fit RLBench's 24-bit coded mask");
  }
  return {static_cast<uint8_t>(id & 0xff), static_cast<uint8_t>((id >> 8) & 0xff), static_cast<uint8_t>(id >> 16)};
}

Value RlbenchDemoValue(const tasks::Demo& demo) {
  if (demo.actions.empty() || demo.keyframes.size() != demo.actions.size() + 1) {
    throw std::invalid_argument("demo of " + demo.task + " has " + std::to_string(demo.actions.size()) +
                                " actions and " + std::to_string(demo.keyframes.size()) +
                                " keyframe observations; expected one action or more and one observation more");
  }
  std::vector<Value> observations;
  for (size_t k = 0; k < demo.keyframes.size(); ++k) observations.push_back(ObservationValue(demo, k));
  Value state = Value::Dict();
  state.Set("_observations", Value::List(std::move(observations)));
  // RLBench keeps numpy's generator state here (restore_state); mjbench's episodes come from a
  // seed, as the Python module's demos say (random_seed: the episode seed).
  state.Set("random_seed", Value::Unsigned(demo.seed));
  state.Set("num_reset_attempts", Value());
  state.Set("variation_number", Value::Int(demo.variation));
  return Value::Object("rlbench.demo", "Demo", std::move(state));
}

void WriteRlbenchEpisode(const tasks::Demo& demo, const std::string& dir) {
  const Value low_dim = RlbenchDemoValue(demo);  // checks the demo first
  if (fs::exists(dir)) throw std::runtime_error("episode folder " + dir + " already exists");
  CreateFolder(dir);
  for (const sim::CameraFrame& f0 : demo.keyframes[0].cameras) {
    const std::string& name = f0.camera.name;
    const fs::path rgb_dir = fs::path(dir) / (name + "_rgb"), depth_dir = fs::path(dir) / (name + "_depth"),
                   mask_dir = fs::path(dir) / (name + "_mask");
    for (const fs::path& d : {rgb_dir, depth_dir, mask_dir}) CreateFolder(d);
    for (size_t k = 0; k < demo.keyframes.size(); ++k) {
      const sim::CameraFrame& f = demo.keyframes[k].camera(name);
      const int w = f.camera.width, h = f.camera.height;
      const std::string file = std::to_string(k) + ".png";
      sim::WritePngRgb((rgb_dir / file).string(), w, h, f.rgb);
      std::vector<uint8_t> depth(3 * f.pixels()), mask(3 * f.pixels());
      for (size_t p = 0; p < f.pixels(); ++p) {
        const std::array<uint8_t, 3> d = PackDepth(f.depth[p], f.camera.near, f.camera.far);
        const std::array<uint8_t, 3> m = PackMaskId(f.mask[p]);
        std::copy(d.begin(), d.end(), depth.begin() + 3 * p);
        std::copy(m.begin(), m.end(), mask.begin() + 3 * p);
      }
      sim::WritePngRgb((depth_dir / file).string(), w, h, depth);
      sim::WritePngRgb((mask_dir / file).string(), w, h, mask);
    }
  }
  WritePickle((fs::path(dir) / "low_dim_obs.pkl").string(), low_dim);
  WritePickle((fs::path(dir) / "variation_number.pkl").string(), Value::Int(demo.variation));
  WritePickle((fs::path(dir) / "variation_descriptions.pkl").string(), Strings(demo.instructions));
}

std::vector<std::string> FindDemoFiles(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const std::string& input : inputs) {
    std::error_code error;
    const fs::file_status status = fs::status(input, error);
    if (error || !fs::exists(status)) {
      throw std::invalid_argument("--demos '" + input + "': no such file or folder");
    }
    if (!fs::is_directory(status)) {
      files.push_back(input);
      continue;
    }
    size_t found = 0;
    for (const fs::directory_entry& e : fs::recursive_directory_iterator(input)) {
      if (e.is_regular_file() && e.path().extension() == ".h5") {
        files.push_back(e.path().string());
        ++found;
      }
    }
    if (found == 0) {
      throw std::invalid_argument("--demos '" + input +
                                  "': no demo files (*.h5) in it; expected what `mjbench demos` "
                                  "writes (OUT/TASK/SPLIT/episodeN.h5)");
    }
  }
  std::sort(files.begin(), files.end(), NaturalLess);
  files.erase(std::unique(files.begin(), files.end()), files.end());
  return files;
}

RlbenchExportSummary ExportRlbench(const std::vector<std::string>& demo_files, const RlbenchExportOptions& options) {
  RlbenchExportSummary summary;
  std::map<std::pair<std::string, int>, int> next_episode;  // (task, variation or -1) -> episode number
  std::string split, split_file;
  const fs::path staging = fs::path(options.out) / ".mjbench_export";
  for (const std::string& file : demo_files) {
    const tasks::Demo demo = tasks::ReadDemo(file);
    if (split.empty()) {
      split = demo.split;
      split_file = file;
    } else if (demo.split != split) {
      throw std::runtime_error("'" + file + "' is a " + demo.split + " demo but '" + split_file + "' a " + split +
                               " one; export each split to its own --out (PerAct: train/, val/, test/)");
    }
    const std::string variation_folder =
        options.all_variations ? "all_variations" : "variation" + std::to_string(demo.variation);
    int& episode = next_episode[{demo.task, options.all_variations ? -1 : demo.variation}];
    const std::string episode_name = "episode" + std::to_string(episode++);
    const fs::path variation_dir = fs::path(options.out) / demo.task / variation_folder;
    const fs::path final_dir = variation_dir / "episodes" / episode_name;
    if (fs::exists(final_dir)) {
      throw std::runtime_error("cannot export '" + file + "': " + final_dir.string() +
                               " already exists (remove it or export to another --out)");
    }
    // Staged under OUT, on the same file system, so the rename is atomic; a folder left there by an
    // interrupted export of the same episode is ours to replace.
    const fs::path partial = staging / (demo.task + "." + variation_folder + "." + episode_name);
    std::error_code error;
    fs::remove_all(partial, error);
    CreateFolder(staging);
    try {
      WriteRlbenchEpisode(demo, partial.string());
    } catch (const std::exception& e) {
      throw std::runtime_error("cannot export '" + file + "': " + e.what());
    }
    CreateFolder(final_dir.parent_path());
    fs::rename(partial, final_dir, error);
    if (error) throw std::runtime_error("cannot move the episode into " + final_dir.string() + ": " + error.message());
    if (!options.all_variations) {
      WritePickle((variation_dir / "variation_descriptions.pkl").string(), Strings(demo.instructions));
    }
    summary.episode_dirs.push_back(final_dir.string());
  }
  std::error_code ignored;
  fs::remove(staging, ignored);  // only when empty
  return summary;
}

}  // namespace mjbench::benchmark
