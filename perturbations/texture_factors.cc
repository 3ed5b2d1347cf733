// The texture factors: MO_Texture and RO_Texture on the task's objects, Table_Texture on the table
// top, Background_Texture on the four walls (one image for all, as COLOSSEUM). Each draws a
// texture of the procedural set (textures.h) uniformly per target, writes it into one of the
// scene's texture slots (sim::TextureSlot) and shows it on the target's visible geoms. Slots are
// assigned by role, so that factors applied together never share one: plane slot 0 the table,
// 1 the walls, then the manipulated objects, then the receivers (cube slots likewise, from 0).
//
// COLOSSEUM's uv scale is the image's size on the surface: the table's (1, 1) is a 1 m image, the
// walls' (4, 4) a 4 m one, an object's 0.1 a 10 cm one. A plane slot repeats per metre, so its
// repeat is 1 / uv.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "perturbations/factor.h"
#include "perturbations/textures.h"

namespace mjbench::perturbations {

std::map<std::string, FactorFactory> TextureFactors();

namespace {

constexpr int kTableSlot = 0, kWallSlot = 1, kFirstObjectSlot = 2;
constexpr double kTableUv = 1.0, kWallUv = 4.0;

int DrawTexture(sim::Rng& rng) { return static_cast<int>(rng.Below(kTextureCount)); }

int ImageSize(sim::TextureMapping mapping) {
  return mapping == sim::TextureMapping::kPlane ? sim::kPlaneTextureSize : sim::kCubeTextureSize;
}

// Shows texture `index` in `slot` on `geoms`.
void Show(sim::Scene& scene, const sim::TextureSlot& slot, sim::TextureMapping mapping, double uv, int index,
          const std::vector<int>& geoms) {
  const int size = ImageSize(mapping);
  scene.SetTextureImage(slot.texture, TextureImage(index, size), size);
  scene.SetMaterialTexRepeat(slot.material, 1.0 / uv, 1.0 / uv);
  for (int g : geoms) scene.SetGeomMaterial(g, slot.material);
}

std::vector<int> VisibleGeoms(const sim::Scene& scene, int body) {
  std::vector<int> out;
  const mjModel* m = scene.model();
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == body && m->geom_group[g] < 3 && m->geom_rgba[4 * g + 3] > 0) out.push_back(g);
  }
  return out;
}

// MO_Texture / RO_Texture. `first_slot` is where this role's slots start for the mapping.
class ObjectTexture : public Factor {
 public:
  ObjectTexture(std::string name, const TaskFactors& config, ObjectTargets targets, int first_slot)
      : Factor(std::move(name), config), targets_(std::move(targets)), first_slot_(first_slot) {
    const int slots =
        targets_.mapping == sim::TextureMapping::kPlane ? sim::kPlaneTextureSlots : sim::kCubeTextureSlots;
    if (first_slot_ + static_cast<int>(targets_.bodies.size()) > slots) {
      throw std::invalid_argument(this->name() + " of task " + config.task + " needs " +
                                  std::to_string(targets_.bodies.size()) + " texture slots from slot " +
                                  std::to_string(first_slot_) + "; the scene compiles " + std::to_string(slots));
    }
  }

  void BeforeTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    sim::Scene& scene = episode.scene();
    const auto& slots = scene.texture_slots(targets_.mapping);
    int same = -1;
    for (size_t i = 0; i < targets_.bodies.size(); ++i) {
      const int index = targets_.same && same >= 0 ? same : DrawTexture(rng);
      same = index;
      const int body = scene.BodyId(targets_.bodies[i]);
      Show(scene, slots[static_cast<size_t>(first_slot_) + i], targets_.mapping, targets_.uv, index,
           VisibleGeoms(scene, body));
      episode.applied[name()][targets_.bodies[i]] = {static_cast<double>(index)};
    }
  }

 private:
  ObjectTargets targets_;
  int first_slot_;
};

// Table_Texture and Background_Texture: one texture on fixed room geoms, in a plane slot.
class RoomTexture : public Factor {
 public:
  RoomTexture(std::string name, const TaskFactors& config, std::vector<std::string> geoms, int slot, double uv)
      : Factor(std::move(name), config), geoms_(std::move(geoms)), slot_(slot), uv_(uv) {}

  void BeforeTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    sim::Scene& scene = episode.scene();
    std::vector<int> ids;
    for (const std::string& g : geoms_) ids.push_back(scene.GeomId(g));
    const int index = DrawTexture(rng);
    Show(scene, scene.texture_slots(sim::TextureMapping::kPlane).at(static_cast<size_t>(slot_)),
         sim::TextureMapping::kPlane, uv_, index, ids);
    episode.applied[name()]["texture"] = {static_cast<double>(index)};
  }

 private:
  std::vector<std::string> geoms_;
  int slot_;
  double uv_;
};

// The first slot of a role: after the manipulated objects' slots of the same mapping for the
// receivers.
int FirstSlot(const TaskFactors& c, bool receivers, sim::TextureMapping mapping) {
  int slot = mapping == sim::TextureMapping::kPlane ? kFirstObjectSlot : 0;
  if (receivers && c.mo_texture.mapping == mapping) slot += static_cast<int>(c.mo_texture.bodies.size());
  return slot;
}

}  // namespace

std::map<std::string, FactorFactory> TextureFactors() {
  return {
      {"MO_Texture",
       [](const TaskFactors& c) {
         return std::make_shared<ObjectTexture>("MO_Texture", c, c.mo_texture,
                                                FirstSlot(c, false, c.mo_texture.mapping));
       }},
      {"RO_Texture",
       [](const TaskFactors& c) {
         return std::make_shared<ObjectTexture>("RO_Texture", c, c.ro_texture,
                                                FirstSlot(c, true, c.ro_texture.mapping));
       }},
      {"Table_Texture",
       [](const TaskFactors& c) {
         return std::make_shared<RoomTexture>("Table_Texture", c, std::vector<std::string>{"table_top"}, kTableSlot,
                                              kTableUv);
       }},
      {"Background_Texture",
       [](const TaskFactors& c) {
         return std::make_shared<RoomTexture>(
             "Background_Texture", c, std::vector<std::string>{"wall_back", "wall_front", "wall_left", "wall_right"},
             kWallSlot, kWallUv);
       }},
  };
}

}  // namespace mjbench::perturbations
