// A small in-memory description of an MJCF model and its serialisation.
//
// Scenes, robots imported from URDF and task objects are all expressed with these structs and
// compiled together from memory (a MuJoCo VFS): nothing is written to disk.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mjbench::sim {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;  // Eigen stores xyzw; MJCF is written wxyz.
using Rgba = std::array<double, 4>;

// Contact classes, as contype/conaffinity bits. Two geoms touch when (contype1 & conaffinity2) or
// (contype2 & conaffinity1) is non-zero. Objects touch everything; the robot touches objects but not
// itself; fixtures (floor, table) touch objects and only the robot's hand and fingers: the
// arm's links never need table contact (the planner keeps them clear) and skipping those pairs
// halves the physics cost, because a large table box's bounding sphere overlaps every link. The
// room's walls are scenery and touch nothing (sim/scene.cc says why).
namespace contact {
constexpr int kObject = 1;
constexpr int kRobot = 2;
constexpr int kFixture = 4;
}  // namespace contact

enum class GeomType { kPlane, kSphere, kCapsule, kEllipsoid, kCylinder, kBox, kMesh };

struct Geom {
  std::string name;
  GeomType type = GeomType::kBox;
  Vec3 size = Vec3(0.01, 0.01, 0.01);  // MuJoCo sizes: half-extents, radius (+ half-length)
  Vec3 pos = Vec3::Zero();
  Quat quat = Quat::Identity();
  Rgba rgba = {0.5, 0.5, 0.5, 1.0};
  std::string material;  // overrides rgba when set
  std::string mesh;      // for kMesh
  int group = 0;         // 0-2 visible, 3 collision-only (hidden in renders)
  int contype = contact::kObject;
  int conaffinity = contact::kObject | contact::kRobot;
  Vec3 friction = Vec3(1.0, 0.005, 0.0001);
  std::optional<double> mass;  // otherwise density gives the mass
  double density = 1000.0;
  int condim = 3;
  std::string solref;  // empty: MuJoCo default
  std::string solimp;  // empty: MuJoCo default
  int priority = 0;    // MuJoCo's contact priority: the higher geom's solref/solimp/friction rule a pair
};

enum class JointType { kFree, kBall, kSlide, kHinge };

struct Joint {
  std::string name;
  JointType type = JointType::kHinge;
  Vec3 pos = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  std::optional<std::array<double, 2>> range;
  double damping = 0.0;
  double armature = 0.0;
  double stiffness = 0.0;
  double frictionloss = 0.0;
  double ref = 0.0;
  double springref = 0.0;
};

// A free joint (6 DoF) for a top-level body.
inline Joint FreeJoint(const std::string& name) {
  Joint j;
  j.name = name;
  j.type = JointType::kFree;
  return j;
}

struct Site {
  std::string name;
  Vec3 pos = Vec3::Zero();
  Quat quat = Quat::Identity();
  Vec3 size = Vec3(0.005, 0.005, 0.005);
  GeomType type = GeomType::kSphere;
  Rgba rgba = {1, 0, 0, 0};
  int group = 4;
};

// A camera in MuJoCo's convention: looks along its local -z, local +y is image up.
struct Camera {
  std::string name;
  Vec3 pos = Vec3::Zero();
  Quat quat = Quat::Identity();
  double fovy_deg = 40.0;
};

struct Inertial {
  Vec3 pos = Vec3::Zero();
  double mass = 1.0;
  // Full inertia about pos, in body frame: ixx iyy izz ixy ixz iyz.
  std::array<double, 6> inertia = {1e-3, 1e-3, 1e-3, 0, 0, 0};
};

struct Body {
  std::string name;
  Vec3 pos = Vec3::Zero();
  Quat quat = Quat::Identity();
  std::optional<Inertial> inertial;
  std::vector<Joint> joints;
  std::vector<Geom> geoms;
  std::vector<Site> sites;
  std::vector<Camera> cameras;
  std::vector<Body> children;
};

struct Mesh {
  std::string name;
  std::vector<float> vertices;  // xyz triples
  std::vector<int> faces;       // index triples, counter-clockwise seen from outside
};

