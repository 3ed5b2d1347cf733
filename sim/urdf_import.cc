#include "sim/urdf_import.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <urdf_parser/urdf_parser.h>
#include <assimp/Importer.hpp>

namespace mjbench::sim {
namespace {

namespace fs = std::filesystem;

Vec3 ToVec(const urdf::Vector3& v) { return Vec3(v.x, v.y, v.z); }
Quat ToQuat(const urdf::Rotation& r) { return Quat(r.w, r.x, r.y, r.z).normalized(); }

std::string ResolveMeshPath(const std::string& filename, const fs::path& urdf_dir) {
  std::string f = filename;
  for (const std::string prefix : {"file://", "package://"}) {
    if (f.rfind(prefix, 0) == 0) f = f.substr(prefix.size());
  }
  fs::path p(f);
  if (p.is_relative()) p = urdf_dir / p;
  return p.string();
}

// Flattens every mesh of a file (node transforms applied) into one triangle mesh.
Mesh LoadMeshFile(const std::string& path, const Vec3& scale, const std::string& name) {
  // A device or pipe (/dev/zero, a FIFO) would never end or block the import.
  if (!fs::is_regular_file(path)) throw std::runtime_error("mesh '" + path + "' is not a readable file");
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices);
  if (scene == nullptr || scene->mNumMeshes == 0) {
    throw std::runtime_error("cannot read mesh '" + path + "': " + importer.GetErrorString());
  }
  Mesh mesh;
  mesh.name = name;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int base = static_cast<int>(mesh.vertices.size() / 3);
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      mesh.vertices.push_back(static_cast<float>(am->mVertices[v].x * scale.x()));
      mesh.vertices.push_back(static_cast<float>(am->mVertices[v].y * scale.y()));
      mesh.vertices.push_back(static_cast<float>(am->mVertices[v].z * scale.z()));
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      if (am->mFaces[f].mNumIndices != 3) continue;  // points and lines carry no surface
      for (int k = 0; k < 3; ++k) mesh.faces.push_back(base + static_cast<int>(am->mFaces[f].mIndices[k]));
    }
  }
  if (mesh.faces.empty()) throw std::runtime_error("mesh '" + path + "' has no triangles");
  return mesh;
}

// The byte offset of the first thing in `text` that is not UTF-8 (a NUL, a stray continuation byte,
// a lead byte without its continuation bytes, an overlong form, a surrogate or a code point above
// U+10FFFF), and what it is; nullopt for valid UTF-8. Why the import checks this before urdfdom:
// urdfdom parses with TinyXML 2.6, which in a document declared UTF-8 steps over a lead byte's
// whole sequence without looking, so a lead byte in the last three bytes takes it past the string's
// terminator into whatever memory follows (found by fuzz/urdf_import_fuzz.cc; a NUL inside the
// text ends TinyXML's string the same way and would silently cut the robot short).
std::optional<std::pair<size_t, std::string>> FirstNonUtf8(const std::string& text) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned char lead = bytes[i];
    if (lead == 0) return std::make_pair(i, std::string("a NUL byte"));
    if (lead < 0x80) {
      ++i;
      continue;
    }
    // Lead byte -> sequence length and the range its second byte must be in (RFC 3629, table 3-7 of
    // the Unicode standard); the other continuation bytes are 0x80-0xBF.
    size_t length = 0;
    unsigned char second_min = 0x80, second_max = 0xBF;
    if (lead >= 0xC2 && lead <= 0xDF) {
      length = 2;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      length = 3;
      if (lead == 0xE0) second_min = 0xA0;  // overlong
      if (lead == 0xED) second_max = 0x9F;  // surrogates
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      length = 4;
      if (lead == 0xF0) second_min = 0x90;  // overlong
      if (lead == 0xF4) second_max = 0x8F;  // above U+10FFFF
    }
    auto bad = [&](const std::string& what) {  // formatted only for the one byte reported
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", lead);
      return std::make_pair(i, "byte " + std::string(hex) + ", " + what);
    };
    if (length == 0) return bad("which cannot start a UTF-8 character");
    for (size_t k = 1; k < length; ++k) {
      const unsigned char lo = k == 1 ? second_min : 0x80, hi = k == 1 ? second_max : 0xBF;
      if (i + k >= n || bytes[i + k] < lo || bytes[i + k] > hi) {
        return bad("a UTF-8 lead byte without its " + std::to_string(length - 1) + " continuation byte(s)");
      }
    }
    i += length;
  }
  return std::nullopt;
}

