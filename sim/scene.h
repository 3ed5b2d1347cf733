// The RLBench-like world: room, table, lights, the five RLBench cameras and a robot from URDF,
// plus whatever objects a task adds. SceneBuilder assembles the MJCF; Scene is the compiled,
// shared model with the indices everything else needs.
#pragma once

#include <array>
#include <cstdint>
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

// RLBench's table and robot placement (its scene file, rlbench/task_design.ttt in RLBench's
// repository).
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
  bool Contains(const Vec3& p) const { return (p.array() >= min.array()).all() && (p.array() <= max.array()).all(); }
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
  std::string hand_link = "panda_hand";  // carries the wrist camera and grasp welds
  int image_width = 128;
  int image_height = 128;
  // Robot joint configuration at reset, in the order of ImportedRobot::joints (leaders and
  // followers); empty: RLBench's Panda home configuration for the Panda, zeros otherwise.
  std::vector<double> home;
  bool add_cameras = true;
};

// Indices into the compiled model for the robot.
struct RobotIndex {
  std::vector<int> arm_joints;      // MuJoCo joint ids of the independently actuated non-gripper joints
  std::vector<int> arm_qpos;        // qpos addresses of arm_joints
  std::vector<int> arm_dof;         // dof addresses of arm_joints
  std::vector<int> arm_actuators;   // actuator ids of arm_joints
  std::vector<int> gripper_joints;  // finger joints (leader first); empty for robots without fingers
  std::vector<int> gripper_qpos;
  int gripper_actuator = -1;
  double gripper_open_width = 0.0;    // leader finger's upper limit
  std::vector<int> robot_dof;         // every robot dof (for bias compensation)
  std::vector<double> robot_damping;  // per robot_dof joint damping (feed-forward)
  int tool_site = -1;
  int hand_body = -1;
  int base_body = -1;
  std::vector<int> link_bodies;  // body ids of all robot links
};

class Scene;

