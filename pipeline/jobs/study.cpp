#include "pipeline/jobs/study.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "pipeline/io/atomic_file.h"
#include "pipeline/jobs/progress.h"
#include "pipeline/jobs/simulate.h"
#include "pipeline/scene/build_simulation.h"
#include "render/image/plot.h"
#include "sim/builder/cloth_builder.h"

namespace drape {

namespace fs = std::filesystem;

namespace {

// the final state of one run, next to its StudyRun row
struct Outcome {
  StudyRun row;
  Matrix3X x;        // 3 x N final positions
  ClothModel model;  // for the resolution comparison
};

// the scene at a resolution (particles along the weft; the warp keeps the aspect ratio)
SceneDesc at_resolution(const SceneDesc& scene, Index nu) {
  SceneDesc s = scene;
  const Real aspect = Real(scene.sheet.count_v - 1) / Real(scene.sheet.count_u - 1);
  s.sheet.count_u = nu;
  s.sheet.count_v = std::max<Index>(2, static_cast<Index>(std::lround(aspect * Real(nu - 1))) + 1);
  // pins are grid coordinates: move them to the same place on the new grid
  for (auto& [u, v] : s.sheet.pins) {
    u = static_cast<Index>(std::lround(Real(u) * Real(nu - 1) / Real(scene.sheet.count_u - 1)));
    v = static_cast<Index>(std::lround(Real(v) * Real(s.sheet.count_v - 1) / Real(scene.sheet.count_v - 1)));
  }
  return s;
}

// a finite step, or the fallback when there is none
Real predicted_step_s_or(Real h, Real fallback) { return std::isfinite(h) && h > 0 ? h : fallback; }

// the links' highest rate of the scene's sheet (its bodies and integrator play no part)
Real links_rate(const SceneDesc& s) {
  ClothBuilder b;
  b.add_sheet(s.sheet);
  return stiffness_rate_bound(b.finalize());
}

Real predicted_stable_step(Real rate, const std::string& method) {
  const Real limit = make_integrator(method)->stability_limit();
  if (!std::isfinite(limit)) return std::numeric_limits<Real>::infinity();
  return rate > 0 ? limit / rate : std::numeric_limits<Real>::infinity();
}

// runs the scene variant to t_end, one frame at a time, timing only the stepping
Outcome run_once(const SceneDesc& s, Real t_end, const std::string& sweep, Real settle_speed_m_s = 0.01) {
  Outcome o;
  o.row.sweep = sweep;
  o.row.method = s.integrator;
  o.row.particles_u = s.sheet.count_u;
  o.row.particles_v = s.sheet.count_v;
  // the step taken (a whole number per frame), not the one asked for; adaptive: the first
  o.row.step_s = make_integrator(s.integrator)->adaptive() ? s.step_s : s.effective_step_s();
  o.row.tolerance_m = make_integrator(s.integrator)->adaptive() ? s.solver.tolerance_m : 0;
  auto sim = build_simulation(s);
  o.row.stable_step_s = std::isfinite(sim->integrator().stability_limit()) ? sim->stable_step_s()
                                                                           : std::numeric_limits<Real>::infinity();
  const auto start = std::chrono::steady_clock::now();
  try {
    const auto frames = std::max<std::int64_t>(1, std::llround(t_end * s.frame_rate_hz));
    for (std::int64_t f = 1; f <= frames; ++f) {
      sim->advance_to(std::min(t_end, Real(f) / s.frame_rate_hz));
      const FrameMetrics m = sim->measure_and_check();
      o.row.worst_stretch_pct = std::max(o.row.worst_stretch_pct, m.stretch.max_pct);
      o.row.final_speed_m_s = m.max_speed_m_s;
      o.row.inside_body = m.inside_body;
      if (m.max_speed_m_s > settle_speed_m_s)
        o.row.settle_s = -1;
      else if (o.row.settle_s < 0)
        o.row.settle_s = m.t_s;
    }
  } catch (const DivergenceError& e) {
    o.row.diverged = true;
    o.row.error = e.what();
  }
  o.row.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  o.row.steps = sim->step_count();
  o.row.rejected = sim->rejected_steps();
  o.row.cg_iterations = sim->solver_iterations();
  if (!o.row.diverged) {
    const StretchMetrics st = measure_stretch(sim->model(), sim->state().x_m);
    o.row.max_stretch_pct = st.max_pct;
    o.row.energy_J = kinetic_energy(sim->model(), sim->state().v_m_per_s) +
                     sim->forces().potential_energy(sim->model(), sim->state().x_m);
  }
  o.x = sim->state().x_m;
  o.model = sim->model();
  return o;
}

// the reference positions at the rest (u, v) of each particle of `coarse`: bilinear in
// the reference grid (one panel)
Matrix3X sample_reference(const Outcome& ref, const ClothModel& coarse) {
  const PanelRange& p = ref.model.panels.at(0);
  const Real du = ref.model.rest_uv_m(0, p.first + 1) - ref.model.rest_uv_m(0, p.first);
  const Real dv = ref.model.rest_uv_m(1, p.first + p.count_u) - ref.model.rest_uv_m(1, p.first);
  Matrix3X out(3, coarse.num_particles);
  for (Index i = 0; i < coarse.num_particles; ++i) {
    const Real fu = coarse.rest_uv_m(0, i) / du, fv = coarse.rest_uv_m(1, i) / dv;
    const Index iu = std::clamp<Index>(static_cast<Index>(std::floor(fu)), 0, p.count_u - 2);
    const Index iv = std::clamp<Index>(static_cast<Index>(std::floor(fv)), 0, p.count_v - 2);
    const Real a = std::clamp<Real>(fu - Real(iu), 0, 1), b = std::clamp<Real>(fv - Real(iv), 0, 1);
    auto at = [&](Index u, Index v) { return Vec3(ref.x.col(p.first + u + p.count_u * v)); };
    out.col(i) = (1 - a) * (1 - b) * at(iu, iv) + a * (1 - b) * at(iu + 1, iv) + (1 - a) * b * at(iu, iv + 1) +
                 a * b * at(iu + 1, iv + 1);
  }
  return out;
}

void compare(Outcome& o, const Outcome& ref) {
  if (o.row.diverged) return;
  const Matrix3X target = o.x.cols() == ref.x.cols() ? ref.x : sample_reference(ref, o.model);
  const Matrix3X d = o.x - target;
  Real sum = 0, mx = 0;
  for (Index p = 0; p < d.cols(); ++p) {
    sum += d.col(p).squaredNorm();
    mx = std::max(mx, d.col(p).norm());
  }
  o.row.rms_mm = 1000 * std::sqrt(sum / Real(d.cols()));
  o.row.max_mm = 1000 * mx;
  o.row.stretch_diff_pct = std::abs(o.row.max_stretch_pct - ref.row.max_stretch_pct);
  o.row.energy_error_J = std::abs(o.row.energy_J - ref.row.energy_J);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string markdown(const SceneDesc& scene, Real t_end, const std::vector<StudyRun>& rows, const StudyRun& step_ref,
                     const StudyRun& res_ref) {
  std::string out = "# Integrator study: " + scene.name + "\n\n";
  out += scene.path + ", " + std::to_string(scene.sheet.count_u) + " x " + std::to_string(scene.sheet.count_v) +
         " particles, " + fmt("%.3g", t_end) + " s simulated per run. Errors at the final time against the reference: " +
         "step sweep: " + step_ref.method + " at " + fmt("%.3g", step_ref.step_s) + " s (" +
         fmt("%.1f", step_ref.wall_s) + " s of wall time); resolution sweep: " + res_ref.method + " at " +
         std::to_string(res_ref.particles_u) + " x " + std::to_string(res_ref.particles_v) + ", " +
         fmt("%.3g", res_ref.step_s) + " s. Wall time is the stepping alone, one thread.\n\n";
  out += "| sweep | method | particles | step, s | tolerance, m | stable step, s | wall, s | steps | rejected | CG "
         "iterations per step | RMS error, mm | max error, mm | max stretch, % | stretch diff, pp | energy error, J |\n";
  out += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const StudyRun& r : rows) {
    out += "| " + r.sweep + " | " + r.method + " | " + std::to_string(r.particles_u) + "x" + std::to_string(r.particles_v) +
           " | " + fmt("%.3g", r.step_s) + " | " + (r.tolerance_m > 0 ? fmt("%.0e", r.tolerance_m) : std::string("-")) +
           " | " + (std::isfinite(r.stable_step_s) ? fmt("%.3g", r.stable_step_s) : std::string("any")) + " | " +
           fmt("%.2f", r.wall_s) + " | " + std::to_string(r.steps) + " | " + std::to_string(r.rejected) + " | " +
           (r.cg_iterations > 0 ? fmt("%.1f", double(r.cg_iterations) / double(std::max<std::int64_t>(1, r.steps)))
                                : std::string("-")) +
           " | ";
    if (r.diverged)
      out += "diverged | | | | |\n";
    else
      out += fmt("%.3g", r.rms_mm) + " | " + fmt("%.3g", r.max_mm) + " | " + fmt("%.3f", r.max_stretch_pct) + " | " +
             fmt("%.3f", r.stretch_diff_pct) + " | " + fmt("%.3g", r.energy_error_J) + " |\n";
  }
  return out;
}

std::string csv(const std::vector<StudyRun>& rows) {
  std::string out =
      "sweep,method,particles_u,particles_v,step_s,tolerance_m,stable_step_s,diverged,wall_s,steps,rejected_steps,"
      "cg_iterations_per_step,rms_error_mm,max_error_mm,max_stretch_pct,stretch_diff_pct,energy_J,energy_error_J\n";
  char buf[512];
  for (const StudyRun& r : rows) {
    std::snprintf(buf, sizeof buf, "%s,%s,%d,%d,%.9g,%.3g,%.9g,%d,%.6f,%lld,%lld,%.6g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                  r.sweep.c_str(), r.method.c_str(), int(r.particles_u), int(r.particles_v), r.step_s, r.tolerance_m,
                  r.stable_step_s, int(r.diverged), r.wall_s, static_cast<long long>(r.steps),
                  static_cast<long long>(r.rejected),
                  double(r.cg_iterations) / double(std::max<std::int64_t>(1, r.steps)), r.rms_mm, r.max_mm,
                  r.max_stretch_pct, r.stretch_diff_pct, r.energy_J, r.energy_error_J);
    out += buf;
  }
  return out;
}

const std::array<std::uint8_t, 3> kColours[] = {{200, 40, 40}, {30, 90, 200}, {40, 150, 60}, {200, 140, 20},
                                                {140, 60, 170}, {20, 160, 170}, {120, 120, 120}, {230, 90, 160},
                                                {90, 60, 20}, {0, 0, 0}};

// a log-log chart of one line per method through the rows of `sweep` that did not
// diverge and have positive x and y
template <typename X, typename Y>
render::Chart method_chart(const std::string& title, const std::string& x_label, const std::string& y_label,
                           const std::vector<std::string>& methods, const std::vector<StudyRun>& rows,
                           const std::string& sweep, X&& x_of, Y&& y_of) {
  render::Chart c;
  c.title = title;
  c.x_label = x_label;
  c.y_label = y_label;
  c.log_x = c.log_y = true;
  std::size_t colour = 0;
  for (const std::string& m : methods) {
    render::Series series{m, {}, {}, kColours[colour++ % std::size(kColours)]};
    for (const StudyRun& r : rows)
      if (r.sweep == sweep && r.method == m && !r.diverged && x_of(r) > 0 && y_of(r) > 0) {
        series.x.push_back(x_of(r));
        series.y.push_back(y_of(r));
      }
    if (!series.x.empty()) c.series.push_back(series);
  }
  return c;
}

void write_png(const fs::path& path, const render::Chart& c) {
  const std::vector<std::uint8_t> png = render::encode_png(render::draw_chart(c));
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

// the step sweep's runs: each method at opt.levels steps, halving from 0.9 of its stable step
// (at most a frame; methods stable at any step from 1/60 s), adaptive ones at tolerances a
// tenth apart; smallest_explicit: the smallest step of a method with a stable bound
struct Plan {
  std::string method;
  Real step_s, tolerance_m;
};

std::vector<Plan> step_plan(const SceneDesc& scene, const std::vector<std::string>& methods, int levels,
                            Real& smallest_explicit) {
  std::vector<Plan> plan;
  const Real rate = links_rate(scene);
  const Real lf_step = 0.9 * predicted_step_s_or(predicted_stable_step(rate, "leapfrog"), 1.0 / 240);
  smallest_explicit = lf_step;
  for (const std::string& m : methods) {
    const auto integ = make_integrator(m);
    const Real stable = predicted_stable_step(rate, m);
    Real tolerance = 1e-4;  // adaptive methods: a tenth per level (by multiplication, not libm's pow)
    for (int k = 0; k < levels; ++k, tolerance *= 0.1) {
      const Real scale = std::ldexp(1.0, -k);
      if (integ->adaptive()) {
        plan.push_back({m, std::min(0.9 * stable, 1 / scene.frame_rate_hz), tolerance});
      } else if (!std::isfinite(stable)) {
        plan.push_back({m, scale / 60, 0});
      } else {
        const Real h = (stable > 0 ? std::min(0.9 * stable, 1 / scene.frame_rate_hz) : lf_step) * scale;
        plan.push_back({m, h, 0});
        smallest_explicit = std::min(smallest_explicit, h);
      }
    }
  }
  return plan;
}

// the study's pictures: error against wall time, the stable step against resolution, the
// resolution sweep's error
void write_study_charts(const fs::path& dir, const SceneDesc& scene, const std::vector<std::string>& methods,
                        const std::vector<StudyRun>& rows, const std::vector<Index>& res) {
  {
    const render::Chart c =
        method_chart(scene.name + ": final-frame RMS error against wall time", "wall time, s", "RMS position error, mm",
                     methods, rows, "step", [](const StudyRun& r) { return r.wall_s; },
                     [](const StudyRun& r) { return r.rms_mm; });
    if (!c.series.empty()) write_png(dir / "error_vs_time.png", c);
  }
  {
    // each explicit method's predicted largest stable step against resolution
    render::Chart c;
    c.title = scene.name + ": largest stable step (Gershgorin bound)";
    c.x_label = "particles along the weft";
    c.y_label = "step, s";
    c.log_x = c.log_y = true;
    std::vector<Real> rates;
    for (Index r : res) rates.push_back(links_rate(at_resolution(scene, r)));
    size_t colour = 0;
    for (const std::string& m : methods) {
      render::Series s{m, {}, {}, kColours[colour++ % std::size(kColours)]};
      for (std::size_t i = 0; i < res.size(); ++i) {
        const Index r = res[i];
        const Real h = predicted_stable_step(rates[i], m);
        if (std::isfinite(h) && h > 0) {
          s.x.push_back(Real(r));
          s.y.push_back(h);
        }
      }
      if (!s.x.empty()) c.series.push_back(s);
    }
    if (!c.series.empty()) write_png(dir / "stable_step.png", c);
  }
  {
    render::Chart c;
    c.title = scene.name + ": leapfrog error against resolution";
    c.x_label = "particles along the weft";
    c.y_label = "RMS error vs finest, mm";
    c.log_x = c.log_y = true;
    render::Series s{"leapfrog", {}, {}, kColours[0]};
    for (const StudyRun& r : rows)
      if (r.sweep == "resolution" && !r.diverged && r.rms_mm > 0) {
        s.x.push_back(Real(r.particles_u));
        s.y.push_back(r.rms_mm);
      }
    if (!s.x.empty()) {
      c.series.push_back(s);
      write_png(dir / "resolution_error.png", c);
    }
  }
}

// the large-step study's table (rows[0] the reference)
std::string steps_markdown(const SceneDesc& scene, const StudyOptions& opt, Real t_end, const std::vector<StudyRun>& rows) {
  const StudyRun& ref = rows.front();
  std::string md = "# Large steps: " + scene.name + "\n\n" + scene.path + ", " + fmt("%.3g", t_end) +
                   " s simulated per run, cg_tolerance " + fmt("%.3g", scene.solver.cg_tolerance) +
                   ". Errors are the final shape's distance to the reference: bdf2 at " + fmt("%.4g", ref.step_s) +
                   " s with cg_tolerance " + fmt("%.3g", scene.solver.cg_tolerance / 100) + " (" + fmt("%.1f", ref.wall_s) +
                   " s of wall time). Settled: from the first frame after which no particle moves faster than " +
                   fmt("%.3g", opt.settle_speed_m_s) +
                   " m/s. Retried: steps undone and taken as two halves (step_retry_strain). Wall time is the "
                   "stepping alone.\n\n";
  md += "| method | step, s | 1 / step | wall, s | steps | retried | CG iterations per step | RMS error, mm | max error, "
        "mm | final max stretch, % | worst stretch, % | settled at, s | final max speed, m/s | inside body |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const StudyRun& r : rows) {
    md += "| " + r.method + (r.sweep == "reference" ? " (reference)" : "") + " | " + fmt("%.4g", r.step_s) + " | " +
          fmt("%.0f", 1 / r.step_s) + " | " + fmt("%.2f", r.wall_s) + " | " + std::to_string(r.steps) + " | " +
          std::to_string(r.rejected) + " | " +
          fmt("%.1f", double(r.cg_iterations) / double(std::max<std::int64_t>(1, r.steps))) + " | ";
    if (r.diverged) {
      md += "diverged | | | | | | |\n";
      continue;
    }
    md += (r.sweep == "reference" ? std::string("-") : fmt("%.3g", r.rms_mm)) + " | " +
          (r.sweep == "reference" ? std::string("-") : fmt("%.3g", r.max_mm)) + " | " + fmt("%.2f", r.max_stretch_pct) +
          " | " + fmt("%.2f", r.worst_stretch_pct) + " | " +
          (r.settle_s >= 0 ? fmt("%.2f", r.settle_s) : std::string("not settled")) + " | " +
          fmt("%.3g", r.final_speed_m_s) + " | " + (r.inside_body >= 0 ? std::to_string(r.inside_body) : "-") + " |\n";
  }
  return md;
}

std::string steps_csv(const std::vector<StudyRun>& rows) {
  std::string out =
      "sweep,method,step_s,diverged,wall_s,steps,retried_steps,cg_iterations_per_step,rms_error_mm,max_error_mm,"
      "max_stretch_pct,worst_stretch_pct,settle_s,final_speed_m_s,inside_body\n";
  char buf[512];
  for (const StudyRun& r : rows) {
    std::snprintf(buf, sizeof buf, "%s,%s,%.9g,%d,%.6f,%lld,%lld,%.6g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%lld\n",
                  r.sweep.c_str(), r.method.c_str(), r.step_s, int(r.diverged), r.wall_s,
                  static_cast<long long>(r.steps), static_cast<long long>(r.rejected),
                  double(r.cg_iterations) / double(std::max<std::int64_t>(1, r.steps)), r.rms_mm, r.max_mm, r.max_stretch_pct, r.worst_stretch_pct,
                  r.settle_s, r.final_speed_m_s, static_cast<long long>(r.inside_body));
    out += buf;
  }
  return out;
}

// the large-step study's methods (those stable at any step), its options checked
std::vector<std::string> step_study_methods(const SceneDesc& scene, const StudyOptions& opt) {
  const std::vector<std::string> known = integrator_names();
  const std::vector<std::string> methods =
      opt.methods.empty() ? std::vector<std::string>{"implicit_euler", "bdf2"} : opt.methods;
  for (const std::string& m : methods) {
    if (std::find(known.begin(), known.end(), m) == known.end())
      throw std::invalid_argument("--methods: unknown integrator '" + m + "'");
    if (std::isfinite(make_integrator(m)->stability_limit()) || make_integrator(m)->adaptive())
      throw std::invalid_argument("--methods: " + m +
                                  " is stable only below its step bound; --steps-s sweeps the methods stable at any "
                                  "step (implicit_euler, bdf2, implicit_midpoint)");
  }
  if (opt.steps_s.empty()) throw std::invalid_argument("--steps-s: expected at least one step (s)");
  const Real frame_s = 1 / scene.frame_rate_hz;
  for (Real h : opt.steps_s)
    if (!(h > 0) || h > frame_s * (1 + 1e-5))
      throw std::invalid_argument("--steps-s: expected steps in s of at most one frame (" + fmt("%.6g", frame_s) +
                                  " s), got " + fmt("%.6g", h));
  if (opt.duration_s < 0) throw std::invalid_argument("--duration-s: expected a positive time (s)");
  if (!(opt.settle_speed_m_s > 0)) throw std::invalid_argument("--settle-speed-m-s: expected a positive speed (m/s)");
  return methods;
}

}  // namespace

std::vector<StudyRun> run_study(const SceneDesc& scene, const StudyOptions& opt) {
  const std::vector<std::string> known = integrator_names();
  const std::vector<std::string> methods = opt.methods.empty() ? known : opt.methods;
  for (const std::string& m : methods)
    if (std::find(known.begin(), known.end(), m) == known.end())
      throw std::invalid_argument("--methods: unknown integrator '" + m + "'");
  if (opt.levels < 1 || opt.levels > 8) throw std::invalid_argument("--levels: expected 1 to 8 step sizes per method");
  if (opt.duration_s < 0) throw std::invalid_argument("--duration-s: expected a positive time (s)");
  const Real t_end = opt.duration_s > 0 ? opt.duration_s : std::min<Real>(scene.duration_s, 0.25);
  std::vector<Index> res = opt.resolutions;
  const Index n = scene.sheet.count_u;
  if (res.empty()) res = {std::max<Index>(3, (n - 1) / 2 + 1), n, 2 * (n - 1) + 1};
  for (Index r : res)
    if (r < 3 || r > 1000) throw std::invalid_argument("--resolutions: expected 3 to 1000 particles along the weft");
  std::sort(res.begin(), res.end());
  res.erase(std::unique(res.begin(), res.end()), res.end());

  Real smallest_explicit = 0;
  const std::vector<Plan> plan = step_plan(scene, methods, opt.levels, smallest_explicit);
  const std::int64_t total = static_cast<std::int64_t>(plan.size() + res.size()) + 2;
  Progress progress("study " + scene.name, total, opt.quiet, 1.0, false, "run");
  std::int64_t done = 0;
  auto variant = [&](const SceneDesc& base, const std::string& m, Real h, Real tol) {
    SceneDesc s = base;
    s.integrator = m;
    s.step_auto = false;
    s.step_s = std::min(h, 1 / s.frame_rate_hz);
    s.solver.tolerance_m = tol > 0 ? tol : s.solver.tolerance_m;
    return s;
  };

  // reference: RK4 at half the smallest explicit step
  Outcome step_ref = run_once(variant(scene, "rk4", 0.5 * smallest_explicit, 0), t_end, "reference");
  progress.update(++done, 0, 0);
  if (step_ref.row.diverged) throw DivergenceError("the reference run diverged: " + step_ref.row.error, 0, 0, 0, 0);
  std::vector<StudyRun> rows;
  for (const Plan& p : plan) {
    Outcome o = run_once(variant(scene, p.method, p.step_s, p.tolerance_m), t_end, "step");
    compare(o, step_ref);
    rows.push_back(o.row);
    progress.update(++done, 0, 0);
  }
  // resolution sweep: leapfrog at 0.9 x its stable step; reference the finest at half
  const SceneDesc finest = at_resolution(scene, res.back());
  const Real finest_step = 0.9 * predicted_step_s_or(predicted_stable_step(links_rate(finest), "leapfrog"), 1.0 / 240);
  Outcome res_ref = run_once(variant(finest, "leapfrog", 0.5 * finest_step, 0), t_end, "reference");
  progress.update(++done, 0, 0);
  if (res_ref.row.diverged) throw DivergenceError("the reference run diverged: " + res_ref.row.error, 0, 0, 0, 0);
  for (Index r : res) {
    const SceneDesc s = at_resolution(scene, r);
    const Real stable = predicted_stable_step(links_rate(s), "leapfrog");
    const Real h = 0.9 * predicted_step_s_or(stable, 1.0 / 240);
    Outcome o = run_once(variant(s, "leapfrog", h, 0), t_end, "resolution");
    o.row.stable_step_s = stable;
    compare(o, res_ref);
    rows.push_back(o.row);
    progress.update(++done, 0, 0);
  }
  progress.end_line();

  // the files
  const fs::path dir = fs::path(output_dir_for(scene, {opt.quiet, opt.output_dir})) / "study";
  fs::create_directories(dir);
  write_file_atomic(dir / "study.md", markdown(scene, t_end, rows, step_ref.row, res_ref.row));
  write_file_atomic(dir / "study.csv", csv(rows));
  write_study_charts(dir, scene, methods, rows, res);
  if (!opt.quiet) std::fprintf(stderr, "study %s: %zu runs -> %s\n", scene.name.c_str(), rows.size(), dir.c_str());
  return rows;
}

}  // namespace drape

