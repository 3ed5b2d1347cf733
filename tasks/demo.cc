#include "tasks/demo.h"

#include <hdf5.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "results/output_file.h"
#include "sim/simulation.h"

namespace mjbench::tasks {
namespace {

constexpr char kVersion[] = "0.1.0";

// The innermost message of HDF5's error stack, cut to its system error where it has one (the
// sec2 driver's "... errno = 28, error message = 'No space left on device', ..."), "" when empty.
std::string Hdf5Reason() {
  std::string reason;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
        if (n == 0 && e->desc) *static_cast<std::string*>(data) = e->desc;
        return 0;
      },
      &reason);
  const std::string tag = "error message = '";
  const size_t at = reason.find(tag);
  if (at != std::string::npos) {
    const size_t from = at + tag.size();
    reason = reason.substr(from, reason.find('\'', from) - from);
  }
  return reason.size() > 200 ? reason.substr(0, 200) + "..." : reason;
}

std::string WithReason(const std::string& what) {
  const std::string reason = Hdf5Reason();
  return reason.empty() ? what : what + " (" + reason + ")";
}

// RAII for HDF5 identifiers.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer closer, const std::string& what) : id_(id), closer_(closer) {
    if (id_ < 0) throw std::runtime_error(WithReason(what));
  }
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id_; }
  // A checked close: closing a file writes what HDF5 still holds in memory.
  void Close(const std::string& what) {
    const hid_t id = id_;
    id_ = -1;
    if (closer_(id) < 0) throw std::runtime_error(WithReason(what));
  }

 private:
  hid_t id_;
  Closer closer_;
};

void Quiet() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

void Check(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error(WithReason(what));
}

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
             "cannot create dataset " + name);
  Check(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "cannot write dataset " + name);
}

// --- reading: every dataset and attribute is checked against the format before it is read -------

// The element type a dataset must have: what WriteDemo writes.
struct ElementType {
  H5T_class_t type_class;
  size_t size;
  bool is_signed;
  const char* name;
};
template <class T>
ElementType ElementTypeOf();
template <>
ElementType ElementTypeOf<double>() {
  return {H5T_FLOAT, 8, true, "float64"};
}
template <>
ElementType ElementTypeOf<float>() {
  return {H5T_FLOAT, 4, true, "float32"};
}
template <>
ElementType ElementTypeOf<int32_t>() {
  return {H5T_INTEGER, 4, true, "int32"};
}
template <>
ElementType ElementTypeOf<uint8_t>() {
  return {H5T_INTEGER, 1, false, "uint8"};
}
template <class T>
hid_t MemoryType();
template <>
hid_t MemoryType<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t MemoryType<float>() {
  return H5T_NATIVE_FLOAT;
}
template <>
hid_t MemoryType<int32_t>() {
  return H5T_NATIVE_INT32;
}
template <>
hid_t MemoryType<uint8_t>() {
  return H5T_NATIVE_UINT8;
}

std::string TypeName(hid_t type) {
  const size_t size = H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_INTEGER:
      return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(8 * size);
    case H5T_FLOAT:
      return "float" + std::to_string(8 * size);
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    default:
      return "a non-numeric type";
  }
}

// A dimension that any size fits (it is checked against the other datasets by the caller).
constexpr int64_t kAny = -1;

