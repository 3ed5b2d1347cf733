#include "sim/example_scene.h"

#include <stdexcept>
#include <vector>

#include "sim/random.h"

namespace mjbench::sim {

void AddExampleBlocks(SceneBuilder& builder, uint64_t seed, int count) {
  Rng rng(seed);
  const Bounds region = SpawnRegion();
  const Rgba colours[] = {{0.85, 0.1, 0.1, 1}, {0.1, 0.3, 0.85, 1}, {0.1, 0.7, 0.2, 1},
                          {0.9, 0.8, 0.1, 1},  {0.6, 0.2, 0.7, 1},  {0.9, 0.5, 0.1, 1}};
  std::vector<Vec3> placed;
  for (int i = 0; i < count; ++i) {
    Vec3 p;
    int tries = 0;
    bool ok = false;
    while (!ok) {
      if (++tries > 200) throw std::runtime_error("could not place example block " + std::to_string(i));
      p = Vec3(rng.Uniform(region.min.x(), region.max.x()), rng.Uniform(region.min.y(), region.max.y()),
               TableGeometry::kTopZ + kExampleBlockHalfSize);
      ok = true;
      for (const Vec3& q : placed) ok &= (q - p).head<2>().norm() >= 0.1;
    }
    placed.push_back(p);
    Body b;
    b.name = "block" + std::to_string(i);
    b.pos = p;
    b.quat = Quat(Eigen::AngleAxisd(rng.Uniform(-M_PI, M_PI), Vec3::UnitZ()));
    b.joints.push_back(FreeJoint(b.name + "_free"));
    Geom g;
    g.name = b.name + "_geom";
    g.type = GeomType::kBox;
    g.size = Vec3::Constant(kExampleBlockHalfSize);
    g.rgba = colours[i % 6];
    g.mass = 0.1;
    b.geoms.push_back(g);
    builder.AddBody(b);
    builder.AddGraspable(b.name);
  }
}

}  // namespace mjbench::sim
