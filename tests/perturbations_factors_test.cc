// COLOSSEUM's factors on real task scenes: each changes what it claims and nothing else (read back
// from the model, and seen in the front camera's pixels under the body masks), the same seed gives
// the same perturbed episode bit for bit, factors draw from independent streams, and the next
// unperturbed reset equals a fresh episode.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "perturbations/distractors.h"
#include "perturbations/factor.h"
#include "perturbations/task_factors.h"
#include "perturbations/textures.h"
#include "sim/renderer.h"
#include "tasks/colors.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::perturbations {
namespace {

constexpr int kVariation = 0;

uint64_t Seed(const std::string& task, int k = 2) { return tasks::EpisodeSeed(task, tasks::Split::kTest, k); }

// The model fields the factors may edit, and the state: equal snapshots mean equal episodes.
struct Snapshot {
  std::vector<float> geom_rgba, light_diffuse, light_specular, mat_texrepeat;
  std::vector<double> geom_friction, body_mass, body_inertia, cam_pos, cam_quat, qpos;
  std::vector<int> geom_priority, geom_matid;
  bool operator==(const Snapshot&) const = default;
};

template <typename T>
std::vector<T> Array(const T* p, int n) {
  return std::vector<T>(p, p + n);
}

Snapshot Take(tasks::TaskWorld& world) {
  const mjModel* m = world.scene().model();
  Snapshot s;
  s.geom_rgba = Array(m->geom_rgba, 4 * m->ngeom);
  s.light_diffuse = Array(m->light_diffuse, 3 * m->nlight);
  s.light_specular = Array(m->light_specular, 3 * m->nlight);
  s.mat_texrepeat = Array(m->mat_texrepeat, 2 * m->nmat);
  s.geom_friction = Array(m->geom_friction, 3 * m->ngeom);
  s.body_mass = Array(m->body_mass, m->nbody);
  s.body_inertia = Array(m->body_inertia, 3 * m->nbody);
  s.cam_pos = Array(m->cam_pos, 3 * m->ncam);
  s.cam_quat = Array(m->cam_quat, 4 * m->ncam);
  s.qpos = Array(world.sim().data()->qpos, m->nq);
  s.geom_priority = Array(m->geom_priority, m->ngeom);
  s.geom_matid = Array(m->geom_matid, m->ngeom);
  return s;
}

tasks::TaskWorldOptions With(const std::string& task, const std::vector<std::string>& factors) {
  tasks::TaskWorldOptions options;
  options.modifiers = MakeModifiers(factors, *tasks::MakeTask(task));
  return options;
}

struct Perturbed {
  explicit Perturbed(const std::string& task, const std::vector<std::string>& factors = {})
      : world(tasks::MakeTask(task), With(task, factors)) {
    world.Reset(kVariation, Seed(task));
  }
  tasks::TaskWorld world;
};

sim::CameraFrame Front(tasks::TaskWorld& world) {
  sim::RenderOptions ro;
  ro.cameras = {"front"};
  ro.depth = ro.point_cloud = false;
  sim::Renderer renderer(world.scene(), ro);
  world.sim().Forward();
  return renderer.RenderCamera(world.sim().data(), "front");
}

// Pixels (of those whose mask is in `bodies`, or of the others) whose colour differs.
struct PixelChange {
  int inside = 0, inside_changed = 0, outside = 0, outside_changed = 0;
};
PixelChange Compare(const sim::CameraFrame& a, const sim::CameraFrame& b, const std::set<int>& bodies) {
  EXPECT_EQ(a.mask, b.mask);
  PixelChange c;
  for (size_t p = 0; p < a.pixels(); ++p) {
    const bool changed =
        a.rgb[3 * p] != b.rgb[3 * p] || a.rgb[3 * p + 1] != b.rgb[3 * p + 1] || a.rgb[3 * p + 2] != b.rgb[3 * p + 2];
    if (bodies.count(a.mask[p]) != 0) {
      ++c.inside;
      c.inside_changed += changed;
    } else {
      ++c.outside;
      c.outside_changed += changed;
    }
  }
  return c;
}

std::set<int> Bodies(tasks::TaskWorld& world, const std::vector<std::string>& names) {
  std::set<int> out;
  for (const std::string& n : names) out.insert(world.scene().BodyId(n));
  return out;
}

bool IsRlbenchColour(const std::vector<double>& rgb) {
  for (const tasks::NamedColor& c : tasks::kColors) {
    if (rgb == std::vector<double>{c.rgb[0], c.rgb[1], c.rgb[2]}) return true;
  }
  return false;
}

TEST(ObjectColorTest, RecoloursTheManipulatedObjectOnlyAndShowsInItsPixels) {
  Perturbed fresh("reach_and_drag");
  Perturbed mo("reach_and_drag", {"MO_Color"});
  // COLOSSEUM's reach_and_drag: the stick is the manipulated object, the cube the receiver.
  const std::vector<double> rgb = mo.world.episode().applied.at("MO_Color").at("stick");
  EXPECT_TRUE(IsRlbenchColour(rgb));
  EXPECT_EQ(mo.world.episode().applied.at("MO_Color").size(), 1u);
  const int stick_geom = mo.world.scene().GeomId("stick_geom");
  EXPECT_FLOAT_EQ(mo.world.scene().model()->geom_rgba[4 * stick_geom], static_cast<float>(rgb[0]));
  const int cube_geom = mo.world.scene().GeomId("cube_geom");
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(mo.world.scene().model()->geom_rgba[4 * cube_geom + k],
              fresh.world.scene().model()->geom_rgba[4 * cube_geom + k]);
  }
  EXPECT_EQ(Take(mo.world).qpos, Take(fresh.world).qpos);  // the same episode, recoloured

