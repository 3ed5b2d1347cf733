#include "sim/scene.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "sim/mujoco_guard.h"

#ifndef MJBENCH_ASSET_DIR
#define MJBENCH_ASSET_DIR "assets"
#endif

namespace mjbench::sim {
namespace {

// MuJoCo camera orientation looking along `dir`, with image-right = dir x up_hint.
Quat CameraLookAlong(const Vec3& dir, const Vec3& up_hint) {
  const Vec3 z = -dir.normalized();
  const Vec3 x = dir.normalized().cross(up_hint).normalized();
  const Vec3 y = z.cross(x);
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return Quat(R).normalized();
}

// Wrist camera pose in the hand frame (see AddCameras).
// Solved once from RLBench's measured wrist camera at the home configuration.
const Vec3 kWristCameraPos(0.042849, -0.000400, -0.013167);
const Quat kWristCameraQuat(0.006567, 0.707077, 0.707076, 0.006567);

Geom StaticBox(const std::string& name, const Vec3& half, const Vec3& pos, const Rgba& rgba,
               const Quat& quat = Quat::Identity()) {
  Geom g;
  g.name = name;
  g.type = GeomType::kBox;
  g.size = half;
  g.pos = pos;
  g.quat = quat;
  g.rgba = rgba;
  g.contype = contact::kFixture;
  g.conaffinity = contact::kObject;
  return g;
}

struct VfsDeleter {
  void operator()(mjVFS* v) const {
    mj_deleteVFS(v);
    delete v;
  }
};

void AddToVfs(mjVFS* vfs, const std::string& name, const std::string& bytes) {
  if (mj_makeEmptyFileVFS(vfs, name.c_str(), static_cast<int>(bytes.size())) != 0) {
    throw std::runtime_error("cannot add '" + name + "' to MuJoCo's virtual file system (full or duplicate name)");
  }
  const int i = mj_findFileVFS(vfs, name.c_str());
  std::memcpy(vfs->filedata[i], bytes.data(), bytes.size());
}

}  // namespace

std::string AssetDir() {
  if (const char* env = std::getenv("MJBENCH_ASSETS"); env != nullptr && *env != '\0') return env;
  return MJBENCH_ASSET_DIR;
}

Bounds SpawnRegion() { return {Vec3(-0.10, -0.30, TableGeometry::kTopZ), Vec3(0.50, 0.30, TableGeometry::kTopZ)}; }

Bounds ActionBounds() {
  const Bounds s = SpawnRegion();
  return {Vec3(s.min.x() - 0.2, s.min.y() - 0.2, TableGeometry::kTopZ),
          Vec3(s.max.x() + 0.2, s.max.y() + 0.2, TableGeometry::kTopZ + 1.0)};
}

SceneBuilder::SceneBuilder(SceneOptions options) : options_(std::move(options)) {
  if (options_.robot_urdf.empty()) options_.robot_urdf = AssetDir() + "/robots/panda/panda.urdf";
  if (options_.image_width <= 0 || options_.image_height <= 0 || options_.image_width > 4096 ||
      options_.image_height > 4096) {
    throw std::invalid_argument("image size " + std::to_string(options_.image_width) + "x" +
                                std::to_string(options_.image_height) + " is invalid; expected 1..4096 per side");
  }
  doc_.options.offscreen_width = options_.image_width;
  doc_.options.offscreen_height = options_.image_height;
  AddRoom();
  AddTextureSlots();
  robot_ = ImportUrdf(options_.robot_urdf, options_.robot);
  Body base = robot_.base;
  base.pos = options_.robot_base;
  doc_.world.children.push_back(std::move(base));
  for (const Mesh& m : robot_.meshes) doc_.meshes.push_back(m);
  for (const PositionActuator& a : robot_.actuators) doc_.actuators.push_back(a);
  for (const JointCoupling& c : robot_.couplings) doc_.couplings.push_back(c);
  if (options_.add_cameras) AddCameras();
}

void SceneBuilder::AddRoom() {
  // Floor, four walls and a wooden table, lit by three soft lights like RLBench's DefaultLightA/B/D.
  doc_.textures.push_back({"floor_tex", "2d", "checker", {0.42, 0.42, 0.44}, {0.36, 0.36, 0.38}, 256, 256});
  doc_.materials.push_back({"floor_mat", {1, 1, 1, 1}, 0.1, 0.1, 0.0, "floor_tex", {8, 8}});
  Body room;
  room.name = "room";
  Geom floor;
  floor.name = "floor";
  floor.type = GeomType::kPlane;
  floor.size = Vec3(4, 4, 0.1);
  floor.material = "floor_mat";
  floor.contype = contact::kFixture;
  floor.conaffinity = contact::kObject;
  room.geoms.push_back(floor);
  // Each wall's local z is its normal, so that a 2D texture (projected along local z) covers its
  // face: along x and y local axes lie the wall's width and height.
  const Rgba wall = {0.82, 0.82, 0.80, 1};
  auto facing = [](const Vec3& width, const Vec3& normal) {
    Eigen::Matrix3d r;
    r.col(0) = width;
    r.col(1) = Vec3::UnitZ();
    r.col(2) = normal;
    return Quat(r);
  };
  const Quat along_x = facing(Vec3::UnitY(), Vec3::UnitX()), along_y = facing(-Vec3::UnitX(), Vec3::UnitY());
  // The walls are scenery: they stand 1.8-2.4 m from the robot, out of the arm's reach and of
  // anything that leaves the table. They collide with nothing, because as boxes of 3 m bounding
  // spheres they put every moving geom of a scene through a box-box test against each of them at
  // every step: in open_drawer that was 60% of the physics time, with no contact ever found.
  auto scenery = [](Geom g) {
    g.contype = 0;
    g.conaffinity = 0;
    return g;
  };
  room.geoms.push_back(scenery(StaticBox("wall_back", Vec3(3.0, 1.5, 0.05), Vec3(-1.8, 0, 1.5), wall, along_x)));
  room.geoms.push_back(scenery(StaticBox("wall_front", Vec3(3.0, 1.5, 0.05), Vec3(3.0, 0, 1.5), wall, along_x)));
  room.geoms.push_back(scenery(StaticBox("wall_left", Vec3(2.5, 1.5, 0.05), Vec3(0.6, 2.4, 1.5), wall, along_y)));
  room.geoms.push_back(scenery(StaticBox("wall_right", Vec3(2.5, 1.5, 0.05), Vec3(0.6, -2.4, 1.5), wall, along_y)));
  doc_.world.children.push_back(room);

  Body table;
  table.name = "table";
  const double top = TableGeometry::kTopZ, t = TableGeometry::kThickness;
  table.pos = Vec3(TableGeometry::kCenterX, 0, 0);
  table.geoms.push_back(StaticBox("table_top", Vec3(TableGeometry::kHalfX, TableGeometry::kHalfY, t / 2),
                                  Vec3(0, 0, top - t / 2), {0.72, 0.58, 0.42, 1}));
  const double lx = TableGeometry::kHalfX - 0.06, ly = TableGeometry::kHalfY - 0.06, lh = (top - t) / 2;
  int leg = 0;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      table.geoms.push_back(StaticBox("table_leg" + std::to_string(leg++), Vec3(0.03, 0.03, lh),
                                      Vec3(sx * lx, sy * ly, lh), {0.45, 0.35, 0.25, 1}));
    }
  }
  doc_.world.children.push_back(table);

  doc_.lights.push_back({"light_a",
                         Vec3(1.2, 1.0, 2.6),
                         Vec3(-0.5, -0.4, -1),
                         false,
                         false,
                         {0.45, 0.45, 0.45},
                         {0.1, 0.1, 0.1},
                         {0.12, 0.12, 0.12}});
  doc_.lights.push_back({"light_b",
                         Vec3(1.2, -1.0, 2.6),
                         Vec3(-0.5, 0.4, -1),
                         false,
                         false,
                         {0.45, 0.45, 0.45},
                         {0.1, 0.1, 0.1},
                         {0.12, 0.12, 0.12}});
  doc_.lights.push_back({"light_d",
                         Vec3(-0.6, 0.0, 2.8),
                         Vec3(0.4, 0, -1),
                         false,
                         false,
                         {0.35, 0.35, 0.35},
                         {0.1, 0.1, 0.1},
                         {0.05, 0.05, 0.05}});
}

