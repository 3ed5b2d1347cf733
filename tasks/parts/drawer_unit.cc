#include "tasks/parts/drawer_unit.h"

#include <cmath>

#include "tasks/parts/articulation.h"
#include "tasks/parts/geometry.h"

namespace mjbench::tasks::drawer {
namespace {

// RLBench's colours: the frame, the drawers, the handle bar, its posts and the legs.
constexpr sim::Rgba kFrameColor = {0.72, 0.624, 0.48, 1.0};
constexpr sim::Rgba kDrawerColor = {0.86, 0.812, 0.74, 1.0};
constexpr sim::Rgba kHandleColor = {0.7, 0.7, 0.7, 1.0};
constexpr sim::Rgba kPostColor = {0.85, 0.85, 0.85, 1.0};
constexpr sim::Rgba kLegColor = {0.8, 0.8, 0.8, 1.0};

// The carcass (frame body frame: the cabinet centre on the table, the task base's axes).
constexpr double kHalf = 0.1875;                                  // half the outer size, every way
constexpr double kBoard = 0.0075;                                 // board thickness
constexpr double kCarcassBottom = 0.089;                          // underside, above the table
constexpr double kCarcassMidZ = kCarcassBottom + kHalf + 0.0005;  // 0.2775, the file's frame centre
constexpr double kBackY = -0.1856;                                // back board centre (the front, +y, is open)
constexpr double kLegX = 0.1785, kLegY = 0.1844, kLegRadius = 0.0075;

// A drawer (drawer body frame: the task base's axes; its origin 0.023 m to +y of the cabinet
// centre, at the drawer's mid height, as RLBench's drawer shapes).
constexpr double kDrawerOffsetY = 0.023;
constexpr std::array<double, 3> kDrawerZ = {0.15887, 0.2789, 0.399};  // above the table
constexpr double kPanel = 0.0071;                                     // drawer boards
constexpr double kPanelHalfZ = 0.0588;                                // half the drawer's height (0.1176 m)
constexpr double kInnerHalfX = 0.178;                                 // front and back panels, half width
constexpr double kSideX = 0.18;                                       // side panels' centre
constexpr double kFrontY = 0.1633;                                    // front panel centre
constexpr double kBackPanelY = -0.1862;                               // back panel centre
constexpr double kTrayMidY = -0.0122;                                 // floor and sides, centre along y
constexpr double kTrayHalfY = 0.178;                                  // floor and sides, half length along y
constexpr double kFloorZ = -0.0554;                                   // floor board centre
constexpr double kFloorTop = kFloorZ + kPanel / 2;
constexpr double kFrontInner = kFrontY - kPanel / 2;
const sim::Vec3 kHandle(0.0, 0.1828, 0.0046);  // bar centre
constexpr double kHandleRadius = 0.0075, kHandleHalfLength = 0.0375;
constexpr double kPostX = 0.033;
// RLBench's success_<level> boxes: centred on the drawer across, their centre this far above or
// below the drawer origin (the middle drawer's sits 30 mm higher than the others in the file; its
// floor still lies 7 mm inside a 4 cm block resting in the drawer).
constexpr std::array<double, 3> kSensorZ = {-0.0119, 0.0181, -0.0075};
constexpr double kSensorHalf = 0.15, kSensorHalfZ = 0.0376;

using parts::Box;

sim::Body Carcass(const sim::Vec3& centre) {
  sim::Body frame;
  frame.name = "drawer_frame";
  frame.pos = centre;
  for (int s = -1; s <= 1; s += 2) {
    frame.geoms.push_back(Box({.name = s < 0 ? "drawer_frame_bottom" : "drawer_frame_top",
                               .half = {kHalf, kHalf, kBoard / 2},
                               .pos = {0, 0, kCarcassMidZ + s * (kHalf - kBoard / 2)},
                               .rgba = kFrameColor}));
    frame.geoms.push_back(Box({.name = s < 0 ? "drawer_frame_near" : "drawer_frame_far",
                               .half = {kBoard / 2, kHalf, kHalf},
                               .pos = {s * (kHalf - kBoard / 2), 0, kCarcassMidZ},
                               .rgba = kFrameColor}));
  }
  frame.geoms.push_back(Box({.name = "drawer_frame_back",
                             .half = {kHalf, kBoard / 2, kHalf},
                             .pos = {0, kBackY, kCarcassMidZ},
                             .rgba = kFrameColor}));
  // RLBench's drawer_legs (a static shape of its own there; geoms of the frame here).
  for (int i = 0; i < 4; ++i) {
    const double x = (i % 2 ? 1 : -1) * kLegX, y = (i / 2 ? 1 : -1) * kLegY;
    frame.geoms.push_back(parts::Cylinder({.name = "drawer_legs" + std::to_string(i),
                                           .radius = kLegRadius,
                                           .half_length = kCarcassBottom / 2,
                                           .pos = {x, y, kCarcassBottom / 2},
                                           .rgba = kLegColor}));
  }
  return frame;
}

sim::Body Drawer(int level) {
  const std::string name = DrawerBody(level);
  sim::Body d;
  d.name = name;
  d.pos = sim::Vec3(0, kDrawerOffsetY, kDrawerZ[static_cast<size_t>(level)]);
  d.joints.push_back(sim::Joint{.name = DrawerJoint(level),
                                .type = sim::JointType::kSlide,
                                .axis = {0, 1, 0},  // positive opens, towards the base's +y
                                .range = std::array<double, 2>{0.0, kTravel},
                                .damping = 3.0,
                                .armature = 0.01,
                                .frictionloss = 0.3});  // a drawer stays where it was left
  // RLBench's drawer weighs 0.3375 kg; here spread over its boards and handle.
  const sim::Vec3 panel(kInnerHalfX, kPanel / 2, kPanelHalfZ);
  d.geoms.push_back(
      Box({.name = name + "_front", .half = panel, .pos = {0, kFrontY, 0}, .rgba = kDrawerColor, .mass = 0.06}));
  d.geoms.push_back(
      Box({.name = name + "_back", .half = panel, .pos = {0, kBackPanelY, 0}, .rgba = kDrawerColor, .mass = 0.05}));
  for (int s = -1; s <= 1; s += 2) {
    d.geoms.push_back(Box({.name = name + (s < 0 ? "_near" : "_far"),
                           .half = {kPanel / 2, kTrayHalfY, kPanelHalfZ},
                           .pos = {s * kSideX, kTrayMidY, 0},
                           .rgba = kDrawerColor,
                           .mass = 0.05}));
  }
  d.geoms.push_back(Box({.name = name + "_floor",
                         .half = {kSideX + kPanel / 2, kTrayHalfY, kPanel / 2},
                         .pos = {0, kTrayMidY, kFloorZ},
                         .rgba = kDrawerColor,
                         .mass = 0.1}));
  // The handle: a round bar across the front (the pads hold it the same at any approach angle)
  // on two posts; a capsule whose caps end where RLBench's cylinder ends.
  sim::Geom bar = parts::Capsule({.name = name + "_handle",
                                  .radius = kHandleRadius,
                                  .half_length = kHandleHalfLength - kHandleRadius,
                                  .pos = kHandle,
                                  .quat = parts::AxisAngle(sim::Vec3::UnitY(), M_PI / 2),
                                  .rgba = kHandleColor,
                                  .mass = 0.0125});
  // The pads pull the drawer by friction (the Panda's fingers squeeze lightly): a grippy bar.
  bar.friction = sim::Vec3(2.5, 0.005, 0.0001);
  d.geoms.push_back(bar);
  const double post_from = kFrontY + kPanel / 2, post_to = kHandle.y() - kHandleRadius + 0.001;
  for (int s = -1; s <= 1; s += 2) {
    d.geoms.push_back(Box({.name = name + (s < 0 ? "_post_near" : "_post_far"),
                           .half = {0.00375, (post_to - post_from) / 2, 0.00375},
                           .pos = {s * kPostX, (post_from + post_to) / 2, kHandle.z()},
                           .rgba = kPostColor,
                           .mass = 0.005}));
  }
  return d;
}

}  // namespace

std::string DrawerBody(int level) { return std::string("drawer_") + kLevels.at(static_cast<size_t>(level)); }
std::string DrawerJoint(int level) { return std::string("drawer_joint_") + kLevels.at(static_cast<size_t>(level)); }

void AddDrawerUnit(sim::SceneBuilder& builder, sim::Body& base, const sim::Vec3& centre) {
  sim::Body frame = Carcass(centre);
  for (int level = 0; level < 3; ++level) frame.children.push_back(Drawer(level));
  base.children.push_back(std::move(frame));
  for (int level = 0; level < 3; ++level) {
    parts::ExcludeStaticParentContact(builder, "drawer_frame", DrawerBody(level));
    // The drawers slide 2-3 mm apart with nothing between them (RLBench's cabinet has no
    // dividers); excluded, their boards never catch on each other, and MuJoCo does not test every
    // pair of their overlapping geoms at every step (that made the cabinet's physics three times
    // slower than the arm's).
    for (int other = level + 1; other < 3; ++other)
      builder.document().excludes.push_back({DrawerBody(level), DrawerBody(other)});
  }
}

void InitDrawerUnit(Episode& episode) {
  for (int level = 0; level < 3; ++level) episode.SetJoint(DrawerJoint(level), 0.0);
}

double Scale(const Episode& episode) { return episode.scene().BodyScale(episode.scene().BodyId("drawer_frame")); }

double Travel(const Episode& episode) { return Scale(episode) * kTravel; }

sim::Vec3 HandlePosition(const Episode& episode, int level) {
  const sim::Pose p = episode.BodyPose(DrawerBody(level));
  return p.position + p.orientation * (Scale(episode) * kHandle);
}

sim::Vec3 OpenDirection(const Episode& episode) { return episode.base().orientation * sim::Vec3::UnitY(); }

sim::Quat HandleGrasp(const Episode& episode) {
  Eigen::Matrix3d r;
  r.col(2) = -OpenDirection(episode);
  r.col(1) = -sim::Vec3::UnitZ();
  r.col(0) = r.col(1).cross(r.col(2));
  return sim::Quat(r).normalized();
}

Volume TrayVolume(int level) {
  return {DrawerBody(level), sim::Vec3(0, 0, kSensorZ[static_cast<size_t>(level)]),
          sim::Vec3(kSensorHalf, kSensorHalf, kSensorHalfZ)};
}

sim::Vec3 TrayPoint(double across, double from_front) { return sim::Vec3(across, kFrontInner - from_front, kFloorTop); }

std::vector<planner::KeyframeAction> PullOpen(const Episode& episode, int level, double distance) {
  const sim::Vec3 handle = HandlePosition(episode, level);
  const sim::Vec3 out = OpenDirection(episode);
  const sim::Quat grasp = HandleGrasp(episode);
  // Onto the bar and close there in one keyframe, as RLBench's waypoint1 closes the gripper once
  // there: with a keyframe of its own the arm can stop for a single tick before the fingers move,
  // too briefly for PerAct's keyframe discovery to see it.
  return {
      Keyframe(handle + 0.087 * Scale(episode) * out, grasp, true),  // in front of the handle
      Keyframe(handle, grasp, false, true),                          // fingers around the bar, closed
      Keyframe(handle + distance * out, grasp, false, true),         // pull along the drawer's axis
  };
}

}  // namespace mjbench::tasks::drawer
