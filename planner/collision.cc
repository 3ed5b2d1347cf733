#include "planner/collision.h"

#include <algorithm>
#include <set>
#include <stdexcept>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/ellipsoid.h>
#include <fcl/geometry/shape/halfspace.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <Eigen/Geometry>

#include "planner/fcl_shapes.h"
#include "planner/scratch.h"
#include "sim/mujoco_guard.h"

namespace mjbench::planner {
namespace {

std::string GeomName(const mjModel* m, int g) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, g);
  if (name != nullptr && *name != '\0') return name;
  const char* body = mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[g]);
  return std::string(body != nullptr ? body : "body") + "/geom" + std::to_string(g);
}

}  // namespace

struct FclCollisionChecker::Impl {
  // A shape that moves with the arm: a robot link's collision shape or a grasped body's geom.
  struct Moving {
    GeometryPtr geometry;
    std::unique_ptr<fcl::CollisionObjectd> object;
    int body = -1;            // MuJoCo body carrying it (the hand for attached geoms)
    Eigen::Isometry3d local;  // pose in that body's frame
    std::string name;
    int link = -1;  // index of its link's group (robot shapes), -1 for grasped geoms
    bool checks_world = true;
  };
  struct World {
    int geom = -1;
    int body = -1;
    GeometryPtr geometry;  // padded
    GeometryPtr exact;     // unpadded, for when the body is grasped
    std::unique_ptr<fcl::CollisionObjectd> object;
    std::string name;
    bool infinite = false;                              // a plane: a half-space below it
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // plane normal and offset (world frame)
    double offset = 0.0;
    bool enabled = true;
    Eigen::Vector3d size = Eigen::Vector3d::Zero();  // the model's geom size the shapes were built with
  };
  // Shapes sharing a link (or all grasped geoms), with their common bounding box.
  struct Group {
    std::vector<int> members;  // moving indices
    fcl::AABBd box;
    bool checks_world = true;
  };
  struct LinkPair {
    int a = -1, b = -1;      // groups
    std::vector<int> pairs;  // indices into self_pairs
  };

  // Forward kinematics of the robot's bodies only (mj_kinematics does every body and geom).
  struct FkJoint {
    bool hinge = true;  // else slide
    int qpos = 0;
    Eigen::Vector3d axis, pos;
    double qpos0 = 0.0;
  };
  struct FkBody {
    int body = -1, parent = -1;
    Eigen::Vector3d pos;
    Eigen::Quaterniond quat;
    std::vector<FkJoint> joints;
  };

  const sim::Scene& scene;
  const mjModel* m;  // the scene's model (geometry, kinematic tree)
  CollisionOptions options;
  ScratchData scratch;
  mjData* data = nullptr;

  std::vector<Moving> robot;     // robot shapes (fixed set)
  std::vector<Moving> attached;  // grasped geoms, rebuilt per query
  std::vector<World> world;
  std::vector<Group> groups;                    // one per link with shapes, then the grasped geoms
  std::vector<std::pair<int, int>> self_pairs;  // indices into robot
  std::vector<LinkPair> link_pairs;
  std::vector<uint8_t> self_disabled;   // per self pair: touching at the start
  std::vector<uint8_t> world_disabled;  // (robot + attached) x world: touching at the start

  std::vector<FkBody> fk;                 // robot bodies, parents first
  std::vector<Eigen::Vector3d> body_pos;  // per body id: world frame of the last placement
  std::vector<Eigen::Quaterniond> body_quat;
  Eigen::VectorXd reach;            // per arm joint: farthest moving point from its axis
  std::vector<int> arm_joint_body;  // per arm joint: the body it moves

  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  bool world_set = false;
  uint64_t synced_revision = ~0ull;

  Impl(const sim::Scene& s, CollisionOptions o) : scene(s), m(s.model()), options(o), scratch(s.model()) {
    data = scratch.data();
    request.num_max_contacts = 1;
    request.enable_contact = false;
    request.gjk_solver_type = fcl::GST_LIBCCD;  // measured faster than GST_INDEP here on primitives
    BuildRobot();
    BuildWorld();
    BuildKinematics();
  }

