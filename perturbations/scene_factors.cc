// The factors that edit what the compiled scene already holds: object and table colours, light
// colour, camera poses, friction and mass. Each runs before the task's own set-up, as COLOSSEUM
// re-randomises its factors before RLBench's init_episode; a task that colours an object for its
// variation (the target of reach_and_drag) therefore keeps its colour, as in COLOSSEUM.
#include <algorithm>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "perturbations/factor.h"
#include "tasks/colors.h"

namespace mjbench::perturbations {

std::map<std::string, FactorFactory> TextureFactors();     // texture_factors.cc
std::map<std::string, FactorFactory> DistractorFactors();  // distractor_factor.cc
std::map<std::string, FactorFactory> SizeFactors();        // size_factor.cc

namespace {

std::vector<int> GeomsOf(const sim::Scene& scene, int body) {
  std::vector<int> out;
  const mjModel* m = scene.model();
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == body) out.push_back(g);
  }
  return out;
}

// Draws a value for each body, or one for all of them (`same`), in the bodies' order.
std::vector<double> DrawPerBody(const std::vector<std::string>& bodies, bool same, sim::Rng& rng,
                                const std::function<double(sim::Rng&)>& draw) {
  std::vector<double> out;
  for (size_t i = 0; i < bodies.size(); ++i) out.push_back(same && i > 0 ? out[0] : draw(rng));
  return out;
}

// MO_Color / RO_Color: each target body takes one of RLBench's 20 colours, drawn uniformly
// (COLOSSEUM's default colour mode), on every geom; a material the geom had is dropped so that
// the colour shows.
class ObjectColor : public Factor {
 public:
  ObjectColor(std::string name, const TaskFactors& config, ObjectTargets targets)
      : Factor(std::move(name), config), targets_(std::move(targets)) {}

  void BeforeTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    const std::vector<double> picks = DrawPerBody(targets_.bodies, targets_.same, rng, [](sim::Rng& r) {
      return static_cast<double>(r.Below(tasks::kColors.size()));
    });
    sim::Scene& scene = episode.scene();
    for (size_t i = 0; i < targets_.bodies.size(); ++i) {
      const tasks::NamedColor& c = tasks::kColors[static_cast<size_t>(picks[i])];
      for (int g : GeomsOf(scene, scene.BodyId(targets_.bodies[i]))) {
        scene.SetGeomMaterial(g, -1);
        scene.SetGeomRgba(g, c.rgba());
      }
      episode.applied[name()][targets_.bodies[i]] = {c.rgb[0], c.rgb[1], c.rgb[2]};
    }
  }

 private:
  ObjectTargets targets_;
};

// Light_Color: one colour, each channel uniform in [0, 0.5], as the diffuse and specular colour
// of the scene's three lights (COLOSSEUM's DefaultLightA/B/D, color_same).
class LightColor : public Factor {
 public:
  using Factor::Factor;
  void BeforeTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    std::array<double, 3> rgb;
    for (double& c : rgb) c = rng.Uniform(0.0, 0.5);
    sim::Scene& scene = episode.scene();
    for (const char* light : {"light_a", "light_b", "light_d"}) {
      scene.SetLightDiffuse(scene.LightId(light), rgb);
      scene.SetLightSpecular(scene.LightId(light), rgb);
    }
    episode.applied[name()]["rgb"] = {rgb[0], rgb[1], rgb[2]};
  }
};

// Table_Color: the table top's colour, each channel uniform in [0.25, 1].
class TableColor : public Factor {
 public:
  using Factor::Factor;
  void BeforeTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    sim::Rgba rgba = {0, 0, 0, 1};
    for (int k = 0; k < 3; ++k) rgba[k] = rng.Uniform(0.25, 1.0);
    sim::Scene& scene = episode.scene();
    scene.SetGeomRgba(scene.GeomId("table_top"), rgba);
    episode.applied[name()]["table_top"] = {rgba[0], rgba[1], rgba[2]};
  }
};

// Camera_Pose: the front and both shoulder cameras (never the wrist or overhead camera), each
// turned by a rotation of U(-0.05, 0.05) rad about each world axis and moved by U(-0.1, 0.1) m
// along each, from their compiled poses; three angle draws, then three offsets, per camera in this
// order, as COLOSSEUM draws them. COLOSSEUM adds the angles to the sensor's Euler angles; turning
// about the world axes instead gives the same range of small rotations without depending on how
// CoppeliaSim's and MuJoCo's camera frames differ.
class CameraPose : public Factor {
 public:
  using Factor::Factor;
  static constexpr double kMaxAngle = 0.05, kMaxOffset = 0.1;