struct Material {
  std::string name;
  Rgba rgba = {1, 1, 1, 1};
  double specular = 0.3;
  double shininess = 0.3;
  double reflectance = 0.0;
  std::string texture;
  std::array<double, 2> texrepeat = {1, 1};
};

// Procedural textures only (builtin="checker|gradient|flat"); files would need the VFS too.
struct Texture {
  std::string name;
  std::string type = "2d";  // 2d, cube, skybox
  std::string builtin = "checker";
  std::array<double, 3> rgb1 = {0.8, 0.8, 0.8};
  std::array<double, 3> rgb2 = {0.6, 0.6, 0.6};
  int width = 256;
  int height = 256;
};

struct Light {
  std::string name;
  Vec3 pos = Vec3(0, 0, 3);
  Vec3 dir = Vec3(0, 0, -1);
  bool directional = false;
  bool castshadow = false;
  std::array<double, 3> diffuse = {0.6, 0.6, 0.6};
  std::array<double, 3> specular = {0.2, 0.2, 0.2};
  std::array<double, 3> ambient = {0.0, 0.0, 0.0};
};

// Position servo: force = kp (ctrl - q), clipped to +-forcelimit. Damping lives on the joint
// (implicit under the Euler integrator, so stiff gains stay stable at a 2 ms step).
struct PositionActuator {
  std::string name;
  std::string joint;
  double kp = 100.0;
  std::array<double, 2> ctrlrange = {-1, 1};
  double forcelimit = 0.0;  // 0: unlimited
};

struct JointCoupling {  // q(joint2) = offset + multiplier * q(joint1), as URDF <mimic>
  std::string name;
  std::string joint_follower;
  std::string joint_leader;
  double multiplier = 1.0;
  double offset = 0.0;
};

struct Weld {  // inactive at compile time; the grasp logic switches it on
  std::string name;
  std::string body1;
  std::string body2;
  bool active = false;
  std::string solref = "0.004 1";
};

struct ContactExclude {
  std::string body1;
  std::string body2;
};

struct ModelOptions {
  double timestep = 0.002;
  std::string integrator = "Euler";
  std::string cone = "pyramidal";
  int iterations = 50;
  Vec3 gravity = Vec3(0, 0, -9.81);
  int offscreen_width = 128;
  int offscreen_height = 128;
  int shadowsize = 0;
  int offsamples = 0;
  // Tessellation of spheres, cylinders and capsules. Software GL spends its time on vertices:
  // MuJoCo's defaults (28 slices, 16 stacks) make a 128 px observation ~3x slower than these,
  // with no visible difference at that size. The pretty profile restores the defaults.
  int numslices = 12;
  int numstacks = 6;
  int numquads = 1;
  double extent = 2.0;  // fixed so near/far planes do not depend on what a task adds
  Vec3 center = Vec3(0, 0, 1);
  double znear = 0.01;  // metres
  double zfar = 4.5;    // metres
  std::array<double, 3> headlight_ambient = {0.1, 0.1, 0.1};
  std::array<double, 3> headlight_diffuse = {0.3, 0.3, 0.3};
};

struct MjcfDocument {
  std::string model_name = "mjbench";
  ModelOptions options;
  std::vector<Mesh> meshes;
  std::vector<Texture> textures;
  std::vector<Material> materials;
  std::vector<Light> lights;
  Body world;  // name ignored: the worldbody
  std::vector<PositionActuator> actuators;
  std::vector<JointCoupling> couplings;
  std::vector<Weld> welds;
  std::vector<ContactExclude> excludes;

  // The MJCF text; meshes are referenced as "<name>.stl" files of the VFS.
  std::string ToXml() const;
  // Binary STL bytes of a mesh, as MuJoCo 2.2 reads it.
  static std::string MeshToStl(const Mesh& mesh);
};

// Finds a body by name anywhere in the tree; nullptr when absent.
Body* FindBody(Body& root, const std::string& name);
const Body* FindBody(const Body& root, const std::string& name);

}  // namespace mjbench::sim
