#include "planner/fcl_shapes.h"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/ellipsoid.h>
#include <fcl/geometry/shape/halfspace.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>

namespace mjbench::planner {

Eigen::Isometry3d BodyFrame(const mjData* d, int body) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * body);
  T.translation() = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * body);
  return T;
}

Eigen::Isometry3d GeomFrame(const mjData* d, int geom) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->geom_xmat + 9 * geom);
  T.translation() = Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * geom);
  return T;
}

GeometryPtr MeshGeometry(const std::vector<fcl::Vector3d>& points, const std::vector<fcl::Triangle>& triangles) {
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(points.size()));
  bvh->addSubModel(points, triangles);
  bvh->endModel();
  return bvh;
}

GeometryPtr PrimitiveGeometry(sim::GeomType type, const Eigen::Vector3d& s, double pad) {
  switch (type) {
    case sim::GeomType::kBox:
      return std::make_shared<fcl::Boxd>(2 * (s.x() + pad), 2 * (s.y() + pad), 2 * (s.z() + pad));
    case sim::GeomType::kSphere:
      return std::make_shared<fcl::Sphered>(s.x() + pad);
    case sim::GeomType::kCapsule:
      return std::make_shared<fcl::Capsuled>(s.x() + pad, 2 * s.y());
    case sim::GeomType::kCylinder:
      return std::make_shared<fcl::Cylinderd>(s.x() + pad, 2 * (s.y() + pad));
    case sim::GeomType::kEllipsoid:
      return std::make_shared<fcl::Ellipsoidd>(s.x() + pad, s.y() + pad, s.z() + pad);
    case sim::GeomType::kPlane:
      return std::make_shared<fcl::Halfspaced>(fcl::Vector3d::UnitZ(), pad);
    default:
      return nullptr;
  }
}

GeometryPtr ModelGeometry(const mjModel* m, int g, double pad) {
  const Eigen::Vector3d s(m->geom_size[3 * g], m->geom_size[3 * g + 1], m->geom_size[3 * g + 2]);
  switch (m->geom_type[g]) {
    case mjGEOM_PLANE:
      return PrimitiveGeometry(sim::GeomType::kPlane, s, pad);
    case mjGEOM_SPHERE:
      return PrimitiveGeometry(sim::GeomType::kSphere, s, pad);
    case mjGEOM_CAPSULE:
      return PrimitiveGeometry(sim::GeomType::kCapsule, s, pad);
    case mjGEOM_ELLIPSOID:
      return PrimitiveGeometry(sim::GeomType::kEllipsoid, s, pad);
    case mjGEOM_CYLINDER:
      return PrimitiveGeometry(sim::GeomType::kCylinder, s, pad);
    case mjGEOM_BOX:
      return PrimitiveGeometry(sim::GeomType::kBox, s, pad);
    case mjGEOM_MESH: {
      const int mesh = m->geom_dataid[g];
      if (mesh < 0) return nullptr;
      std::vector<fcl::Vector3d> points;
      std::vector<fcl::Triangle> triangles;
      const float* v = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
      for (int i = 0; i < m->mesh_vertnum[mesh]; ++i) points.emplace_back(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
      const int* f = m->mesh_face + 3 * m->mesh_faceadr[mesh];
      for (int i = 0; i < m->mesh_facenum[mesh]; ++i) triangles.emplace_back(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
      return MeshGeometry(points, triangles);
    }
    default:
      return nullptr;  // height fields are not supported as obstacles
  }
}

}  // namespace mjbench::planner
