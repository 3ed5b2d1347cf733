// What perturbations cost: an observation (four policy cameras) and a reset with and without every
// implemented factor that applies to a task, and the two ways of getting per-episode textures into
// MuJoCo 2.2, which compiles textures into the model: the texture slots mjbench uses (a few blank
// textures compiled once, an episode's images written into them and uploaded with
// mjr_uploadTexture) against a bank (every texture of the set compiled into the model as its own
// texture and material, swapped per geom). Prints figures (medians over the episodes, every
// configuration's episodes run round-robin); asserts nothing.
//
//   bench_perturbations [task=reach_and_drag] [repeats=40]
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/median.h"
#include "perturbations/factor.h"
#include "perturbations/task_factors.h"
#include "perturbations/textures.h"
#include "sim/observation.h"
#include "sim/renderer.h"
#include "tasks/registry.h"

using namespace mjbench;
using Clock = std::chrono::steady_clock;

namespace {

double Ms(Clock::time_point since) { return 1e3 * std::chrono::duration<double>(Clock::now() - since).count(); }

struct Costs {
  double reset_ms = 0, observe_ms = 0;  // medians over the episodes: this VM's timings have spikes
};

// Every configuration's world is built first and the episodes are run round-robin across them
// (episode k of each, then k + 1), so that a slow spell of the machine falls on all of them alike.
std::vector<Costs> Measure(const std::string& task, const std::vector<std::vector<std::string>>& configs, int repeats) {
  struct World {
    std::unique_ptr<tasks::TaskWorld> world;
    std::unique_ptr<sim::Renderer> renderer;
    std::vector<double> reset, observe;
  };
  std::vector<World> worlds;
  for (const std::vector<std::string>& factors : configs) {
    tasks::TaskWorldOptions options;
    options.modifiers = perturbations::MakeModifiers(factors, *tasks::MakeTask(task));
    World w;
    w.world = std::make_unique<tasks::TaskWorld>(tasks::MakeTask(task), options);
    w.renderer = std::make_unique<sim::Renderer>(w.world->scene());
    worlds.push_back(std::move(w));
  }
  for (int k = 0; k < repeats; ++k) {
    const uint64_t seed = tasks::EpisodeSeed(task, tasks::Split::kTest, static_cast<uint64_t>(k));
    for (World& w : worlds) {
      Clock::time_point t = Clock::now();
      w.world->Reset(0, seed);
      w.reset.push_back(Ms(t));
      t = Clock::now();
      const sim::Observation obs = sim::Observe(w.world->sim(), *w.renderer);
      w.observe.push_back(Ms(t));
    }
  }
  std::vector<Costs> out;
  for (const World& w : worlds) out.push_back({bench::Median(w.reset), bench::Median(w.observe)});
  return out;
}

long MaxRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string task = argc > 1 ? argv[1] : "reach_and_drag";
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 40;
  const auto probe = tasks::MakeTask(task);
  std::vector<std::string> all;
  const std::vector<std::string> implemented = perturbations::ImplementedFactors();
  for (const std::string& f : perturbations::ApplicableFactors(perturbations::FactorsOf(*probe))) {
    if (std::count(implemented.begin(), implemented.end(), f)) all.push_back(f);
  }
  for (int i = 0; i < perturbations::kTextureCount; ++i) perturbations::TextureImage(i, sim::kPlaneTextureSize);