  const PixelChange c = Compare(Front(fresh.world), Front(mo.world), Bodies(mo.world, {"stick"}));
  ASSERT_GT(c.inside, 20);
  EXPECT_GT(c.inside_changed, c.inside * 9 / 10);
  EXPECT_EQ(c.outside_changed, 0);

  Perturbed ro("reach_and_drag", {"RO_Color"});
  EXPECT_TRUE(IsRlbenchColour(ro.world.episode().applied.at("RO_Color").at("cube")));
  const PixelChange rc = Compare(Front(fresh.world), Front(ro.world), Bodies(ro.world, {"cube"}));
  ASSERT_GT(rc.inside, 20);
  EXPECT_GT(rc.inside_changed, rc.inside * 9 / 10);
  EXPECT_EQ(rc.outside_changed, 0);
}

TEST(TableColorTest, RecoloursTheTableTopWithinColosseumsRange) {
  Perturbed fresh("reach_and_drag");
  Perturbed table("reach_and_drag", {"Table_Color"});
  const std::vector<double> rgb = table.world.episode().applied.at("Table_Color").at("table_top");
  ASSERT_EQ(rgb.size(), 3u);
  for (double v : rgb) {
    EXPECT_GE(v, 0.25);
    EXPECT_LE(v, 1.0);
  }
  const PixelChange c = Compare(Front(fresh.world), Front(table.world), Bodies(table.world, {"table"}));
  ASSERT_GT(c.inside, 1000);
  EXPECT_GT(c.inside_changed, c.inside / 2);
  EXPECT_EQ(c.outside_changed, 0);
}

TEST(LightColorTest, OneColourForEveryLightDarkensTheImage) {
  Perturbed fresh("reach_and_drag");
  Perturbed light("reach_and_drag", {"Light_Color"});
  const std::vector<double> rgb = light.world.episode().applied.at("Light_Color").at("rgb");
  const mjModel* m = light.world.scene().model();
  ASSERT_EQ(m->nlight, 3);
  for (int l = 0; l < m->nlight; ++l) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(rgb[k], 0.0);
      EXPECT_LT(rgb[k], 0.5);
      EXPECT_FLOAT_EQ(m->light_diffuse[3 * l + k], static_cast<float>(rgb[k]));
      EXPECT_FLOAT_EQ(m->light_specular[3 * l + k], static_cast<float>(rgb[k]));
    }
  }
  const sim::CameraFrame a = Front(fresh.world), b = Front(light.world);
  EXPECT_NE(a.rgb, b.rgb);
  EXPECT_EQ(a.mask, b.mask);
}

