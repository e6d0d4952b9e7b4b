// The drape command: one subcommand per pipeline stage.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "pipeline/jobs/simulate.h"
#include "pipeline/scene/scene.h"
#include "sim/simulator.h"
#include "pipeline/scene/build_simulation.h"

namespace {

// prints what a scene builds without simulating it
int check_scene(const drape::SceneDesc& scene) {
  const auto sim = drape::build_simulation(scene);
  const drape::ClothModel& m = sim->model();
  std::printf("%s: scene '%s' is valid\n", scene.path.c_str(), scene.name.c_str());
  std::printf("  particles %d, triangles %lld, total mass %.4g kg\n", m.num_particles,
              static_cast<long long>(m.triangles.cols()), m.mass_kg.sum());
  for (const drape::LinkSet& s : m.links) std::printf("  %s links %d\n", s.family.c_str(), s.size());
  std::printf("  forces:");
  for (const std::string& f : sim->forces().names()) std::printf(" %s", f.c_str());
  std::printf("\n  colliders:");
  for (const auto& c : sim->colliders()) std::printf(" %s", c->name().c_str());
  std::printf("%s\n", sim->colliders().empty() ? " none" : "");
  std::printf("  integrator %s, step %.4g s (stable bound %.4g s), %lld steps per frame, %lld frames\n",
              sim->integrator().name().c_str(), sim->step_s(), sim->stable_step_s(),
              static_cast<long long>(scene.steps_per_frame()),
              static_cast<long long>(scene.frame_count()));
  std::printf("  output %s\n", scene.output_dir.c_str());
  return drape::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"drape: sews, drapes and renders garments from their cutting patterns.\n"
               "Exit status: 0 success, 1 I/O or internal failure, 2 bad input, 3 the "
               "simulation diverged (frames written so far are kept)."};
  app.set_version_flag("--version", std::string("drape ") + DRAPE_VERSION);
  app.require_subcommand(1);

  std::string scene_path, output_dir;
  bool quiet = false;
  auto add_common = [&](CLI::App* sub, bool writes) {
    sub->add_option("scene", scene_path, "Scene file, e.g. scenes/drape_sphere/scene.toml")
        ->required();
    if (writes) {
      sub->add_option("-o,--output", output_dir,
                      "Results folder (default: the scene's [output] folder, "
                      "output/<scene folder name>)");
      sub->add_flag("-q,--quiet", quiet, "No progress lines on stderr");
    }
  };
  CLI::App* simulate = app.add_subcommand(
      "simulate", "Simulate a scene; write <output>/cache/frame_NNNN.obj and manifest.json");
  add_common(simulate, true);
  CLI::App* run = app.add_subcommand(
      "run", "Run every pipeline stage for a scene (today: simulate; render and encode follow)");
  add_common(run, true);
  CLI::App* check = app.add_subcommand(
      "check", "Validate a scene file and print what it would build; writes nothing");
  add_common(check, false);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? drape::kExitOk : drape::kExitInput;
  }

  try {
    const drape::SceneDesc scene = drape::parse_scene_file(scene_path);
    if (check->parsed()) return check_scene(scene);
    drape::SimulateOptions options;
    options.quiet = quiet;
    options.output_dir = output_dir;
    return drape::run_simulate(scene, options);
  } catch (const drape::SceneError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return drape::kExitInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return drape::kExitFailure;
  }
}
