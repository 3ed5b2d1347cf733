// Demonstrations: HDF5 round trip and PerAct's keyframe discovery against the expert's keyframes.
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>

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
      windows.push_back({arm_stop - 4, end});  // the last 200 ms of the approach are already slow
      start = end;
    }
    for (const auto& [lo, hi] : windows) {
      bool hit = false;
      for (int f : found) hit |= f >= lo && f <= hi;
      EXPECT_TRUE(hit) << "expert keyframe in ticks [" << lo << ", " << hi << "] not recovered";
    }
    for (int f : found) {
      bool inside = false;
      for (const auto& [lo, hi] : windows) inside |= f >= lo && f <= hi;
      EXPECT_TRUE(inside) << "discovered keyframe at tick " << f << " is not an expert keyframe";
    }
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace mjbench::tasks