  void BuildRobot() {
    const sim::RobotIndex& r = scene.robot();
    const sim::ImportedRobot& desc = scene.robot_description();
    std::set<int> arm_bodies;
    for (int j : r.arm_joints) arm_bodies.insert(m->jnt_bodyid[j]);
    auto moved_by_arm = [&](int b) {
      for (; b > 0; b = m->body_parentid[b]) {
        if (arm_bodies.count(b) != 0) return true;
      }
      return false;
    };
    std::vector<int> shape_links;  // body ids of links that carry shapes
    for (const sim::RobotCollisionShape& shape : desc.collision_shapes) {
      GeometryPtr geometry;
      if (shape.type == sim::GeomType::kMesh) {
        for (const sim::Mesh& mesh : desc.meshes) {
          if (mesh.name != shape.mesh) continue;
          std::vector<fcl::Vector3d> points;
          std::vector<fcl::Triangle> triangles;
          for (size_t i = 0; i + 2 < mesh.vertices.size(); i += 3) {
            points.emplace_back(mesh.vertices[i], mesh.vertices[i + 1], mesh.vertices[i + 2]);
          }
          for (size_t i = 0; i + 2 < mesh.faces.size(); i += 3) {
            triangles.emplace_back(mesh.faces[i], mesh.faces[i + 1], mesh.faces[i + 2]);
          }
          geometry = MeshGeometry(points, triangles);
        }
      } else {
        geometry = PrimitiveGeometry(shape.type, shape.size);
      }
      if (!geometry) {
        throw std::runtime_error("collision shape of link '" + shape.link + "' has an unsupported type for FCL");
      }
      Moving s;
      s.geometry = geometry;
      s.object = std::make_unique<fcl::CollisionObjectd>(geometry);
      s.body = mj_name2id(m, mjOBJ_BODY, shape.link.c_str());
      if (s.body < 0)
        throw std::runtime_error("collision shape names link '" + shape.link + "', not a body of the model");
      s.local = Eigen::Isometry3d::Identity();
      s.local.linear() = shape.quat.normalized().toRotationMatrix();
      s.local.translation() = shape.pos;
      s.name = shape.link;
      s.checks_world = moved_by_arm(s.body);
      auto it = std::find(shape_links.begin(), shape_links.end(), s.body);
      s.link = static_cast<int>(it - shape_links.begin());
      if (it == shape_links.end()) shape_links.push_back(s.body);
      robot.push_back(std::move(s));
    }

    // Tree of the shape-carrying links: a link's parent is its nearest ancestor carrying shapes.
    const int nl = static_cast<int>(shape_links.size());
    std::vector<int> parent(nl, -1), depth(nl, 0);
    for (int i = 0; i < nl; ++i) {
      for (int b = m->body_parentid[shape_links[i]]; b > 0 && parent[i] < 0; b = m->body_parentid[b]) {
        auto it = std::find(shape_links.begin(), shape_links.end(), b);
        if (it != shape_links.end()) parent[i] = static_cast<int>(it - shape_links.begin());
      }
    }
    for (int i = 0; i < nl; ++i) {
      for (int p = parent[i]; p >= 0; p = parent[p]) ++depth[i];
    }
    auto distance = [&](int a, int b) {
      int d = 0;
      while (a != b) {
        if (depth[a] >= depth[b]) {
          a = parent[a];
        } else {
          b = parent[b];
        }
        ++d;
        if (a < 0 || b < 0) return 1 << 20;  // separate trees
      }
      return d;
    };
    std::set<int> gripper_bodies;
    if (r.hand_body >= 0) gripper_bodies.insert(r.hand_body);
    for (int j : r.gripper_joints) gripper_bodies.insert(m->jnt_bodyid[j]);
    for (size_t a = 0; a < robot.size(); ++a) {
      for (size_t b = a + 1; b < robot.size(); ++b) {
        const Moving& sa = robot[a];
        const Moving& sb = robot[b];
        if (sa.link == sb.link || distance(sa.link, sb.link) <= 2) continue;
        if (gripper_bodies.count(sa.body) != 0 && gripper_bodies.count(sb.body) != 0) continue;
        if (!sa.checks_world && !sb.checks_world) continue;  // neither moves
        self_pairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
      }
    }
    // Link-level boxes cull most pairs before the shapes' own boxes are compared.
    groups.resize(shape_links.size() + 1);
    for (size_t i = 0; i < robot.size(); ++i) {
      groups[robot[i].link].members.push_back(static_cast<int>(i));
      groups[robot[i].link].checks_world = robot[i].checks_world;
    }
    for (size_t p = 0; p < self_pairs.size(); ++p) {
      const int la = robot[self_pairs[p].first].link, lb = robot[self_pairs[p].second].link;
      auto it = std::find_if(link_pairs.begin(), link_pairs.end(),
                             [&](const LinkPair& lp) { return lp.a == la && lp.b == lb; });
      if (it == link_pairs.end()) {
        link_pairs.push_back({la, lb, {}});
        it = link_pairs.end() - 1;
      }
      it->pairs.push_back(static_cast<int>(p));
    }
  }