TEST(CameraPoseTest, MovesTheFrontAndShoulderCamerasWithinRangeAndNeverTheWrist) {
  Perturbed fresh("reach_and_drag");
  Perturbed moved("reach_and_drag", {"Camera_Pose"});
  sim::Renderer a(fresh.world.scene()), b(moved.world.scene());
  for (const std::string& camera : sim::AllCameraNames()) {
    const sim::CameraModel before = a.Camera(fresh.world.sim().data(), camera);
    const sim::CameraModel after = b.Camera(moved.world.sim().data(), camera);
    const Eigen::Vector3d offset = after.extrinsics.topRightCorner<3, 1>() - before.extrinsics.topRightCorner<3, 1>();
    const Eigen::Matrix3d turn =
        after.extrinsics.topLeftCorner<3, 3>() * before.extrinsics.topLeftCorner<3, 3>().transpose();
    const double angle = Eigen::AngleAxisd(turn).angle();
    if (camera == "wrist" || camera == "overhead") {
      EXPECT_EQ(after.extrinsics, before.extrinsics) << camera;
      continue;
    }
    EXPECT_GT(offset.norm(), 1e-4) << camera;
    EXPECT_LE(offset.cwiseAbs().maxCoeff(), 0.1) << camera;
    EXPECT_GT(angle, 1e-4) << camera;
    EXPECT_LE(angle, std::sqrt(3.0) * 0.05 + 1e-9) << camera;
    const std::vector<double> recorded = moved.world.episode().applied.at("Camera_Pose").at(camera + ".offset");
    EXPECT_NEAR(offset.x(), recorded[0], 1e-9) << camera;
    EXPECT_NEAR(offset.z(), recorded[2], 1e-9) << camera;
  }
}

// A task's own higher contact priority survives the factor: hockey's ball (priority 2, so that its stiff
// contacts rule the pair with the stick's blade) gets the drawn friction and keeps 2.
TEST(ObjectPhysicsTest, FrictionKeepsAHigherPriorityTheTaskGave) {
  Perturbed fresh("hockey");
  Perturbed physics("hockey", {"Object_Friction"});
  const mjModel* m = physics.world.scene().model();
  const mjModel* f = fresh.world.scene().model();
  const int ball = physics.world.scene().BodyId("hockey_ball");
  const double mu = physics.world.episode().applied.at("Object_Friction").at("hockey_ball").at(0);
  int checked = 0;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != ball || (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0)) continue;
    ASSERT_EQ(f->geom_priority[g], 2);
    EXPECT_EQ(m->geom_priority[g], 2);
    EXPECT_DOUBLE_EQ(m->geom_friction[3 * g], mu);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

TEST(ObjectPhysicsTest, FrictionAndMassOfTheCubeOnlyWithinColosseumsRanges) {
  Perturbed fresh("reach_and_drag");
  Perturbed physics("reach_and_drag", {"Object_Friction", "Object_Mass"});
  const mjModel* m = physics.world.scene().model();
  const mjModel* f = fresh.world.scene().model();
  const int cube = physics.world.scene().BodyId("cube");
  const double mu = physics.world.episode().applied.at("Object_Friction").at("cube").at(0);
  EXPECT_GE(mu, 0.75);
  EXPECT_LE(mu, 1.0);
  const double kg = physics.world.episode().applied.at("Object_Mass").at("cube").at(0);
  EXPECT_GE(kg, 0.5);
  EXPECT_LE(kg, 2.5);
  EXPECT_DOUBLE_EQ(m->body_mass[cube], kg);
  EXPECT_NEAR(m->body_inertia[3 * cube] / f->body_inertia[3 * cube], kg / f->body_mass[cube], 1e-9);
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] == cube && (m->geom_contype[g] != 0 || m->geom_conaffinity[g] != 0)) {
      EXPECT_DOUBLE_EQ(m->geom_friction[3 * g], mu);
      EXPECT_EQ(m->geom_priority[g], std::max(1, f->geom_priority[g]));
    } else {
      EXPECT_EQ(m->geom_friction[3 * g], f->geom_friction[3 * g]) << g;
      EXPECT_EQ(m->geom_priority[g], f->geom_priority[g]) << g;
    }
  }
  for (int b = 0; b < m->nbody; ++b) {
    if (b != cube) {
      EXPECT_EQ(m->body_mass[b], f->body_mass[b]) << b;
    }
  }
}

// The factors that edit what the scene compiles (all but Distractor, which adds bodies).
const std::vector<std::string> kInPlace = {
    "MO_Size",     "RO_Size",       "MO_Color",           "RO_Color",    "MO_Texture",      "RO_Texture", "Light_Color",
    "Table_Color", "Table_Texture", "Background_Texture", "Camera_Pose", "Object_Friction", "Object_Mass"};
std::vector<std::string> Implemented() {
  std::vector<std::string> all = kInPlace;
  all.push_back("Distractor");
  return all;
}

