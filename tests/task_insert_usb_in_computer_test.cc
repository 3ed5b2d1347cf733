// insert_usb_in_computer: the plug counts inside the port's sensor and not just outside it (along
// the port and across it), and not stopped on the computer's face 3 mm off the port; pushed in
// aimed 1 mm below the port or 2 mm to either side it stops on the face and does not count;
// held at the mouth it does not count, pushed in it does.
#include <gtest/gtest.h>

#include "tasks/registry.h"
#include "tasks/task_world.h"
#include "tests/task_test_util.h"

namespace mjbench::tasks {
namespace {

// The layout, in the task base's frame (tasks/insert_usb_in_computer.cc): the computer's face,
// the port's axis, the opening's half sizes, where the sensor starts inside the mouth and where
// the port ends; the stick's plug and body lengths and the plug's half sizes.
constexpr double kFaceX = 0.06, kPortY = 0.0, kPortZ = 0.07;
constexpr double kPortHalfWidth = 0.00625, kPortHalfHeight = 0.00256;
constexpr double kSensorFrom = 0.006, kPortDepth = 0.014;
constexpr double kPlugLength = 0.012, kBodyHalfLength = 0.025;
constexpr double kPlugHalfWidth = 0.006, kPlugHalfThickness = 0.00225;

// The stick placed level, its plug's front `depth` past the computer's face and its axis
// (dy, dz) off the port's, without stepping the physics.
bool SolvedAt(TaskWorld& world, double depth, double dy = 0.0, double dz = 0.0) {
  Episode& e = world.episode();
  const sim::Vec3 at(kFaceX + depth - kPlugLength - kBodyHalfLength, kPortY + dy, kPortZ + dz);
  e.PlaceFree("usb", e.ToWorld(at), e.base().orientation);
  world.sim().Forward();
  ConditionPtr c = world.task().Success(e);
  c->Reset(world.sim());
  return c->Met(world.sim());
}

// How far the plug's front is past the computer's face (m).
double PlugPastFace(const Episode& e) {
  const sim::Pose tip = e.BodyPose("usb_tip");
  return (e.base().orientation.conjugate() * (tip.position - e.base().position)).x() + kPlugLength / 2 - kFaceX;
}

TEST(InsertUsbInComputerTest, PlugDetectedInThePortsSensorAndNotJustOutside) {
  TaskWorld world(MakeTask("insert_usb_in_computer"));
  world.Reset(0, EpisodeSeed("insert_usb_in_computer", Split::kTest, 2));
  const double eps = 0.0005;
  // Along the port: from the plug's front 6 mm in (the sensor's near face) to all of it in.
  EXPECT_FALSE(SolvedAt(world, kSensorFrom - eps));
  EXPECT_TRUE(SolvedAt(world, kSensorFrom + eps));
  EXPECT_TRUE(SolvedAt(world, kPlugLength));
  // The plug's back is past the port's end: out of the sensor on the far side.
  EXPECT_TRUE(SolvedAt(world, kPortDepth + kPlugLength - eps));
  EXPECT_FALSE(SolvedAt(world, kPortDepth + kPlugLength + eps));
  // Across it, 10 mm in: the plug overlaps the sensor (the channel inside the opening) while its
  // axis is less than the two half sizes off the port's.
  const double across = kPortHalfWidth + kPlugHalfWidth, up = kPortHalfHeight + kPlugHalfThickness;
  for (double side : {-1.0, 1.0}) {
    EXPECT_TRUE(SolvedAt(world, 0.01, side * (across - eps), 0.0));
    EXPECT_FALSE(SolvedAt(world, 0.01, side * (across + eps), 0.0));
    EXPECT_TRUE(SolvedAt(world, 0.01, 0.0, side * (up - eps)));
    EXPECT_FALSE(SolvedAt(world, 0.01, 0.0, side * (up + eps)));
  }
  // A plug 3 mm off the port stops with its front on the computer's face: not detected.
  EXPECT_FALSE(SolvedAt(world, 0.0, 0.003, 0.0));
  EXPECT_FALSE(SolvedAt(world, 0.0, 0.0, 0.003));
  EXPECT_FALSE(SolvedAt(world, 0.0, 0.0, -0.003));
}

// The expert's keyframes with the last three (lined up, at the mouth, in) moved by (dy, dz) in
// the task base's frame.
std::vector<planner::KeyframeAction> AimedOff(const Episode& e, double dy, double dz) {
  std::vector<planner::KeyframeAction> keys = e.task().Expert(e);
  for (size_t k = 3; k < keys.size(); ++k) keys[k].position += e.base().orientation * sim::Vec3(0, dy, dz);
  return keys;
}

TEST(InsertUsbInComputerTest, PushedInOffThePortItStopsOnTheFaceAndDoesNotCount) {
  TaskWorld world(MakeTask("insert_usb_in_computer"));
  const uint64_t seed = EpisodeSeed("insert_usb_in_computer", Split::kTest, 1);
  for (const sim::Vec3& off : {sim::Vec3(0, 0, -0.001), sim::Vec3(0, 0.002, 0), sim::Vec3(0, -0.002, 0)}) {
    world.Reset(0, seed);
    const std::vector<planner::KeyframeAction> keys = AimedOff(world.episode(), off.y(), off.z());
    ASSERT_EQ(keys.size(), 6u);
    EXPECT_FALSE(RunKeys(world, keys)) << "aimed " << off.transpose() * 1e3 << " mm off";
    // Pushed against the face, the plug got no further than its surface.
    EXPECT_LT(PlugPastFace(world.episode()), 0.001) << "aimed " << off.transpose() * 1e3 << " mm off";
  }
}

TEST(InsertUsbInComputerTest, HeldAtTheMouthDoesNotCountPushedInItDoes) {
  TaskWorld world(MakeTask("insert_usb_in_computer"));
  world.Reset(0, EpisodeSeed("insert_usb_in_computer", Split::kTest, 4));
  const std::vector<planner::KeyframeAction> keys = world.task().Expert(world.episode());
  ASSERT_EQ(keys.size(), 6u);
  EXPECT_FALSE(RunKeys(world, {keys.begin(), keys.end() - 1}));
  EXPECT_LT(PlugPastFace(world.episode()), 0.0);
  EXPECT_TRUE(RunKeys(world, {keys.back()}));
  EXPECT_GT(PlugPastFace(world.episode()), kSensorFrom - 0.001);  // solved as its front passed 6 mm
}

}  // namespace
}  // namespace mjbench::tasks
