// The straight skirt of scenes/skirt_straight sewn and draped on the dress form: wall
// time of stage 1 (the seams pulled closed) and stage 2 (the drape) at 2 and 1 cm node
// spacing, with leapfrog (the scenes' default) and with implicit Euler at 2 ms, over
// the scene's 2 s of drape (and 4 s at 1 cm: the 10 s target of docs/garments.md); counters give particles, steps and simulated time. One
// iteration each (a run takes 10 s to minutes).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "pipeline/cache/manifest.h"
#include "pipeline/jobs/simulate.h"
#include "pipeline/scene/scene.h"

namespace drape {
namespace {

void BM_Skirt(benchmark::State& state, const std::string& integrator, Real spacing_m, Real step_s, Real drape_s = 2) {
  SceneDesc s = parse_scene_file(std::string(DRAPE_SOURCE_DIR) + "/scenes/skirt_straight/scene.toml");
  s.garment->spacing_m = spacing_m;
  s.integrator = integrator;
  s.step_s = step_s;
  s.duration_s = drape_s;
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "drape_bench_garment";
  for (auto _ : state) {
    if (run_simulate(s, {true, out.string()}) != kExitOk) {
      state.SkipWithError("the skirt did not assemble and drape");
      return;
    }
  }
  // stage times from the per-frame wall times beside the cache
  const nlohmann::json m = read_manifest(out / "cache" / "manifest.json");
  const auto& frames = m["frames"];
  std::ifstream timings(out / "timings.csv");
  std::string line;
  std::getline(timings, line);
  double stage[3] = {0, 0, 0};
  for (std::size_t k = 0; std::getline(timings, line) && k < frames.size(); ++k) {
    double t = 0, wall = 0, contact = 0;
    long long frame = 0;
    std::sscanf(line.c_str(), "%lld,%lf,%lf,%lf", &frame, &t, &wall, &contact);
    stage[frames[k]["stage"].get<int>()] += wall;
  }
  state.counters["particles"] = m["particles"].get<double>();
  state.counters["steps"] = frames.back()["steps"].get<double>();
  state.counters["simulated_s"] = frames.back()["t_s"].get<double>();
  state.counters["stage1_wall_s"] = stage[1];
  state.counters["stage2_wall_s"] = stage[2];
  state.counters["closed_at_s"] = m["assembly"]["closed_at_s"].get<double>();
  state.counters["max_stretch_pct"] = frames.back()["max_stretch_pct"].get<double>();
  std::filesystem::remove_all(out);
}

BENCHMARK_CAPTURE(BM_Skirt, leapfrog_2cm, std::string("leapfrog"), 0.02, 4e-5)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_Skirt, implicit_euler_2cm, std::string("implicit_euler"), 0.02, 2e-3)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_Skirt, implicit_euler_1cm, std::string("implicit_euler"), 0.01, 2e-3)->Iterations(1)->Unit(benchmark::kSecond);
// the 10 s target: 1 cm, 4 s of drape (run it with OMP_NUM_THREADS=2: the target is on
// this 2-core machine)
BENCHMARK_CAPTURE(BM_Skirt, implicit_euler_1cm_4s, std::string("implicit_euler"), 0.01, 2e-3, 4.0)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_Skirt, leapfrog_1cm, std::string("leapfrog"), 0.01, 1.6e-5)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace drape

BENCHMARK_MAIN();
