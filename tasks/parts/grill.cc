#include "tasks/parts/grill.h"

#include <cmath>

#include "tasks/parts/geometry.h"

namespace mjbench::tasks::parts {
namespace {

// A capsule or cylinder lying along the body's y axis.
const sim::Quat kAlongY = AxisAngle(sim::Vec3::UnitX(), M_PI / 2);

}  // namespace

sim::Body Grill() {
  const sim::Rgba metal = {0.12, 0.12, 0.13, 1};
  const sim::Rgba steel = {0.72, 0.72, 0.74, 1};
  sim::Body grill;
  grill.name = "grill";
  for (int i = 0; i < 4; ++i) {
    const double x = (i % 2 ? 1 : -1) * (kGrillBoxHalfX - 0.015);
    const double y = (i / 2 ? 1 : -1) * (kGrillBoxHalfY - 0.015);
    grill.geoms.push_back(Cylinder({.name = "grill_leg" + std::to_string(i),
                                    .radius = 0.009,
                                    .half_length = kGrillLegHeight / 2,
                                    .pos = {x, y, kGrillLegHeight / 2},
                                    .rgba = steel}));
  }
  grill.geoms.push_back(Box({.name = "grill_box",
                             .half = {kGrillBoxHalfX, kGrillBoxHalfY, kGrillBoxHalfZ},
                             .pos = {0, 0, kGrillLegHeight + kGrillBoxHalfZ},
                             .rgba = metal}));
  // The glowing bed under the grate (visual only) and the bars across it.
  grill.geoms.push_back(VisualShell(Box({.name = "grill_coals",
                                         .half = {kGrillBoxHalfX - 0.012, kGrillBoxHalfY - 0.012, 0.0008},
                                         .pos = {0, 0, kGrillBoxTop},
                                         .rgba = {0.28, 0.09, 0.05, 1}})));
  for (int k = 0; k < 7; ++k) {
    const double y = -0.06 + 0.02 * k;
    grill.geoms.push_back(Box({.name = "grill_bar" + std::to_string(k),
                               .half = {kGrillBoxHalfX - 0.005, 0.003, kGrillBarHalfZ},
                               .pos = {0, y, kGrillBoxTop + kGrillBarHalfZ},
                               .rgba = steel}));
  }
  // Side handles.
  for (int s : {-1, 1}) {
    grill.geoms.push_back(Box({.name = std::string("grill_handle") + (s < 0 ? "0" : "1"),
                               .half = {0.012, 0.03, 0.006},
                               .pos = {s * (kGrillBoxHalfX + 0.012), 0, kGrillBoxTop - 0.012},
                               .rgba = metal}));
  }
  return grill;
}

sim::Body Chicken() {
  // A drumstick: a meaty capsule with a round end and a bone.
  const sim::Rgba meat = {0.62, 0.34, 0.13, 1};
  const sim::Rgba bone = {0.93, 0.89, 0.78, 1};
  sim::Body b;
  b.name = "chicken";
  b.joints.push_back(sim::FreeJoint("chicken_free"));
  b.geoms = {
      Capsule({.name = "chicken_meat",
               .radius = 0.02,
               .half_length = 0.025,
               .pos = {0, -0.005, 0.02},
               .quat = kAlongY,
               .rgba = meat,
               .mass = 0.7 * kMeatMass}),
      Sphere(
          {.name = "chicken_bulb", .radius = 0.026, .pos = {0, -0.035, 0.026}, .rgba = meat, .mass = 0.2 * kMeatMass}),
      Capsule({.name = "chicken_bone",
               .radius = 0.007,
               .half_length = 0.018,
               .pos = {0, 0.04, 0.016},
               .quat = kAlongY,
               .rgba = bone,
               .mass = 0.05 * kMeatMass}),
      Sphere(
          {.name = "chicken_knob", .radius = 0.011, .pos = {0, 0.062, 0.011}, .rgba = bone, .mass = 0.05 * kMeatMass}),
  };
  return b;
}

sim::Body Steak() {
  // A flat oval steak with grill marks.
  sim::Body b;
  b.name = "steak";
  b.joints.push_back(sim::FreeJoint("steak_free"));
  // MuJoCo 2.2 finds one contact point between an ellipsoid and a box, so a resting ellipsoid
  // rocks: the steak touches things with a hidden box inside the ellipsoid that is seen.
  const sim::Rgba red_meat = {0.58, 0.22, 0.18, 1};
  b.geoms.push_back(VisualShell(Ellipsoid(
      {.name = "steak_meat", .radii = {0.05, 0.03, 0.014}, .pos = {0, 0, 0.014}, .rgba = red_meat, .mass = 0.001})));
  b.geoms.push_back(CollisionOnly(Box({.name = "steak_box",
                                       .half = {0.038, 0.022, 0.011},
                                       .pos = {0, 0, 0.011},
                                       .rgba = red_meat,
                                       .mass = kMeatMass})));
  // Grill marks across the top (visual only).
  for (int k = -1; k <= 1; ++k) {
    b.geoms.push_back(VisualShell(Box({.name = "steak_mark" + std::to_string(k + 1),
                                       .half = {0.004, 0.022, 0.001},
                                       .pos = {0.022 * k, 0, 0.0272},
                                       .rgba = {0.25, 0.08, 0.05, 1},
                                       .mass = 0.0001})));
  }
  return b;
}

double Scale(const Episode& e, const std::string& body) { return e.scene().BodyScale(e.scene().BodyId(body)); }

sim::Quat MeatGrasp(const Episode& e, const std::string& meat) {
  const sim::Pose pose = e.BodyPose(meat);
  const sim::Vec3 open_along = pose.orientation * (meat == kMeats[0] ? sim::Vec3::UnitX() : sim::Vec3::UnitY());
  double yaw = std::atan2(open_along.y(), open_along.x()) - M_PI / 2;
  yaw = std::remainder(yaw, M_PI);  // the grasp is symmetric: take the turn closest to zero
  return TopDownGrasp(yaw);
}

}  // namespace mjbench::tasks::parts