TEST(FactorDeterminismTest, SameSeedSamePerturbedEpisodeAndAFreshOneAfterIt) {
  Perturbed fresh("reach_and_drag");
  const Snapshot fresh_state = Take(fresh.world);
  Perturbed all("reach_and_drag", kInPlace);
  const Snapshot first = Take(all.world);
  const auto applied = all.world.episode().applied;
  EXPECT_EQ(applied.size(), kInPlace.size());
  EXPECT_FALSE(first == fresh_state);

  all.world.Reset(kVariation, Seed("reach_and_drag", 5));  // another episode in between
  all.world.Reset(kVariation, Seed("reach_and_drag"));
  EXPECT_TRUE(Take(all.world) == first);
  EXPECT_EQ(all.world.episode().applied, applied);

  all.world.set_modifiers({});
  all.world.Reset(kVariation, Seed("reach_and_drag"));
  EXPECT_TRUE(Take(all.world) == fresh_state);
  EXPECT_TRUE(all.world.episode().applied.empty());
  const sim::CameraFrame after = Front(all.world), before = Front(fresh.world);
  EXPECT_EQ(after.rgb, before.rgb);
}

TEST(TextureSetTest, TwoHundredFortyDistinctDeterministicImages) {
  std::set<uint64_t> images;  // FNV-1a of each image
  for (int i = 0; i < kTextureCount; ++i) {
    const std::vector<uint8_t>& image = TextureImage(i, 32);
    ASSERT_EQ(image.size(), 32u * 32u * 3u);
    uint64_t hash = 14695981039346656037ull;
    for (uint8_t b : image) hash = (hash ^ b) * 1099511628211ull;
    images.insert(hash);
    EXPECT_EQ(TextureImage(i, 32), image);
    // Not a flat colour: some pixel differs from the first one.
    EXPECT_NE(std::count(image.begin(), image.end(), image[0]), static_cast<long>(image.size())) << TextureName(i);
  }
  EXPECT_EQ(images.size(), static_cast<size_t>(kTextureCount));
  EXPECT_THROW(TextureImage(kTextureCount, 32), std::out_of_range);
  EXPECT_EQ(TextureName(3), "wood 0 (palette 0)");
}

TEST(TextureFactorTest, EachTextureShowsOnItsTargetsOnly) {
  Perturbed fresh("reach_and_drag");
  const sim::CameraFrame plain = Front(fresh.world);
  struct Case {
    std::string factor;
    std::vector<std::string> bodies;
  };
  for (const Case& c : {Case{"MO_Texture", {"stick"}}, Case{"RO_Texture", {"cube"}}, Case{"Table_Texture", {"table"}},
                        Case{"Background_Texture", {"room"}}}) {
    Perturbed textured("reach_and_drag", {c.factor});
    const PixelChange change = Compare(plain, Front(textured.world), Bodies(textured.world, c.bodies));
    ASSERT_GT(change.inside, 20) << c.factor;
    EXPECT_GT(change.inside_changed, change.inside / 3) << c.factor;
    EXPECT_EQ(change.outside_changed, 0) << c.factor;
    const auto& applied = textured.world.episode().applied.at(c.factor);
    ASSERT_EQ(applied.size(), 1u) << c.factor;
    const double index = applied.begin()->second.at(0);
    EXPECT_GE(index, 0) << c.factor;
    EXPECT_LT(index, kTextureCount) << c.factor;
  }
  // Both object textures at once use slots of their own.
  Perturbed both("reach_and_drag", {"MO_Texture", "RO_Texture"});
  const mjModel* m = both.world.scene().model();
  const int stick = m->geom_matid[both.world.scene().GeomId("stick_geom")];
  const int cube = m->geom_matid[both.world.scene().GeomId("cube_geom")];
  EXPECT_GE(stick, 0);
  EXPECT_GE(cube, 0);
  EXPECT_NE(stick, cube);
}

// A renderer that lives across episodes shows each episode's textures: what it renders equals
// what a renderer made for that episode renders.
TEST(TextureFactorTest, ALongLivedRendererUploadsEachEpisodesTextures) {
  tasks::TaskWorld world(tasks::MakeTask("reach_and_drag"));
  world.set_modifiers(MakeModifiers({"Table_Texture", "MO_Texture"}, world.task()));
  sim::RenderOptions ro;
  ro.cameras = {"front"};
  ro.depth = ro.point_cloud = false;
  sim::Renderer kept(world.scene(), ro);
  world.Reset(kVariation, Seed("reach_and_drag", 1));
  const std::vector<uint8_t> first = kept.RenderCamera(world.sim().data(), "front").rgb;
  world.Reset(kVariation, Seed("reach_and_drag", 2));
  const std::vector<uint8_t> second = kept.RenderCamera(world.sim().data(), "front").rgb;
  EXPECT_NE(first, second);
  sim::Renderer made(world.scene(), ro);
  EXPECT_EQ(made.RenderCamera(world.sim().data(), "front").rgb, second);
}

