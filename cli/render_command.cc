// mjbench render: the scene from RLBench's cameras, as PNGs and camera JSON files.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "perturbations/factor.h"
#include "perturbations/factors.h"
#include "results/output_file.h"
#include "sim/example_scene.h"
#include "sim/image_io.h"
#include "sim/observation.h"
#include "sim/renderer.h"
#include "sim/simulation.h"
#include "tasks/registry.h"
#include "tasks/task_world.h"

namespace mjbench::cli {
namespace {

struct RenderArgs {
  std::string out;
  std::string task;  // empty: the example scene
  int variation = 0;
  std::vector<std::string> cameras = sim::AllCameraNames();
  int size = 128;
  uint64_t seed = 0;
  bool pretty = false;
  std::vector<std::string> perturb;
};

nlohmann::json CameraJson(const sim::CameraModel& c) {
  nlohmann::json j;
  j["name"] = c.name;
  j["width"] = c.width;
  j["height"] = c.height;
  j["fovy_deg"] = c.fovy_deg;
  j["intrinsics"] = {{c.fx, 0.0, c.cx}, {0.0, c.fy, c.cy}, {0.0, 0.0, 1.0}};
  nlohmann::json e = nlohmann::json::array();
  for (int i = 0; i < 4; ++i)
    e.push_back({c.extrinsics(i, 0), c.extrinsics(i, 1), c.extrinsics(i, 2), c.extrinsics(i, 3)});
  j["extrinsics"] = e;
  j["extrinsics_convention"] = "camera-to-world; camera x right, y down, z forward (OpenCV)";
  j["near"] = c.near;
  j["far"] = c.far;
  j["depth_png"] = "uint16 millimetres along the optical axis";
  return j;
}

void RunRender(const RenderArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  sim::SceneOptions options;
  options.image_width = options.image_height = args.size;
  std::unique_ptr<sim::Scene> example_scene;
  std::unique_ptr<sim::Simulation> example_sim;
  std::unique_ptr<tasks::TaskWorld> world;
  const std::vector<std::string> factors = perturbations::ParseFactors(args.perturb);
  if (args.task.empty() && !factors.empty()) {
    throw std::invalid_argument("--perturb needs --task: the example scene has no COLOSSEUM objects");
  }
  if (args.task.empty()) {
    sim::SceneBuilder builder(options);
    sim::AddExampleBlocks(builder, args.seed);
    example_scene = builder.Build();
    example_sim = std::make_unique<sim::Simulation>(*example_scene);
  } else {
    tasks::TaskWorldOptions world_options;
    world_options.scene = options;
    std::unique_ptr<tasks::Task> task = tasks::MakeTask(args.task);
    world_options.modifiers = perturbations::MakeModifiers(factors, *task);
    world = std::make_unique<tasks::TaskWorld>(std::move(task), world_options);
    world->Reset(args.variation, args.seed);
    std::printf("%s, variation %d, seed %llu: \"%s\"\n", args.task.c_str(), args.variation,
                static_cast<unsigned long long>(args.seed), world->Instructions().at(0).c_str());
  }
  const sim::Scene* scene = world ? &world->scene() : example_scene.get();
  sim::Simulation& simulation = world ? world->sim() : *example_sim;
  sim::RenderOptions render_options;
  render_options.cameras = args.cameras;
  render_options.profile = args.pretty ? sim::RenderProfile::kPretty : sim::RenderProfile::kFast;
  sim::Renderer renderer(*scene, render_options);
  const sim::Observation obs = sim::Observe(simulation, renderer);

  std::filesystem::create_directories(args.out);
  nlohmann::json names;
  for (int b = 0; b < scene->model()->nbody; ++b) names[std::to_string(b)] = scene->BodyName(b);
  for (const sim::CameraFrame& f : obs.cameras) {
    const std::string base = args.out + "/" + f.camera.name;
    sim::WritePngRgb(base + "_rgb.png", f.camera.width, f.camera.height, f.rgb);
    sim::WritePngGray16(base + "_depth.png", f.camera.width, f.camera.height, sim::DepthToMillimetres(f.depth));
    sim::WritePngGray16(base + "_mask.png", f.camera.width, f.camera.height, sim::MaskToUint16(f.mask));
    nlohmann::json j = CameraJson(f.camera);
    j["mask_ids"] = names;
    results::WriteFile(base + "_camera.json", j.dump(2) + "\n");
    std::printf("%s: %s_{rgb,depth,mask}.png, %s_camera.json\n", f.camera.name.c_str(), base.c_str(), base.c_str());
  }
  if (!factors.empty()) {
    const std::string path = args.out + "/perturbations.json";
    results::WriteFile(
        path,
        nlohmann::json{{"perturbations", factors}, {"perturbation_parameters", world->episode().applied}}.dump(2) +
            "\n");
    std::printf("perturbed by %s: the values drawn are in %s\n", perturbations::JoinNames(factors).c_str(),
                path.c_str());
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("rendered %zu cameras at %dx%d (seed %llu, %s) into %s in %.2f s\n", obs.cameras.size(), args.size,
              args.size, static_cast<unsigned long long>(args.seed), sim::GlContext::BackendName(), args.out.c_str(),
              s);
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd =
      app.add_subcommand("render", "Render the example scene (robot at RLBench's home) from RLBench's cameras");
  cmd->add_option("--out", args->out, "Output directory")->required();
  cmd->add_option("--cameras", args->cameras, "Cameras to render")
      ->check(CLI::IsMember(sim::AllCameraNames()))
      ->delimiter(',');
  cmd->add_option("--size", args->size, "Image width and height in pixels")->check(CLI::Range(16, 2048));
  cmd->add_option("--seed", args->seed, "Seed for the object placement")->check(SeedValue());
  cmd->add_option("--task", args->task, "Render this task's initial scene instead of the example scene");
  cmd->add_option("--variation", args->variation, "Task variation")->check(IntegerAtLeast(0));
  cmd->add_flag("--pretty", args->pretty, "Shadows and anti-aliasing (slow on software GL)");
  cmd->add_option("--perturb", args->perturb,
                  "With --task: COLOSSEUM factors, comma-separated (" +
                      perturbations::JoinNames(perturbations::FactorNames()) +
                      "); drawn from --seed as an evaluation episode with that seed would draw them")
      ->delimiter(',');
  cmd->callback([args] { RunRender(*args); });
}

}  // namespace mjbench::cli
