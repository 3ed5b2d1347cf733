#include "tasks/demo.h"

#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "sim/simulation.h"

namespace mjbench::tasks {
namespace {

constexpr char kVersion[] = "0.1.0";

// RAII for HDF5 identifiers.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer closer, const std::string& what) : id_(id), closer_(closer) {
    if (id_ < 0) throw std::runtime_error("HDF5: " + what);
  }
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id_; }

 private:
  hid_t id_;
  Closer closer_;
};

void Quiet() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

Handle Group(hid_t parent, const std::string& name) {
  return Handle(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                "cannot create group " + name);
}
Handle OpenGroup(hid_t parent, const std::string& name, const std::string& file) {
  return Handle(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), H5Gclose, "'" + file + "' has no group '" + name + "'");
}

void Write(hid_t loc, const std::string& name, hid_t type, const std::vector<hsize_t>& dims, const void* data) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose, "dataspace " + name);
  Handle set(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose,
             "create " + name);
  if (H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw std::runtime_error("HDF5: cannot write " + name);
}

template <class T>
std::vector<T> Read(hid_t loc, const std::string& name, hid_t type, std::vector<hsize_t>* dims_out,
                    const std::string& file) {
  Handle set(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, "'" + file + "' has no dataset '" + name + "'");
  Handle space(H5Dget_space(set), H5Sclose, "dataspace of " + name);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(rank);
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  size_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<T> out(n);
  if (n > 0 && H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
    throw std::runtime_error("'" + file + "': dataset '" + name + "' has an unexpected type");
  }
  if (dims_out) *dims_out = dims;
  return out;
}

void StringAttribute(hid_t loc, const std::string& name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  H5Tset_size(type, H5T_VARIABLE);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "scalar");
  Handle attr(H5Acreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "attribute " + name);
  const char* p = value.c_str();
  H5Awrite(attr, type, &p);
}

void StringsAttribute(hid_t loc, const std::string& name, const std::vector<std::string>& values) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  H5Tset_size(type, H5T_VARIABLE);
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose, "strings");
  Handle attr(H5Acreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "attribute " + name);
  std::vector<const char*> p;
  for (const std::string& v : values) p.push_back(v.c_str());
  H5Awrite(attr, type, p.data());
}

template <class T>
void ScalarAttribute(hid_t loc, const std::string& name, hid_t type, T value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "scalar");
  Handle attr(H5Acreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "attribute " + name);
  H5Awrite(attr, type, &value);
}

Handle OpenAttribute(hid_t loc, const std::string& name, const std::string& file) {
  return Handle(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose, "'" + file + "' has no attribute '" + name + "'");
}

std::vector<std::string> ReadStrings(hid_t loc, const std::string& name, const std::string& file) {
  Handle attr = OpenAttribute(loc, name, file);
  Handle space(H5Aget_space(attr), H5Sclose, "dataspace");
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  H5Tset_size(type, H5T_VARIABLE);
  std::vector<char*> p(static_cast<size_t>(n), nullptr);
  if (H5Aread(attr, type, p.data()) < 0)
    throw std::runtime_error("'" + file + "': attribute '" + name + "' is not text");
  std::vector<std::string> out;
  for (char* s : p) {
    out.emplace_back(s ? s : "");
    H5free_memory(s);
  }
  return out;
}

template <class T>
T ReadScalar(hid_t loc, const std::string& name, hid_t type, const std::string& file) {
  Handle attr = OpenAttribute(loc, name, file);
  T v{};
  if (H5Aread(attr, type, &v) < 0) throw std::runtime_error("'" + file + "': attribute '" + name + "' has a bad type");
  return v;
}

