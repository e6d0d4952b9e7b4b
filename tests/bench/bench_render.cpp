// Render time per frame at 1280x720 against triangle count, MSAA and shadows; PNG
// encoding. One process, one context (llvmpipe's raster threads: all cores).
#include <benchmark/benchmark.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>

#include "render/gl/renderer.h"

namespace drape::render {
namespace {

// a wavy n x n sheet (2 (n-1)^2 triangles) over a ground square, studio lights
DrawList wavy_sheet(int n) {
  DrawList d;
  Mesh sheet;
  sheet.two_sided = true;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float u = float(i) / float(n - 1), v = float(j) / float(n - 1);
      sheet.positions.insert(sheet.positions.end(),
                             {u - 0.5f, 0.6f + 0.05f * std::sin(12 * u) * std::cos(9 * v), v - 0.5f});
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const auto a = std::uint32_t(j * n + i), b = a + 1, c = a + std::uint32_t(n), e = c + 1;
      sheet.indices.insert(sheet.indices.end(), {a, e, b, a, c, e});
    }
  Mesh ground;
  ground.material = 1;
  ground.casts_shadow = false;
  ground.positions = {-20, 0, -20, 20, 0, -20, 20, 0, 20, -20, 0, 20};
  ground.indices = {0, 2, 1, 0, 3, 2};
  d.meshes = {sheet, ground};
  d.materials = {Material{}, Material{}};
  d.lights = studio_lights();
  Box b;
  b.extend(Vec3f(-0.5f, 0, -0.5f));
  b.extend(Vec3f(0.5f, 0.7f, 0.5f));
  d.camera = camera_preset("three_quarter", b, 16.0f / 9.0f, 35);
  return d;
}

// Registered first: it forks, and a process must fork before it creates any GL context
// (Mesa's threads do not survive a fork).
// `inflight` processes, each with its own context, rendering 8 frames of a 10k-triangle
// sheet at once; time per frame of the whole batch (context creation included, about
// 40 ms a process, so slightly pessimistic)
void BM_RenderInFlight(benchmark::State& state) {
  const int inflight = int(state.range(0)), frames = 8;
  const DrawList d = wavy_sheet(72);
  for (auto _ : state) {
    std::vector<pid_t> pids;
    for (int p = 0; p < inflight; ++p) {
      const pid_t pid = ::fork();
      if (pid == 0) {
        if (inflight > 1) ::setenv("LP_NUM_THREADS", "1", 1);
        Renderer r(RenderSettings{});
        for (int k = 0; k < frames; ++k) benchmark::DoNotOptimize(r.render(d));
        ::_exit(0);
      }
      pids.push_back(pid);
    }
    for (pid_t pid : pids) ::waitpid(pid, nullptr, 0);
  }
  state.SetItemsProcessed(state.iterations() * inflight * frames);
}
BENCHMARK(BM_RenderInFlight)->ArgName("in_flight")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderFrame(benchmark::State& state) {
  const int triangles = int(state.range(0));
  RenderSettings s;
  s.msaa = int(state.range(1));
  s.shadows = state.range(2) != 0;
  const int n = int(std::lround(std::sqrt(triangles / 2.0))) + 1;
  const DrawList d = wavy_sheet(n);
  Renderer r(s);
  r.render(d);  // warm-up: shader compilation
  for (auto _ : state) benchmark::DoNotOptimize(r.render(d));
  state.counters["triangles"] = 2.0 * (n - 1) * (n - 1);
}
BENCHMARK(BM_RenderFrame)
    ->ArgNames({"tris", "msaa", "shadows"})
    ->Args({3000, 4, 1})->Args({10000, 4, 1})->Args({50000, 4, 1})->Args({100000, 4, 1})
    ->Args({10000, 1, 1})->Args({10000, 4, 0})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EncodePng(benchmark::State& state) {
  Renderer r(RenderSettings{});
  const Image img = r.render(wavy_sheet(40));
  for (auto _ : state) benchmark::DoNotOptimize(encode_png(img));
}
BENCHMARK(BM_EncodePng)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace drape::render

BENCHMARK_MAIN();
