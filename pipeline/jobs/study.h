// `drape study SCENE`: the speed-accuracy trade of every integrator on one scene, as
// Markdown, CSV and PNG plots (docs/integrators.md, "The study").
#pragma once

#include <string>
#include <vector>

#include "pipeline/scene/scene.h"

namespace drape {

struct StudyOptions {
  std::vector<std::string> methods;  ///< integrators to run (empty: every registered one)
  /// simulated time of each run, s (0: the scene's, at most 0.25 s: later, the sheets'
  /// wrinkling makes any two runs drift apart by millimetres whatever the method)
  Real duration_s = 0;
  int levels = 3;                    ///< step sizes per method, each half the last
  std::vector<Index> resolutions;    ///< particles along the weft for the resolution sweep
                                     ///< (empty: half, once and twice the scene's)
  bool quiet = false;
  std::string output_dir;            ///< overrides the scene's output folder when not empty
  /// Not empty: the large-step sweep instead (run_step_study): each method stable at any
  /// step at each of these steps, s
  std::vector<Real> steps_s;
  /// the large-step sweep: a run has settled from the first frame after which no particle
  /// moves faster than this, m/s
  Real settle_speed_m_s = 0.01;
};

/// One run: a method at a step (or, for adaptive methods, a tolerance) and a resolution,
/// with its cost and its error against the sweep's reference run at the final time.
struct StudyRun {
  std::string sweep;     ///< "step" or "resolution"
  std::string method;
  Index particles_u = 0, particles_v = 0;
  Real step_s = 0;       ///< the step (adaptive methods: the first step)
  Real tolerance_m = 0;  ///< adaptive methods: the local error tolerance, m (else 0)
  Real stable_step_s = 0;  ///< the method's predicted largest stable step here, s (inf: any)
  bool diverged = false;
  std::string error;     ///< the divergence message
  double wall_s = 0;     ///< time spent stepping, s
  std::int64_t steps = 0, rejected = 0, cg_iterations = 0;
  Real rms_mm = 0, max_mm = 0;   ///< final-frame position error against the reference, mm
  Real max_stretch_pct = 0;      ///< final-frame max stretch, %
  Real stretch_diff_pct = 0;     ///< |max stretch - the reference's|, percentage points
  Real energy_J = 0;             ///< final kinetic + potential energy, J
  Real energy_error_J = 0;       ///< |energy - the reference's|, J
  // the large-step sweep's measures, over every frame of the run
  Real worst_stretch_pct = 0;    ///< the largest max stretch of any frame, %
  Real settle_s = -1;            ///< the time it settled from (StudyOptions::settle_speed_m_s); -1: never
  Real final_speed_m_s = 0;      ///< the fastest particle at the end, m/s
  Index inside_body = -1;        ///< particles inside a mesh body at the end (-1: none in the scene)
};

/// Runs the step sweep (every method over `levels` steps from 0.9 x its stable step, or
/// 1/60 s for methods stable at any step; explicit Euler at leapfrog's steps; adaptive
/// methods over tolerances 1e-4 m down) against RK4 at half the smallest explicit step,
/// then the resolution sweep (leapfrog at 0.9 x its stable step at each resolution)
/// against the finest resolution at half its step, compared by bilinear interpolation at
/// the coarse grids' nodes. Writes `<output>/study/study.md`, `study.csv`,
/// `error_vs_time.png`, `stable_step.png` and `resolution_error.png` atomically; returns
/// the runs. Throws std::invalid_argument for bad options (naming the option), and
/// DivergenceError when a reference run diverges.
std::vector<StudyRun> run_study(const SceneDesc& scene, const StudyOptions& options);

/// The large-step sweep (`drape study SCENE --steps-s ...`): each method stable at any
/// step (`options.methods`, default implicit_euler and bdf2) over the whole scene (or
/// `duration_s`) at each of `options.steps_s`, against a reference of BDF2 at half the
/// smallest step with a 100 x tighter cg_tolerance. Per run: wall time, steps (and steps
/// retried as halves), CG iterations, the final shape's distance to the reference (RMS and
/// max, mm), the final and the worst stretch, when it settled, particles inside a body.
/// Writes `<output>/study/steps.md`, `steps.csv`, `steps_error.png` and `steps_time.png`
/// atomically; returns the runs (the reference first, sweep "reference"). Throws
/// std::invalid_argument for a method with a stability limit or a step longer than a
/// frame, DivergenceError when the reference diverges.
std::vector<StudyRun> run_step_study(const SceneDesc& scene, const StudyOptions& options);

/// A step in s as a command line writes it: a number ("0.004") or a fraction ("1/240").
/// Throws std::invalid_argument naming `option` for anything else or a step <= 0.
Real parse_step_s(const std::string& text, const std::string& option);

}  // namespace drape