  void BuildKinematics() {
    std::vector<int> bodies = scene.robot().link_bodies;
    std::sort(bodies.begin(), bodies.end());  // MuJoCo numbers parents before children
    for (int b : bodies) {
      FkBody f;
      f.body = b;
      f.parent = m->body_parentid[b];
      f.pos = Eigen::Vector3d(m->body_pos[3 * b], m->body_pos[3 * b + 1], m->body_pos[3 * b + 2]);
      f.quat = Eigen::Quaterniond(m->body_quat[4 * b], m->body_quat[4 * b + 1], m->body_quat[4 * b + 2],
                                  m->body_quat[4 * b + 3]);
      for (int j = m->body_jntadr[b]; j >= 0 && j < m->body_jntadr[b] + m->body_jntnum[b]; ++j) {
        if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) {
          throw std::runtime_error("robot joint " + std::to_string(j) + " is neither a hinge nor a slide");
        }
        FkJoint fj;
        fj.hinge = m->jnt_type[j] == mjJNT_HINGE;
        fj.qpos = m->jnt_qposadr[j];
        fj.axis = Eigen::Vector3d(m->jnt_axis[3 * j], m->jnt_axis[3 * j + 1], m->jnt_axis[3 * j + 2]);
        fj.pos = Eigen::Vector3d(m->jnt_pos[3 * j], m->jnt_pos[3 * j + 1], m->jnt_pos[3 * j + 2]);
        fj.qpos0 = m->qpos0[fj.qpos];
        f.joints.push_back(fj);
      }
      fk.push_back(f);
    }
    body_pos.assign(m->nbody, Eigen::Vector3d::Zero());
    body_quat.assign(m->nbody, Eigen::Quaterniond::Identity());
    for (int j : scene.robot().arm_joints) arm_joint_body.push_back(m->jnt_bodyid[j]);
    ComputeReach();
  }

  // A configuration-free bound: the distance from joint i's anchor to a point on body b is at
  // most |joint pos| plus the lengths of the body offsets on the way down to b, plus the point's
  // distance from b's origin. (Rotating about an axis moves a point by at most its distance from
  // the anchor times the angle.)
  void ComputeReach() {
    const sim::RobotIndex& r = scene.robot();
    reach = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(r.arm_joints.size()));
    auto extent = [](const Moving& s) {
      const fcl::CollisionGeometryd& g = *s.geometry;
      return s.local.translation().norm() + g.aabb_center.norm() + g.aabb_radius;
    };
    for (size_t i = 0; i < r.arm_joints.size(); ++i) {
      const int joint = r.arm_joints[i];
      const int jbody = arm_joint_body[i];
      const double anchor =
          Eigen::Vector3d(m->jnt_pos[3 * joint], m->jnt_pos[3 * joint + 1], m->jnt_pos[3 * joint + 2]).norm();
      double best = 0.0;
      for (size_t k = 0; k < moving_count(); ++k) {
        const Moving& s = MovingAt(k);
        double chain = 0.0;
        int b = s.body;
        for (; b > 0 && b != jbody; b = m->body_parentid[b]) {
          chain += Eigen::Vector3d(m->body_pos[3 * b], m->body_pos[3 * b + 1], m->body_pos[3 * b + 2]).norm();
        }
        if (b != jbody) continue;  // not moved by this joint
        best = std::max(best, anchor + chain + extent(s));
      }
      reach[static_cast<Eigen::Index>(i)] = best;
    }
  }

  // MuJoCo's body placement (mj_kinematics) restricted to the robot: frame = parent * local,
  // then each joint about its anchor (hinge) or along its axis (slide), relative to qpos0.
  void RobotKinematics() {
    for (const FkBody& f : fk) {
      Eigen::Quaterniond q = body_quat[f.parent] * f.quat;
      Eigen::Vector3d p = body_pos[f.parent] + body_quat[f.parent] * f.pos;
      for (const FkJoint& j : f.joints) {
        const double v = data->qpos[j.qpos] - j.qpos0;
        if (j.hinge) {
          const Eigen::Vector3d anchor = p + q * j.pos;
          q = q * Eigen::Quaterniond(Eigen::AngleAxisd(v, j.axis));
          p = anchor - q * j.pos;
        } else {
          p += q * (j.axis * v);
        }
      }
      body_quat[f.body] = q.normalized();
      body_pos[f.body] = p;
    }
  }

  Eigen::Isometry3d Frame(int body) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = body_quat[body].toRotationMatrix();
    T.translation() = body_pos[body];
    return T;
  }

  // False when the box lies entirely above the plane of half-space w.
  static bool MayTouch(const fcl::AABBd& box, const World& w) {
    if (!w.infinite) return box.overlap(w.object->getAABB());
    const Eigen::Vector3d c = box.center(), h = 0.5 * (box.max_ - box.min_);
    return w.normal.dot(c) - w.normal.cwiseAbs().dot(h) <= w.offset;
  }

  void BuildWorld() {
    const sim::RobotIndex& r = scene.robot();
    std::set<int> robot_bodies(r.link_bodies.begin(), r.link_bodies.end());
    // The robot's collision masks, to apply MuJoCo's contype/conaffinity rule.
    int robot_contype = 0, robot_conaffinity = 0;
    for (int g = 0; g < m->ngeom; ++g) {
      if (robot_bodies.count(m->geom_bodyid[g]) == 0) continue;
      robot_contype |= m->geom_contype[g];
      robot_conaffinity |= m->geom_conaffinity[g];
    }
    for (int g = 0; g < m->ngeom; ++g) {
      if (robot_bodies.count(m->geom_bodyid[g]) != 0) continue;
      const bool touches =
          (m->geom_contype[g] & robot_conaffinity) != 0 || (m->geom_conaffinity[g] & robot_contype) != 0;
      if (!touches) continue;
      GeometryPtr geometry = ModelGeometry(m, g, options.padding);
      if (!geometry) continue;
      World w;
      w.geom = g;
      w.body = m->geom_bodyid[g];
      w.geometry = geometry;
      w.exact = options.padding > 0 ? ModelGeometry(m, g, 0.0) : geometry;
      w.object = std::make_unique<fcl::CollisionObjectd>(geometry);
      w.name = GeomName(m, g);
      w.infinite = m->geom_type[g] == mjGEOM_PLANE;
      w.size = Eigen::Vector3d(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
      world.push_back(std::move(w));
    }
  }

  // Rebuilds the shapes of world geoms whose size differs from what they were built with.
  void ResizeWorld() {
    for (World& w : world) {
      const Eigen::Vector3d size(m->geom_size[3 * w.geom], m->geom_size[3 * w.geom + 1], m->geom_size[3 * w.geom + 2]);
      if (size == w.size) continue;
      w.geometry = ModelGeometry(m, w.geom, options.padding);
      w.exact = options.padding > 0 ? ModelGeometry(m, w.geom, 0.0) : w.geometry;
      w.object = std::make_unique<fcl::CollisionObjectd>(w.geometry);
      w.size = size;
    }
  }

  void PlaceRobot(std::span<const double> q) {
    const sim::RobotIndex& r = scene.robot();
    for (size_t i = 0; i < r.arm_qpos.size(); ++i) data->qpos[r.arm_qpos[i]] = q[i];
    RobotKinematics();
    for (Moving& s : robot) {
      s.object->setTransform(Frame(s.body) * s.local);
      s.object->computeAABB();
    }
    if (!attached.empty()) {
      const Eigen::Isometry3d hand = Frame(r.hand_body);
      for (Moving& s : attached) {
        s.object->setTransform(hand * s.local);
        s.object->computeAABB();
      }
    }
    for (Group& g : groups) {
      if (g.members.empty()) continue;
      g.box = MovingAt(g.members.front()).object->getAABB();
      for (size_t k = 1; k < g.members.size(); ++k) g.box += MovingAt(g.members[k]).object->getAABB();
    }
  }

  bool Collide(const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b) {
    result.clear();
    fcl::collide(a, b, request, result);
    return result.isCollision();
  }

  const Moving& MovingAt(size_t i) const { return i < robot.size() ? robot[i] : attached[i - robot.size()]; }
  size_t moving_count() const { return robot.size() + attached.size(); }

  // Collisions at the placed configuration. With `record`, every colliding pair is disabled
  // (start contacts) instead of returning at the first one.
  bool Check(std::string* what, bool record) {
    const size_t nw = world.size();
    for (const Group& g : groups) {
      if (!g.checks_world || g.members.empty()) continue;
      for (size_t k = 0; k < nw; ++k) {
        const World& w = world[k];
        if (!w.enabled || !MayTouch(g.box, w)) continue;
        for (int i : g.members) {
          const Moving& s = MovingAt(static_cast<size_t>(i));
          if (world_disabled[i * nw + k] != 0 || !MayTouch(s.object->getAABB(), w)) continue;
          if (!Collide(s.object.get(), w.object.get())) continue;
          if (record) {
            world_disabled[i * nw + k] = 1;
            continue;
          }
          if (what != nullptr) *what = s.name + " vs " + w.name;
          return true;
        }
      }
    }
    for (const LinkPair& lp : link_pairs) {
      if (!groups[lp.a].box.overlap(groups[lp.b].box)) continue;
      for (int p : lp.pairs) {
        if (self_disabled[p] != 0) continue;
        const Moving& a = robot[self_pairs[p].first];
        const Moving& b = robot[self_pairs[p].second];
        if (!a.object->getAABB().overlap(b.object->getAABB())) continue;
        if (!Collide(a.object.get(), b.object.get())) continue;
        if (record) {
          self_disabled[p] = 1;
          continue;
        }
        if (what != nullptr) *what = a.name + " vs " + b.name + " (self)";
        return true;
      }
    }
    return false;
  }
};