void WriteLowDim(hid_t loc, const std::vector<sim::LowDimState>& states) {
  const hsize_t n = states.size();
  const hsize_t dof = n ? static_cast<hsize_t>(states[0].joint_positions.size()) : 0;
  std::vector<double> q, qd, pose, open, fingers;
  for (const sim::LowDimState& s : states) {
    for (int i = 0; i < s.joint_positions.size(); ++i) q.push_back(s.joint_positions[i]);
    for (int i = 0; i < s.joint_velocities.size(); ++i) qd.push_back(s.joint_velocities[i]);
    const sim::Quat& o = s.gripper_orientation;
    for (double v :
         {s.gripper_position.x(), s.gripper_position.y(), s.gripper_position.z(), o.x(), o.y(), o.z(), o.w()}) {
      pose.push_back(v);
    }
    open.push_back(s.gripper_open ? 1.0 : 0.0);
    fingers.push_back(s.finger_positions[0]);
    fingers.push_back(s.finger_positions[1]);
  }
  Handle g = Group(loc, "low_dim");
  Write(g, "joint_positions", H5T_NATIVE_DOUBLE, {n, dof}, q.data());
  Write(g, "joint_velocities", H5T_NATIVE_DOUBLE, {n, dof}, qd.data());
  Write(g, "gripper_pose", H5T_NATIVE_DOUBLE, {n, 7}, pose.data());
  Write(g, "gripper_open", H5T_NATIVE_DOUBLE, {n}, open.data());
  Write(g, "finger_positions", H5T_NATIVE_DOUBLE, {n, 2}, fingers.data());
}

std::vector<sim::LowDimState> ReadLowDim(hid_t loc, const std::string& file) {
  Handle g = OpenGroup(loc, "low_dim", file);
  std::vector<hsize_t> dq, dp, dg, df;
  const auto q = Read<double>(g, "joint_positions", H5T_NATIVE_DOUBLE, &dq, file);
  const auto qd = Read<double>(g, "joint_velocities", H5T_NATIVE_DOUBLE, nullptr, file);
  const auto pose = Read<double>(g, "gripper_pose", H5T_NATIVE_DOUBLE, &dp, file);
  const auto open = Read<double>(g, "gripper_open", H5T_NATIVE_DOUBLE, &dg, file);
  const auto fingers = Read<double>(g, "finger_positions", H5T_NATIVE_DOUBLE, &df, file);
  if (dq.size() != 2 || dp.size() != 2 || dp[1] != 7 || dg[0] != dq[0] || dp[0] != dq[0] || qd.size() != q.size() ||
      fingers.size() != 2 * dq[0]) {
    throw std::runtime_error("'" + file + "': low_dim datasets have inconsistent shapes");
  }
  const size_t n = dq[0], dof = dq[1];
  std::vector<sim::LowDimState> out(n);
  for (size_t i = 0; i < n; ++i) {
    sim::LowDimState& s = out[i];
    s.joint_positions = Eigen::Map<const Eigen::VectorXd>(&q[i * dof], static_cast<Eigen::Index>(dof));
    s.joint_velocities = Eigen::Map<const Eigen::VectorXd>(&qd[i * dof], static_cast<Eigen::Index>(dof));
    const double* p = &pose[7 * i];
    s.gripper_position = sim::Vec3(p[0], p[1], p[2]);
    s.gripper_orientation = sim::Quat(p[6], p[3], p[4], p[5]);
    s.gripper_open = open[i] > 0.5;
    s.finger_positions = {fingers[2 * i], fingers[2 * i + 1]};
  }
  return out;
}

}  // namespace