namespace drape {

Real parse_step_s(const std::string& text, const std::string& option) {
  auto number = [&](const std::string& t) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != t.size() || !std::isfinite(v) || v <= 0)
      throw std::invalid_argument(option + ": expected a step in s, a positive number or a fraction such as 1/240, got '" +
                                  text + "'");
    return v;
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) return number(text);
  return number(text.substr(0, slash)) / number(text.substr(slash + 1));
}

std::vector<StudyRun> run_step_study(const SceneDesc& scene, const StudyOptions& opt) {
  const std::vector<std::string> methods = step_study_methods(scene, opt);
  const Real frame_s = 1 / scene.frame_rate_hz;
  const Real t_end = opt.duration_s > 0 ? opt.duration_s : scene.duration_s;
  std::vector<Real> steps = opt.steps_s;
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());

  auto variant = [&](const std::string& m, Real h, Real cg_tolerance) {
    SceneDesc s = scene;
    s.integrator = m;
    s.step_auto = false;
    s.step_s = std::min(h, frame_s);
    s.solver.cg_tolerance = cg_tolerance;
    return s;
  };
  const std::int64_t total = static_cast<std::int64_t>(methods.size() * steps.size()) + 1;
  Progress progress("study " + scene.name + " (steps)", total, opt.quiet, 1.0, false, "run");
  std::int64_t done = 0;
  // the reference: BDF2 (second order) at half the smallest step, 100 x tighter
  const Real ref_step = 0.5 * steps.front();
  Outcome ref = run_once(variant("bdf2", ref_step, scene.solver.cg_tolerance / 100), t_end, "reference",
                         opt.settle_speed_m_s);
  progress.update(++done, 0, 0);
  if (ref.row.diverged) throw DivergenceError("the reference run diverged: " + ref.row.error, 0, 0, 0, 0);
  std::vector<StudyRun> rows{ref.row};
  for (const std::string& m : methods)
    for (Real h : steps) {
      const SceneDesc s = variant(m, h, scene.solver.cg_tolerance);
      Outcome o = run_once(s, t_end, "steps", opt.settle_speed_m_s);
      compare(o, ref);
      rows.push_back(o.row);
      progress.update(++done, 0, 0);
    }
  progress.end_line();

  // the files
  const fs::path dir = fs::path(output_dir_for(scene, {opt.quiet, opt.output_dir})) / "study";
  fs::create_directories(dir);
  write_file_atomic(dir / "steps.md", steps_markdown(scene, opt, t_end, rows));
  write_file_atomic(dir / "steps.csv", steps_csv(rows));
  const auto step = [](const StudyRun& r) { return r.step_s; };
  const render::Chart error =
      method_chart(scene.name + ": final-shape max distance to the reference", "step, s", "max error, mm", methods,
                   rows, "steps", step, [](const StudyRun& r) { return r.max_mm; });
  if (!error.series.empty()) write_png(dir / "steps_error.png", error);
  const render::Chart time = method_chart(scene.name + ": wall time against the step", "step, s", "wall time, s",
                                          methods, rows, "steps", step, [](const StudyRun& r) { return r.wall_s; });
  if (!time.series.empty()) write_png(dir / "steps_time.png", time);
  if (!opt.quiet) std::fprintf(stderr, "study %s: %zu runs -> %s\n", scene.name.c_str(), rows.size(), (dir / "steps.md").c_str());
  return rows;
}

}  // namespace drape
