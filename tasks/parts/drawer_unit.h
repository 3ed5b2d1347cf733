// The three-drawer cabinet of open_drawer and put_item_in_drawer (RLBench's drawer_frame with
// drawer_bottom / drawer_middle / drawer_top on prismatic joints), and the grasp that pulls a
// drawer by its handle.
//
// In the task base frame the cabinet stands centred on the origin on a low plinth, its front
// facing -x (towards the robot at base yaw 0). Each drawer is a body with a slide joint whose
// positive direction opens it along -x; its frame sits on the cabinet's front plane at the
// height of its slot, +x pointing into the cabinet. A horizontal bar handle sticks out of each
// drawer front; the gripper takes it from the front with the fingers opening vertically and
// pulls the drawer by friction (the drawers are not graspable: a weld to a body that can only
// slide fights the arm's servos at the end of the pull, since the tool orientation the IK reaches
// is only within 1 deg of the one the grasp started with).
#pragma once

#include <array>
#include <string>

#include "sim/scene.h"
#include "tasks/conditions.h"
#include "tasks/task.h"

namespace mjbench::tasks::drawer {

inline constexpr std::array<const char*, 3> kLevels = {"bottom", "middle", "top"};

// Cabinet dimensions (metres, task base frame).
inline constexpr double kWidth = 0.30;                    // along y
inline constexpr double kDepth = 0.26;                    // along x
inline constexpr double kPlinth = 0.07;                   // height of the plinth under the carcass
inline constexpr double kWall = 0.01;                     // carcass boards
inline constexpr double kSlot = 0.09;                     // inner height of one drawer slot
inline constexpr double kHeight = 4 * kWall + 3 * kSlot;  // carcass, without the plinth
inline constexpr double kTopZ = kPlinth + kHeight;        // the cabinet's top surface
inline constexpr double kTravel = 0.21;                   // joint range of every drawer, [0, kTravel]
inline constexpr double kTrayDepth = 0.23;
inline constexpr double kHandleOut = 0.047;  // handle bar centre in front of the drawer frame

std::string DrawerBody(int level);   // "drawer_bottom", ...
std::string DrawerJoint(int level);  // "drawer_joint_bottom", ... (RLBench's names)
// Height of the slot centre of a level above the table, in the base frame.
double SlotCentreZ(int level);

// Adds the cabinet ("drawer_frame", static) and its three drawers under `base`, and excludes
// the drawers' contacts with the carcass they slide in.
void AddDrawerUnit(sim::SceneBuilder& builder, sim::Body& base);

// Closes every drawer.
void InitDrawerUnit(Episode& episode);

// How far the drawers slide: kTravel, times the cabinet's scale (COLOSSEUM's size factor scales
// the whole cabinet, the handles' offsets included).
double Travel(const Episode& episode);
// World position of a drawer's handle bar centre at the current state.
sim::Vec3 HandlePosition(const Episode& episode, int level);
// The tool orientation that takes a level's handle from the front: tool z along the drawer's
// inward axis (base +x), the fingers opening vertically. The top handle is taken from slightly
// above: a horizontal tool at the Panda's shoulder height is a singular pose its IK cannot reach.
sim::Quat HandleGrasp(const Episode& episode, int level);
// Unit vector (world) along which the drawers open.
sim::Vec3 OpenDirection(const Episode& episode);

// The drawer's inner volume (in the drawer body's frame, so it moves with the drawer).
Volume TrayVolume(int level);
// A point of the tray floor (drawer frame): x from the drawer front, y across.
sim::Vec3 TrayPoint(double x, double y);

// Expert keyframes that grasp a drawer's handle from the front and pull it open by `distance`
// (the handle slips ~5 mm in the pads over a 0.2 m pull).
std::vector<planner::KeyframeAction> PullOpen(const Episode& episode, int level, double distance);

}  // namespace mjbench::tasks::drawer