void WriteDemo(const std::string& path, const Demo& demo) {
  Quiet();
  if (demo.keyframes.size() != demo.actions.size() + 1) {
    throw std::invalid_argument("demo has " + std::to_string(demo.actions.size()) + " actions but " +
                                std::to_string(demo.keyframes.size()) + " keyframe observations; expected one more");
  }
  const std::string tmp = path + ".tmp";
  {
    Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose,
                "cannot create '" + tmp + "'");
    StringAttribute(file, "task", demo.task);
    StringAttribute(file, "split", demo.split);
    StringAttribute(file, "mjbench_version", kVersion);
    ScalarAttribute<int>(file, "variation", H5T_NATIVE_INT, demo.variation);
    ScalarAttribute<uint64_t>(file, "seed", H5T_NATIVE_UINT64, demo.seed);
    StringsAttribute(file, "instructions", demo.instructions);

    std::vector<double> actions;
    for (const planner::KeyframeAction& a : demo.actions) {
      for (double v : a.ToVector()) actions.push_back(v);
    }
    Write(file, "actions", H5T_NATIVE_DOUBLE, {demo.actions.size(), 9}, actions.data());

    Handle kf = Group(file, "keyframes");
    const hsize_t k = demo.keyframes.size();
    std::vector<double> times;
    std::vector<sim::LowDimState> low;
    for (const sim::Observation& o : demo.keyframes) {
      times.push_back(o.time);
      low.push_back(o.low_dim);
    }
    Write(kf, "time", H5T_NATIVE_DOUBLE, {k}, times.data());
    WriteLowDim(kf, low);
    for (size_t c = 0; c < demo.keyframes[0].cameras.size(); ++c) {
      const sim::CameraModel& cam0 = demo.keyframes[0].cameras[c].camera;
      Handle g = Group(kf, cam0.name);
      const hsize_t h = cam0.height, w = cam0.width;
      std::vector<uint8_t> rgb;
      std::vector<float> depth, points;
      std::vector<int32_t> mask;
      std::vector<double> intrinsics, extrinsics;
      for (const sim::Observation& o : demo.keyframes) {
        const sim::CameraFrame& f = o.camera(cam0.name);
        rgb.insert(rgb.end(), f.rgb.begin(), f.rgb.end());
        depth.insert(depth.end(), f.depth.begin(), f.depth.end());
        mask.insert(mask.end(), f.mask.begin(), f.mask.end());
        points.insert(points.end(), f.points.begin(), f.points.end());
        const Eigen::Matrix3d K = f.camera.Intrinsics();
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) intrinsics.push_back(K(i, j));
        }
        for (int i = 0; i < 4; ++i) {
          for (int j = 0; j < 4; ++j) extrinsics.push_back(f.camera.extrinsics(i, j));
        }
      }
      if (rgb.size() == k * h * w * 3) Write(g, "rgb", H5T_NATIVE_UINT8, {k, h, w, 3}, rgb.data());
      if (depth.size() == k * h * w) Write(g, "depth", H5T_NATIVE_FLOAT, {k, h, w}, depth.data());
      if (mask.size() == k * h * w) Write(g, "mask", H5T_NATIVE_INT32, {k, h, w}, mask.data());
      if (points.size() == k * h * w * 3) Write(g, "points", H5T_NATIVE_FLOAT, {k, h, w, 3}, points.data());
      Write(g, "intrinsics", H5T_NATIVE_DOUBLE, {k, 3, 3}, intrinsics.data());
      Write(g, "extrinsics", H5T_NATIVE_DOUBLE, {k, 4, 4}, extrinsics.data());
      ScalarAttribute<double>(g, "near", H5T_NATIVE_DOUBLE, cam0.near);
      ScalarAttribute<double>(g, "far", H5T_NATIVE_DOUBLE, cam0.far);
      ScalarAttribute<double>(g, "fovy_deg", H5T_NATIVE_DOUBLE, cam0.fovy_deg);
    }
    StringsAttribute(kf, "cameras", [&] {
      std::vector<std::string> names;
      for (const sim::CameraFrame& f : demo.keyframes[0].cameras) names.push_back(f.camera.name);
      return names;
    }());

    Handle dense = Group(file, "dense");
    Write(dense, "time", H5T_NATIVE_DOUBLE, {demo.dense_time.size()}, demo.dense_time.data());
    WriteLowDim(dense, demo.dense);
    Write(dense, "keyframe_ticks", H5T_NATIVE_INT, {demo.keyframe_ticks.size()}, demo.keyframe_ticks.data());
  }
  std::filesystem::rename(tmp, path);
}