  std::printf("%s, %d episodes, 4 cameras at 128x128 (rgb, depth, point cloud)\n", task.c_str(), repeats);
  // Texture slots against a bank of every texture compiled in.
  auto build = [&](bool bank) {
    sim::SceneBuilder builder;
    sim::Body base;
    base.name = "task_base";
    probe->Build(builder, builder.AddBody(base));
    if (bank) {
      for (int i = 0; i < perturbations::kTextureCount; ++i) {
        const std::string name = "bank" + std::to_string(i);
        builder.document().textures.push_back(
            {name, "2d", "flat", {1, 1, 1}, {1, 1, 1}, sim::kPlaneTextureSize, sim::kPlaneTextureSize});
        builder.AddMaterial({name, {1, 1, 1, 1}, 0.1, 0.1, 0.0, name, {1, 1}});
      }
    }
    Clock::time_point t = Clock::now();
    std::unique_ptr<sim::Scene> scene = builder.Build();
    const double compile_ms = Ms(t);
    if (bank) {  // the bank's images, written once
      const mjModel* m = scene->model();
      for (int i = 0; i < perturbations::kTextureCount; ++i) {
        scene->SetTextureImage(mj_name2id(m, mjOBJ_TEXTURE, ("bank" + std::to_string(i)).c_str()),
                               perturbations::TextureImage(i, sim::kPlaneTextureSize), sim::kPlaneTextureSize);
      }
    }
    t = Clock::now();
    sim::Renderer renderer(*scene);
    const double context_ms = Ms(t);
    std::printf("%-6s %4d textures: compile %7.1f ms, render context %7.1f ms, model %6.1f MiB\n",
                bank ? "bank" : "slots", scene->model()->ntex, compile_ms, context_ms,
                static_cast<double>(scene->model()->nbuffer) / (1 << 20));
    return scene;
  };
  const long rss0 = MaxRssMiB();
  {
    auto slots = build(false);
    // Per episode with slots: write an image and upload it.
    sim::Renderer renderer(*slots);
    sim::Simulation sim(*slots);
    sim.Forward();
    const sim::TextureSlot slot = slots->texture_slots(sim::TextureMapping::kPlane)[0];
    Clock::time_point t = Clock::now();
    for (int i = 0; i < repeats; ++i) {
      slots->SetTextureImage(slot.texture, perturbations::TextureImage(i, sim::kPlaneTextureSize),
                             sim::kPlaneTextureSize);
      renderer.RenderCamera(sim.data(), "front");
    }
    const double with_upload = Ms(t) / repeats;
    t = Clock::now();
    for (int i = 0; i < repeats; ++i) renderer.RenderCamera(sim.data(), "front");
    std::printf("slots: one %dx%d texture written and uploaded per render: %+.2f ms per render\n",
                sim::kPlaneTextureSize, sim::kPlaneTextureSize, with_upload - Ms(t) / repeats);
  }
  const long rss1 = MaxRssMiB();
  { auto bank = build(true); }
  std::printf("peak resident memory: %ld MiB after the slot scene, %ld MiB after the bank scene\n", rss1,
              std::max(rss0, MaxRssMiB()));
  // Last: it keeps every configuration's world alive at once, which would hide the memory
  // figures above.
  std::vector<std::vector<std::string>> configs = {{}, all};
  for (const std::string& f : all) configs.push_back({f});
  const std::vector<Costs> costs = Measure(task, configs, repeats);
  const Costs& plain = costs[0];
  const Costs& perturbed = costs[1];
  std::printf("%-44s %10s %12s   (medians over the episodes)\n", "", "reset ms", "observe ms");
  std::printf("%-44s %10.2f %12.2f\n", "unperturbed", plain.reset_ms, plain.observe_ms);
  std::printf("%-44s %10.2f %12.2f\n", ("all " + std::to_string(all.size()) + " applicable factors").c_str(),
              perturbed.reset_ms, perturbed.observe_ms);
  std::printf("perturbed / unperturbed observation: %.2fx; reset with all factors: %+.2f ms\n",
              perturbed.observe_ms / plain.observe_ms, perturbed.reset_ms - plain.reset_ms);
  for (size_t i = 0; i < all.size(); ++i) {
    const Costs& one = costs[i + 2];
    std::printf("  %-42s %10.2f %12.2f  (%.2fx)\n", all[i].c_str(), one.reset_ms, one.observe_ms,
                one.observe_ms / plain.observe_ms);
  }

  return 0;
}