class Importer {
 public:
  // `path` names the URDF in errors; mesh file names resolve against `dir`.
  Importer(const std::string& path, const fs::path& dir, const RobotImportOptions& options)
      : path_(path), dir_(dir), options_(options) {}

  ImportedRobot Run(const std::string& xml) {
    if (const auto bad = FirstNonUtf8(xml)) {
      throw std::runtime_error("URDF file '" + path_ + "': offset " + std::to_string(bad->first) + " holds " +
                               bad->second + "; expected UTF-8 text");
    }
    urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
    if (!model) throw std::runtime_error("URDF file '" + path_ + "' could not be parsed (see urdfdom's message above)");
    urdf::LinkConstSharedPtr root = model->getRoot();
    if (!root) throw std::runtime_error("URDF file '" + path_ + "' has no root link");
    // A robot without the named link (an arm without a hand) touches fixtures with every link.
    touches_fixtures_ = options_.fixture_contact_subtree.empty() || !model->getLink(options_.fixture_contact_subtree);
    robot_.name = model->getName();
    robot_.base_link = root->name;
    robot_.base = MakeBody(*root, nullptr);
    robot_.tool_link = options_.tool_link.empty() ? deepest_link_ : options_.tool_link;
    bool tool_found = false;
    for (const std::string& l : robot_.links) tool_found |= (l == robot_.tool_link);
    if (!tool_found) {
      throw std::runtime_error("URDF file '" + path_ + "': tool link '" + robot_.tool_link +
                               "' is not a link of the robot");
    }
    Body* tool = FindBody(robot_.base, robot_.tool_link);
    Site site;
    site.name = robot_.tool_link + "_site";
    tool->sites.push_back(site);
    return std::move(robot_);
  }