// Textures a perturbation can show on any geom. Every scene compiles these slots, blank; an
// episode writes an image into a slot's texture (Scene::SetTextureImage) and shows it on geoms
// through the slot's material (Scene::SetGeomMaterial). A plane slot's image is projected along
// the geom's local z and repeats texrepeat times per metre (MuJoCo's 2D mapping on primitives,
// like CoppeliaSim's plane mapping); a cube slot shows the image on every face of the geom.
enum class TextureMapping { kPlane, kCube };
struct TextureSlot {
  int texture = -1;
  int material = -1;
};
inline constexpr int kPlaneTextureSlots = 20;
inline constexpr int kCubeTextureSlots = 8;
inline constexpr int kPlaneTextureSize = 128;  // pixels per side
inline constexpr int kCubeTextureSize = 64;    // pixels per side of each face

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
  void AddTextureSlots();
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
  const RobotIndex& robot() const { return index_; }
  const ImportedRobot& robot_description() const { return robot_; }
  const SceneOptions& options() const { return options_; }
  const std::string& xml() const { return xml_; }

  // Home configuration of the robot joints, as MuJoCo qpos values for their addresses.
  const std::vector<std::pair<int, double>>& home_qpos() const { return home_qpos_; }
  std::vector<double> HomeArm() const;

  int CameraId(const std::string& name) const;  // throws on unknown names, listing the valid ones
  std::vector<std::string> CameraNames() const;
  int BodyId(const std::string& name) const;  // throws on unknown names
  std::string BodyName(int id) const;
  // Weld id for a registered graspable body, -1 if none.
  int GraspWeld(int body_id) const;
  const std::map<int, int>& grasp_welds() const { return grasp_welds_; }
  int GeomId(const std::string& name) const;      // throws on unknown names
  int LightId(const std::string& name) const;     // throws on unknown names
  int MaterialId(const std::string& name) const;  // throws on unknown names
  const std::vector<TextureSlot>& texture_slots(TextureMapping mapping) const {
    return mapping == TextureMapping::kPlane ? plane_slots_ : cube_slots_;
  }

  // Per-episode edits of the compiled model: the one way anything changes the scene after it was
  // compiled. Tasks place static bodies and recolour; perturbation factors change colours,
  // materials, sizes, friction, masses, lights and camera poses. RestoreCompiled() puts every
  // edited value back as compiled (TaskWorld calls it at every reset, so no episode sees another's
  // edits). revision() changes with every edit that moves or reshapes geometry, so copies of the
  // model (the planner's collision model) know when to follow. Ids out of range throw
  // std::out_of_range naming the kind and the id.
  //
  // Pose of a static body (no joint) relative to its parent: the world for a top-level body, the
  // task base for its children.
  void SetStaticBodyPose(int body, const Vec3& position, const Quat& orientation);
  void SetGeomRgba(int geom, const Rgba& rgba);
  void SetBodyRgba(int body, const Rgba& rgba);  // every geom of the body
  // The material a geom shows (its texture and colour); -1 shows the geom's own rgba.
  void SetGeomMaterial(int geom, int material);
  void SetMaterialRgba(int material, const Rgba& rgba);
  // How often a material's 2D texture repeats (per metre on primitives).
  void SetMaterialTexRepeat(int material, double u, double v);
  // A texture's image: `rgb` is size x size RGB bytes, the texture's side (a cube texture shows it
  // on all six faces). Renderers upload it before their next render (texture_revision()). Not
  // undone by RestoreCompiled(): slot textures show only on geoms whose material an episode set.
  void SetTextureImage(int texture, const std::vector<uint8_t>& rgb, int size);
  uint64_t texture_revision(int texture) const { return texture_revisions_.at(static_cast<size_t>(texture)); }
  // MuJoCo sizes (half extents; radius, half length) of a primitive geom; the bounding radius
  // follows. Mass and inertia do not: SetBodyMass is a separate edit. Mesh and plane geoms throw.
  void SetGeomSize(int geom, const Vec3& size);
  // Pose of a geom in its body's frame.
  void SetGeomLocalPose(int geom, const Vec3& position, const Quat& orientation);
  void SetGeomFriction(int geom, const Vec3& friction);  // sliding, torsional, rolling
  // MuJoCo combines two geoms' friction by taking the larger, unless one has the higher priority:
  // then its own friction (and solver parameters) alone define their contacts.
  void SetGeomPriority(int geom, int priority);
  // Mass of a body (> 0); its inertia scales by the same factor.
  void SetBodyMass(int body, double mass);
  // Scales a body and everything under it by `factor` about the body's frame (COLOSSEUM's object
  // size): its geoms' sizes and positions, its sites, joint anchors and slide-joint ranges, its
  // children's frames, and its mass (factor^3) and inertia (factor^5). Mesh geoms cannot be
  // scaled (they throw). BodyScale() reads back the product of the scales on a body's chain.
  void ScaleBody(int body, double factor);
  double BodyScale(int body) const { return body_scale_.at(static_cast<size_t>(body)); }
  // Mass, centre of mass (body frame) and principal inertias (along the body's axes) at once: a
  // body whose geoms were reshaped.
  void SetBodyInertial(int body, double mass, const Vec3& centre, const Vec3& inertia);
  void SetLightDiffuse(int light, const std::array<double, 3>& rgb);
  void SetLightSpecular(int light, const std::array<double, 3>& rgb);
  // Pose of a camera relative to its body (the world for RLBench's fixed cameras).
  void SetCameraPose(int camera, const Vec3& position, const Quat& orientation);
  // Grasp welds: MuJoCo 2.2 keeps a weld's switch and its relative pose in the model. `relpose`
  // is body2's pose in body1's frame (position, then quaternion wxyz). Not counted in revision().
  void ActivateWeld(int weld, const Vec3& relative_position, const Quat& relative_orientation);
  void DeactivateWeld(int weld);
  bool WeldActive(int weld) const;
  void RestoreCompiled();
  uint64_t revision() const { return revision_; }

 private:
  friend class SceneBuilder;
  Scene() = default;
  struct Compiled;  // the edited fields as compiled
  void CheckId(const char* kind, int id, int count) const;
  void SnapshotCompiled();

  mjModel* model_ = nullptr;
  std::string xml_;
  SceneOptions options_;
  ImportedRobot robot_;
  RobotIndex index_;
  std::vector<std::pair<int, double>> home_qpos_;
  std::map<int, int> grasp_welds_;  // body id -> weld equality id
  std::shared_ptr<const Compiled> compiled_;
  uint64_t revision_ = 0;
  std::vector<TextureSlot> plane_slots_, cube_slots_;
  std::vector<uint64_t> texture_revisions_;  // per texture
  std::vector<double> body_scale_;           // per body, 1 as compiled
};

}  // namespace mjbench::sim