FclCollisionChecker::FclCollisionChecker(const sim::Scene& scene, CollisionOptions options)
    : impl_(std::make_unique<Impl>(scene, options)) {}

double FclCollisionChecker::MotionBound(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  return impl_->reach.dot((b - a).cwiseAbs());
}

const Eigen::VectorXd& FclCollisionChecker::joint_reach() const { return impl_->reach; }

FclCollisionChecker::~FclCollisionChecker() = default;

int FclCollisionChecker::dof() const { return static_cast<int>(impl_->scene.robot().arm_qpos.size()); }
int FclCollisionChecker::world_geom_count() const { return static_cast<int>(impl_->world.size()); }
int FclCollisionChecker::robot_shape_count() const { return static_cast<int>(impl_->robot.size()); }

void FclCollisionChecker::SetWorld(const mjData* state, const CollisionQuery& query) {
  Impl& s = *impl_;
  const mjModel* m = s.m;
  // Everything from the state's qpos through our own mj_kinematics: after mj_step, the state's
  // own frames lag its qpos by one step.
  mju_copy(s.data->qpos, state->qpos, m->nq);
  mjData* d = s.data;
  // The scene's per-episode edits (a task base placed, a static body moved, a geom resized) since
  // the last query: bring them over.
  if (s.synced_revision != s.scene.revision()) {
    s.scratch.SyncEdits(m);
    s.ResizeWorld();
    s.synced_revision = s.scene.revision();
  }
  const mjModel* km = s.scratch.model();
  sim::RunGuarded([km, d] { mj_kinematics(km, d); });
  for (int b = 0; b < m->nbody; ++b) {
    s.body_pos[b] = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * b);
    s.body_quat[b] = Eigen::Quaterniond(d->xquat[4 * b], d->xquat[4 * b + 1], d->xquat[4 * b + 2], d->xquat[4 * b + 3]);
  }
  std::set<int> ignored(query.ignored_bodies.begin(), query.ignored_bodies.end());
  std::set<int> attached(query.attached_bodies.begin(), query.attached_bodies.end());
  const int hand = s.scene.robot().hand_body;
  if (!attached.empty() && hand < 0) throw std::invalid_argument("attached bodies need a hand body in the robot");
  const Eigen::Isometry3d hand_frame = hand >= 0 ? BodyFrame(d, hand) : Eigen::Isometry3d::Identity();
  s.attached.clear();
  for (Impl::World& w : s.world) {
    const Eigen::Isometry3d frame = GeomFrame(d, w.geom);
    w.object->setTransform(frame);
    w.object->computeAABB();
    w.normal = frame.linear().col(2);
    w.offset = w.normal.dot(frame.translation());
    w.enabled = ignored.count(w.body) == 0 && attached.count(w.body) == 0;
    if (attached.count(w.body) != 0) {
      Impl::Moving a;
      a.geometry = w.exact;
      a.object = std::make_unique<fcl::CollisionObjectd>(w.exact);
      a.body = hand;
      a.local = hand_frame.inverse() * frame;
      a.name = w.name + " (grasped)";
      s.attached.push_back(std::move(a));
    }
  }
  Impl::Group& grasped = s.groups.back();
  grasped.members.clear();
  for (size_t i = 0; i < s.attached.size(); ++i) grasped.members.push_back(static_cast<int>(s.robot.size() + i));
  s.world_disabled.assign(s.moving_count() * s.world.size(), 0);
  s.ComputeReach();
  s.self_disabled.assign(s.self_pairs.size(), 0);
  s.world_set = true;
  if (query.ignore_start_contacts) {
    const sim::RobotIndex& r = s.scene.robot();
    std::vector<double> q(r.arm_qpos.size());
    for (size_t i = 0; i < q.size(); ++i) q[i] = d->qpos[r.arm_qpos[i]];
    s.PlaceRobot(q);
    s.Check(nullptr, true);
  }
}

