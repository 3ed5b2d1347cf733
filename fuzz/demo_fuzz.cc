// libFuzzer target: the demo reader's checks (tasks::ReadDemoImage) on well-formed HDF5 files of
// every shape. The input does not hold the file's bytes: it describes a demo file (K actions, the
// cameras and their image sizes, the dense rows), and then, dataset by dataset and attribute by
// attribute, keeps it as the format says, drops it, or gives it another element type, rank or
// dimension, and fills keyframe ticks and scalars with its own values. The file is made with HDF5
// in memory and read back. This reaches every check of the reader without depending on HDF5's own
// decoder, which fuzzing raw bytes (demo_image_fuzz.cc) mostly exercises, and where libhdf5 1.10
// itself reads out of bounds. A malformed demo must give std::runtime_error; any other exception,
// a crash or a sanitizer report is a bug, and so is a demo that reads but breaks the format's
// promises.
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <fuzzer/FuzzedDataProvider.h>

#include "tasks/demo.h"

namespace {

struct Type {
  hid_t id;
  size_t size;
};

// The element types a dataset may get: the format's four and their neighbours.
Type PickType(FuzzedDataProvider& in, hid_t format_type) {
  const Type types[] = {{H5T_NATIVE_DOUBLE, 8}, {H5T_NATIVE_FLOAT, 4}, {H5T_NATIVE_INT32, 4}, {H5T_NATIVE_UINT8, 1},
                        {H5T_NATIVE_UINT32, 4}, {H5T_NATIVE_INT8, 1},  {H5T_NATIVE_INT64, 8}, {H5T_NATIVE_UINT16, 2}};
  const size_t i = in.ConsumeIntegralInRange<size_t>(0, 2 * std::size(types) - 1);
  if (i >= std::size(types)) return {format_type, H5Tget_size(format_type)};  // mostly the right one
  return types[i];
}

// A dataset of the format with its expected `dims`, possibly altered; its elements are drawn from
// the input (0 when it runs out), at most 1 << 16 of them.
void Dataset(FuzzedDataProvider& in, hid_t file, const std::string& name, hid_t format_type,
             std::vector<hsize_t> dims) {
  const int edit = in.ConsumeIntegralInRange<int>(0, 15);
  if (edit == 0) return;  // missing
  if (edit == 1) dims.push_back(in.ConsumeIntegralInRange<hsize_t>(0, 3));
  if (edit == 2 && !dims.empty()) dims.pop_back();
  if (edit >= 3 && edit <= 5 && !dims.empty()) {
    dims[in.ConsumeIntegralInRange<size_t>(0, dims.size() - 1)] = in.ConsumeIntegralInRange<hsize_t>(0, 9);
  }
  const Type type = edit == 6 ? PickType(in, format_type) : Type{format_type, H5Tget_size(format_type)};
  size_t n = 1;
  for (hsize_t d : dims) n *= d;
  if (n > (1 << 16)) return;
  std::vector<char> data(n * type.size, 0);
  const std::vector<uint8_t> bytes = in.ConsumeBytes<uint8_t>(in.ConsumeIntegralInRange<size_t>(0, data.size()));
  std::copy(bytes.begin(), bytes.end(), data.begin());
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t set = H5Dcreate2(file, name.c_str(), type.id, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set >= 0 && n > 0) H5Dwrite(set, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  if (set >= 0) H5Dclose(set);
  H5Sclose(space);
}

// A string attribute holding `values` (or, sometimes, a number or nothing).
void Strings(FuzzedDataProvider& in, hid_t loc, const std::string& name, std::vector<std::string> values) {
  const int edit = in.ConsumeIntegralInRange<int>(0, 9);
  if (edit == 0) return;
  if (edit == 1) {
    const double v = in.ConsumeFloatingPoint<double>();
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate2(loc, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
    if (attr >= 0) {
      H5Awrite(attr, H5T_NATIVE_DOUBLE, &v);
      H5Aclose(attr);
    }
    H5Sclose(space);
    return;
  }
  if (edit == 2) values.push_back(in.ConsumeRandomLengthString(16));
  if (edit == 3 && !values.empty()) values.pop_back();
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  const hsize_t n = values.size();
  const hid_t space = edit == 4 && n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr);
  const hid_t attr = H5Acreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  std::vector<const char*> p;
  for (const std::string& v : values) p.push_back(v.c_str());
  if (attr >= 0 && n > 0) H5Awrite(attr, type, p.data());
  if (attr >= 0) H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

// A numeric attribute: one value of the format's type, or several, or another type.
void Number(FuzzedDataProvider& in, hid_t loc, const std::string& name, hid_t format_type) {
  const int edit = in.ConsumeIntegralInRange<int>(0, 9);
  if (edit == 0) return;
  const Type type = edit == 1 ? PickType(in, format_type) : Type{format_type, H5Tget_size(format_type)};
  const hsize_t n = edit == 2 ? in.ConsumeIntegralInRange<hsize_t>(0, 4) : 1;
  std::vector<char> data(n * type.size, 0);
  const std::vector<uint8_t> bytes = in.ConsumeBytes<uint8_t>(data.size());
  std::copy(bytes.begin(), bytes.end(), data.begin());
  const hid_t space = edit == 2 ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(loc, name.c_str(), type.id, space, H5P_DEFAULT, H5P_DEFAULT);
  if (attr >= 0 && n > 0) H5Awrite(attr, type.id, data.data());
  if (attr >= 0) H5Aclose(attr);
  H5Sclose(space);
}

void LowDim(FuzzedDataProvider& in, hid_t file, const std::string& group, hsize_t rows, hsize_t dof) {
  const hid_t g = H5Gcreate2(file, (group + "/low_dim").c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const std::string p = group + "/low_dim/";
  Dataset(in, file, p + "joint_positions", H5T_NATIVE_DOUBLE, {rows, dof});
  Dataset(in, file, p + "joint_velocities", H5T_NATIVE_DOUBLE, {rows, dof});
  Dataset(in, file, p + "gripper_pose", H5T_NATIVE_DOUBLE, {rows, 7});
  Dataset(in, file, p + "gripper_open", H5T_NATIVE_DOUBLE, {rows});
  Dataset(in, file, p + "finger_positions", H5T_NATIVE_DOUBLE, {rows, 2});
  if (g >= 0) H5Gclose(g);
}

// The file's bytes (an HDF5 image made in memory), "" if HDF5 refused to make it.
std::string MakeFile(FuzzedDataProvider& in) {
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fapl_core(fapl, 1 << 16, /*backing_store=*/0);
  const hid_t file = H5Fcreate("fuzz-make.h5", H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file < 0) return "";
  const hsize_t k = in.ConsumeIntegralInRange<hsize_t>(0, 3), frames = k + 1;
  const hsize_t dof = in.ConsumeIntegralInRange<hsize_t>(0, 8), ticks = in.ConsumeIntegralInRange<hsize_t>(0, 8);
  Strings(in, file, "task", {"reach_target"});
  Strings(in, file, "split", {"train"});
  Number(in, file, "variation", H5T_NATIVE_INT);
  Number(in, file, "seed", H5T_NATIVE_UINT64);
  Strings(in, file, "instructions", {"reach the red target"});
  Dataset(in, file, "actions", H5T_NATIVE_DOUBLE, {k, 9});
  const hid_t kf = H5Gcreate2(file, "keyframes", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  Dataset(in, file, "keyframes/time", H5T_NATIVE_DOUBLE, {frames});
  LowDim(in, file, "keyframes", frames, dof);
  std::vector<std::string> cameras;
  const int camera_count = in.ConsumeIntegralInRange<int>(0, 2);
  for (int c = 0; c < camera_count; ++c) {
    const std::string name = c == 0 ? "front" : "wrist";
    cameras.push_back(name);
    const hsize_t h = in.ConsumeIntegralInRange<hsize_t>(1, 4), w = in.ConsumeIntegralInRange<hsize_t>(1, 4);
    const std::string p = "keyframes/" + name + "/";
    const hid_t g = H5Gcreate2(file, p.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    Dataset(in, file, p + "rgb", H5T_NATIVE_UINT8, {frames, h, w, 3});
    Dataset(in, file, p + "depth", H5T_NATIVE_FLOAT, {frames, h, w});
    Dataset(in, file, p + "mask", H5T_NATIVE_INT32, {frames, h, w});
    Dataset(in, file, p + "points", H5T_NATIVE_FLOAT, {frames, h, w, 3});
    Dataset(in, file, p + "intrinsics", H5T_NATIVE_DOUBLE, {frames, 3, 3});
    Dataset(in, file, p + "extrinsics", H5T_NATIVE_DOUBLE, {frames, 4, 4});
    if (g >= 0) {
      Number(in, g, "near", H5T_NATIVE_DOUBLE);
      Number(in, g, "far", H5T_NATIVE_DOUBLE);
      Number(in, g, "fovy_deg", H5T_NATIVE_DOUBLE);
      H5Gclose(g);
    }
  }
  if (kf >= 0) {
    Strings(in, kf, "cameras", cameras);
    H5Gclose(kf);
  }
  const hid_t dense = H5Gcreate2(file, "dense", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  Dataset(in, file, "dense/time", H5T_NATIVE_DOUBLE, {ticks});
  LowDim(in, file, "dense", ticks, dof);
  Dataset(in, file, "dense/keyframe_ticks", H5T_NATIVE_INT32, {k});
  if (dense >= 0) H5Gclose(dense);
  std::string image;
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) >= 0) {
    const ssize_t size = H5Fget_file_image(file, nullptr, 0);
    if (size > 0) {
      image.resize(static_cast<size_t>(size));
      if (H5Fget_file_image(file, image.data(), image.size()) != size) image.clear();
    }
  }
  H5Fclose(file);
  return image;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const std::string image = MakeFile(in);
  if (image.empty()) return 0;
  try {
    const mjbench::tasks::Demo demo = mjbench::tasks::ReadDemoImage(image, "fuzz.h5");
    // What a read demo promises (tasks/demo.h): K actions, K+1 keyframes, every frame's images
    // sized by its camera, keyframe ticks inside the dense trajectory.
    if (demo.keyframes.size() != demo.actions.size() + 1) __builtin_trap();
    if (demo.keyframe_ticks.size() != demo.actions.size()) __builtin_trap();
    for (const int tick : demo.keyframe_ticks) {
      if (tick < 0 || static_cast<size_t>(tick) >= demo.dense.size()) __builtin_trap();
    }
    for (const mjbench::sim::Observation& o : demo.keyframes) {
      for (const mjbench::sim::CameraFrame& f : o.cameras) {
        const size_t px = static_cast<size_t>(f.camera.width) * static_cast<size_t>(f.camera.height);
        if (f.rgb.size() != 3 * px || f.depth.size() != px || f.mask.size() != px || f.points.size() != 3 * px) {
          __builtin_trap();
        }
      }
    }
  } catch (const std::runtime_error&) {
  }
  return 0;
}
