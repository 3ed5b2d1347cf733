// The RLBench-like world: room, table, lights, the five RLBench cameras and a robot from URDF,
// plus whatever objects a task adds. SceneBuilder assembles the MJCF; Scene is the compiled,
// shared model with the indices everything else needs.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "sim/mjcf.h"
#include "sim/urdf_import.h"

namespace mjbench::sim {

// Directory of the project's assets: $MJBENCH_ASSETS if set, else the source tree's assets/.
std::string AssetDir();

// RLBench's table and robot placement (rlbench.md sections 0 and 9).
struct TableGeometry {
  static constexpr double kTopZ = 0.752;
  static constexpr double kCenterX = 0.10;
  static constexpr double kHalfX = 0.70;
  static constexpr double kHalfY = 0.75;
  static constexpr double kThickness = 0.04;
};

// Axis-aligned box in world coordinates.
struct Bounds {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();
  bool Contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

// The placement region on the table and the action bounds derived from it as RLBench does
// (placement bbox +-0.2 m in x/y, z from the table to 1 m above it).
Bounds SpawnRegion();
Bounds ActionBounds();

// Names of RLBench's cameras; the first four are the policy cameras.
inline const std::vector<std::string>& AllCameraNames() {
  static const std::vector<std::string> names = {"front", "left_shoulder", "right_shoulder", "wrist", "overhead"};
  return names;
}
inline std::vector<std::string> DefaultCameraNames() { return {"front", "left_shoulder", "right_shoulder", "wrist"}; }

struct SceneOptions {
  std::string robot_urdf;  // empty: assets/robots/panda/panda.urdf
  RobotImportOptions robot;
  Vec3 robot_base = Vec3(-0.268, -0.0064, 0.750);
  std::string hand_link = "panda_hand";   // carries the wrist camera and grasp welds
  int image_width = 128;
  int image_height = 128;
  // Robot joint configuration at reset, in the order of ImportedRobot::joints (leaders and
  // followers); empty: RLBench's Panda home configuration for the Panda, zeros otherwise.
  std::vector<double> home;
  bool add_cameras = true;
};

// Indices into the compiled model for the robot.
struct RobotIndex {
  std::vector<int> arm_joints;       // MuJoCo joint ids of the independently actuated non-gripper joints
  std::vector<int> arm_qpos;         // qpos addresses of arm_joints
  std::vector<int> arm_dof;          // dof addresses of arm_joints
  std::vector<int> arm_actuators;    // actuator ids of arm_joints
  std::vector<int> gripper_joints;   // finger joints (leader first); empty for robots without fingers
  std::vector<int> gripper_qpos;
  int gripper_actuator = -1;
  double gripper_open_width = 0.0;   // leader finger's upper limit
  std::vector<int> robot_dof;        // every robot dof (for bias compensation)
  std::vector<double> robot_damping; // per robot_dof joint damping (feed-forward)
  int tool_site = -1;
  int hand_body = -1;
  int base_body = -1;
  std::vector<int> link_bodies;      // body ids of all robot links
};

class Scene;

class SceneBuilder {
 public:
  explicit SceneBuilder(SceneOptions options = {});

  MjcfDocument& document() { return doc_; }
  const ImportedRobot& robot() const { return robot_; }
  const SceneOptions& options() const { return options_; }

  // Adds a body to the world (a task object, a static fixture, an articulated part).
  Body& AddBody(Body body);
  void AddMesh(Mesh mesh) { doc_.meshes.push_back(std::move(mesh)); }
  void AddMaterial(Material material) { doc_.materials.push_back(std::move(material)); }
  // Registers a body the gripper may attach (an inactive weld to the hand is compiled in).
  void AddGraspable(const std::string& body_name);

  // Compiles from memory; throws std::runtime_error with MuJoCo's message on failure.
  std::unique_ptr<Scene> Build() const;

 private:
  void AddRoom();
  void AddCameras();

  SceneOptions options_;
  MjcfDocument doc_;
  ImportedRobot robot_;
  std::vector<std::string> graspables_;
};

class Scene {
 public:
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  const mjModel* model() const { return model_; }
  // Mutable access for the few model-level switches MuJoCo 2.2 has (weld activation).
  mjModel* mutable_model() { return model_; }
  const RobotIndex& robot() const { return index_; }
  const ImportedRobot& robot_description() const { return robot_; }
  const SceneOptions& options() const { return options_; }
  const std::string& xml() const { return xml_; }

  // Home configuration of the robot joints, as MuJoCo qpos values for their addresses.
  const std::vector<std::pair<int, double>>& home_qpos() const { return home_qpos_; }
  std::vector<double> HomeArm() const;

  int CameraId(const std::string& name) const;  // throws on unknown names, listing the valid ones
  std::vector<std::string> CameraNames() const;
  int BodyId(const std::string& name) const;   // throws on unknown names
  std::string BodyName(int id) const;
  // Weld id for a registered graspable body, -1 if none.
  int GraspWeld(int body_id) const;
  const std::map<int, int>& grasp_welds() const { return grasp_welds_; }

 private:
  friend class SceneBuilder;
  Scene() = default;

  mjModel* model_ = nullptr;
  std::string xml_;
  SceneOptions options_;
  ImportedRobot robot_;
  RobotIndex index_;
  std::vector<std::pair<int, double>> home_qpos_;
  std::map<int, int> grasp_welds_;  // body id -> weld equality id
};

}  // namespace mjbench::sim
