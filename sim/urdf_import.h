// Turns a URDF robot (read with urdfdom, meshes with assimp) into MJCF bodies, servos and couplings.
//
// Conventions: each URDF link becomes a body named after the link, placed at its parent joint's
// origin; revolute/continuous joints become hinges, prismatic joints slides, fixed joints nothing
// (the child body stays, so frames such as a tool point keep their names). <mimic> joints become
// equality couplings and get no actuator. Visual geoms are render-only (group 1); collision geoms
// are hidden (group 3) and do not collide with the robot itself: self-collision is the planner's job.
#pragma once

#include <string>
#include <vector>

#include "sim/mjcf.h"

namespace mjbench::sim {

struct RobotImportOptions {
  // Servo stiffness per unit of the joint's URDF effort limit: kp = gain_per_effort * effort.
  double gain_per_effort = 50.0;
  // Joint damping as a fraction of kp (damping = kv, integrated implicitly by MuJoCo's Euler).
  // 0.02 s gives the Panda's joints a damping ratio near 0.8 and lets a torque-saturated joint
  // still move at about 1 rad/s.
  double damping_per_gain = 0.02;
  double revolute_armature = 0.1;
  double prismatic_armature = 0.01;
  // Collision geoms of this link and its descendants also touch fixtures (table, floor);
  // the links above it touch objects only (see contact:: in mjcf.h). Empty, or a link the robot
  // does not have: every link touches fixtures.
  std::string fixture_contact_subtree = "panda_hand";
  // Link whose origin is the tool point; empty: the deepest link not carried by a prismatic
  // joint (for a Panda-like hand: the fixed tool frame, not a finger).
  std::string tool_link;
};

enum class RobotJointKind { kRevolute, kContinuous, kPrismatic };

struct RobotJoint {
  std::string name;
  std::string child_link;
  RobotJointKind kind = RobotJointKind::kRevolute;
  double lower = 0.0;
  double upper = 0.0;
  double velocity_limit = 0.0;
  double effort_limit = 0.0;
  std::string mimic_of;  // empty when independently actuated
  double mimic_multiplier = 1.0;
  double mimic_offset = 0.0;
};

// Collision geometry of one link in the link frame (what the planner's collision checker uses).
struct RobotCollisionShape {
  std::string link;
  GeomType type = GeomType::kBox;
  Vec3 size = Vec3::Zero();  // MuJoCo size convention (half extents, radius, half length)
  Vec3 pos = Vec3::Zero();
  Quat quat = Quat::Identity();
  std::string mesh;  // for kMesh: name in ImportedRobot::meshes
};

struct ImportedRobot {
  std::string name;
  std::string base_link;
  std::string tool_link;
  Body base;  // the base link's body, with the whole tree below it
  std::vector<Mesh> meshes;
  std::vector<PositionActuator> actuators;  // one per independently actuated joint, tree order
  std::vector<JointCoupling> couplings;
  std::vector<RobotJoint> joints;  // all movable joints, tree order
  std::vector<std::string> links;  // all links, tree order
  std::vector<RobotCollisionShape> collision_shapes;
};

// Throws std::runtime_error naming the file and the problem (unreadable, unsupported joint type,
// missing mesh, unknown tool link).
ImportedRobot ImportUrdf(const std::string& urdf_path, const RobotImportOptions& options = {});
// The same import from a URDF's text: mesh file names resolve against `mesh_dir`, and `name` stands
// for the file in errors.
ImportedRobot ImportUrdfString(const std::string& urdf_xml, const std::string& mesh_dir, const std::string& name,
                               const RobotImportOptions& options = {});

}  // namespace mjbench::sim
