// Distractor: COLOSSEUM's count of household objects (distractors.h) on the table, drawn with
// replacement from the catalogue by the factor's stream, upright (COLOSSEUM spawns them without
// rotation), resting on the table top.
//
// COLOSSEUM samples their positions in the task's spawn boundary with a minimum distance of 5 cm
// between them, before the task places its own objects, which may then land on them. Here they
// are placed after the task's set-up, in the region where RLBench's tasks place their objects
// (sim::SpawnRegion), so that none overlaps a task object (5 cm apart, as from each other) or
// stands within a hand's half width of a position the expert's keyframes move the hand to, nor
// on the robot's base. The arm's links are kept clear by the reset's reachability check, which counts distractors as
// obstacles (ExpertObstacles): a placement where every IK solution of a keyframe puts a link into
// one is drawn again. A draw that finds no free spot in kTries asks for another placement of the
// task (tasks::PlacementError), as any failed placement does.
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "perturbations/distractors.h"
#include "perturbations/factor.h"
#include "tasks/parts/hand.h"

namespace mjbench::perturbations {

std::map<std::string, FactorFactory> DistractorFactors();

namespace {

constexpr int kTries = 100;
constexpr double kMinDistance = 0.05;  // COLOSSEUM's min_distance
constexpr double kTinySize = 0.002;    // a slot's unused parts, inside the object
constexpr double kWristLength = 0.2;   // tool point to the wrist (panda_link7's far side), along the approach
constexpr double kWristStep = 0.05;
constexpr double kTallest = 0.3;  // above the table: no catalogue object reaches higher
// Where a slot compiles (every episode moves each slot onto the table): off the table, apart.
const sim::Vec3 kCompiledAt(2.55, -1.2, 0.03);
const sim::Vec3 kCompiledStep(0, 0.8, 0);

struct Circle {
  double x = 0, y = 0, r = 0;
};

bool Clear(const Circle& c, const std::vector<Circle>& others, double gap) {
  for (const Circle& o : others) {
    if (std::hypot(c.x - o.x, c.y - o.y) < c.r + o.r + gap) return false;
  }
  return true;
}

class Distractor : public Factor {
 public:
  using Factor::Factor;

  // As many slots as the task's count: every slot is on the table in every episode. (A slot left
  // unused would lie somewhere with contacts of its own; parked cubes on the floor made half of a
  // two-distractor scene's contacts and doubled its reset time.)
  int SlotCount() const { return std::min(config().distractors, kMaxDistractorSlots); }

  void AddToScene(sim::SceneBuilder& builder) const override {
    for (int slot = 0; slot < SlotCount(); ++slot) {
      sim::Body body;
      body.name = DistractorBody(slot);
      body.pos = kCompiledAt + slot * kCompiledStep;
      body.joints.push_back(sim::FreeJoint(body.name + "_free"));
      // An inertial off the body's frame: MuJoCo then compiles the body as one whose centre of
      // mass may move (sim::Scene::SetBodyInertial), which an object's shape moves.
      body.inertial = sim::Inertial{sim::Vec3(0, 0, 0.001), 0.1, {6e-5, 6e-5, 6e-5, 0, 0, 0}};
      const auto& kinds = DistractorSlotParts();
      for (size_t part = 0; part < kinds.size(); ++part) {
        sim::Geom g;
        g.name = DistractorGeom(slot, static_cast<int>(part));
        g.type = kinds[part];
        const bool shown = part == 0;  // a cube until an episode reshapes the slot
        g.size = sim::Vec3::Constant(shown ? kCompiledAt.z() : kTinySize);
        g.rgba = shown ? sim::Rgba{0.5, 0.5, 0.5, 1} : sim::Rgba{0, 0, 0, 0};
        g.mass = shown ? 0.1 : 1e-4;
        // Round parts get torsional and rolling friction: a fruit or a ball settles where it was put
        // instead of rolling away on the smallest push (YCB's scanned shapes are not perfect
        // spheres either), and a can, which MuJoCo 2.2 supports on one contact point, does not
        // spin or rock on it. A box rests on several contacts and needs neither: at condim 3 its
        // contacts are 4 constraint rows instead of 10, which halved the reset's settling cost.
        g.condim = kinds[part] == sim::GeomType::kBox ? 3 : 6;
        g.friction = sim::Vec3(1.0, 0.005, 0.002);
        body.geoms.push_back(g);
      }
      builder.AddBody(std::move(body));
    }
  }

  std::vector<std::string> ExpertObstacles() const override {
    std::vector<std::string> bodies;
    for (int slot = 0; slot < SlotCount(); ++slot) bodies.push_back(DistractorBody(slot));
    return bodies;
  }

