#include "tasks/parts/drawer_unit.h"

#include "tasks/parts/articulation.h"
#include "tasks/parts/geometry.h"

#include <cmath>

namespace mjbench::tasks::drawer {
namespace {

constexpr sim::Rgba kWood = {0.70, 0.53, 0.36, 1.0};
constexpr sim::Rgba kFront = {0.82, 0.67, 0.48, 1.0};
constexpr sim::Rgba kPlinthColor = {0.33, 0.25, 0.18, 1.0};
constexpr sim::Rgba kMetal = {0.22, 0.22, 0.25, 1.0};
constexpr sim::Rgba kBackPanel = {0.50, 0.36, 0.24, 1.0};

// Tray geometry in the drawer frame.
constexpr double kFrontThickness = 0.012;
constexpr double kTrayHalfWidth = kWidth / 2 - kWall - 0.004;  // 4 mm clear of the carcass sides
constexpr double kTrayBoard = 0.008;
constexpr double kTrayFloorZ = -kSlot / 2 + 0.004 + kTrayBoard;  // top of the floor board
constexpr double kTrayWallTopZ = 0.025;

using parts::Box;

sim::Body Carcass() {
  sim::Body frame;
  frame.name = "drawer_frame";
  const double mid_z = kPlinth + kHeight / 2;
  // The plinth is set back a little, like a toe kick.
  frame.geoms.push_back(Box({.name = "drawer_frame_plinth",
                             .half = {kDepth / 2 - 0.02, kWidth / 2 - 0.015, kPlinth / 2},
                             .pos = {0.01, 0, kPlinth / 2},
                             .rgba = kPlinthColor}));
  // Boards: bottom, two dividers and top; sides; back.
  for (int i = 0; i <= 3; ++i) {
    const double z = kPlinth + i * (kSlot + kWall) + kWall / 2;
    frame.geoms.push_back(Box({.name = "drawer_frame_board" + std::to_string(i),
                               .half = {kDepth / 2, kWidth / 2, kWall / 2},
                               .pos = {0, 0, z},
                               .rgba = kWood}));
  }
  for (int s = -1; s <= 1; s += 2) {
    frame.geoms.push_back(Box({.name = s < 0 ? "drawer_frame_right" : "drawer_frame_left",
                               .half = {kDepth / 2, kWall / 2, kHeight / 2},
                               .pos = {0, s * (kWidth / 2 - kWall / 2), mid_z},
                               .rgba = kWood}));
  }
  // The back is a darker panel set into the frame, so the cabinet reads as furniture from behind
  // too (the front camera's view).
  frame.geoms.push_back(Box({.name = "drawer_frame_back",
                             .half = {kWall / 2, kWidth / 2 - kWall, kHeight / 2 - kWall},
                             .pos = {kDepth / 2 - kWall / 2 - 0.005, 0, mid_z},
                             .rgba = kBackPanel}));
  return frame;
}

sim::Body Drawer(int level) {
  const std::string name = DrawerBody(level);
  sim::Body d;
  d.name = name;
  d.pos = sim::Vec3(-kDepth / 2, 0, SlotCentreZ(level));
  d.joints.push_back(sim::Joint{.name = DrawerJoint(level),
                                .type = sim::JointType::kSlide,
                                .axis = {-1, 0, 0},  // positive opens, towards the robot side of the base
                                .range = std::array<double, 2>{0.0, kTravel},
                                .damping = 3.0,
                                .armature = 0.01,
                                .frictionloss = 0.3});  // a drawer stays where it was left

  const double wall_half_z = (kTrayWallTopZ - (-kSlot / 2 + 0.004)) / 2;
  const double wall_z = kTrayWallTopZ - wall_half_z;
  d.geoms.push_back(Box({.name = name + "_front",
                         .half = {kFrontThickness / 2, kWidth / 2 - 0.003, kSlot / 2 + kWall / 2 - 0.002},
                         .pos = {-kFrontThickness / 2, 0, 0},
                         .rgba = kFront,
                         .mass = 0.15}));
  d.geoms.push_back(Box({.name = name + "_floor",
                         .half = {kTrayDepth / 2, kTrayHalfWidth, kTrayBoard / 2},
                         .pos = {kTrayDepth / 2, 0, kTrayFloorZ - kTrayBoard / 2},
                         .rgba = kWood,
                         .mass = 0.08}));
  for (int s = -1; s <= 1; s += 2) {
    d.geoms.push_back(Box({.name = name + (s < 0 ? "_right" : "_left"),
                           .half = {kTrayDepth / 2, kTrayBoard / 2, wall_half_z},
                           .pos = {kTrayDepth / 2, s * (kTrayHalfWidth - kTrayBoard / 2), wall_z},
                           .rgba = kWood,
                           .mass = 0.04}));
  }
  d.geoms.push_back(Box({.name = name + "_back",
                         .half = {kTrayBoard / 2, kTrayHalfWidth, wall_half_z},
                         .pos = {kTrayDepth - kTrayBoard / 2, 0, wall_z},
                         .rgba = kWood,
                         .mass = 0.04}));
  // Handle: a bar across the front on two posts; the fingers close on the bar between them. Round:
  // the pads hold it the same at any approach pitch.
  sim::Geom bar = parts::Capsule({.name = name + "_handle",
                                  .radius = 0.0065,
                                  .half_length = 0.05,
                                  .pos = {-kHandleOut, 0, 0},
                                  .quat = parts::AxisAngle(sim::Vec3::UnitX(), M_PI / 2),
                                  .rgba = kMetal,
                                  .mass = 0.02});
  // The pads pull the drawer by friction (the Panda's fingers squeeze lightly): a grippy bar.
  bar.friction = sim::Vec3(2.5, 0.005, 0.0001);
  d.geoms.push_back(bar);
  const double post_half = (kHandleOut - 0.006 - kFrontThickness) / 2;
  for (int s = -1; s <= 1; s += 2) {
    d.geoms.push_back(Box({.name = name + (s < 0 ? "_post_right" : "_post_left"),
                           .half = {post_half, 0.005, 0.005},
                           .pos = {-kFrontThickness - post_half, s * 0.04, 0},
                           .rgba = kMetal,
                           .mass = 0.01}));
  }
  return d;
}

}  // namespace

std::string DrawerBody(int level) { return std::string("drawer_") + kLevels.at(static_cast<size_t>(level)); }
std::string DrawerJoint(int level) { return std::string("drawer_joint_") + kLevels.at(static_cast<size_t>(level)); }

double SlotCentreZ(int level) { return kPlinth + kWall + level * (kSlot + kWall) + kSlot / 2; }

void AddDrawerUnit(sim::SceneBuilder& builder, sim::Body& base) {
  sim::Body frame = Carcass();
  for (int level = 0; level < 3; ++level) frame.children.push_back(Drawer(level));
  base.children.push_back(std::move(frame));
  for (int level = 0; level < 3; ++level) {
    parts::ExcludeStaticParentContact(builder, "drawer_frame", DrawerBody(level));
    // The carcass's boards keep the drawers apart, so they never touch each other; without the
    // exclusion MuJoCo tests every pair of their overlapping geoms at every step, which made the
    // cabinet's physics three times slower than the arm's.
    for (int other = level + 1; other < 3; ++other)
      builder.document().excludes.push_back({DrawerBody(level), DrawerBody(other)});
  }
}

void InitDrawerUnit(Episode& episode) {
  for (int level = 0; level < 3; ++level) episode.SetJoint(DrawerJoint(level), 0.0);
}

sim::Vec3 HandlePosition(const Episode& episode, int level) {
  const sim::Pose p = episode.BodyPose(DrawerBody(level));
  const double scale = episode.scene().BodyScale(episode.scene().BodyId(DrawerBody(level)));
  return p.position + p.orientation * sim::Vec3(-scale * kHandleOut, 0, 0);
}

double Travel(const Episode& episode) {
  return episode.scene().BodyScale(episode.scene().BodyId("drawer_frame")) * kTravel;
}

sim::Vec3 OpenDirection(const Episode& episode) { return episode.base().orientation * sim::Vec3(-1, 0, 0); }

sim::Quat HandleGrasp(const Episode& episode, int level) {
  const double pitch = level == 2 ? 0.35 : 0.0;  // tool z tilted down by this much
  const sim::Vec3 in = -OpenDirection(episode);
  Eigen::Matrix3d r;
  r.col(2) = std::cos(pitch) * in - std::sin(pitch) * sim::Vec3::UnitZ();
  r.col(1) = -std::sin(pitch) * in - std::cos(pitch) * sim::Vec3::UnitZ();
  r.col(0) = r.col(1).cross(r.col(2));
  return sim::Quat(r).normalized();
}

Volume TrayVolume(int level) {
  const double inner_depth = kTrayDepth - kTrayBoard;
  const double bottom = kTrayFloorZ - 0.002;
  const double top = kTrayWallTopZ + 0.002;
  return {DrawerBody(level), sim::Vec3(inner_depth / 2, 0, (bottom + top) / 2),
          sim::Vec3(inner_depth / 2, kTrayHalfWidth - kTrayBoard, (top - bottom) / 2)};
}

sim::Vec3 TrayPoint(double x, double y) { return sim::Vec3(x, y, kTrayFloorZ); }

std::vector<planner::KeyframeAction> PullOpen(const Episode& episode, int level, double distance) {
  const sim::Vec3 handle = HandlePosition(episode, level);
  const sim::Vec3 out = OpenDirection(episode);
  const sim::Quat grasp = HandleGrasp(episode, level);
  return {
      Keyframe(handle - 0.10 * (grasp * sim::Vec3::UnitZ()), grasp, true),  // in front of the handle
      Keyframe(handle, grasp, true, true),                                  // fingers around the bar
      Keyframe(handle, grasp, false, true),                                 // close on the bar
      Keyframe(handle + distance * out, grasp, false, true),                // pull along the drawer's axis
  };
}

}  // namespace mjbench::tasks::drawer