void SceneBuilder::AddTextureSlots() {
  auto add = [&](const std::string& name, const char* type, int size) {
    doc_.textures.push_back({name, type, "flat", {1, 1, 1}, {1, 1, 1}, size, size});
    doc_.materials.push_back({name, {1, 1, 1, 1}, 0.1, 0.1, 0.0, name, {1, 1}});
  };
  for (int k = 0; k < kPlaneTextureSlots; ++k) add("texture_slot_plane" + std::to_string(k), "2d", kPlaneTextureSize);
  for (int k = 0; k < kCubeTextureSlots; ++k) add("texture_slot_cube" + std::to_string(k), "cube", kCubeTextureSize);
}

void SceneBuilder::AddCameras() {
  // Poses and fields of view measured from RLBench's stored demos (the camera extrinsics and
  // intrinsics in each observation's misc).
  Body& world = doc_.world;
  const Vec3 up = Vec3::UnitZ();
  auto add = [&](const std::string& name, const Vec3& pos, const Vec3& dir, double fovy) {
    world.cameras.push_back({name, pos, CameraLookAlong(dir, up), fovy});
  };
  add("front", Vec3(1.35, 0.0, 1.58), Vec3(-0.906, 0.0, -0.423), 40.0);
  add("left_shoulder", Vec3(-0.175, 0.20, 1.98), Vec3(0.416, -0.073, -0.906), 40.0);
  add("right_shoulder", Vec3(-0.175, -0.20, 1.98), Vec3(0.416, 0.073, -0.906), 40.0);
  add("overhead", Vec3(-0.175, 0.0, 2.43), Vec3(0.423, 0.0, -0.906), 40.0);
  // The wrist camera rides on the hand. Its pose in the hand frame reproduces RLBench's wrist
  // camera at the home configuration: position (0.305, -0.006, 1.573), looking along
  // (0.154, 0, -0.988) with image-up towards the table's far side.
  Body* hand = FindBody(world, options_.hand_link);
  if (hand != nullptr) {
    hand->cameras.push_back({"wrist", kWristCameraPos, kWristCameraQuat, 60.0});
  }
}

