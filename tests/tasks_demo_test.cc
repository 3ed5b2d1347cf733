// Demonstrations: HDF5 round trip and PerAct's keyframe discovery against the expert's keyframes.
#include <hdf5.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>

#include "sim/renderer.h"
#include "tasks/demo.h"
#include "tasks/registry.h"

namespace mjbench::tasks {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("mjbench_" + std::to_string(::getpid()) + "_" + name)).string();
}

TEST(DemoTest, WriteReadRoundTrip) {
  TaskWorld world(MakeTask("reach_target"));
  sim::Renderer renderer(world.scene());
  Demo demo;
  const uint64_t seed = EpisodeSeed("reach_target", Split::kTrain, 0);
  ASSERT_TRUE(RecordExpertDemo(world, renderer, 4, seed, Split::kTrain, &demo).success);
  const std::string path = TempPath("roundtrip.h5");
  WriteDemo(path, demo);
  const Demo back = ReadDemo(path);
  std::filesystem::remove(path);

  EXPECT_EQ(back.task, "reach_target");
  EXPECT_EQ(back.split, "train");
  EXPECT_EQ(back.variation, 4);
  EXPECT_EQ(back.seed, demo.seed);
  EXPECT_EQ(back.instructions, demo.instructions);
  ASSERT_EQ(back.actions.size(), demo.actions.size());
  for (size_t i = 0; i < demo.actions.size(); ++i) EXPECT_EQ(back.actions[i].ToVector(), demo.actions[i].ToVector());
  ASSERT_EQ(back.keyframes.size(), demo.keyframes.size());
  for (size_t k = 0; k < demo.keyframes.size(); ++k) {
    ASSERT_EQ(back.keyframes[k].cameras.size(), 4u);
    for (size_t c = 0; c < 4; ++c) {
      const sim::CameraFrame& a = demo.keyframes[k].cameras[c];
      const sim::CameraFrame& b = back.keyframes[k].cameras[c];
      EXPECT_EQ(a.camera.name, b.camera.name);
      EXPECT_EQ(a.rgb, b.rgb);
      EXPECT_EQ(a.depth, b.depth);
      EXPECT_EQ(a.mask, b.mask);
      EXPECT_EQ(std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(float)), 0);
      EXPECT_EQ(a.camera.extrinsics, b.camera.extrinsics);
      EXPECT_EQ(a.camera.fx, b.camera.fx);
      EXPECT_EQ(a.camera.near, b.camera.near);
    }
    EXPECT_EQ(back.keyframes[k].low_dim.joint_positions, demo.keyframes[k].low_dim.joint_positions);
  }
  ASSERT_EQ(back.dense.size(), demo.dense.size());
  for (size_t i = 0; i < demo.dense.size(); ++i) {
    EXPECT_EQ(back.dense[i].joint_velocities, demo.dense[i].joint_velocities);
    EXPECT_EQ(back.dense[i].gripper_open, demo.dense[i].gripper_open);
    EXPECT_EQ(back.dense[i].gripper_position, demo.dense[i].gripper_position);
  }
  EXPECT_EQ(back.keyframe_ticks, demo.keyframe_ticks);
}

