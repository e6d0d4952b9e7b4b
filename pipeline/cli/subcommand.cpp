#include "pipeline/cli/subcommand.h"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>

#include "pipeline/scene/scene_error.h"
#include "sim/core/diagnostics.h"

namespace drape::cli {

std::vector<Subcommand> subcommands() {
  std::vector<Subcommand> all;
  for (auto family : {stage_commands, picture_commands, study_commands, regression_commands, catalogue_commands,
                       pattern_commands})
    for (Subcommand& c : family()) all.push_back(std::move(c));
  return all;
}

int guarded(const Runner& command, int other) {
  auto report = [](const std::exception& e) { std::fprintf(stderr, "error: %s\n", e.what()); };
  try {
    return command();
  } catch (const DivergenceError& e) {
    report(e);
    return kExitDiverged;
  } catch (const SceneError& e) {
    report(e);
    return kExitInput;
  } catch (const std::invalid_argument& e) {
    report(e);
    return kExitInput;
  } catch (const std::exception& e) {
    report(e);
    return other;
  }
}

void add_scene(CLI::App& sub, SceneArgs& args) {
  sub.add_option("scene", args.scene_path, "Scene file, e.g. scenes/drape_sphere/scene.toml")->required();
}

void add_output(CLI::App& sub, SceneArgs& args) {
  sub.add_option("-o,--output", args.output_dir,
                 "Results folder (default: the scene's [output] folder, output/<scene folder name>)");
  sub.add_flag("-q,--quiet", args.quiet, "No progress lines on stderr");
}

void add_dt(CLI::App& sub, SceneArgs& args) {
  sub.add_option("--dt", args.dt, "Step size in s, or 'auto' (0.9 x the integrator's stable step bound); "
                                  "overrides the scene's simulation.step_s");
}

void add_frame_over(CLI::App& sub, SceneArgs& args) {
  sub.add_option("--frame-over", args.frame_over,
                 "What a preset camera frames: last (the last frame's cloth and the spheres: the settled garment) "
                 "or clip (the cloth over every frame, the spheres and the bodies) (default: the scene's "
                 "[render] frame_over)")
      ->check(CLI::IsMember({"clip", "last"}));
}

SceneDesc load_scene(const SceneArgs& args) {
  SceneDesc scene = parse_scene_file(args.scene_path);
  if (!args.frame_over.empty()) {
    scene.render.frame_last = args.frame_over == "last";
    scene.render_hash = "fnv1a64:" + fnv1a64_hex(scene.render_hash + "|--frame-over " + args.frame_over);
  }
  const std::string& dt = args.dt;
  if (dt.empty()) return scene;
  char* end = nullptr;
  const double h = std::strtod(dt.c_str(), &end);
  if (dt == "auto") {
    scene.step_auto = true;
    scene.step_s = 1 / scene.frame_rate_hz;
  } else if (end != dt.c_str() && *end == 0 && h >= kMinStep_s && h <= 1 / scene.frame_rate_hz * (1 + 1e-5)) {
    scene.step_auto = false;
    scene.step_s = std::min(h, 1 / scene.frame_rate_hz);
  } else {
    char text[256];
    std::snprintf(text, sizeof text, "--dt: expected 'auto' or a step in s from %g s up to one frame (%g s), got '%s'",
                  kMinStep_s, 1 / scene.frame_rate_hz, dt.c_str());
    throw std::invalid_argument(text);
  }
  scene.add_override("--dt", dt);  // part of the cache key
  return scene;
}

bool parse_size(const std::string& text, int& w, int& h) {
  char x = 0, extra = 0;
  return std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) == 3 && (x == 'x' || x == 'X') && w >= 1 &&
         w <= 4096 && h >= 1 && h <= 4096;
}

}  // namespace drape::cli