  void AfterTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    const int count = SlotCount();
    sim::Scene& scene = episode.scene();
    if (mj_name2id(scene.model(), mjOBJ_BODY, DistractorBody(0).c_str()) < 0) {
      throw std::logic_error(
          "Distractor: the scene was built without distractor bodies; give the factor to the TaskWorld in "
          "TaskWorldOptions::modifiers, not through set_modifiers()");
    }
    episode.sim().Forward();  // the task's objects where its set-up put them
    std::vector<Circle> taken = TaskObjects(scene, episode.sim().data());
    // The hand at each keyframe: its tool point and, for a hand that is not top-down (a handle
    // grasped from the side), the hand and wrist behind it along the approach axis, where they
    // are low enough to meet a distractor. Without them, most placements a side grasp allowed
    // were then refused by the reset's reachability check, 10-20 ms each.
    std::vector<Circle> keyframes;
    for (const planner::KeyframeAction& k : episode.task().Expert(episode)) {
      keyframes.push_back({k.position.x(), k.position.y(), tasks::parts::kHandHalfWidth});
      const sim::Vec3 approach = k.orientation * sim::Vec3::UnitZ();
      for (double back = kWristStep; back <= kWristLength + 1e-9; back += kWristStep) {
        const sim::Vec3 p = k.position - back * approach;
        if (p.z() - sim::TableGeometry::kTopZ > kTallest) continue;
        keyframes.push_back({p.x(), p.y(), tasks::parts::kHandHalfWidth});
      }
    }
    const sim::Bounds region = sim::SpawnRegion();
    const std::vector<DistractorObject>& catalogue = DistractorObjects();
    for (int slot = 0; slot < count; ++slot) {
      const int index = static_cast<int>(rng.Below(catalogue.size()));
      const DistractorObject& object = catalogue[static_cast<size_t>(index)];
      const DistractorExtent extent = ExtentOf(object);
      Circle spot;
      bool found = false;
      for (int attempt = 0; attempt < kTries && !found; ++attempt) {
        spot = {rng.Uniform(region.min.x(), region.max.x()), rng.Uniform(region.min.y(), region.max.y()),
                extent.radius};
        found = Clear(spot, taken, kMinDistance) && Clear(spot, keyframes, 0.0);
      }
      if (!found) {
        throw tasks::PlacementError("Distractor: no free spot for a " + object.name + " in " + std::to_string(kTries) +
                                    " tries");
      }
      taken.push_back(spot);
      Reshape(scene, slot, object, extent);
      const sim::Vec3 at(spot.x, spot.y, sim::TableGeometry::kTopZ + 0.001 - extent.bottom);
      episode.PlaceFree(DistractorBody(slot), at, sim::Quat::Identity());
      episode.applied[name()][DistractorBody(slot)] = {static_cast<double>(index), at.x(), at.y(), at.z()};
    }
  }

 private:
  // Where the task's objects and the robot's foot stand: every geom of a body that is not the
  // room, the table or a distractor, as a circle of its bounding radius about its centre; of the
  // robot's links only those that reach down to where a distractor stands (its base, in the home
  // pose: one set down over its edge rested tilted on it and slid off, into a task's objects).
  std::vector<Circle> TaskObjects(const sim::Scene& scene, const mjData* d) const {
    const mjModel* m = scene.model();
    const std::set<int> robot(scene.robot().link_bodies.begin(), scene.robot().link_bodies.end());
    std::set<int> skip = {0};
    for (const char* fixed : {"room", "table"}) skip.insert(scene.BodyId(fixed));
    for (int slot = 0; slot < SlotCount(); ++slot) skip.insert(scene.BodyId(DistractorBody(slot)));
    std::vector<Circle> out;
    for (int g = 0; g < m->ngeom; ++g) {
      if (skip.count(m->geom_bodyid[g]) != 0 || m->geom_type[g] == mjGEOM_PLANE) continue;
      const bool above_distractors = d->geom_xpos[3 * g + 2] - m->geom_rbound[g] > sim::TableGeometry::kTopZ + kTallest;
      if (robot.count(m->geom_bodyid[g]) != 0 && above_distractors) continue;
      out.push_back({d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], m->geom_rbound[g]});
    }
    return out;
  }

  // Gives a slot the object's parts (one slot geom of the same kind per part; the rest shrink,
  // hidden, to the object's centre) and its mass, spread over its bounding box.
  static void Reshape(sim::Scene& scene, int slot, const DistractorObject& object, const DistractorExtent& extent) {
    const auto& kinds = DistractorSlotParts();
    std::vector<bool> used(kinds.size(), false);
    for (const DistractorPart& part : object.parts) {
      size_t k = 0;
      while (k < kinds.size() && (used[k] || kinds[k] != part.type)) ++k;
      if (k == kinds.size())
        throw std::logic_error("distractor " + object.name + " has more parts of a kind than a slot");
      used[k] = true;
      const int g = scene.GeomId(DistractorGeom(slot, static_cast<int>(k)));
      scene.SetGeomSize(g, part.size);
      scene.SetGeomLocalPose(g, part.pos, part.quat);
      scene.SetGeomRgba(g, part.rgba);
    }
    for (size_t k = 0; k < kinds.size(); ++k) {
      if (used[k]) continue;
      const int g = scene.GeomId(DistractorGeom(slot, static_cast<int>(k)));
      scene.SetGeomSize(g, sim::Vec3::Constant(kTinySize));
      scene.SetGeomLocalPose(g, extent.centre, sim::Quat::Identity());
      scene.SetGeomRgba(g, {0, 0, 0, 0});
    }
    const sim::Vec3 e = extent.extents;
    const double m = object.mass;
    const sim::Vec3 inertia(m / 12 * (e.y() * e.y() + e.z() * e.z()), m / 12 * (e.x() * e.x() + e.z() * e.z()),
                            m / 12 * (e.x() * e.x() + e.y() * e.y()));
    scene.SetBodyInertial(scene.BodyId(DistractorBody(slot)), m, extent.centre, inertia);
  }
};

}  // namespace

std::map<std::string, FactorFactory> DistractorFactors() {
  return {{"Distractor", [](const TaskFactors& c) { return std::make_shared<Distractor>("Distractor", c); }}};
}

}  // namespace mjbench::perturbations