 private:
  Geom ConvertGeometry(const urdf::Geometry& g, const urdf::Pose& origin, const std::string& name) {
    Geom out;
    out.name = name;
    out.pos = ToVec(origin.position);
    out.quat = ToQuat(origin.rotation);
    switch (g.type) {
      case urdf::Geometry::SPHERE: {
        out.type = GeomType::kSphere;
        const double r = static_cast<const urdf::Sphere&>(g).radius;
        out.size = Vec3(r, 0, 0);
        break;
      }
      case urdf::Geometry::BOX: {
        out.type = GeomType::kBox;
        out.size = 0.5 * ToVec(static_cast<const urdf::Box&>(g).dim);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(g);
        out.type = GeomType::kCylinder;
        out.size = Vec3(c.radius, 0.5 * c.length, 0);
        break;
      }
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(g);
        out.type = GeomType::kMesh;
        out.mesh = name + "_mesh";
        robot_.meshes.push_back(LoadMeshFile(ResolveMeshPath(m.filename, dir_), ToVec(m.scale), out.mesh));
        break;
      }
    }
    out.mass = 0.0;  // the link's <inertial> carries the mass
    return out;
  }

  Body MakeBody(const urdf::Link& link, const urdf::Joint* parent_joint) {
    // urdfdom takes <link> without a name; MuJoCo bodies, servos and the tool are found by name.
    if (link.name.empty()) throw std::runtime_error("URDF file '" + path_ + "': a link has no name");
    const bool touched_before = touches_fixtures_;
    if (link.name == options_.fixture_contact_subtree) touches_fixtures_ = true;
    Body body;
    body.name = link.name;
    robot_.links.push_back(link.name);
    if (parent_joint != nullptr) {
      body.pos = ToVec(parent_joint->parent_to_joint_origin_transform.position);
      body.quat = ToQuat(parent_joint->parent_to_joint_origin_transform.rotation);
      AddJoint(*parent_joint, body);
    }
    Inertial inertial;
    if (link.inertial && link.inertial->mass > 0) {
      const urdf::Inertial& in = *link.inertial;
      // Rotate the inertia tensor into the body frame when the URDF gives it in a rotated frame.
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Eigen::Matrix3d R = ToQuat(in.origin.rotation).toRotationMatrix();
      const Eigen::Matrix3d Ib = R * I * R.transpose();
      inertial.pos = ToVec(in.origin.position);
      inertial.mass = in.mass;
      inertial.inertia = {Ib(0, 0), Ib(1, 1), Ib(2, 2), Ib(0, 1), Ib(0, 2), Ib(1, 2)};
    } else {
      // Frames without mass (flange, tool point) still need a positive mass in MuJoCo.
      inertial.mass = 1e-3;
      inertial.inertia = {1e-7, 1e-7, 1e-7, 0, 0, 0};
    }
    body.inertial = inertial;

    int index = 0;
    for (const auto& v : link.visual_array) {
      if (!v || !v->geometry) continue;
      Geom g = ConvertGeometry(*v->geometry, v->origin, link.name + "_visual" + std::to_string(index++));
      if (v->material) {
        const urdf::Color& c = v->material->color;
        g.rgba = {c.r, c.g, c.b, c.a};
      }
      g.group = 1;
      g.contype = 0;
      g.conaffinity = 0;
      body.geoms.push_back(g);
    }
    index = 0;
    for (const auto& c : link.collision_array) {
      if (!c || !c->geometry) continue;
      Geom g = ConvertGeometry(*c->geometry, c->origin, link.name + "_collision" + std::to_string(index++));
      g.group = 3;
      g.rgba = {0.8, 0.2, 0.2, 0.5};
      // Touches objects but never another robot geom; fixtures only below the fixture-contact link.
      g.contype = contact::kRobot;
      g.conaffinity = contact::kObject | (touches_fixtures_ ? contact::kFixture : 0);
      g.condim = 4;  // torsional friction helps pinch grasps and pushing
      body.geoms.push_back(g);
      RobotCollisionShape shape;
      shape.link = link.name;
      shape.type = g.type;
      shape.size = g.size;
      shape.pos = g.pos;
      shape.quat = g.quat;
      shape.mesh = g.mesh;
      robot_.collision_shapes.push_back(shape);
    }

    // The default tool is the deepest link not carried by a prismatic joint (fingers move).
    const bool on_finger = parent_joint != nullptr && parent_joint->type == urdf::Joint::PRISMATIC;
    if (!on_finger && depth_ > deepest_) {
      deepest_ = depth_;
      deepest_link_ = link.name;
    }
    ++depth_;
    for (const auto& j : link.child_joints) {
      const urdf::LinkConstSharedPtr child = FindChild(link, j->child_link_name);
      body.children.push_back(MakeBody(*child, j.get()));
    }
    --depth_;
    touches_fixtures_ = touched_before;
    return body;
  }

  urdf::LinkConstSharedPtr FindChild(const urdf::Link& link, const std::string& name) {
    for (const auto& c : link.child_links) {
      if (c->name == name) return c;
    }
    throw std::runtime_error("URDF file '" + path_ + "': link '" + name + "' not found under '" + link.name + "'");
  }

  void AddJoint(const urdf::Joint& j, Body& body) {
    if (j.type == urdf::Joint::FIXED) return;
    if (j.name.empty())
      throw std::runtime_error("URDF file '" + path_ + "': a joint of link '" + body.name + "' has no name");
    RobotJoint info;
    info.name = j.name;
    info.child_link = j.child_link_name;
    Joint mj;
    mj.name = j.name;
    mj.axis = ToVec(j.axis);
    if (mj.axis.norm() < 1e-9) throw std::runtime_error("URDF joint '" + j.name + "' has a zero axis");
    mj.axis.normalize();
    switch (j.type) {
      case urdf::Joint::REVOLUTE:
        info.kind = RobotJointKind::kRevolute;
        mj.type = JointType::kHinge;
        break;
      case urdf::Joint::CONTINUOUS:
        info.kind = RobotJointKind::kContinuous;
        mj.type = JointType::kHinge;
        break;
      case urdf::Joint::PRISMATIC:
        info.kind = RobotJointKind::kPrismatic;
        mj.type = JointType::kSlide;
        break;
      default:
        throw std::runtime_error("URDF joint '" + j.name +
                                 "': only revolute, continuous, prismatic and fixed joints are supported");
    }
    if (j.limits) {
      info.lower = j.limits->lower;
      info.upper = j.limits->upper;
      info.velocity_limit = j.limits->velocity;
      info.effort_limit = j.limits->effort;
    }
    if (info.kind != RobotJointKind::kContinuous) {
      if (!(info.upper > info.lower)) {
        throw std::runtime_error("URDF joint '" + j.name + "': limits [" + std::to_string(info.lower) + ", " +
                                 std::to_string(info.upper) + "] are empty; expected lower < upper");
      }
      mj.range = std::array<double, 2>{info.lower, info.upper};
    }
    if (info.effort_limit <= 0) {
      throw std::runtime_error("URDF joint '" + j.name + "': effort limit " + std::to_string(info.effort_limit) +
                               " must be positive (servo gains are derived from it)");
    }
    const bool prismatic = info.kind == RobotJointKind::kPrismatic;
    const double kp = options_.gain_per_effort * info.effort_limit;
    mj.damping = options_.damping_per_gain * kp;
    if (j.dynamics) mj.damping += j.dynamics->damping;
    mj.armature = prismatic ? options_.prismatic_armature : options_.revolute_armature;
    body.joints.push_back(mj);

    if (j.mimic) {
      info.mimic_of = j.mimic->joint_name;
      info.mimic_multiplier = j.mimic->multiplier;
      info.mimic_offset = j.mimic->offset;
      JointCoupling c;
      c.name = j.name + "_mimic";
      c.joint_follower = j.name;
      c.joint_leader = j.mimic->joint_name;
      c.multiplier = j.mimic->multiplier;
      c.offset = j.mimic->offset;
      robot_.couplings.push_back(c);
    } else {
      PositionActuator a;
      a.name = j.name + "_servo";
      a.joint = j.name;
      a.kp = kp;
      a.ctrlrange = mj.range ? *mj.range : std::array<double, 2>{-1e3, 1e3};
      a.forcelimit = info.effort_limit;
      robot_.actuators.push_back(a);
    }
    robot_.joints.push_back(info);
  }

  std::string path_;
  fs::path dir_;
  RobotImportOptions options_;
  ImportedRobot robot_;
  bool touches_fixtures_ = false;
  int depth_ = 0;
  int deepest_ = -1;
  std::string deepest_link_;
};

}  // namespace

ImportedRobot ImportUrdf(const std::string& urdf_path, const RobotImportOptions& options) {
  if (!fs::exists(urdf_path)) throw std::runtime_error("URDF file '" + urdf_path + "' does not exist");
  std::ifstream in(urdf_path, std::ios::binary);
  std::ostringstream xml;
  xml << in.rdbuf();
  if (!in) throw std::runtime_error("URDF file '" + urdf_path + "' cannot be read");
  return Importer(urdf_path, fs::path(urdf_path).parent_path(), options).Run(xml.str());
}

ImportedRobot ImportUrdfString(const std::string& urdf_xml, const std::string& mesh_dir, const std::string& name,
                               const RobotImportOptions& options) {
  return Importer(name, mesh_dir, options).Run(urdf_xml);
}

}  // namespace mjbench::sim