std::string ShapeText(const std::vector<int64_t>& dims) {
  std::string s = "[";
  for (size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + (dims[i] == kAny ? "n" : std::to_string(dims[i]));
  return s + "]";
}

// Larger than any demo (a 1024x1024 camera over 200 keyframes is 2.5 GB of points): a file that
// declares more is refused before anything is allocated for it.
constexpr uint64_t kMaxDatasetBytes = uint64_t{8} << 30;

// Reads dataset `name` (a path from the file's root, which the errors name) after checking its
// element type, rank and every dimension given in `expected`; `dims_out` gets the dimensions.
template <class T>
std::vector<T> Read(hid_t file_id, const std::string& name, const std::vector<int64_t>& expected,
                    std::vector<hsize_t>* dims_out, const std::string& file) {
  Handle set(H5Dopen2(file_id, name.c_str(), H5P_DEFAULT), H5Dclose, "'" + file + "' has no dataset '" + name + "'");
  const std::string where = "'" + file + "': dataset '" + name + "' ";
  Handle type(H5Dget_type(set), H5Tclose, where + "has no readable type");
  const ElementType want = ElementTypeOf<T>();
  const bool sign_ok = want.type_class != H5T_INTEGER || (H5Tget_sign(type) != H5T_SGN_NONE) == want.is_signed;
  if (H5Tget_class(type) != want.type_class || H5Tget_size(type) != want.size || !sign_ok) {
    throw std::runtime_error(where + "has type " + TypeName(type) + ", expected " + want.name);
  }
  Handle space(H5Dget_space(set), H5Sclose, where + "has no readable dataspace");
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(rank > 0 ? rank : 0);
  if (rank < 0 || H5Sget_simple_extent_dims(space, dims.data(), nullptr) < 0) {
    throw std::runtime_error(where + "has an unreadable shape");
  }
  std::vector<int64_t> found(dims.begin(), dims.end());
  bool match = dims.size() == expected.size();
  for (size_t i = 0; match && i < dims.size(); ++i) match = expected[i] == kAny || found[i] == expected[i];
  if (!match) throw std::runtime_error(where + "has shape " + ShapeText(found) + ", expected " + ShapeText(expected));
  uint64_t n = 1;
  for (hsize_t d : dims) {
    if (d != 0 && n > kMaxDatasetBytes / sizeof(T) / d) {
      throw std::runtime_error(where + "has shape " + ShapeText(found) + ", larger than any demo");
    }
    n *= d;
  }
  std::vector<T> out(n);
  if (n > 0 && H5Dread(set, MemoryType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
    throw std::runtime_error(WithReason(where + "cannot be read"));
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
  Check(H5Awrite(attr, type, &p), "cannot write attribute " + name);
}

void StringsAttribute(hid_t loc, const std::string& name, const std::vector<std::string>& values) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  H5Tset_size(type, H5T_VARIABLE);
  const hsize_t n = values.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose, "strings");
  Handle attr(H5Acreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "attribute " + name);
  std::vector<const char*> p;
  for (const std::string& v : values) p.push_back(v.c_str());
  Check(H5Awrite(attr, type, p.data()), "cannot write attribute " + name);
}

template <class T>
void ScalarAttribute(hid_t loc, const std::string& name, hid_t type, T value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose, "scalar");
  Handle attr(H5Acreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "attribute " + name);
  Check(H5Awrite(attr, type, &value), "cannot write attribute " + name);
}

Handle OpenAttribute(hid_t loc, const std::string& name, const std::string& file) {
  return Handle(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose, "'" + file + "' has no attribute '" + name + "'");
}

// An attribute's element count and type class, checked before it is read into memory sized for it.
hssize_t CheckAttribute(hid_t attr, H5T_class_t type_class, const std::string& where) {
  Handle type(H5Aget_type(attr), H5Tclose, where + "has no readable type");
  if (H5Tget_class(type) != type_class) {
    throw std::runtime_error(where + "has type " + TypeName(type) + ", expected " +
                             (type_class == H5T_STRING ? "string" : "a number"));
  }
  Handle space(H5Aget_space(attr), H5Sclose, where + "has no readable dataspace");
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0 || n > (1 << 20)) throw std::runtime_error(where + "has an unreadable size");
  return n;
}