  void BeforeTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    sim::Scene& scene = episode.scene();
    const mjModel* m = scene.model();
    for (const char* camera : {"front", "left_shoulder", "right_shoulder"}) {
      const int id = scene.CameraId(camera);
      sim::Vec3 angle, offset;
      for (int k = 0; k < 3; ++k) angle[k] = rng.Uniform(-kMaxAngle, kMaxAngle);
      for (int k = 0; k < 3; ++k) offset[k] = rng.Uniform(-kMaxOffset, kMaxOffset);
      const sim::Vec3 position(m->cam_pos[3 * id], m->cam_pos[3 * id + 1], m->cam_pos[3 * id + 2]);
      const sim::Quat orientation(m->cam_quat[4 * id], m->cam_quat[4 * id + 1], m->cam_quat[4 * id + 2],
                                  m->cam_quat[4 * id + 3]);
      const sim::Quat turn = Eigen::AngleAxisd(angle.x(), sim::Vec3::UnitX()) *
                             Eigen::AngleAxisd(angle.y(), sim::Vec3::UnitY()) *
                             Eigen::AngleAxisd(angle.z(), sim::Vec3::UnitZ());
      scene.SetCameraPose(id, position + offset, turn * orientation);
      episode.applied[name()][std::string(camera) + ".rotation"] = {angle.x(), angle.y(), angle.z()};
      episode.applied[name()][std::string(camera) + ".offset"] = {offset.x(), offset.y(), offset.z()};
    }
  }
};

// Object_Friction: the sliding friction of the target bodies' colliding geoms. MuJoCo combines two
// geoms' friction by taking the larger, so a coefficient below the table's 1.0 would change
// nothing; the targets' geoms are therefore given contact priority, which makes their coefficient
// the contact's. That is what COLOSSEUM's Bullet friction does against RLBench's surfaces of
// friction 1 (Bullet multiplies the two). A geom the task already raised higher (hockey's ball, whose
// stiff contacts must rule the stick's blade too) keeps its priority.
class ObjectFriction : public Factor {
 public:
  using Factor::Factor;
  void BeforeTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    const RangedTargets& t = config().friction;
    const std::vector<double> mu =
        DrawPerBody(t.bodies, t.same, rng, [&](sim::Rng& r) { return r.Uniform(t.low, t.high); });
    sim::Scene& scene = episode.scene();
    const mjModel* m = scene.model();
    for (size_t i = 0; i < t.bodies.size(); ++i) {
      for (int g : GeomsOf(scene, scene.BodyId(t.bodies[i]))) {
        if (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0) continue;  // visual only
        scene.SetGeomFriction(g, sim::Vec3(mu[i], m->geom_friction[3 * g + 1], m->geom_friction[3 * g + 2]));
        scene.SetGeomPriority(g, std::max(1, m->geom_priority[g]));
      }
      episode.applied[name()][t.bodies[i]] = {mu[i]};
    }
  }
};

// Object_Mass: the target bodies' masses in kg (COLOSSEUM's ranges), or, for a task COLOSSEUM does
// not cover, their compiled masses times a draw; inertia follows.
class ObjectMass : public Factor {
 public:
  using Factor::Factor;
  void BeforeTaskInit(tasks::Episode& episode, sim::Rng& rng) const override {
    const RangedTargets& t = config().mass;
    const std::vector<double> draws =
        DrawPerBody(t.bodies, t.same, rng, [&](sim::Rng& r) { return r.Uniform(t.low, t.high); });
    sim::Scene& scene = episode.scene();
    for (size_t i = 0; i < t.bodies.size(); ++i) {
      const int body = scene.BodyId(t.bodies[i]);
      const double mass = config().mass_relative ? draws[i] * scene.model()->body_mass[body] : draws[i];
      scene.SetBodyMass(body, mass);
      episode.applied[name()][t.bodies[i]] = {mass};
    }
  }
};

template <typename F>
FactorFactory Simple(const std::string& name) {
  return [name](const TaskFactors& c) { return std::make_shared<F>(name, c); };
}

FactorFactory Colour(const std::string& name, ObjectTargets TaskFactors::*targets) {
  return [name, targets](const TaskFactors& c) { return std::make_shared<ObjectColor>(name, c, c.*targets); };
}

}  // namespace

std::map<std::string, FactorFactory> BuiltinFactors() {
  std::map<std::string, FactorFactory> factors = TextureFactors();
  factors.merge(DistractorFactors());
  factors.merge(SizeFactors());
  factors.merge(std::map<std::string, FactorFactory>{
      {"MO_Color", Colour("MO_Color", &TaskFactors::mo_color)},
      {"RO_Color", Colour("RO_Color", &TaskFactors::ro_color)},
      {"Light_Color", Simple<LightColor>("Light_Color")},
      {"Table_Color", Simple<TableColor>("Table_Color")},
      {"Camera_Pose", Simple<CameraPose>("Camera_Pose")},
      {"Object_Friction", Simple<ObjectFriction>("Object_Friction")},
      {"Object_Mass", Simple<ObjectMass>("Object_Mass")},
  });
  return factors;
}

}  // namespace mjbench::perturbations