bool FclCollisionChecker::IsCollisionFree(std::span<const double> q) {
  Impl& s = *impl_;
  if (!s.world_set) throw std::logic_error("FclCollisionChecker: SetWorld() must be called before checking");
  ++checks_;
  s.PlaceRobot(q);
  return !s.Check(nullptr, false);
}

std::string FclCollisionChecker::DescribeCollision(const Eigen::VectorXd& q) {
  Impl& s = *impl_;
  if (!s.world_set) throw std::logic_error("FclCollisionChecker: SetWorld() must be called before checking");
  s.PlaceRobot(std::span<const double>(q.data(), q.size()));
  std::string what;
  s.Check(&what, false);
  return what;
}

std::vector<std::string> FclCollisionChecker::IgnoredStartContacts() const {
  const Impl& s = *impl_;
  std::vector<std::string> pairs;
  const size_t nw = s.world.size();
  for (size_t i = 0; i < s.moving_count(); ++i) {
    for (size_t k = 0; k < nw; ++k) {
      if (s.world_disabled[i * nw + k] != 0) pairs.push_back(s.MovingAt(i).name + " vs " + s.world[k].name);
    }
  }
  for (size_t p = 0; p < s.self_pairs.size(); ++p) {
    if (s.self_disabled[p] != 0) {
      pairs.push_back(s.robot[s.self_pairs[p].first].name + " vs " + s.robot[s.self_pairs[p].second].name);
    }
  }
  return pairs;
}

}  // namespace mjbench::planner