std::vector<std::string> ReadStrings(hid_t loc, const std::string& group, const std::string& name,
                                     const std::string& file) {
  Handle attr = OpenAttribute(loc, name, file);
  const std::string where = "'" + file + "': attribute '" + group + name + "' ";
  const hssize_t n = CheckAttribute(attr, H5T_STRING, where);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "string type");
  H5Tset_size(type, H5T_VARIABLE);
  std::vector<char*> p(static_cast<size_t>(n), nullptr);
  if (n > 0 && H5Aread(attr, type, p.data()) < 0) throw std::runtime_error(where + "is not variable-length text");
  std::vector<std::string> out;
  for (char* s : p) {
    out.emplace_back(s ? s : "");
    H5free_memory(s);
  }
  return out;
}

std::string ReadString(hid_t loc, const std::string& group, const std::string& name, const std::string& file) {
  std::vector<std::string> values = ReadStrings(loc, group, name, file);
  if (values.size() != 1) {
    throw std::runtime_error("'" + file + "': attribute '" + group + name + "' holds " + std::to_string(values.size()) +
                             " strings, expected 1");
  }
  return values[0];
}

template <class T>
T ReadScalar(hid_t loc, const std::string& group, const std::string& name, hid_t type, const std::string& file) {
  Handle attr = OpenAttribute(loc, name, file);
  const std::string where = "'" + file + "': attribute '" + group + name + "' ";
  Handle file_type(H5Aget_type(attr), H5Tclose, where + "has no readable type");
  const H5T_class_t c = H5Tget_class(file_type);
  if (c != H5T_INTEGER && c != H5T_FLOAT) {
    throw std::runtime_error(where + "has type " + TypeName(file_type) + ", expected a number");
  }
  const hssize_t n = CheckAttribute(attr, c, where);
  if (n != 1) throw std::runtime_error(where + "holds " + std::to_string(n) + " values, expected 1");
  T v{};
  if (H5Aread(attr, type, &v) < 0) throw std::runtime_error(where + "cannot be read as a number");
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

// `prefix`'s low_dim group with exactly `rows` rows (one per entry of its time dataset).
std::vector<sim::LowDimState> ReadLowDim(hid_t file_id, const std::string& prefix, int64_t rows,
                                         const std::string& file) {
  const std::string g = prefix + "/low_dim/";
  std::vector<hsize_t> dq;
  const auto q = Read<double>(file_id, g + "joint_positions", {rows, kAny}, &dq, file);
  const int64_t dof = static_cast<int64_t>(dq[1]);
  const auto qd = Read<double>(file_id, g + "joint_velocities", {rows, dof}, nullptr, file);
  const auto pose = Read<double>(file_id, g + "gripper_pose", {rows, 7}, nullptr, file);
  const auto open = Read<double>(file_id, g + "gripper_open", {rows}, nullptr, file);
  const auto fingers = Read<double>(file_id, g + "finger_positions", {rows, 2}, nullptr, file);
  const size_t n = static_cast<size_t>(rows), d = static_cast<size_t>(dof);
  std::vector<sim::LowDimState> out(n);
  for (size_t i = 0; i < n; ++i) {
    sim::LowDimState& s = out[i];
    s.joint_positions = Eigen::Map<const Eigen::VectorXd>(q.data() + i * d, dof);
    s.joint_velocities = Eigen::Map<const Eigen::VectorXd>(qd.data() + i * d, dof);
    const double* p = &pose[7 * i];
    s.gripper_position = sim::Vec3(p[0], p[1], p[2]);
    s.gripper_orientation = sim::Quat(p[6], p[3], p[4], p[5]);
    s.gripper_open = open[i] > 0.5;
    s.finger_positions = {fingers[2 * i], fingers[2 * i + 1]};
  }
  return out;
}

void WriteDemoContents(hid_t file, const Demo& demo) {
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

}  // namespace

void WriteDemo(const std::string& path, const Demo& demo) {
  Quiet();
  if (demo.keyframes.size() != demo.actions.size() + 1) {
    throw std::invalid_argument("demo has " + std::to_string(demo.actions.size()) + " actions but " +
                                std::to_string(demo.keyframes.size()) + " keyframe observations; expected one more");
  }
  // The file is built in memory (HDF5's core driver) and written by WriteFileAtomically, whose
  // every write, fsync, close and rename is checked. HDF5 writing to disk itself would report a
  // full disk, but a file whose close failed stays in its tables and crashes the process at exit.
  std::string image;
  try {
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access properties");
    Check(H5Pset_fapl_core(fapl, size_t{1} << 20, /*backing_store=*/0), "in-memory HDF5 driver");
    Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose, "cannot create the file");
    WriteDemoContents(file, demo);  // closes every group and dataset it opened
    Check(H5Fflush(file, H5F_SCOPE_GLOBAL), "cannot flush the file");
    const ssize_t size = H5Fget_file_image(file, nullptr, 0);
    if (size < 0) throw std::runtime_error(WithReason("cannot take the file's image"));
    image.resize(static_cast<size_t>(size));
    if (H5Fget_file_image(file, image.data(), image.size()) != size) {
      throw std::runtime_error(WithReason("cannot take the file's image"));
    }
    file.Close("cannot close the file");
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot write demo " + path + ": " + e.what());
  }
  results::WriteFileAtomically(path, image);
}