void SceneBuilder::AddGraspable(const std::string& body_name) {
  // Existence is checked in Build(): a task's articulated parts are children of the task base,
  // which joins the world only after Task::Build() returns.
  graspables_.push_back(body_name);
  doc_.welds.push_back({"grasp_" + body_name, options_.hand_link, body_name, false, "0.004 1"});
}

Body& SceneBuilder::AddBody(Body body) {
  doc_.world.children.push_back(std::move(body));
  return doc_.world.children.back();
}

std::unique_ptr<Scene> SceneBuilder::Build() const {
  InstallMujocoHandlers();
  std::unique_ptr<Scene> scene(new Scene());
  scene->options_ = options_;
  scene->robot_ = robot_;
  scene->xml_ = doc_.ToXml();
  for (const std::string& g : graspables_) {
    if (FindBody(doc_.world, g) == nullptr) {
      throw std::invalid_argument("graspable '" + g + "' is not a body of the scene");
    }
  }

  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  AddToVfs(vfs.get(), "scene.xml", scene->xml_);
  for (const Mesh& m : doc_.meshes) AddToVfs(vfs.get(), m.name + ".stl", MjcfDocument::MeshToStl(m));
  char error[1024] = "";
  mjModel* model = nullptr;
  RunGuarded([&] { model = mj_loadXML("scene.xml", vfs.get(), error, sizeof(error)); });
  if (model == nullptr) throw std::runtime_error(std::string("MuJoCo could not compile the scene: ") + error);
  scene->model_ = model;

  const mjModel* m = model;
  RobotIndex& idx = scene->index_;
  auto id_of = [&](mjtObj type, const std::string& name) {
    const int id = mj_name2id(m, type, name.c_str());
    if (id < 0) throw std::runtime_error("compiled scene lacks '" + name + "'");
    return id;
  };
  idx.tool_site = id_of(mjOBJ_SITE, robot_.tool_link + "_site");
  idx.base_body = id_of(mjOBJ_BODY, robot_.base_link);
  idx.hand_body = mj_name2id(m, mjOBJ_BODY, options_.hand_link.c_str());
  for (const std::string& l : robot_.links) idx.link_bodies.push_back(id_of(mjOBJ_BODY, l));

  // Fingers are the prismatic joints (a leader and its mimic followers); the rest is the arm.
  std::string finger_leader;
  for (const RobotJoint& j : robot_.joints) {
    if (j.kind == RobotJointKind::kPrismatic && j.mimic_of.empty() && finger_leader.empty()) finger_leader = j.name;
  }
  for (const RobotJoint& j : robot_.joints) {
    const int jid = id_of(mjOBJ_JOINT, j.name);
    idx.robot_dof.push_back(m->jnt_dofadr[jid]);
    idx.robot_damping.push_back(m->dof_damping[m->jnt_dofadr[jid]]);
    const bool finger = !finger_leader.empty() && (j.name == finger_leader || j.mimic_of == finger_leader);
    if (finger) {
      if (j.name == finger_leader) {
        idx.gripper_joints.insert(idx.gripper_joints.begin(), jid);
        idx.gripper_qpos.insert(idx.gripper_qpos.begin(), m->jnt_qposadr[jid]);
        idx.gripper_actuator = id_of(mjOBJ_ACTUATOR, j.name + "_servo");
        idx.gripper_open_width = j.upper;
      } else {
        idx.gripper_joints.push_back(jid);
        idx.gripper_qpos.push_back(m->jnt_qposadr[jid]);
      }
    } else if (j.mimic_of.empty()) {
      idx.arm_joints.push_back(jid);
      idx.arm_qpos.push_back(m->jnt_qposadr[jid]);
      idx.arm_dof.push_back(m->jnt_dofadr[jid]);
      idx.arm_actuators.push_back(id_of(mjOBJ_ACTUATOR, j.name + "_servo"));
    }
  }

  // Home: RLBench's Panda home (the configuration RLBench resets its Panda to before every
  // episode) when the robot is the 7-joint Panda.
  std::vector<double> home = options_.home;
  if (home.empty()) {
    const bool panda = robot_.name == "panda" && idx.arm_joints.size() == 7;
    for (const RobotJoint& j : robot_.joints) {
      double q = 0.0;
      if (j.kind == RobotJointKind::kPrismatic) {
        q = j.upper;  // open
      } else if (j.kind == RobotJointKind::kRevolute) {
        q = std::clamp(0.0, j.lower, j.upper);
      }
      home.push_back(q);
    }
    if (panda) {
      const double panda_home[7] = {0.0, 0.1752, 0.0, -0.8732, 0.0, 1.2216, 0.7854};
      for (size_t k = 0, a = 0; k < robot_.joints.size(); ++k) {
        if (robot_.joints[k].kind != RobotJointKind::kPrismatic) home[k] = panda_home[a++];
      }
    }
  }
  if (home.size() != robot_.joints.size()) {
    throw std::invalid_argument("home configuration has " + std::to_string(home.size()) + " values; the robot has " +
                                std::to_string(robot_.joints.size()) + " movable joints");
  }
  for (size_t k = 0; k < robot_.joints.size(); ++k) {
    scene->home_qpos_.push_back({m->jnt_qposadr[id_of(mjOBJ_JOINT, robot_.joints[k].name)], home[k]});
  }
  for (const std::string& g : graspables_) {
    scene->grasp_welds_[id_of(mjOBJ_BODY, g)] = id_of(mjOBJ_EQUALITY, "grasp_" + g);
  }
  for (int k = 0; k < kPlaneTextureSlots; ++k) {
    const std::string name = "texture_slot_plane" + std::to_string(k);
    scene->plane_slots_.push_back({id_of(mjOBJ_TEXTURE, name), id_of(mjOBJ_MATERIAL, name)});
  }
  for (int k = 0; k < kCubeTextureSlots; ++k) {
    const std::string name = "texture_slot_cube" + std::to_string(k);
    scene->cube_slots_.push_back({id_of(mjOBJ_TEXTURE, name), id_of(mjOBJ_MATERIAL, name)});
  }
  scene->texture_revisions_.assign(static_cast<size_t>(m->ntex), 0);
  scene->SnapshotCompiled();
  return scene;
}

