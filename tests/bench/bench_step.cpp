// Step time of the sheet scenes per integrator and resolution, and the cost of a frame
// write. Warm-up first, then batches of steps (no timing is asserted anywhere).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "pipeline/cache/obj_cache.h"
#include "pipeline/scene/build_simulation.h"
#include "pipeline/scene/scene.h"

namespace drape {
namespace {

SceneDesc bundled(const std::string& name, Index n) {
  SceneDesc s = parse_scene_file(std::string(DRAPE_SOURCE_DIR) + "/scenes/" + name + "/scene.toml");
  // the stable step scales with the spacing: keep the scene's ratio to it
  s.step_s *= 40.0 / double(n);
  s.sheet.count_u = s.sheet.count_v = n;
  s.sheet.pins = {{0, n - 1}, {n - 1, n - 1}};
  return s;
}

// one Simulator::advance(100) of the scene at n x n particles
void step_scene(benchmark::State& state, const std::string& name) {
  const Index n = static_cast<Index>(state.range(0));
  SceneDesc s = bundled(name, n);
  if (name == "drape_sphere") s.sheet.pins.clear();
  auto sim = build_simulation(s);
  sim->advance(500);  // warm-up: into contact for the sphere scene
  for (auto _ : state) sim->advance(100);
  state.SetItemsProcessed(state.iterations() * 100);
  state.counters["particles"] = double(n) * n;
}

void BM_StepHangingSheet(benchmark::State& state) { step_scene(state, "hanging_sheet"); }
void BM_StepDrapeSphere(benchmark::State& state) { step_scene(state, "drape_sphere"); }
BENCHMARK(BM_StepHangingSheet)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepDrapeSphere)->Arg(20)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond);

// formatting and atomically writing one 40 x 40 frame with normals
void BM_WriteFrame(benchmark::State& state) {
  auto sim = build_simulation(bundled("hanging_sheet", 40));
  MeshFrame f;
  f.positions_m = sim->state().x_m;
  f.uv_m = sim->model().rest_uv_m;
  f.triangles = sim->model().triangles;
  const auto path = std::filesystem::temp_directory_path() / "drape_bench_frame.obj";
  for (auto _ : state) {
    f.normals = vertex_normals(f.positions_m, f.triangles);
    write_obj_frame(path, f, "bench");
  }
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteFrame)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace drape

BENCHMARK_MAIN();
