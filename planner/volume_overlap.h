// Whether a body's collision geometry overlaps a solid box or cylinder: the test behind RLBench's
// proximity sensors, which detect an object when any part of it lies inside the sensor's volume.
// Exact on MuJoCo's shapes (FCL): primitives as solids, meshes as their triangles (a mesh counts
// when a triangle reaches into the volume, as CoppeliaSim's sensors see surfaces).
#pragma once

#include <memory>

#include <mujoco/mujoco.h>
#include <Eigen/Geometry>

namespace mjbench::planner {

struct SolidVolume {
  enum class Shape { kBox, kCylinder };
  Shape shape = Shape::kBox;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // in the world; a cylinder's axis is its z
  // Half extents of a box; a cylinder's radius is x, its half height z (y is not used).
  Eigen::Vector3d half_extents = Eigen::Vector3d::Constant(0.01);

  bool Contains(const Eigen::Vector3d& world_point) const;
};

class BodyOverlap {
 public:
  // The collision geoms (contype or conaffinity set; planes left out) of `body` and of the bodies
  // fixed to it (descendants with no joint on the way). Throws std::out_of_range for a bad id.
  BodyOverlap(const mjModel* m, int body);
  ~BodyOverlap();
  BodyOverlap(BodyOverlap&&) noexcept;
  BodyOverlap& operator=(BodyOverlap&&) noexcept;

  // True when one of the geoms overlaps the volume at the state `d` (after mj_kinematics). A
  // body without collision geoms (a frame such as the tool point: RLBench's dummies) counts when
  // its origin is inside. Shapes follow size edits of the model (sim::Scene::SetGeomSize).
  bool Overlaps(const mjData* d, const SolidVolume& volume);
  int geom_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mjbench::planner