Scene::~Scene() {
  if (model_ != nullptr) mj_deleteModel(model_);
}

std::vector<double> Scene::HomeArm() const {
  std::vector<double> q;
  for (int adr : index_.arm_qpos) {
    for (const auto& [a, v] : home_qpos_) {
      if (a == adr) q.push_back(v);
    }
  }
  return q;
}

int Scene::CameraId(const std::string& name) const {
  const int id = mj_name2id(model_, mjOBJ_CAMERA, name.c_str());
  if (id < 0) {
    std::string valid;
    for (const std::string& n : CameraNames()) valid += (valid.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown camera '" + name + "'; expected one of: " + valid);
  }
  return id;
}

std::vector<std::string> Scene::CameraNames() const {
  std::vector<std::string> names;
  for (int i = 0; i < model_->ncam; ++i) names.push_back(mj_id2name(model_, mjOBJ_CAMERA, i));
  return names;
}

int Scene::BodyId(const std::string& name) const {
  const int id = mj_name2id(model_, mjOBJ_BODY, name.c_str());
  if (id < 0) throw std::invalid_argument("unknown body '" + name + "'");
  return id;
}

std::string Scene::BodyName(int id) const {
  if (id < 0 || id >= model_->nbody) return "";
  const char* n = mj_id2name(model_, mjOBJ_BODY, id);
  return n != nullptr ? n : (id == 0 ? "world" : "body" + std::to_string(id));
}

int Scene::GraspWeld(int body_id) const {
  auto it = grasp_welds_.find(body_id);
  return it == grasp_welds_.end() ? -1 : it->second;
}

}  // namespace mjbench::sim
