#include "perturbations/distractors.h"

#include <algorithm>
#include <cmath>

namespace mjbench::perturbations {
namespace {

using sim::GeomType;
using sim::Quat;
using sim::Rgba;
using sim::Vec3;

const Quat kLying = Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()));  // local z along x

Quat LyingAt(double yaw) { return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())) * kLying; }

// Parts standing on the table: their z centre is set so that their bottom is at z = 0 when `base`
// is their bottom height.
DistractorPart Box(double hx, double hy, double hz, Rgba rgba, double base = 0, double x = 0, double y = 0) {
  return {GeomType::kBox, Vec3(hx, hy, hz), Vec3(x, y, base + hz), Quat::Identity(), rgba};
}
DistractorPart Can(double r, double half, Rgba rgba, double base = 0, double x = 0, double y = 0) {
  return {GeomType::kCylinder, Vec3(r, half, 0), Vec3(x, y, base + half), Quat::Identity(), rgba};
}
DistractorPart Ball(double r, Rgba rgba, double base = 0) {
  return {GeomType::kSphere, Vec3(r, 0, 0), Vec3(0, 0, base + r), Quat::Identity(), rgba};
}
DistractorPart Egg(double rx, double ry, double rz, Rgba rgba, double base = 0) {
  return {GeomType::kEllipsoid, Vec3(rx, ry, rz), Vec3(0, 0, base + rz), Quat::Identity(), rgba};
}
// A capsule or cylinder lying along x (turned by `yaw`), its centre at (x, y).
DistractorPart Rod(GeomType type, double r, double half, Rgba rgba, double x = 0, double y = 0, double yaw = 0) {
  return {type, Vec3(r, half, 0), Vec3(x, y, r), LyingAt(yaw), rgba};
}

constexpr Rgba kRed = {0.78, 0.12, 0.10, 1}, kBlue = {0.15, 0.30, 0.70, 1}, kYellow = {0.95, 0.80, 0.15, 1},
               kWhite = {0.92, 0.92, 0.90, 1}, kBrown = {0.50, 0.33, 0.18, 1}, kBlack = {0.12, 0.12, 0.12, 1},
               kSilver = {0.70, 0.72, 0.74, 1}, kGreen = {0.35, 0.62, 0.20, 1}, kOrange = {0.95, 0.55, 0.10, 1};