TEST(DemoTest, CorruptFilesAreClearErrors) {
  const std::string path = TempPath("corrupt.h5");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::fputs("not an hdf5 file", f);
  std::fclose(f);
  try {
    ReadDemo(path);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  std::filesystem::remove(path);
}

// A reach_target demo with the front camera only, written once for the tests below.
const std::string& SmallDemoFile() {
  static const std::string path = [] {
    TaskWorld world(MakeTask("reach_target"));
    sim::RenderOptions front;
    front.cameras = {"front"};
    sim::Renderer renderer(world.scene(), front);
    Demo demo;
    const uint64_t seed = EpisodeSeed("reach_target", Split::kTrain, 0);
    EXPECT_TRUE(RecordExpertDemo(world, renderer, 0, seed, Split::kTrain, &demo).success);
    const std::string p = TempPath("small.h5");
    WriteDemo(p, demo);
    return p;
  }();
  return path;
}

// A copy of the small demo with one dataset replaced by one of another shape or type (zeros).
std::string WithDataset(const std::string& name, const std::string& dataset, hid_t type,
                        const std::vector<hsize_t>& dims) {
  const std::string path = TempPath(name + ".h5");
  std::filesystem::copy_file(SmallDemoFile(), path, std::filesystem::copy_options::overwrite_existing);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(file, 0);
  EXPECT_GE(H5Ldelete(file, dataset.c_str(), H5P_DEFAULT), 0) << dataset;
  size_t n = 1;
  for (hsize_t d : dims) n *= d;
  const std::vector<char> zeros(n * H5Tget_size(type), 0);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t set = H5Dcreate2(file, dataset.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(set, 0) << dataset;
  if (n > 0) {
    EXPECT_GE(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, zeros.data()), 0);
  }
  H5Dclose(set);
  H5Sclose(space);
  H5Fclose(file);
  return path;
}

// ReadDemo throws one line naming the file and `fragments`.
void ExpectReadError(const std::string& path, const std::vector<std::string>& fragments) {
  try {
    ReadDemo(path);
    ADD_FAILURE() << path << " was read";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    for (const std::string& f : fragments) EXPECT_NE(what.find(f), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  std::filesystem::remove(path);
}

// The in-memory reader (the fuzz target's entry point, fuzz/demo_fuzz.cc) is ReadDemo's code on a
// file image: the same demo, errors naming the given name, and an empty image never opens a file.
TEST(DemoTest, FileImageReadsLikeTheFile) {
  const Demo file = ReadDemo(SmallDemoFile());
  std::ifstream in(SmallDemoFile(), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Demo image = ReadDemoImage(bytes, "memory.h5");
  EXPECT_EQ(image.task, file.task);
  EXPECT_EQ(image.seed, file.seed);
  EXPECT_EQ(image.instructions, file.instructions);
  ASSERT_EQ(image.keyframes.size(), file.keyframes.size());
  ASSERT_EQ(image.keyframes[0].cameras.size(), file.keyframes[0].cameras.size());
  EXPECT_EQ(image.keyframes[0].cameras[0].rgb, file.keyframes[0].cameras[0].rgb);
  EXPECT_EQ(image.keyframe_ticks, file.keyframe_ticks);
  for (const std::string& bad : {std::string(), bytes.substr(0, bytes.size() / 2), std::string("not hdf5")}) {
    try {
      ReadDemoImage(bad, SmallDemoFile());  // a name that exists on disk: it must not be opened
      ADD_FAILURE() << "read an image of " << bad.size() << " bytes";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(SmallDemoFile()), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
}

// Every dataset is checked before it is read: one with another shape used to be read past the end
// of the buffers sized from the others (ASan: heap-buffer-overflow), or copied in part.
TEST(DemoTest, DatasetsOfAnotherShapeOrTypeAreClearErrors) {
  const Demo good = ReadDemo(SmallDemoFile());
  const hsize_t frames = good.keyframes.size(), k = good.actions.size(), ticks = good.dense.size();
  const hsize_t h = good.keyframes[0].cameras.at(0).camera.height, w = good.keyframes[0].cameras[0].camera.width;
  const hsize_t dof = good.dense[0].joint_positions.size();
  ASSERT_GT(k, 0u);
  auto shape = [](std::vector<hsize_t> d) {
    std::string s = "[";
    for (size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
    return s + "]";
  };
  struct Case {
    std::string dataset;
    hid_t type;
    std::vector<hsize_t> dims;
    std::string expected;  // what the error says was expected
  };
  const std::string hw = std::to_string(h) + ", " + std::to_string(w);
  const std::string f = std::to_string(frames);
  const std::vector<Case> cases = {
      {"keyframes/front/depth", H5T_NATIVE_FLOAT, {frames, h / 2, w}, "[" + f + ", " + hw + "]"},
      {"keyframes/front/depth", H5T_NATIVE_FLOAT, {frames, h * w}, "[" + f + ", " + hw + "]"},
      {"keyframes/front/mask", H5T_NATIVE_INT32, {frames - 1, h, w}, "[" + f + ", " + hw + "]"},
      {"keyframes/front/points", H5T_NATIVE_FLOAT, {frames, h, w, 2}, "[" + f + ", " + hw + ", 3]"},
      {"keyframes/front/rgb", H5T_NATIVE_UINT8, {frames, h, w}, "[" + f + ", n, n, 3]"},
      {"keyframes/front/intrinsics", H5T_NATIVE_DOUBLE, {frames, 3}, "[" + f + ", 3, 3]"},
      {"keyframes/front/extrinsics", H5T_NATIVE_DOUBLE, {1, 4, 4}, "[" + f + ", 4, 4]"},
      {"keyframes/time", H5T_NATIVE_DOUBLE, {frames + 1}, "[" + f + "]"},
      {"keyframes/low_dim/gripper_pose", H5T_NATIVE_DOUBLE, {frames, 6}, "[" + f + ", 7]"},
      {"keyframes/low_dim/joint_velocities",
       H5T_NATIVE_DOUBLE,
       {frames, dof - 1},
       "[" + f + ", " + std::to_string(dof) + "]"},
      {"dense/low_dim/finger_positions", H5T_NATIVE_DOUBLE, {ticks, 1}, "[" + std::to_string(ticks) + ", 2]"},
      {"dense/low_dim/gripper_open", H5T_NATIVE_DOUBLE, {ticks - 1}, "[" + std::to_string(ticks) + "]"},
      {"dense/keyframe_ticks", H5T_NATIVE_INT, {k + 1}, "[" + std::to_string(k) + "]"},
      {"actions", H5T_NATIVE_DOUBLE, {k, 8}, "[n, 9]"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.dataset + " " + shape(c.dims));
    ExpectReadError(WithDataset("shape" + std::to_string(i), c.dataset, c.type, c.dims),
                    {"dataset '" + c.dataset + "'", "has shape " + shape(c.dims), "expected " + c.expected});
  }
  // Another element type: named with the expected one, never converted or read into a buffer of
  // another element size.
  ExpectReadError(WithDataset("type_depth", "keyframes/front/depth", H5T_NATIVE_INT32, {frames, h, w}),
                  {"dataset 'keyframes/front/depth'", "has type int32, expected float32"});
  ExpectReadError(WithDataset("type_rgb", "keyframes/front/rgb", H5T_NATIVE_UINT16, {frames, h, w, 3}),
                  {"dataset 'keyframes/front/rgb'", "has type uint16, expected uint8"});
  ExpectReadError(WithDataset("type_ticks", "dense/keyframe_ticks", H5T_NATIVE_DOUBLE, {k}),
                  {"dataset 'dense/keyframe_ticks'", "has type float64, expected int32"});
  // An action whose quaternion is zero (found by fuzz/demo_fuzz.cc: planner's InvalidActionError
  // escaped the reader without the file's name).
  ExpectReadError(WithDataset("zero_quaternion", "actions", H5T_NATIVE_DOUBLE, {k, 9}),
                  {"dataset 'actions' row 0", "quaternion (0, 0, 0, 0)"});
  // A keyframe tick outside the dense rows.
  {
    const std::string path = TempPath("tick_range.h5");
    std::filesystem::copy_file(SmallDemoFile(), path, std::filesystem::copy_options::overwrite_existing);
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t set = H5Dopen2(file, "dense/keyframe_ticks", H5P_DEFAULT);
    std::vector<int> bad(k, static_cast<int>(ticks));
    ASSERT_GE(H5Dwrite(set, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, bad.data()), 0);
    H5Dclose(set);
    H5Fclose(file);
    ExpectReadError(path, {"dataset 'dense/keyframe_ticks'", "expected a dense row 0.." + std::to_string(ticks - 1)});
  }
  // An attribute with more values than the one it must hold (read into a single double before).
  {
    const std::string path = TempPath("near.h5");
    std::filesystem::copy_file(SmallDemoFile(), path, std::filesystem::copy_options::overwrite_existing);
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t group = H5Gopen2(file, "keyframes/front", H5P_DEFAULT);
    ASSERT_GE(H5Adelete(group, "near"), 0);
    const hsize_t n = 64;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t attr = H5Acreate2(group, "near", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
    const std::vector<double> values(n, 0.01);
    ASSERT_GE(H5Awrite(attr, H5T_NATIVE_DOUBLE, values.data()), 0);
    H5Aclose(attr);
    H5Sclose(space);
    H5Gclose(group);
    H5Fclose(file);
    ExpectReadError(path, {"attribute 'keyframes/front/near'", "holds 64 values, expected 1"});
  }
}

// Write errors are errors: a full disk (here the file size limit) is a std::runtime_error naming
// the file, neither the demo nor its temporary file is left behind, and the process goes on (an
// HDF5 file whose close failed used to crash it at exit).
TEST(DemoTest, WriteFailuresNameTheFileAndLeaveNothing) {
  const Demo demo = ReadDemo(SmallDemoFile());
  const std::string path = TempPath("full.h5");
  std::filesystem::remove(path);
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  struct sigaction ignore {
  }, previous{};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGXFSZ, &ignore, &previous);  // a write past the limit then fails with EFBIG
  rlimit small = saved;
  small.rlim_cur = 16 * 1024;  // the demo's images alone are larger
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string what;
  try {
    WriteDemo(path, demo);
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::sigaction(SIGXFSZ, &previous, nullptr);
  ASSERT_FALSE(what.empty()) << "WriteDemo succeeded past the file size limit";
  EXPECT_NE(what.find("cannot write " + path + ".tmp: File too large"), std::string::npos) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

  // A folder in the way is not replaced by the rename.
  const std::string folder = TempPath("folder.h5");
  std::filesystem::create_directories(folder);
  try {
    WriteDemo(folder, demo);
    ADD_FAILURE() << "wrote over a folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(folder + ": Is a directory"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(std::filesystem::is_directory(folder));
  std::filesystem::remove_all(folder);
}

// The expert's keyframes of every registered task are found again by PerAct's heuristic on the
// dense trajectory. An expert keyframe is the arm coming to rest at its pose and, when the
// gripper changes there, the fingers moving afterwards: the heuristic marks the arm stopping
// and/or the gripper state flipping, so a discovered keyframe matches an expert keyframe when it
// falls in that window (from four ticks, 200 ms, before the arm stops to the action's end: the
// heuristic's 0.1 rad/s threshold is met while the arm settles onto the pose).
TEST(DemoTest, KeyframeDiscoveryRecoversTheExpertKeyframes) {
  int checked = 0;
  for (const std::string& name : TaskNames()) {
    SCOPED_TRACE(name);
    TaskWorld world(MakeTask(name));
    sim::RenderOptions no_images;
    no_images.cameras = {"front"};
    sim::Renderer renderer(world.scene(), no_images);
    Demo demo;
    const uint64_t seed = EpisodeSeed(name, Split::kTrain, 1);
    if (!RecordExpertDemo(world, renderer, VariationForSeed(seed, world.task().variation_count()), seed, Split::kTrain,
                          &demo)
             .success) {
      ADD_FAILURE() << "the expert failed";
      continue;
    }
    const std::vector<int> found = DiscoverKeyframes(demo.dense);
    std::vector<std::pair<int, int>> windows;
    int start = 0;
    for (int end : demo.keyframe_ticks) {
      // The gripper acts after the arm settles: the arm stopped just before the fingers moved.
      int arm_stop = end;
      const double f0 = demo.dense[start].finger_positions[0];
      for (int i = start + 1; i <= end; ++i) {
        if (std::abs(demo.dense[i].finger_positions[0] - f0) > 2e-4) {
          arm_stop = i - 1;
          break;
        }
      }
      // When the next keyframe begins by moving the gripper where this one stopped, the heuristic
      // marks the tick the gripper's state flips, one after the arm came to rest, at the same pose
      // (its test for a stop wants the gripper state unchanged on both sides): with servos that
      // arrive on time, the arm is still only from the action's last tick.
      const bool gripper_flips_next = end + 1 < static_cast<int>(demo.dense.size()) &&
                                      demo.dense[end + 1].gripper_open != demo.dense[end].gripper_open;
      // The last 200 ms of the approach are already slow.
      windows.push_back({arm_stop - 4, gripper_flips_next ? end + 1 : end});
      start = end;
    }
    for (const auto& [lo, hi] : windows) {
      bool hit = false;
      for (int f : found) hit |= f >= lo && f <= hi;
      EXPECT_TRUE(hit) << "expert keyframe in ticks [" << lo << ", " << hi << "] not recovered";
    }
    // The heuristic may also mark one pause of the arm inside a planned path (a corner of the path
    // taken slower than 0.1 rad/s; it happens in stack_blocks with clang's numerics), not more.
    std::vector<int> extra;
    for (int f : found) {
      bool inside = false;
      for (const auto& [lo, hi] : windows) inside |= f >= lo && f <= hi;
      if (!inside) extra.push_back(f);
    }
    EXPECT_LE(extra.size(), 1u) << "discovered keyframes at ticks " << ::testing::PrintToString(extra)
                                << " are not expert keyframes";
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace mjbench::tasks
