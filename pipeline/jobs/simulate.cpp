#include "pipeline/jobs/simulate.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "pipeline/cache/manifest.h"
#include "pipeline/cache/obj_cache.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/jobs/progress.h"
#include "pipeline/scene/build_simulation.h"

namespace drape {

namespace fs = std::filesystem;

std::string output_dir_for(const SceneDesc& scene, const SimulateOptions& options) {
  return options.output_dir.empty() ? scene.output_dir : options.output_dir;
}

namespace {

std::string frame_file_name(std::int64_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%04lld.obj", static_cast<long long>(k));
  return buf;
}

// empties the cache folder of an earlier run's frames, manifest and temporaries
void clear_cache(const fs::path& cache) {
  fs::create_directories(cache);
  for (const auto& e : fs::directory_iterator(cache)) {
    const std::string n = e.path().filename().string();
    const bool frame = n.rfind("frame_", 0) == 0 && e.path().extension() == ".obj";
    if (frame || n == "manifest.json") fs::remove(e.path());
  }
  remove_stale_temporaries(cache);
}

}  // namespace

int run_simulate(const SceneDesc& scene, const SimulateOptions& options) {
  std::unique_ptr<Simulator> sim = build_simulation(scene);
  const fs::path cache = fs::path(output_dir_for(scene, options)) / "cache";
  clear_cache(cache);
  if (!options.quiet && sim->step_s() > sim->stable_step_s())
    std::fprintf(stderr,
                 sim->stable_step_s() > 0
                     ? "warning: step %.3g s exceeds the stable step bound %.3g s of these links for %s; "
                       "the run may diverge\n"
                     : "warning: step %.3g s: no step is stable (bound %.3g s) for %s on undamped links; "
                       "the run may diverge\n",
                 sim->step_s(), sim->stable_step_s(), sim->integrator().name().c_str());

  Manifest manifest(scene, *sim);
  MeshFrame mesh;
  mesh.uv_m = sim->model().rest_uv_m;
  mesh.triangles = sim->model().triangles;
  const std::int64_t frames = scene.frame_count();
  Progress progress("simulate " + scene.name, frames, options.quiet);
  std::int64_t k = 0;
  // wall-clock times per frame go to their own file beside the cache, which stays
  // byte-identical from run to run
  std::string timings = "frame,t_s,wall_s,contact_wall_s\n";
  double wall_before = 0;
  try {
    for (k = 1; k <= frames; ++k) {
      // step to the frame's time, check it, write it, record it
      sim->advance_to(Real(k) / scene.frame_rate_hz);
      const FrameMetrics m = sim->measure_and_check();
      mesh.positions_m = sim->state().x_m;
      mesh.normals = vertex_normals(mesh.positions_m, mesh.triangles);
      const std::string file = frame_file_name(k);
      write_obj_frame(cache / file, mesh,
                      "drape cache " + scene.name + " frame " + std::to_string(k));
      manifest.add_frame(k, file, m, mesh.positions_m);
      manifest.write(cache / "manifest.json");
      char row[128];
      std::snprintf(row, sizeof row, "%lld,%.9g,%.6f,%.6f\n", static_cast<long long>(k), m.t_s,
                    progress.elapsed_s() - wall_before, std::max(0.0, m.contact_wall_s));
      wall_before = progress.elapsed_s();
      timings += row;
      write_file_atomic(cache.parent_path() / "timings.csv", timings);
      progress.update(k, sim->state().t_s, sim->step_count());
    }
  } catch (const DivergenceError& e) {
    manifest.set_status("diverged", e.what());
    manifest.write(cache / "manifest.json");
    std::fprintf(stderr, "%s: %s\n%lld frames written so far are kept in %s\n",
                 scene.path.c_str(), e.what(), static_cast<long long>(k - 1), cache.c_str());
    return kExitDiverged;
  }
  manifest.set_status("complete");
  manifest.write(cache / "manifest.json");
  progress.finish(frames, sim->state().t_s, sim->step_count());
  if (!options.quiet && !sim->colliders().empty())
    std::fprintf(stderr, "simulate %s: contact search and response %.2f s of %.2f s (%.0f %%)\n", scene.name.c_str(),
                 sim->contact_time_s(), progress.elapsed_s(),
                 progress.elapsed_s() > 0 ? 100 * sim->contact_time_s() / progress.elapsed_s() : 0.0);
  return kExitOk;
}

}  // namespace drape