Demo ReadDemo(const std::string& path) {
  Quiet();
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "cannot open '" + path + "' as HDF5");
  Demo d;
  d.task = ReadStrings(file, "task", path).at(0);
  d.split = ReadStrings(file, "split", path).at(0);
  d.variation = ReadScalar<int>(file, "variation", H5T_NATIVE_INT, path);
  d.seed = ReadScalar<uint64_t>(file, "seed", H5T_NATIVE_UINT64, path);
  d.instructions = ReadStrings(file, "instructions", path);
  std::vector<hsize_t> dims;
  const auto actions = Read<double>(file, "actions", H5T_NATIVE_DOUBLE, &dims, path);
  if (dims.size() != 2 || dims[1] != 9) throw std::runtime_error("'" + path + "': /actions must be [K, 9]");
  for (size_t i = 0; i < dims[0]; ++i) {
    d.actions.push_back(planner::KeyframeAction::FromVector(std::span<const double>(&actions[9 * i], 9)));
  }
  Handle kf = OpenGroup(file, "keyframes", path);
  const auto times = Read<double>(kf, "time", H5T_NATIVE_DOUBLE, nullptr, path);
  const auto low = ReadLowDim(kf, path);
  d.keyframes.resize(times.size());
  for (size_t i = 0; i < times.size(); ++i) {
    d.keyframes[i].time = times[i];
    d.keyframes[i].low_dim = low.at(i);
  }
  for (const std::string& name : ReadStrings(kf, "cameras", path)) {
    Handle g = OpenGroup(kf, name, path);
    std::vector<hsize_t> rd;
    const auto rgb = Read<uint8_t>(g, "rgb", H5T_NATIVE_UINT8, &rd, path);
    const auto depth = Read<float>(g, "depth", H5T_NATIVE_FLOAT, nullptr, path);
    const auto mask = Read<int32_t>(g, "mask", H5T_NATIVE_INT32, nullptr, path);
    const auto points = Read<float>(g, "points", H5T_NATIVE_FLOAT, nullptr, path);
    const auto intr = Read<double>(g, "intrinsics", H5T_NATIVE_DOUBLE, nullptr, path);
    const auto extr = Read<double>(g, "extrinsics", H5T_NATIVE_DOUBLE, nullptr, path);
    if (rd.size() != 4 || rd[0] != times.size())
      throw std::runtime_error("'" + path + "': " + name + "/rgb has the wrong shape");
    const size_t h = rd[1], w = rd[2], px = h * w;
    for (size_t i = 0; i < times.size(); ++i) {
      sim::CameraFrame f;
      f.camera.name = name;
      f.camera.width = static_cast<int>(w);
      f.camera.height = static_cast<int>(h);
      f.camera.fx = intr[9 * i];
      f.camera.fy = intr[9 * i + 4];
      f.camera.cx = intr[9 * i + 2];
      f.camera.cy = intr[9 * i + 5];
      f.camera.near = ReadScalar<double>(g, "near", H5T_NATIVE_DOUBLE, path);
      f.camera.far = ReadScalar<double>(g, "far", H5T_NATIVE_DOUBLE, path);
      f.camera.fovy_deg = ReadScalar<double>(g, "fovy_deg", H5T_NATIVE_DOUBLE, path);
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) f.camera.extrinsics(r, c) = extr[16 * i + 4 * r + c];
      }
      f.rgb.assign(rgb.begin() + 3 * px * i, rgb.begin() + 3 * px * (i + 1));
      f.depth.assign(depth.begin() + px * i, depth.begin() + px * (i + 1));
      f.mask.assign(mask.begin() + px * i, mask.begin() + px * (i + 1));
      f.points.assign(points.begin() + 3 * px * i, points.begin() + 3 * px * (i + 1));
      d.keyframes[i].cameras.push_back(std::move(f));
    }
  }
  Handle dense = OpenGroup(file, "dense", path);
  d.dense_time = Read<double>(dense, "time", H5T_NATIVE_DOUBLE, nullptr, path);
  d.dense = ReadLowDim(dense, path);
  d.keyframe_ticks = Read<int>(dense, "keyframe_ticks", H5T_NATIVE_INT, nullptr, path);
  if (d.keyframes.size() != d.actions.size() + 1)
    throw std::runtime_error("'" + path + "': keyframe and action counts disagree");
  return d;
}

