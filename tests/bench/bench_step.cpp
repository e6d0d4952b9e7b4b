// Step time of the sheet scenes per integrator and resolution, and the cost of a frame
// write. Warm-up first, then batches of steps (no timing is asserted anywhere).
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <Eigen/Sparse>

#include "pipeline/cache/obj_cache.h"
#include "pipeline/scene/build_simulation.h"
#include "pipeline/scene/scene.h"
#include "sim/linalg/pcg.h"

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

// resident set size of this process, bytes
double rss_bytes() {
  std::FILE* f = std::fopen("/proc/self/statm", "r");
  long pages = 0, resident = 0;
  if (f) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return double(resident) * double(sysconf(_SC_PAGESIZE));
}

// one method on the hanging sheet at n x n: explicit methods at 0.9 x their stable step,
// methods stable at any step at 1/240 s, adaptive ones from 0.9 x their stable step at
// the scene's tolerance. Counters: the step, CG iterations per step, the time per
// simulated second and the memory the simulation added (RSS), per particle.
void step_method(benchmark::State& state, const std::string& method) {
  const Index n = static_cast<Index>(state.range(0));
  SceneDesc s = bundled("hanging_sheet", n);
  s.integrator = method;
  // the falling sheet's own best SSOR factor (the default, 1.0, suits the garments):
  // docs/solvers.md
  s.solver.cg_ssor_omega = 1.6;
  Real bound = 0;
  {
    const auto probe = build_simulation(s);
    bound = probe->integrator().stability_limit() / stiffness_rate_bound(probe->model());
  }
  s.step_s = std::isfinite(bound) ? 0.9 * bound : 1.0 / 240;
  const double rss0 = rss_bytes();
  auto sim = build_simulation(s);
  sim->advance(std::isfinite(bound) ? 50 : 3);  // warm-up
  const double rss1 = rss_bytes();
  const std::int64_t steps0 = sim->step_count(), cg0 = sim->solver_iterations();
  const Real t0 = sim->state().t_s;
  for (auto _ : state) {
    if (sim->integrator().adaptive())
      sim->advance_to(sim->state().t_s + 10 * s.step_s);
    else
      sim->advance(std::isfinite(bound) ? 10 : 1);
  }
  const double steps = double(sim->step_count() - steps0), sim_time = sim->state().t_s - t0;
  state.counters["steps"] = benchmark::Counter(steps, benchmark::Counter::kAvgIterations);
  state.counters["h_s"] = s.step_s;
  state.counters["cg_per_step"] = steps > 0 ? double(sim->solver_iterations() - cg0) / steps : 0;
  // wall seconds per simulated second, from the benchmark's own timing
  state.counters["sim_s"] = benchmark::Counter(sim_time, benchmark::Counter::kAvgIterations);
  state.counters["particles"] = double(n) * n;
  state.counters["rss_MB"] = (rss1 - rss0) / 1e6;
  state.counters["bytes_per_particle"] = (rss1 - rss0) / (double(n) * n);
}

void register_method_benchmarks() {
  for (const std::string& m : integrator_names()) {
    if (m == "explicit_euler") continue;  // unstable at any step on these links
    benchmark::RegisterBenchmark(("BM_Method/" + m).c_str(), [m](benchmark::State& st) { step_method(st, m); })
        ->Arg(40)
        ->Arg(100)
        ->Arg(200)
        ->Unit(benchmark::kMillisecond);
  }
}

// the implicit-Euler matrix of the 100 x 100 hanging sheet at 1/240 s, as the
// project's 3x3-block CSR and as Eigen's scalar CSR: one product with each
struct SpmvFixture {
  SystemMatrix sys;
  Eigen::SparseMatrix<Real, Eigen::RowMajor> eigen;
  Matrix3X x, y;
  explicit SpmvFixture(Index side = 100) {
    auto sim = build_simulation(bundled("hanging_sheet", side));
    const ClothModel& m = sim->model();
    sys = SystemMatrix::for_model(m);
    const Real h = 1.0 / 240;
    for (Index p = 0; p < m.num_particles; ++p) sys.matrix.block(sys.matrix.diag(p)).diagonal().setConstant(m.mass_kg[p]);
    sim->forces().add_jacobians(m, m.rest_position_m, Matrix3X::Zero(3, m.num_particles), h * h, h, sys);
    std::vector<Eigen::Triplet<Real>> t;
    for (Index i = 0; i < sys.matrix.rows(); ++i)
      for (Index k = sys.matrix.row_start(i); k < sys.matrix.row_start(i + 1); ++k)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) t.emplace_back(3 * i + r, 3 * sys.matrix.col(k) + c, sys.matrix.block(k)(r, c));
    eigen.resize(3 * m.num_particles, 3 * m.num_particles);
    eigen.setFromTriplets(t.begin(), t.end());
    x = Matrix3X::Random(3, m.num_particles);
    y = Matrix3X::Zero(3, m.num_particles);
  }
};

void BM_SpmvBlockCsr(benchmark::State& state) {
  SpmvFixture f;
  for (auto _ : state) {
    f.sys.matrix.multiply(f.x, f.y);
    benchmark::DoNotOptimize(f.y.data());
  }
}
void BM_SpmvEigenSparse(benchmark::State& state) {
  SpmvFixture f;
  Eigen::Map<const VectorX> xv(f.x.data(), f.x.size());
  Eigen::Map<VectorX> yv(f.y.data(), f.y.size());
  for (auto _ : state) {
    yv.noalias() = f.eigen * xv;
    benchmark::DoNotOptimize(f.y.data());
  }
}
BENCHMARK(BM_SpmvBlockCsr)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SpmvEigenSparse)->Unit(benchmark::kMicrosecond);

// 50 iterations of SSOR-preconditioned CG on the same matrix (tolerance 0, so every
// iteration runs), in one chunk or two (the default cg_chunks), on the 100 x 100 sheet
// (and a 40 x 40 one, whose matrix stays in a core's cache: time per row against the
// larger one's tells how far memory bounds the sweeps)
void BM_PcgSsor50(benchmark::State& state) {
  SpmvFixture f(static_cast<Index>(state.range(1)));
  PcgSolver cg;
  cg.resize(f.sys.matrix.rows(), static_cast<Index>(state.range(0)));
  cg.set_preconditioner(Preconditioner::ssor);
  const Matrix3X b = f.x;
  int iterations = 0;
  for (auto _ : state) {
    f.y.setZero();
    iterations = cg.solve(f.sys.matrix, b, f.y, 0.0, 50).iterations;
    benchmark::DoNotOptimize(f.y.data());
  }
  state.counters["iterations"] = iterations;
  // seconds per row and iteration
  state.counters["per_row_iteration"] = benchmark::Counter(
      50.0 * double(f.sys.matrix.rows()), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PcgSsor50)->Args({1, 100})->Args({2, 100})->Args({1, 40})->Unit(benchmark::kMicrosecond);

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

void register_methods() { register_method_benchmarks(); }

}  // namespace drape

int main(int argc, char** argv) {
  drape::register_methods();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
