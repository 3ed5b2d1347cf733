// The one vocabulary every task builds its objects with: shape factories whose arguments are
// named (designated initialisers), so that a half extent cannot be passed where a position was
// meant, plus the three roles a geom plays (seen and touched, only seen, only touched) and the
// angle helpers the experts share.
//
//   body.geoms.push_back(parts::Box({.name = "block", .half = {0.03, 0.03, 0.02}, .rgba = kRed}));
//   body.geoms.push_back(parts::VisualOnly(parts::Cylinder({.name = "mark", .radius = 0.02,
//                                                            .half_length = 0.001, .pos = {0, 0, 0.04}})));
//
// Every geom made here has the default contact class (touches objects and the robot; see
// sim/mjcf.h contact::) and MuJoCo's default friction; its mass comes from `mass` when given,
// else from the default density (1000 kg/m^3) and its volume. A field left out is an error at
// compile time if it has no default (name, the size fields) and a clear exception otherwise.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "sim/mjcf.h"

namespace mjbench::tasks::parts {

inline constexpr sim::Rgba kDefaultGrey = {0.5, 0.5, 0.5, 1.0};

// A box of half extents `half` centred at `pos` in its body's frame.
struct BoxShape {
  std::string name;
  sim::Vec3 half;
  sim::Vec3 pos = sim::Vec3::Zero();
  sim::Quat quat = sim::Quat::Identity();
  sim::Rgba rgba = kDefaultGrey;
  std::optional<double> mass = std::nullopt;
};
// A cylinder along its local z (turned by `quat`).
struct CylinderShape {
  std::string name;
  double radius;
  double half_length;
  sim::Vec3 pos = sim::Vec3::Zero();
  sim::Quat quat = sim::Quat::Identity();
  sim::Rgba rgba = kDefaultGrey;
  std::optional<double> mass = std::nullopt;
};
// A capsule: a cylinder of `half_length` along local z with hemispherical caps of `radius`; the
// same fields as a cylinder.
using CapsuleShape = CylinderShape;
struct SphereShape {
  std::string name;
  double radius;
  sim::Vec3 pos = sim::Vec3::Zero();
  sim::Rgba rgba = kDefaultGrey;
  std::optional<double> mass = std::nullopt;
};
// An ellipsoid with semi-axes `radii` along its local x, y, z.
struct EllipsoidShape {
  std::string name;
  sim::Vec3 radii;
  sim::Vec3 pos = sim::Vec3::Zero();
  sim::Quat quat = sim::Quat::Identity();
  sim::Rgba rgba = kDefaultGrey;
  std::optional<double> mass = std::nullopt;
};

sim::Geom Box(const BoxShape& shape);
sim::Geom Cylinder(const CylinderShape& shape);
sim::Geom Capsule(const CapsuleShape& shape);
sim::Geom Sphere(const SphereShape& shape);
sim::Geom Ellipsoid(const EllipsoidShape& shape);
// A box between two corners, in its body's frame.
sim::Geom BoxBetween(const std::string& name, const sim::Vec3& lo, const sim::Vec3& hi, const sim::Rgba& rgba);
// The box between two corners as pieces[0] x pieces[1] x pieces[2] boxes that fill it, named name
// followed by the piece's three indices. A large fixture cut so (a fridge, a dishwasher) leaves the
// distractor factor, which keeps off every geom's bounding circle, more of the table.
void AddCutBox(sim::Body& body, const std::string& name, const sim::Vec3& lo, const sim::Vec3& hi,
               const std::array<int, 3>& pieces, const sim::Rgba& rgba);

// Roles. A geom is seen and touched unless one of these says otherwise.
// Only seen, weighing nothing: markers, decorations, target areas.
sim::Geom VisualOnly(sim::Geom geom);
// Only seen, but still counted in its body's mass and inertia: the visible round shell of an
// object whose contacts come from hidden boxes inside it (MuJoCo 2.2's cylinder-on-box contact
// is a single point and rocks; tasks/README.md).
sim::Geom VisualShell(sim::Geom geom);
// Only touched: hidden from the cameras (group 3), e.g. the boxes inside a VisualShell.
sim::Geom CollisionOnly(sim::Geom geom);

// Rotation by `yaw` about the world (or body) z axis.
sim::Quat Yaw(double yaw);
// Rotation by `angle` about a unit axis.
sim::Quat AxisAngle(const sim::Vec3& axis, double angle);
// The rotation whose columns are the given (orthonormal) axes: a frame written as where its x, y
// and z point.
sim::Quat FromAxes(const sim::Vec3& x, const sim::Vec3& y, const sim::Vec3& z);

// Angles. One helper per question an expert asks:
// `a` wrapped into [-pi, pi).
double WrapAngle(double a);
// The angle among {angle + k period} closest to `reference` (a grasp with a period-fold symmetry).
double NearestTurn(double angle, double period, double reference);
// A yaw of a two-fold symmetric top-down grasp, yaw or yaw + pi, whichever lies in [-pi/2, pi/2).
double SymmetricYaw(double yaw);

}  // namespace mjbench::tasks::parts
