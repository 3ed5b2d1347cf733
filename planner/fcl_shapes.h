// FCL shapes of MuJoCo geoms and MuJoCo frames as Eigen isometries, shared by the planner's
// collision checker and the volume-overlap test. Internal to the planner library: it includes FCL,
// which nothing outside planner/ sees.
#pragma once

#include <memory>
#include <vector>

#include <fcl/geometry/collision_geometry.h>
#include <fcl/math/triangle.h>
#include <mujoco/mujoco.h>
#include <Eigen/Geometry>

#include "sim/scene.h"

namespace mjbench::planner {

using GeometryPtr = std::shared_ptr<fcl::CollisionGeometryd>;

// World frames of a body and of a geom at the state `d` (after mj_kinematics).
Eigen::Isometry3d BodyFrame(const mjData* d, int body);
Eigen::Isometry3d GeomFrame(const mjData* d, int geom);

// A BVH of triangles (surface only: a point inside a closed mesh is not in the BVH).
GeometryPtr MeshGeometry(const std::vector<fcl::Vector3d>& points, const std::vector<fcl::Triangle>& triangles);
// FCL geometry for a MuJoCo-sized primitive grown by `pad` on every side; nullptr for
// unsupported types.
GeometryPtr PrimitiveGeometry(sim::GeomType type, const Eigen::Vector3d& size, double pad = 0.0);
// FCL geometry for a compiled model geom at its current size (meshes from the compiled vertices,
// in the geom frame); nullptr for height fields.
GeometryPtr ModelGeometry(const mjModel* m, int geom, double pad);

}  // namespace mjbench::planner