namespace {

// Reads an open demo file; `path` names it in every error.
Demo ReadDemoFile(hid_t file, const std::string& path) {
  Demo d;
  d.task = ReadString(file, "", "task", path);
  d.split = ReadString(file, "", "split", path);
  d.variation = ReadScalar<int>(file, "", "variation", H5T_NATIVE_INT, path);
  if (d.variation < 0) {
    throw std::runtime_error("'" + path + "': attribute 'variation' is " + std::to_string(d.variation) +
                             ", expected 0 or more");
  }
  d.seed = ReadScalar<uint64_t>(file, "", "seed", H5T_NATIVE_UINT64, path);
  d.instructions = ReadStrings(file, "", "instructions", path);
  std::vector<hsize_t> dims;
  const auto actions = Read<double>(file, "actions", {kAny, 9}, &dims, path);
  const int64_t K = static_cast<int64_t>(dims[0]);
  for (int64_t i = 0; i < K; ++i) {
    try {
      d.actions.push_back(planner::KeyframeAction::FromVector(std::span<const double>(&actions[9 * i], 9)));
    } catch (const planner::InvalidActionError& e) {  // a zero or non-finite quaternion
      throw std::runtime_error("'" + path + "': dataset 'actions' row " + std::to_string(i) + ": " + e.what());
    }
  }
  // K actions, K+1 keyframe observations: every keyframe dataset has K+1 rows.
  const int64_t frames = K + 1;
  Handle kf = OpenGroup(file, "keyframes", path);
  const auto times = Read<double>(file, "keyframes/time", {frames}, nullptr, path);
  const auto low = ReadLowDim(file, "keyframes", frames, path);
  d.keyframes.resize(frames);
  for (int64_t i = 0; i < frames; ++i) {
    d.keyframes[i].time = times[i];
    d.keyframes[i].low_dim = low[i];
  }
  for (const std::string& name : ReadStrings(kf, "keyframes/", "cameras", path)) {
    Handle g = OpenGroup(kf, name, path);
    const std::string c = "keyframes/" + name + "/";
    std::vector<hsize_t> rd;
    const auto rgb = Read<uint8_t>(file, c + "rgb", {frames, kAny, kAny, 3}, &rd, path);
    const int64_t h = static_cast<int64_t>(rd[1]), w = static_cast<int64_t>(rd[2]);
    if (h < 1 || w < 1 || h > (1 << 16) || w > (1 << 16)) {
      throw std::runtime_error("'" + path + "': dataset '" + c + "rgb' has images of " + std::to_string(h) + "x" +
                               std::to_string(w) + ", expected 1..65536 pixels a side");
    }
    const auto depth = Read<float>(file, c + "depth", {frames, h, w}, nullptr, path);
    const auto mask = Read<int32_t>(file, c + "mask", {frames, h, w}, nullptr, path);
    const auto points = Read<float>(file, c + "points", {frames, h, w, 3}, nullptr, path);
    const auto intr = Read<double>(file, c + "intrinsics", {frames, 3, 3}, nullptr, path);
    const auto extr = Read<double>(file, c + "extrinsics", {frames, 4, 4}, nullptr, path);
    const double near = ReadScalar<double>(g, c, "near", H5T_NATIVE_DOUBLE, path);
    const double far = ReadScalar<double>(g, c, "far", H5T_NATIVE_DOUBLE, path);
    const double fovy = ReadScalar<double>(g, c, "fovy_deg", H5T_NATIVE_DOUBLE, path);
    const size_t px = static_cast<size_t>(h * w);
    for (int64_t i = 0; i < frames; ++i) {
      sim::CameraFrame f;
      f.camera.name = name;
      f.camera.width = static_cast<int>(w);
      f.camera.height = static_cast<int>(h);
      f.camera.fx = intr[9 * i];
      f.camera.fy = intr[9 * i + 4];
      f.camera.cx = intr[9 * i + 2];
      f.camera.cy = intr[9 * i + 5];
      f.camera.near = near;
      f.camera.far = far;
      f.camera.fovy_deg = fovy;
      for (int r = 0; r < 4; ++r) {
        for (int col = 0; col < 4; ++col) f.camera.extrinsics(r, col) = extr[16 * i + 4 * r + col];
      }
      f.rgb.assign(rgb.begin() + 3 * px * i, rgb.begin() + 3 * px * (i + 1));
      f.depth.assign(depth.begin() + px * i, depth.begin() + px * (i + 1));
      f.mask.assign(mask.begin() + px * i, mask.begin() + px * (i + 1));
      f.points.assign(points.begin() + 3 * px * i, points.begin() + 3 * px * (i + 1));
      d.keyframes[i].cameras.push_back(std::move(f));
    }
  }
  std::vector<hsize_t> td;
  d.dense_time = Read<double>(file, "dense/time", {kAny}, &td, path);
  const int64_t ticks = static_cast<int64_t>(td[0]);
  d.dense = ReadLowDim(file, "dense", ticks, path);
  d.keyframe_ticks = Read<int32_t>(file, "dense/keyframe_ticks", {K}, nullptr, path);
  for (size_t i = 0; i < d.keyframe_ticks.size(); ++i) {
    if (d.keyframe_ticks[i] < 0 || d.keyframe_ticks[i] >= ticks) {
      throw std::runtime_error("'" + path + "': dataset 'dense/keyframe_ticks' has " +
                               std::to_string(d.keyframe_ticks[i]) + " at row " + std::to_string(i) +
                               ", expected a dense row 0.." + std::to_string(ticks - 1));
    }
  }
  return d;
}

}  // namespace

Demo ReadDemo(const std::string& path) {
  Quiet();
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "cannot open '" + path + "' as HDF5");
  return ReadDemoFile(file, path);
}

Demo ReadDemoImage(const std::string& image, const std::string& name) {
  Quiet();
  // Without an image the core driver would open `name` on disk.
  if (image.empty()) throw std::runtime_error("cannot open '" + name + "' as HDF5: the file is empty");
  // HDF5's core driver on a copy of the image: nothing is read from or written to disk.
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "file access properties");
  Check(H5Pset_fapl_core(fapl, size_t{1} << 20, /*backing_store=*/0), "in-memory HDF5 driver");
  Check(H5Pset_file_image(fapl, const_cast<char*>(image.data()), image.size()), "'" + name + "': file image");
  Handle file(H5Fopen(name.c_str(), H5F_ACC_RDONLY, fapl), H5Fclose, "cannot open '" + name + "' as HDF5");
  return ReadDemoFile(file, name);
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
