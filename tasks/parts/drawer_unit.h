// The three-drawer cabinet of open_drawer and put_item_in_drawer (RLBench's drawer_frame with
// drawer_bottom / drawer_middle / drawer_top on prismatic joints, and its drawer_legs), and the
// grasp that pulls a drawer by its handle.
//
// Laid out as RLBench's scene file has it, in the task base frame: a 0.375 m cube of 7.5 mm
// boards (no dividers), open towards the base's +y (the robot's left at base yaw 0), standing on
// four legs so that its underside is 0.089 m above the table. The three drawers are open boxes
// 0.368 x 0.356 x 0.118 m stacked inside it; each slides on a prismatic joint along +y with a
// range of [0, 0.30] m. A 15 mm round bar handle, 75 mm long on two short posts, sits 16 mm in
// front of each drawer front, 0.195 m to +y of the cabinet centre and 0.163 / 0.283 / 0.403 m
// above the table.
//
// The gripper takes a handle from +y with the tool pointing along -y and the fingers opening
// vertically (RLBench's waypoints; the hand turned half a turn about the tool axis from theirs,
// which the symmetric gripper allows: the arm then tracks the pull's start more closely) and
// pulls the drawer by friction. The drawers are not graspable, as in RLBench, where open_drawer
// registers no graspable object (a weld to a body that can only slide would also fight the arm's
// servos at the end of the pull). In about 1 pull in 70 the arm's tracking lag at the start of
// the pull (the tool swings ~2 cm off the line) wedges the bar out of the fingers.
#pragma once

#include <array>
#include <string>

#include "sim/scene.h"
#include "tasks/conditions.h"
#include "tasks/task.h"

namespace mjbench::tasks::drawer {

inline constexpr std::array<const char*, 3> kLevels = {"bottom", "middle", "top"};

inline constexpr double kTravel = 0.30;  // joint range of every drawer, [0, kTravel] (RLBench's)

std::string DrawerBody(int level);   // "drawer_bottom", ...
std::string DrawerJoint(int level);  // "drawer_joint_bottom", ... (RLBench's names)

// Adds the cabinet ("drawer_frame", static, its centre at `centre` of the task base on the table)
// and its three drawers under `base`, and excludes the drawers' contacts with the carcass they
// slide in and with each other.
void AddDrawerUnit(sim::SceneBuilder& builder, sim::Body& base, const sim::Vec3& centre = sim::Vec3::Zero());

// Closes every drawer.
void InitDrawerUnit(Episode& episode);

// The cabinet's scale (COLOSSEUM's size factor scales the whole cabinet, its handles' offsets
// included).
double Scale(const Episode& episode);
// How far the drawers slide: kTravel, times the cabinet's scale.
double Travel(const Episode& episode);
// World position of a drawer's handle bar centre at the current state.
sim::Vec3 HandlePosition(const Episode& episode, int level);
// The tool orientation that takes a handle: tool z along the drawers' inward axis (base -y), the
// fingers opening vertically (tool y down).
sim::Quat HandleGrasp(const Episode& episode);
// Unit vector (world) along which the drawers open: the base's +y.
sim::Vec3 OpenDirection(const Episode& episode);

// RLBench's success_<level> sensor of put_item_in_drawer: a 0.3 x 0.3 x 0.075 m box inside the
// drawer, in the drawer body's frame (so it moves with the drawer).
Volume TrayVolume(int level);
// A point of the tray floor's top (drawer frame): `across` along the base's x, `from_front` from
// the drawer front's inner face towards the back.
sim::Vec3 TrayPoint(double across, double from_front);

// Expert keyframes that grasp a drawer's handle and pull it open by `distance` (RLBench's
// waypoints: 0.087 m in front of the handle, on the handle closing the gripper, then pulled out).
std::vector<planner::KeyframeAction> PullOpen(const Episode& episode, int level, double distance);

}  // namespace mjbench::tasks::drawer