TEST(FactorDeterminismTest, EnablingOneFactorNeverChangesAnothersDraws) {
  Perturbed alone("reach_and_drag", {"MO_Color"});
  Perturbed together("reach_and_drag", Implemented());
  EXPECT_EQ(together.world.episode().applied.at("MO_Color"), alone.world.episode().applied.at("MO_Color"));
  Perturbed camera("reach_and_drag", {"Camera_Pose"});
  EXPECT_EQ(together.world.episode().applied.at("Camera_Pose"), camera.world.episode().applied.at("Camera_Pose"));
  // Another episode seed draws other values.
  tasks::TaskWorld other(tasks::MakeTask("reach_and_drag"));
  other.set_modifiers(MakeModifiers({"Camera_Pose"}, other.task()));
  other.Reset(kVariation, Seed("reach_and_drag", 7));
  EXPECT_NE(other.episode().applied.at("Camera_Pose"), camera.world.episode().applied.at("Camera_Pose"));
}

TEST(TaskFactorsTest, ColosseumsTargetsForItsTasksAndDeclaredObjectsForTheOthers) {
  const TaskFactors drag = FactorsOf(*tasks::MakeTask("reach_and_drag"));
  EXPECT_TRUE(drag.from_colosseum);
  EXPECT_EQ(drag.ro_color.bodies, std::vector<std::string>{"cube"});
  EXPECT_EQ(drag.mass.low, 0.5);
  EXPECT_EQ(drag.mass.high, 2.5);
  // open_drawer has no receiver, texture, friction or mass factor in COLOSSEUM.
  const auto drawer = tasks::MakeTask("open_drawer");
  const std::vector<std::string> applicable = ApplicableFactors(FactorsOf(*drawer));
  EXPECT_EQ(std::count(applicable.begin(), applicable.end(), "RO_Color"), 0);
  EXPECT_EQ(std::count(applicable.begin(), applicable.end(), "Object_Mass"), 0);
  EXPECT_EQ(std::count(applicable.begin(), applicable.end(), "MO_Color"), 1);
  std::string error;
  try {
    MakeModifiers({"RO_Color"}, *drawer);
  } catch (const std::invalid_argument& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("RO_Color does not apply to task open_drawer"), std::string::npos) << error;
  EXPECT_NE(error.find("MO_Color"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  const TaskFactors jar = FactorsOf(*tasks::MakeTask("close_jar"));
  EXPECT_FALSE(jar.from_colosseum);
  EXPECT_EQ(jar.mo_color.bodies, std::vector<std::string>{"lid"});
  EXPECT_TRUE(jar.mass_relative);
}

// close_box's lid texture is in COLOSSEUM's yaml, but its own setting is off in the strategy
// json: it perturbs the scene inside All and is no setting of its own.
TEST(TaskFactorsTest, AFactorColosseumRunsOnlyInsideAllIsPartOfAllAndNoSettingOfItsOwn) {
  const auto box = tasks::MakeTask("close_box");
  const TaskFactors factors = FactorsOf(*box);
  const std::vector<std::string> alone = ApplicableFactors(factors), in_all = AllSettingFactors(factors);
  EXPECT_EQ(std::count(alone.begin(), alone.end(), "MO_Texture"), 0);
  EXPECT_EQ(std::count(in_all.begin(), in_all.end(), "MO_Texture"), 1);
  EXPECT_EQ(in_all.size(), alone.size() + 1);
  EXPECT_FALSE(FactorsApply({"MO_Texture"}, *box));
  EXPECT_TRUE(FactorsApply({"All"}, *box));
  std::string error;
  try {
    MakeModifiers({"MO_Texture"}, *box);
  } catch (const std::invalid_argument& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("MO_Texture applies to task close_box only inside All"), std::string::npos) << error;
  Perturbed all("close_box", {"All"});
  EXPECT_EQ(all.world.episode().applied.count("MO_Texture"), 1u);
  EXPECT_EQ(all.world.episode().applied.at("MO_Texture").count("box_lid"), 1u);
}

// Every registered task's targets are bodies of its scene, and every factor that applies to it
// and is implemented sets its episode up. Some draws of all factors at once leave no placement
// the expert can work from (empty_dishwasher scaled down: 20 of 25 test resets under All fail), so
// each task gets up to 25 test seeds; one must reset.
TEST(TaskFactorsTest, EveryRegisteredTaskTakesEveryImplementedFactorThatAppliesToIt) {
  for (const std::string& name : tasks::TaskNames()) {
    std::vector<std::string> factors;
    for (const std::string& f : ApplicableFactors(FactorsOf(*tasks::MakeTask(name)))) {
      if (std::count(kInPlace.begin(), kInPlace.end(), f) != 0 || f == "Distractor") factors.push_back(f);
    }
    tasks::TaskWorld world(tasks::MakeTask(name), With(name, factors));
    std::string last_error;
    bool reset = false;
    for (int k = 2; k < 27 && !reset; ++k) {
      try {
        world.Reset(0, Seed(name, k));
        reset = true;
      } catch (const tasks::PlacementError& e) {
        last_error = e.what();
      }
    }
    ASSERT_TRUE(reset) << name << ": " << last_error;
    EXPECT_EQ(world.episode().applied.size(), factors.size()) << name;
  }
}

TEST(ObjectSizeTest, ScalesGeomsMassAndChildrenAndTheExpertFollows) {
  Perturbed fresh("reach_and_drag");
  Perturbed sized("reach_and_drag", {"MO_Size", "RO_Size"});
  const mjModel* m = sized.world.scene().model();
  const mjModel* f = fresh.world.scene().model();
  const double stick = sized.world.episode().applied.at("MO_Size").at("stick").at(0);
  const double cube = sized.world.episode().applied.at("RO_Size").at("cube").at(0);
  EXPECT_GE(stick, 0.8);
  EXPECT_LE(stick, 1.1);
  EXPECT_GE(cube, 0.5);
  EXPECT_LE(cube, 1.0);
  const int stick_geom = sized.world.scene().GeomId("stick_geom"), cube_body = sized.world.scene().BodyId("cube");
  EXPECT_NEAR(m->geom_size[3 * stick_geom], stick * f->geom_size[3 * stick_geom], 1e-12);
  EXPECT_NEAR(m->body_mass[cube_body], cube * cube * cube * f->body_mass[cube_body], 1e-12);
  EXPECT_NEAR(m->body_inertia[3 * cube_body], std::pow(cube, 5) * f->body_inertia[3 * cube_body], 1e-15);
  EXPECT_DOUBLE_EQ(sized.world.scene().BodyScale(cube_body), cube);
  // The cube rests on the table at its scaled height.
  EXPECT_NEAR(sized.world.episode().BodyPose("cube").position.z() - sim::TableGeometry::kTopZ,
              cube * f->geom_size[3 * sized.world.scene().GeomId("cube_geom")], 2e-3);
  // The expert solves scaled episodes of both COLOSSEUM tasks here.
  for (const char* task : {"reach_and_drag", "open_drawer"}) {
    tasks::TaskWorld world(tasks::MakeTask(task), With(task, {"MO_Size"}));
    for (int k = 0; k < 3; ++k) {
      world.Reset(0, Seed(task, k));
      const tasks::TaskWorld::ExpertRun run = world.RunExpert();
      EXPECT_TRUE(run.success) << task << " episode " << k << ": " << run.failure;
    }
  }
  // A cabinet scaled down has its drawers, handles and travel scaled with it.
  Perturbed drawer("open_drawer", {"MO_Size"});
  const double s = drawer.world.episode().applied.at("MO_Size").at("drawer_frame").at(0);
  const int top = drawer.world.scene().BodyId("drawer_top");
  EXPECT_DOUBLE_EQ(drawer.world.scene().BodyScale(top), s);
  const int joint = mj_name2id(drawer.world.scene().model(), mjOBJ_JOINT, "drawer_joint_top");
  Perturbed plain("open_drawer");
  EXPECT_NEAR(drawer.world.scene().model()->jnt_range[2 * joint + 1],
              s * plain.world.scene().model()->jnt_range[2 * joint + 1], 1e-12);
}

TEST(DistractorTest, CatalogueOfThirtyHouseholdObjectsThatFitASlot) {
  const std::vector<DistractorObject>& objects = DistractorObjects();
  EXPECT_GE(objects.size(), 30u);
  std::set<std::string> names;
  for (const DistractorObject& o : objects) {
    names.insert(o.name);
    EXPECT_GT(o.mass, 0) << o.name;
    std::map<sim::GeomType, int> kinds;
    for (const DistractorPart& p : o.parts) ++kinds[p.type];
    for (const auto& [kind, n] : kinds) {
      EXPECT_LE(n, std::count(DistractorSlotParts().begin(), DistractorSlotParts().end(), kind)) << o.name;
    }
    const DistractorExtent e = ExtentOf(o);
    EXPECT_NEAR(e.bottom, 0.0, 1e-9) << o.name;  // stands on its origin
    EXPECT_GT(e.top, 0.01) << o.name;
    EXPECT_LT(e.top, 0.3) << o.name;
    EXPECT_LT(e.radius, 0.2) << o.name;
  }
  EXPECT_EQ(names.size(), objects.size());
}

TEST(DistractorTest, ObjectsRestOnTheTableClearOfTheTaskAndOfTheExpertsPath) {
  Perturbed fresh("reach_and_drag");
  Perturbed with("reach_and_drag", {"Distractor"});
  const auto& applied = with.world.episode().applied.at("Distractor");
  ASSERT_EQ(applied.size(), 2u);  // COLOSSEUM's count for reach_and_drag
  const sim::Bounds region = sim::SpawnRegion();
  const std::vector<planner::KeyframeAction> keys = with.world.task().Expert(with.world.episode());
  const mjData* d = with.world.sim().data();
  std::set<int> shown;
  for (int slot = 0; slot < 2; ++slot) {
    const std::vector<double>& v = applied.at(DistractorBody(slot));
    const DistractorObject& object = DistractorObjects().at(static_cast<size_t>(v[0]));
    const int body = with.world.scene().BodyId(DistractorBody(slot));
    shown.insert(body);
    // After the settle steps it still stands where it was put, on the table.
    const sim::Vec3 at(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
    EXPECT_NEAR(at.x(), v[1], 0.01) << object.name;
    EXPECT_NEAR(at.y(), v[2], 0.01) << object.name;
    EXPECT_NEAR(at.z(), v[3], 0.01) << object.name;
    EXPECT_TRUE(at.x() >= region.min.x() && at.x() <= region.max.x()) << object.name;
    const double radius = ExtentOf(object).radius;
    for (const planner::KeyframeAction& k : keys) {
      EXPECT_GE(std::hypot(k.position.x() - at.x(), k.position.y() - at.y()), radius) << object.name;
    }
    for (const char* task_body : {"stick", "cube"}) {
      const sim::Pose p = with.world.episode().BodyPose(task_body);
      EXPECT_GT(std::hypot(p.position.x() - at.x(), p.position.y() - at.y()), radius + 0.05) << object.name;
    }
  }
  // The task's own objects are where they are without distractors.
  for (const char* task_body : {"stick", "cube"}) {
    EXPECT_LT(
        (with.world.episode().BodyPose(task_body).position - fresh.world.episode().BodyPose(task_body).position).norm(),
        1e-6);
  }
  // Both are in the front camera's view, and the scene has no slot beyond the task's count.
  const sim::CameraFrame front = Front(with.world);
  std::set<int> seen(front.mask.begin(), front.mask.end());
  for (int b : shown) EXPECT_EQ(seen.count(b), 1u) << with.world.scene().BodyName(b);
  EXPECT_LT(mj_name2id(with.world.scene().model(), mjOBJ_BODY, DistractorBody(2).c_str()), 0);
  // Same seed, same objects at the same places.
  const auto first = applied;
  with.world.Reset(kVariation, Seed("reach_and_drag", 4));
  with.world.Reset(kVariation, Seed("reach_and_drag"));
  EXPECT_EQ(with.world.episode().applied.at("Distractor"), first);
}

// Every catalogue object stays where it was put for two seconds of physics with the arm at rest:
// a distractor that rocks, rolls, topples or is launched by its contacts knocks the task's objects
// over (a bowl did, in one of wipe_desk's test episodes). Before the fix, 8 of the 37 moved here:
// the cans on one bogus contact, a pear and a strawberry toppling, a screwdriver of lying
// cylinders creeping, scissors set down over the robot's base, and a baseball they hit.
TEST(DistractorTest, EveryCatalogueObjectStaysWhereItWasPut) {
  tasks::TaskWorld world(tasks::MakeTask("reach_target"), With("reach_target", {"Distractor"}));
  std::map<std::string, double> worst;  // object -> largest drift seen
  for (int k = 0; k < 120 && worst.size() < DistractorObjects().size(); ++k) {
    world.Reset(kVariation, Seed("reach_target", k));
    const auto& applied = world.episode().applied.at("Distractor");
    world.sim().Step(1000);  // 2 s at the 2 ms step
    const mjData* d = world.sim().data();
    for (const auto& [body_name, v] : applied) {
      const std::string& object = DistractorObjects().at(static_cast<size_t>(v[0])).name;
      const int body = world.scene().BodyId(body_name);
      const double drift = std::hypot(d->xpos[3 * body] - v[1], d->xpos[3 * body + 1] - v[2]);
      worst[object] = std::max(worst[object], drift);
    }
  }
  EXPECT_EQ(worst.size(), DistractorObjects().size());
  for (const auto& [object, drift] : worst) EXPECT_LT(drift, 0.005) << object;
}

// open_drawer's test episodes where a distractor stood where every IK solution of the approach
// put the arm's forearm (Distractor 4; All 15 and 20), or in the way of the straight move to the
// handle (All 8). Placement now keeps clear of the wrist behind a side grasp, and the reset draws
// again a placement that still blocks the arm (SceneModifierTest in perturbations_test.cc tests
// that directly). The arm touches no distractor while the expert opens the drawer, at any tick.
TEST(DistractorTest, TheArmOfTheExpertNeverTouchesADistractor) {
  const std::vector<std::pair<std::vector<std::string>, int>> cases = {
      {{"Distractor"}, 4}, {{"All"}, 8}, {{"All"}, 15}, {{"All"}, 20}};
  for (const auto& [factors, k] : cases) {
    tasks::TaskWorld world(tasks::MakeTask("open_drawer"), With("open_drawer", factors));
    const uint64_t seed = Seed("open_drawer", k);
    world.Reset(tasks::VariationForSeed(seed, world.task().variation_count()), seed);
    const sim::Scene& scene = world.scene();
    const std::vector<int>& links = scene.robot().link_bodies;
    std::set<int> distractors;
    for (int slot = 0; slot < kMaxDistractorSlots; ++slot) {
      const int b = mj_name2id(scene.model(), mjOBJ_BODY, DistractorBody(slot).c_str());
      if (b >= 0) distractors.insert(b);
    }
    ASSERT_FALSE(distractors.empty());
    std::string touched;
    world.set_tick_observer([&](const sim::Simulation& s) {
      const mjModel* m = s.model();
      const mjData* d = s.data();
      for (int c = 0; c < d->ncon; ++c) {
        const int b1 = m->geom_bodyid[d->contact[c].geom1], b2 = m->geom_bodyid[d->contact[c].geom2];
        const bool arm = std::count(links.begin(), links.end(), b1) + std::count(links.begin(), links.end(), b2) > 0;
        if (arm && (distractors.count(b1) + distractors.count(b2) > 0)) {
          touched = scene.BodyName(b1) + " - " + scene.BodyName(b2);
        }
      }
    });
    const tasks::TaskWorld::ExpertRun run = world.RunExpert();
    EXPECT_TRUE(run.success) << factors[0] << " episode " << k << ": " << run.failure;
    EXPECT_EQ(touched, "") << factors[0] << " episode " << k;
  }
}

// COLOSSEUM's cube of up to 2.5 kg (0.1 kg compiled): dragged through the stick, the arm stops
// a fraction of a milliradian short of the stroke's keyframe without settling, as a position servo
// under load does. That is no failure of the action (an evaluation goes on, and RLBench has no
// settle check), and the expert goes on and drags the cube onto the target.
TEST(ObjectMassTest, TheExpertDragsTheHeaviestCubesOntoTheTarget) {
  tasks::TaskWorld world(tasks::MakeTask("reach_and_drag"), With("reach_and_drag", {"Object_Mass"}));
  int heavy = 0;
  for (int k = 0; k < 25 && heavy < 2; ++k) {
    const uint64_t seed = Seed("reach_and_drag", k);
    world.Reset(tasks::VariationForSeed(seed, world.task().variation_count()), seed);
    if (world.episode().applied.at("Object_Mass").at("cube").at(0) < 1.9) continue;
    ++heavy;
    const tasks::TaskWorld::ExpertRun run = world.RunExpert();
    EXPECT_TRUE(run.success) << "episode " << k << ": " << run.failure;
  }
  EXPECT_EQ(heavy, 2);
}

TEST(DistractorTest, TheExpertStillSolvesAndAWorldWithoutSlotsIsToldHowToGetThem) {
  tasks::TaskWorld world(tasks::MakeTask("reach_and_drag"), With("reach_and_drag", {"Distractor"}));
  int solved = 0;
  for (int k = 0; k < 4; ++k) {
    world.Reset(kVariation, Seed("reach_and_drag", k));
    solved += world.RunExpert().success;
  }
  EXPECT_EQ(solved, 4);
  tasks::TaskWorld plain(tasks::MakeTask("reach_and_drag"));
  plain.set_modifiers(MakeModifiers({"Distractor"}, plain.task()));
  std::string error;
  try {
    plain.Reset(kVariation, Seed("reach_and_drag"));
  } catch (const std::exception& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("TaskWorldOptions::modifiers"), std::string::npos) << error;
}

}  // namespace
}  // namespace mjbench::perturbations