std::vector<DistractorObject> MakeCatalogue() {
  return {
      {"tomato_soup_can", 0.349, {Can(0.0335, 0.0505, kRed)}},
      {"master_chef_can", 0.414, {Can(0.051, 0.07, kBlue)}},
      {"tuna_fish_can", 0.171, {Can(0.043, 0.0168, kSilver)}},
      {"potted_meat_can", 0.370, {Box(0.0255, 0.0485, 0.0418, {0.25, 0.35, 0.65, 1})}},
      {"cracker_box", 0.411, {Box(0.03, 0.079, 0.105, kRed)}},
      {"sugar_box", 0.514, {Box(0.019, 0.0445, 0.0875, kYellow)}},
      {"pudding_box", 0.187, {Box(0.0175, 0.055, 0.0445, kBrown)}},
      {"gelatin_box", 0.097, {Box(0.014, 0.0425, 0.0365, {0.85, 0.20, 0.35, 1})}},
      {"mustard_bottle", 0.603, {Box(0.029, 0.0475, 0.08, kYellow), Can(0.012, 0.015, kYellow, 0.16)}},
      {"bleach_cleanser", 1.131, {Box(0.0325, 0.049, 0.105, kWhite), Can(0.015, 0.02, kBlue, 0.21)}},
      {"mug",
       0.118,
       {Can(0.04, 0.04, {0.80, 0.25, 0.20, 1}),
        {GeomType::kCapsule, Vec3(0.008, 0.02, 0), Vec3(0.048, 0, 0.04), Quat::Identity(), {0.80, 0.25, 0.20, 1}}}},
      {"bowl", 0.147, {Can(0.075, 0.027, {0.85, 0.30, 0.25, 1})}},
      {"plate", 0.279, {Can(0.1, 0.008, kWhite)}},
      {"banana",
       0.066,
       {Rod(GeomType::kCapsule, 0.018, 0.045, kYellow, -0.035, 0, 0.45),
        Rod(GeomType::kCapsule, 0.018, 0.045, kYellow, 0.035, 0, -0.45)}},
      {"apple", 0.068, {Ball(0.037, {0.75, 0.10, 0.10, 1})}},
      {"orange", 0.047, {Ball(0.036, kOrange)}},
      {"lemon",
       0.029,
       {{GeomType::kEllipsoid, Vec3(0.034, 0.026, 0.026), Vec3(0, 0, 0.026), Quat::Identity(), kYellow}}},
      {"peach", 0.033, {Ball(0.029, {0.95, 0.60, 0.40, 1})}},
      // Lying on its side, as a pear comes to rest: stood on its end (taller than wide) it toppled.
      {"pear",
       0.049,
       {Egg(0.035, 0.03, 0.03, kGreen),
        {GeomType::kSphere, Vec3(0.021, 0, 0), Vec3(0.04, 0, 0.021), Quat::Identity(), kGreen}}},
      {"plum", 0.025, {Ball(0.026, {0.40, 0.10, 0.35, 1})}},
      // Wider than tall, so that it sits on its bottom (a taller one toppled).
      {"strawberry", 0.018, {Egg(0.024, 0.024, 0.021, {0.85, 0.10, 0.15, 1})}},
      {"tennis_ball", 0.058, {Ball(0.0325, {0.80, 0.90, 0.20, 1})}},
      {"baseball", 0.148, {Ball(0.037, kWhite)}},
      {"softball", 0.191, {Ball(0.048, {0.90, 0.90, 0.40, 1})}},
      {"golf_ball", 0.046, {Ball(0.0214, kWhite)}},
      {"rubiks_cube", 0.094, {Box(0.0285, 0.0285, 0.0285, {0.20, 0.55, 0.25, 1})}},
      {"foam_brick", 0.028, {Box(0.025, 0.0375, 0.025, kRed)}},
      {"wood_block", 0.729, {Box(0.043, 0.043, 0.1, {0.72, 0.55, 0.35, 1})}},
      {"hammer",
       0.665,
       {Rod(GeomType::kCapsule, 0.013, 0.1, kBrown),
        {GeomType::kBox, Vec3(0.015, 0.05, 0.02), Vec3(0.11, 0, 0.02), Quat::Identity(), kBlack}}},
      {"flat_screwdriver",
       0.098,
       // Capsules: a cylinder lying on the table gets one contact point in MuJoCo 2.2 and crept.
       {Rod(GeomType::kCapsule, 0.015, 0.03, kYellow), Rod(GeomType::kCapsule, 0.004, 0.046, kSilver, 0.095)}},
      {"scissors", 0.082, {Box(0.07, 0.012, 0.004, kSilver), Box(0.03, 0.03, 0.006, {0.20, 0.30, 0.80, 1}, 0, -0.095)}},
      {"spatula",
       0.052,
       {Rod(GeomType::kCapsule, 0.012, 0.08, kBlack),
        {GeomType::kBox, Vec3(0.035, 0.03, 0.003), Vec3(0.13, 0, 0.003), Quat::Identity(), kBlack}}},
      {"large_marker", 0.016, {Rod(GeomType::kCapsule, 0.009, 0.05, kBlack)}},
      {"power_drill",
       0.895,
       {Box(0.035, 0.05, 0.015, kBlack), Can(0.02, 0.055, {0.15, 0.45, 0.70, 1}, 0.03),
        Box(0.03, 0.09, 0.035, {0.15, 0.45, 0.70, 1}, 0.14, 0, 0.03)}},
      {"padlock",
       0.208,
       {Box(0.025, 0.015, 0.03, kSilver),
        {GeomType::kCapsule, Vec3(0.004, 0.012, 0), Vec3(0, 0, 0.072), Quat::Identity(), kSilver}}},
      {"pitcher_base",
       0.178,
       {Can(0.065, 0.1, {0.25, 0.50, 0.80, 1}),
        {GeomType::kCapsule, Vec3(0.01, 0.05, 0), Vec3(0.078, 0, 0.11), Quat::Identity(), {0.25, 0.50, 0.80, 1}}}},
      {"sponge", 0.0062, {Box(0.036, 0.057, 0.0165, {0.95, 0.85, 0.30, 1})}},
  };
}