std::vector<int> DiscoverKeyframes(const std::vector<sim::LowDimState>& dense) {
  std::vector<int> keyframes;
  const int n = static_cast<int>(dense.size());
  int stopped_buffer = 0;
  for (int i = 1; i < n; ++i) {
    const bool gripper_changed = dense[i].gripper_open != dense[i - 1].gripper_open;
    const bool last = i == n - 1;
    bool stopped = false;
    if (i >= 2 && i + 1 < n) {
      const bool still = dense[i].joint_velocities.cwiseAbs().maxCoeff() <= 0.1;
      const bool same_gripper = dense[i].gripper_open == dense[i + 1].gripper_open &&
                                dense[i].gripper_open == dense[i - 1].gripper_open &&
                                dense[i - 2].gripper_open == dense[i - 1].gripper_open;
      stopped = stopped_buffer <= 0 && still && i != n - 2 && same_gripper;
    }
    stopped_buffer = stopped ? 4 : stopped_buffer - 1;
    if (gripper_changed || last || stopped) keyframes.push_back(i);
  }
  if (keyframes.size() > 1 && keyframes[keyframes.size() - 1] - 1 == keyframes[keyframes.size() - 2]) {
    keyframes.erase(keyframes.end() - 2);
  }
  return keyframes;
}

DemoAttempt RecordExpertDemo(TaskWorld& world, sim::Renderer& renderer, int variation, uint64_t seed, Split split,
                             Demo* demo, int max_attempts) {
  DemoAttempt attempt;
  uint64_t s = seed;
  for (int a = 0; a < max_attempts; ++a, s = s * 6364136223846793005ull + 1442695040888963407ull) {
    attempt.attempts = a + 1;
    attempt.seed = s;
    try {
      world.Reset(variation, s);
    } catch (const PlacementError& e) {
      attempt.failure = e.what();
      continue;
    }
    Demo d;
    d.task = world.task().name();
    d.split = SplitName(split);
    d.variation = variation;
    d.seed = s;
    d.instructions = world.Instructions();
    // Dense rows: every control tick, plus the state at which each action ended (actions end
    // when the arm has settled, usually between two ticks).
    auto record = [&](const sim::Simulation& sim) {
      if (!d.dense_time.empty() && d.dense_time.back() == sim.time()) return;
      d.dense_time.push_back(sim.time());
      d.dense.push_back(sim::ReadLowDim(sim));
    };
    world.set_tick_observer(record);
    record(world.sim());
    const TaskWorld::ExpertRun run = world.RunExpert([&](size_t k) {
      if (k > 0) {
        record(world.sim());
        d.keyframe_ticks.push_back(static_cast<int>(d.dense.size()) - 1);
      }
      d.keyframes.push_back(sim::Observe(world.sim(), renderer));
    });
    world.set_tick_observer(nullptr);
    if (!run.success) {
      attempt.failure = run.failure;
      continue;
    }
    d.actions = run.keyframes;
    record(world.sim());
    d.keyframe_ticks.push_back(static_cast<int>(d.dense.size()) - 1);
    d.keyframes.push_back(sim::Observe(world.sim(), renderer));
    attempt.success = true;
    attempt.failure.clear();
    if (demo) *demo = std::move(d);
    return attempt;
  }
  return attempt;
}

}  // namespace mjbench::tasks
