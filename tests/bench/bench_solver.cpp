// The implicit methods' linear solve at scale: CG preconditioned by SSOR and by the
// smoothed-aggregation multigrid on sheets of 1,600 to 160,000 particles, one solve at a
// time (BM_Solve) and whole runs of the sheet-on-sphere benchmark scenes (BM_SheetOnSphere:
// a 1 m cotton sheet falls 0.3 m onto a 0.3 m sphere given as a 15,100-triangle mesh,
// 96 frames at 24 fps, implicit Euler; the sphere and the scene are written here, so the
// program needs nothing outside the repository). docs/solvers.md reports the results.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "pipeline/scene/build_simulation.h"
#include "pipeline/scene/scene.h"
#include "sim/builder/cloth_builder.h"
#include "sim/forces/air_drag.h"
#include "sim/forces/spring_force.h"
#include "sim/integrators/implicit.h"
#include "sim/linalg/pcg.h"
#include "sim/linalg/system_matrix.h"

namespace drape {
namespace {

Preconditioner preconditioner(std::int64_t k) { return k == 0 ? Preconditioner::ssor : Preconditioner::amg; }
const char* preconditioner_name(std::int64_t k) { return k == 0 ? "ssor" : "amg"; }

// implicit Euler's matrix at 1/240 s for a side x side sheet of 1 cm spacing in a
// randomly bent state (2 mm of noise on the rest positions)
struct SheetSystem {
  ClothModel model;
  SystemMatrix sys;
  Matrix3X x, b;
  explicit SheetSystem(Index side) {
    SheetSpec s;
    s.count_u = s.count_v = side;
    s.width_m = s.height_m = 0.01 * (side - 1);
    ClothBuilder builder;
    builder.add_sheet(s);
    model = builder.finalize();
    ForceSet forces;
    add_spring_forces(model, forces);
    forces.add(std::make_unique<AirDragForce>(0.3));
    std::mt19937 rng(7);
    std::normal_distribution<Real> noise(0, 0.002);
    x = model.rest_position_m;
    for (Index c = 0; c < x.size(); ++c) x.data()[c] += noise(rng);
    sys = SystemMatrix::for_model(model);
    for (Index p = 0; p < model.num_particles; ++p) sys.matrix.block(sys.matrix.diag(p)).diagonal().setConstant(model.mass_kg[p]);
    const Real h = 1.0 / 240;
    forces.add_jacobians(model, x, Matrix3X::Zero(3, model.num_particles), h * h, h, sys);
    b = Matrix3X::Random(3, model.num_particles);
  }
};

// one solve to the default tolerance (1e-3) from zero; for the multigrid every solve
// refreshes its hierarchy, as a step does (the first one builds it, outside the timing)
void BM_Solve(benchmark::State& state) {
  SheetSystem f(static_cast<Index>(state.range(1)));
  PcgSolver cg;
  cg.resize(f.sys.matrix.rows(), 2);
  cg.set_preconditioner(preconditioner(state.range(0)));
  cg.set_positions(&f.x);
  Matrix3X y = Matrix3X::Zero(3, f.sys.matrix.rows());
  cg.solve(f.sys.matrix, f.b, y, 1e-3, 5000);
  CgResult r;
  for (auto _ : state) {
    y.setZero();
    r = cg.solve(f.sys.matrix, f.b, y, 1e-3, 5000);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetLabel(preconditioner_name(state.range(0)));
  state.counters["iterations"] = r.iterations;
  state.counters["rows"] = double(f.sys.matrix.rows());
  if (cg.amg().ready()) {
    state.counters["levels"] = cg.amg().levels();
    state.counters["hierarchy_MB"] = double(cg.amg().memory_bytes()) / 1e6;
  }
}
BENCHMARK(BM_Solve)
    ->ArgsProduct({{0, 1}, {40, 100, 200}})
    ->Args({1, 400})
    ->Unit(benchmark::kMillisecond);

// the 15,100-triangle UV sphere of radius 0.3 m (151 segments, 51 rings, a pole on top)
void write_sphere(const std::filesystem::path& path) {
  constexpr int kSegments = 151, kRings = 51;
  constexpr double kPi = 3.14159265358979323846;
  std::ofstream out(path);
  out.precision(9);
  out << "v 0 0.3 0\n";
  for (int r = 1; r < kRings; ++r)
    for (int s = 0; s < kSegments; ++s) {
      const double theta = kPi * r / kRings, phi = 2 * kPi * s / kSegments;
      out << "v " << 0.3 * std::sin(theta) * std::cos(phi) << ' ' << 0.3 * std::cos(theta) << ' '
          << 0.3 * std::sin(theta) * std::sin(phi) << '\n';
    }
  out << "v 0 -0.3 0\n";
  const auto ring = [&](int r, int s) { return 2 + (r - 1) * kSegments + (s % kSegments); };
  for (int s = 0; s < kSegments; ++s) out << "f 1 " << ring(1, s + 1) << ' ' << ring(1, s) << '\n';
  for (int r = 1; r + 1 < kRings; ++r)
    for (int s = 0; s < kSegments; ++s) {
      out << "f " << ring(r, s) << ' ' << ring(r, s + 1) << ' ' << ring(r + 1, s + 1) << '\n';
      out << "f " << ring(r, s) << ' ' << ring(r + 1, s + 1) << ' ' << ring(r + 1, s) << '\n';
    }
  const int bottom = 2 + (kRings - 1) * kSegments;
  for (int s = 0; s < kSegments; ++s) out << "f " << bottom << ' ' << ring(kRings - 1, s) << ' ' << ring(kRings - 1, s + 1) << '\n';
}

// the benchmark scene: side x side particles, cotton shirting written out, implicit Euler
std::string sphere_scene(int side, double step_s, double duration_s, const char* preconditioner) {
  return "[cloth]\nwidth_m = 1.0\nheight_m = 1.0\nparticles_weft = " + std::to_string(side) +
         "\nparticles_warp = " + std::to_string(side) +
         "\ncenter_m = [0.0, 0.6, 0.0]\nrotation_deg = [-90.0, 0.0, 0.0]\n\n[fabric]\ndensity_kg_m2 = 0.125\n"
         "tensile_N_per_m = 5500.0\nkes_shear_gf_cm_deg = 2.0\nkes_bending_weft_gf_cm2_cm = 0.10\n"
         "kes_bending_warp_gf_cm2_cm = 0.10\ndamping_N_s_per_m = 0.005\n\n[forces]\ngravity_m_s2 = [0.0, -9.81, 0.0]\n"
         "air_drag_N_s_per_m3 = 0.3\n\n[[colliders]]\ntype = \"mesh\"\nfile = \"sphere15100.obj\"\nunits = \"m\"\n"
         "friction = 0.4\noffset_m = 0.003\n\n[simulation]\nintegrator = \"implicit_euler\"\nstep_s = " +
         std::to_string(step_s) + "\nduration_s = " + std::to_string(duration_s) +
         "\nframe_rate_hz = 24.0\ncg_preconditioner = \"" + preconditioner + "\"\n";
}

// a whole run: side, preconditioner (0 ssor, 1 amg), step in 1/s, simulated ms
void BM_SheetOnSphere(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const double step_s = 1.0 / double(state.range(2)), duration_s = double(state.range(3)) / 1000;
  const auto dir = std::filesystem::temp_directory_path() / "drape_bench_solver";
  std::filesystem::create_directories(dir);
  write_sphere(dir / "sphere15100.obj");
  std::ofstream(dir / "scene.toml") << sphere_scene(side, step_s, duration_s, preconditioner_name(state.range(1)));
  const SceneDesc scene = parse_scene_file((dir / "scene.toml").string());
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto sim = build_simulation(scene);
    std::int64_t iterations = 0, steps = 0, most = 0;
    Index inside = 0;
    for (std::int64_t k = 1; k <= scene.frame_count(); ++k) {
      sim->advance_to(double(k) / scene.frame_rate_hz);
      const FrameMetrics m = sim->measure_and_check();
      iterations += m.solver_iterations;
      steps += m.steps_since_last;
      most = std::max<std::int64_t>(most, m.solver_iterations_max);
      inside = std::max(inside, m.inside_body);
      if (k == scene.frame_count()) {
        state.counters["end_speed_cm_s"] = 100 * m.max_speed_m_s;
        state.counters["end_stretch_pct"] = m.stretch.max_pct;
      }
    }
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    state.counters["cg_per_step"] = double(iterations) / double(std::max<std::int64_t>(1, steps));
    state.counters["cg_most"] = double(most);
    state.counters["over_cap_steps"] = double(sim->solver_over_cap_steps());
    state.counters["inside"] = double(inside);
    state.counters["steps"] = double(steps);
    const auto* implicit = dynamic_cast<const LinearlyImplicit*>(&sim->integrator());
    if (implicit != nullptr && implicit->solver().amg().ready())
      state.counters["hierarchy_MB"] = double(implicit->solver().amg().memory_bytes()) / 1e6;
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    state.counters["peak_rss_MB"] = double(usage.ru_maxrss) / 1e3;
  }
  state.SetLabel(preconditioner_name(state.range(1)));
}
// S1 (40 x 40), S3_100, S3_200 at the scenes' 4 ms (1/264 s taken) with both
// preconditioners (S3_200 under SSOR takes about 6 minutes); S3_400's first 0.25 s
// for its memory
BENCHMARK(BM_SheetOnSphere)
    ->Args({40, 0, 250, 4000})
    ->Args({40, 1, 250, 4000})
    ->Args({100, 0, 250, 4000})
    ->Args({100, 1, 250, 4000})
    ->Args({200, 1, 250, 4000})
    ->Args({200, 0, 250, 4000})
    ->Args({400, 1, 250, 250})
    ->UseManualTime()
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace drape

BENCHMARK_MAIN();