// Half extents of a part's bounding box in its own frame.
Vec3 PartHalf(const DistractorPart& p) {
  switch (p.type) {
    case GeomType::kSphere:
      return Vec3::Constant(p.size.x());
    case GeomType::kCylinder:
      return Vec3(p.size.x(), p.size.x(), p.size.y());
    case GeomType::kCapsule:
      return Vec3(p.size.x(), p.size.x(), p.size.y() + p.size.x());
    default:
      return p.size;
  }
}

// A can standing on the table touches it through a hidden box foot, not its own end face: in
// MuJoCo 2.2 a cylinder on a box gets one contact point from the general convex collider, a
// bogus one as deep as 2 cm for a flat one, which walks around the rim, so that a bowl wandered
// 40 cm in its first half second and knocked a task's objects over. The foot, the square inside
// the can's end face, 2 mm thick, reaches 0.5 mm below it (the object is raised by as much), so
// the can's own face never meets the table; a box on a box rests on four contacts.
constexpr double kFootThickness = 0.002, kFootBelow = 0.0005;

std::vector<DistractorObject> WithFeet(std::vector<DistractorObject> objects) {
  for (DistractorObject& object : objects) {
    std::vector<DistractorPart> feet;
    for (const DistractorPart& p : object.parts) {
      const bool upright = p.quat.isApprox(Quat::Identity());
      const bool on_table = std::abs(p.pos.z() - p.size.y()) < 1e-9;
      if (p.type != GeomType::kCylinder || !upright || !on_table) continue;
      const double half = p.size.x() * M_SQRT1_2;
      feet.push_back({GeomType::kBox,
                      Vec3(half, half, kFootThickness / 2),
                      Vec3(p.pos.x(), p.pos.y(), kFootThickness / 2),
                      Quat::Identity(),
                      {0, 0, 0, 0}});
    }
    if (feet.empty()) continue;
    for (DistractorPart& p : object.parts) p.pos.z() += kFootBelow;
    object.parts.insert(object.parts.end(), feet.begin(), feet.end());
  }
  return objects;
}

}  // namespace

const std::vector<DistractorObject>& DistractorObjects() {
  static const std::vector<DistractorObject> objects = WithFeet(MakeCatalogue());
  return objects;
}

const std::vector<sim::GeomType>& DistractorSlotParts() {
  static const std::vector<GeomType> parts = {GeomType::kBox,      GeomType::kBox,      GeomType::kCylinder,
                                              GeomType::kCylinder, GeomType::kSphere,   GeomType::kCapsule,
                                              GeomType::kCapsule,  GeomType::kEllipsoid};
  return parts;
}

std::string DistractorBody(int slot) { return "colosseum_distractor" + std::to_string(slot); }
std::string DistractorGeom(int slot, int part) { return DistractorBody(slot) + "_part" + std::to_string(part); }

DistractorExtent ExtentOf(const DistractorObject& object) {
  Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  double radius = 0;
  for (const DistractorPart& p : object.parts) {
    const Vec3 half = p.quat.toRotationMatrix().cwiseAbs() * PartHalf(p);
    lo = lo.cwiseMin(p.pos - half);
    hi = hi.cwiseMax(p.pos + half);
    radius = std::max(radius, std::hypot(p.pos.x(), p.pos.y()) + std::hypot(half.x(), half.y()));
  }
  return {lo.z(), hi.z(), radius, (lo + hi) / 2, hi - lo};
}

}  // namespace mjbench::perturbations
