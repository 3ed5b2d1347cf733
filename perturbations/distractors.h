// The Distractor factor's objects: household things at the sizes and masses of the YCB object
// set, which COLOSSEUM draws its distractors from (78 scanned models that cannot be shipped here),
// each made of a few primitive parts.
//
// MuJoCo 2.2 cannot add a body to a compiled model, so a scene perturbed with distractors compiles
// one free body per distractor of the task's count (a slot), each with one geom of every part kind
// in DistractorSlotParts(); an episode reshapes each slot into its object (sizes, part poses,
// colours, mass) and places it on the table.
#pragma once

#include <string>
#include <vector>

#include "sim/mjcf.h"

namespace mjbench::perturbations {

struct DistractorPart {
  sim::GeomType type = sim::GeomType::kBox;
  sim::Vec3 size = sim::Vec3::Zero();  // MuJoCo sizes: half extents; radius (and half length)
  sim::Vec3 pos = sim::Vec3::Zero();   // in the object's frame, z up, origin on its footprint's centre
  sim::Quat quat = sim::Quat::Identity();
  sim::Rgba rgba = {0.5, 0.5, 0.5, 1};
};

struct DistractorObject {
  std::string name;
  double mass = 0.1;  // kg
  std::vector<DistractorPart> parts;
};

// The catalogue, in a fixed order (records hold an object's index).
const std::vector<DistractorObject>& DistractorObjects();

inline constexpr int kMaxDistractorSlots = 4;  // COLOSSEUM's most per task (move_hanger)
// The kinds of the parts every slot compiles, one geom each; an object uses at most these.
const std::vector<sim::GeomType>& DistractorSlotParts();

std::string DistractorBody(int slot);  // "colosseum_distractor0", ... (tasks have "distractor" bodies of their own)
std::string DistractorGeom(int slot, int part);

// An object's extent in its own frame: the lowest point of its parts (their bounding boxes) and
// the radius of a vertical cylinder about its origin that holds it.
struct DistractorExtent {
  double bottom = 0, top = 0, radius = 0;
  sim::Vec3 centre = sim::Vec3::Zero();   // of the bounding box
  sim::Vec3 extents = sim::Vec3::Zero();  // full sizes of the bounding box
};
DistractorExtent ExtentOf(const DistractorObject& object);

}  // namespace mjbench::perturbations
