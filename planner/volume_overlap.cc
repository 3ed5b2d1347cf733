#include "planner/volume_overlap.h"

#include <stdexcept>
#include <string>
#include <vector>

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>

#include "planner/fcl_shapes.h"

namespace mjbench::planner {

bool SolidVolume::Contains(const Eigen::Vector3d& world_point) const {
  const Eigen::Vector3d p = pose.inverse() * world_point;
  if (shape == Shape::kBox) return (p.cwiseAbs().array() <= half_extents.array()).all();
  return std::abs(p.z()) <= half_extents.z() && p.head<2>().norm() <= half_extents.x();
}

struct BodyOverlap::Impl {
  struct Part {
    int geom;
    Eigen::Vector3d size;  // the size the shape was built with
    GeometryPtr shape;
  };
  const mjModel* m;
  int body;
  std::vector<Part> parts;
  // The volume's FCL shape, kept between calls: a condition asks about the same volume at every
  // control tick.
  SolidVolume::Shape solid_shape = SolidVolume::Shape::kBox;
  Eigen::Vector3d solid_half = Eigen::Vector3d::Constant(-1.0);
  GeometryPtr solid;
};

BodyOverlap::BodyOverlap(const mjModel* m, int body) : impl_(std::make_unique<Impl>()) {
  if (body < 0 || body >= m->nbody) {
    throw std::out_of_range("body id " + std::to_string(body) + " is not in the model (0.." +
                            std::to_string(m->nbody - 1) + ")");
  }
  impl_->m = m;
  impl_->body = body;
  for (int g = 0; g < m->ngeom; ++g) {
    if ((m->geom_contype[g] | m->geom_conaffinity[g]) == 0 || m->geom_type[g] == mjGEOM_PLANE) continue;
    // Fixed to `body`: the geom's body is `body` or below it with no joint from there up to it.
    int b = m->geom_bodyid[g];
    while (b != body && b > 0 && m->body_jntnum[b] == 0) b = m->body_parentid[b];
    if (b != body) continue;
    GeometryPtr shape = ModelGeometry(m, g, 0.0);
    if (!shape) continue;
    impl_->parts.push_back({g, Eigen::Map<const Eigen::Vector3d>(m->geom_size + 3 * g), shape});
  }
}

BodyOverlap::~BodyOverlap() = default;
BodyOverlap::BodyOverlap(BodyOverlap&&) noexcept = default;
BodyOverlap& BodyOverlap::operator=(BodyOverlap&&) noexcept = default;

int BodyOverlap::geom_count() const { return static_cast<int>(impl_->parts.size()); }

bool BodyOverlap::Overlaps(const mjData* d, const SolidVolume& volume) {
  if (impl_->parts.empty()) return volume.Contains(Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * impl_->body));
  const Eigen::Vector3d& h = volume.half_extents;
  GeometryPtr& solid = impl_->solid;
  if (!solid || impl_->solid_shape != volume.shape || impl_->solid_half != h) {
    if (volume.shape == SolidVolume::Shape::kBox) {
      solid = std::make_shared<fcl::Boxd>(2 * h.x(), 2 * h.y(), 2 * h.z());
    } else {
      solid = std::make_shared<fcl::Cylinderd>(h.x(), 2 * h.z());
    }
    impl_->solid_shape = volume.shape;
    impl_->solid_half = h;
  }
  const mjModel* m = impl_->m;
  fcl::CollisionRequestd request;  // a yes or no: one contact, no contact details
  for (Impl::Part& part : impl_->parts) {
    const Eigen::Map<const Eigen::Vector3d> size(m->geom_size + 3 * part.geom);
    if (size != part.size) {
      part.shape = ModelGeometry(m, part.geom, 0.0);
      part.size = size;
    }
    fcl::CollisionResultd result;
    if (fcl::collide(part.shape.get(), GeomFrame(d, part.geom), solid.get(), volume.pose, request, result) > 0) {
      return true;
    }
  }
  return false;
}

}  // namespace mjbench::planner
