// Speed of the simulator: observation rendering and physics stepping. Prints figures; asserts nothing.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "bench/median.h"
#include "sim/example_scene.h"
#include "sim/observation.h"
#include "sim/renderer.h"
#include "sim/simulation.h"

using namespace mjbench::sim;
using Clock = std::chrono::steady_clock;

namespace {

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

void BenchObservation(Scene& scene, Simulation& sim, const char* label, RenderOptions options) {
  Renderer renderer(scene, options);
  for (int i = 0; i < 10; ++i) Observe(sim, renderer);  // warm-up (shader compilation)
  std::vector<double> ms;
  for (int i = 0; i < 200; ++i) {
    sim.Step(1);
    const auto t0 = Clock::now();
    const Observation o = Observe(sim, renderer);
    ms.push_back(1e3 * Seconds(t0, Clock::now()));
  }
  std::printf("%-58s median %6.2f ms  (min %.2f)\n", label, mjbench::bench::Median(ms),
              *std::min_element(ms.begin(), ms.end()));
}

// Physics: the robot and the table (plus resting blocks), the arm tracking a moving target.
void BenchPhysics(int blocks) {
  SceneBuilder builder;
  AddExampleBlocks(builder, 0, blocks);
  auto scene = builder.Build();
  Simulation sim(*scene);
  const Eigen::VectorXd home = sim.ArmPositions();
  const int steps = 50000;
  const auto t0 = Clock::now();
  for (int i = 0; i < steps; i += 25) {
    Eigen::VectorXd target = home;
    target[0] += 0.3 * std::sin(i * 0.0005);
    target[3] += 0.2 * std::sin(i * 0.0007);
    sim.SetArmTarget(target);
    sim.Step(25);
  }
  const double s = Seconds(t0, Clock::now());
  const double rate = steps / s;
  std::printf(
      "physics, robot + table + %d blocks (nv=%d): %.0f steps/s of %.0f ms, real-time factor %.0f, "
      "%.3f ms per 50 ms control step\n",
      blocks, scene->model()->nv, rate, 1e3 * sim.timestep(), rate * sim.timestep(), 1e3 * s / (steps / 25));
}

}  // namespace

int main() {
  SceneBuilder builder;
  AddExampleBlocks(builder, 0, 3);
  auto scene = builder.Build();
  Simulation sim(*scene);
  std::printf("mjbench sim benchmark (GL backend: %s, MuJoCo %s)\n", GlContext::BackendName(), mj_versionString());

  RenderOptions full;  // 4 policy cameras, RGB + depth + mask + point cloud
  BenchObservation(*scene, sim, "4-camera 128x128 RGB+depth+mask+points observation", full);
  RenderOptions images = full;
  images.point_cloud = false;
  BenchObservation(*scene, sim, "4-camera 128x128 RGB+depth+mask observation", images);
  RenderOptions rgb_depth = images;
  rgb_depth.mask = false;
  BenchObservation(*scene, sim, "4-camera 128x128 RGB+depth observation", rgb_depth);
  RenderOptions pretty = full;
  pretty.profile = RenderProfile::kPretty;
  BenchObservation(*scene, sim, "4-camera 128x128 full observation, pretty profile", pretty);

  BenchPhysics(0);
  BenchPhysics(3);
  return 0;
}
