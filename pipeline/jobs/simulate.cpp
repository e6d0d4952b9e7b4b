#include "pipeline/jobs/simulate.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <omp.h>

#include "pipeline/cache/manifest.h"
#include "pipeline/cache/obj_cache.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/jobs/progress.h"
#include "pipeline/jobs/thread_governor.h"
#include "pipeline/scene/build_simulation.h"
#include "sim/assembly/assembly.h"
#include "sim/forces/seam_force.h"
#include "sim/integrators/implicit.h"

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

// empties the cache folder of an earlier run's frames, manifest, checkpoint and temporaries
void clear_cache(const fs::path& cache) {
  fs::create_directories(cache);
  for (const auto& e : fs::directory_iterator(cache)) {
    const std::string n = e.path().filename().string();
    const bool frame = n.rfind("frame_", 0) == 0 && e.path().extension() == ".obj";
    if (frame || n == "manifest.json" || n == kCheckpointFile) fs::remove(e.path());
  }
  remove_stale_temporaries(cache);
}

// whether `cache` holds a complete simulation (which a new one must not delete before it
// is itself complete)
bool holds_complete_cache(const fs::path& cache) {
  try {
    return fs::exists(cache / "manifest.json") && read_manifest(cache / "manifest.json").value("status", "") == "complete";
  } catch (const std::exception&) {
    return false;
  }
}

// A checkpoint: the pipeline's place in the run (frame, stage, the manifest and timings
// so far) around the simulator's state (Simulator::archive_state), all through one
// archive so that a reader reads what the writer wrote.
struct RunPoint {
  std::string scene_hash;
  std::int64_t frame = 0;
  std::int64_t drape_from = -1;  // the frame the drape stage began after (-1: still assembling)
  std::string manifest, timings;
};

void archive_run(StateArchive& a, RunPoint& p, Simulator& sim) {
  std::string magic = "drape-checkpoint-1";
  a.io("format", magic);
  if (magic != "drape-checkpoint-1") throw std::runtime_error("checkpoint: not a drape checkpoint");
  a.io("scene_hash", p.scene_hash);
  a.io("frame", p.frame);
  a.io("drape_from", p.drape_from);
  a.io("manifest", p.manifest);
  a.io("timings", p.timings);
  sim.archive_state(a);
  if (a.loading() && !a.finished()) throw std::runtime_error("checkpoint: bytes left over after the state");
}

// Reads `dir`'s checkpoint into `sim` when it is for this scene's key and the cache it
// belongs to did not end; false with the reason otherwise (sim is then not to be used).
bool read_checkpoint(const fs::path& dir, const SceneDesc& scene, Simulator& sim, RunPoint& p, std::string& why) {
  const fs::path file = dir / kCheckpointFile;
  if (!fs::exists(file)) {
    why = "no checkpoint in " + dir.string();
    return false;
  }
  try {
    const std::string status = read_manifest(dir / "manifest.json").value("status", "");
    if (status != "running" && status != "interrupted") {
      why = (dir / "manifest.json").string() + " says \"" + status + "\"";
      return false;
    }
    // the key first: a checkpoint of other inputs may not even fit this model
    const std::string bytes = read_file(file);
    StateArchive head = StateArchive::reader(bytes);
    std::string magic;
    head.io("format", magic);
    head.io("scene_hash", p.scene_hash);
    if (p.scene_hash != scene.hash) {
      why = "the checkpoint is for other inputs or another build of drape";
      return false;
    }
    StateArchive a = StateArchive::reader(bytes);
    archive_run(a, p, sim);
    return true;
  } catch (const std::exception& e) {
    why = std::string("the checkpoint cannot be used: ") + e.what();
    return false;
  }
}

}  // namespace

namespace {

std::string fmt_seconds(Real x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

}  // namespace

int run_simulate(const SceneDesc& scene, const SimulateOptions& options) {
  std::unique_ptr<Simulator> sim = build_simulation(scene);
  const fs::path out = output_dir_for(scene, options);
  const fs::path target = out / "cache";
  // a new run beside a complete earlier one writes into cache.next and takes the earlier
  // one's place only when it is complete itself
  const fs::path staging = out / "cache.next";
  // one run at a time writes this folder's cache (and reads its checkpoint)
  DirectoryLock lock(out);
  // the folder swap below, when a run died between its two renames
  if (!fs::exists(target) && fs::exists(out / "cache.old")) fs::rename(out / "cache.old", target);
  fs::remove_all(out / "cache.old");
  RunPoint point;
  fs::path cache;
  std::string why_not;
  if (options.resume) {
    for (const fs::path& dir : {staging, target}) {
      if (!fs::exists(dir / kCheckpointFile)) continue;
      if (read_checkpoint(dir, scene, *sim, point, why_not)) {
        cache = dir;
        break;
      }
      sim = build_simulation(scene);  // a failed read may have left part of a state
    }
    if (cache.empty() && !options.quiet && !why_not.empty())
      std::fprintf(stderr, "simulate %s: not resumed (%s): from the start\n", scene.name.c_str(), why_not.c_str());
  }
  const bool resumed = !cache.empty();
  if (!resumed) cache = holds_complete_cache(target) ? staging : target;
  if (resumed) {
    // frames past the checkpoint are written again, with the same bytes
    remove_stale_temporaries(cache);
    if (!options.quiet)
      std::fprintf(stderr, "simulate %s: resumed from the checkpoint at frame %lld (t = %.4g s) in %s\n",
                   scene.name.c_str(), static_cast<long long>(point.frame), sim->state().t_s, cache.c_str());
  } else {
    clear_cache(cache);
  }
  if (!options.quiet && sim->step_s() > sim->stable_step_s())
    std::fprintf(stderr,
                 sim->stable_step_s() > 0
                     ? "warning: step %.3g s exceeds the stable step bound %.3g s of these links for %s; "
                       "the run may diverge\n"
                     : "warning: step %.3g s: no step is stable (bound %.3g s) for %s on undamped links; "
                       "the run may diverge\n",
                 sim->step_s(), sim->stable_step_s(), sim->integrator().name().c_str());

  Manifest manifest(scene, *sim);
  if (resumed) manifest.replace(nlohmann::json::parse(point.manifest));
  MeshFrame mesh;
  mesh.uv_m = sim->model().rest_uv_m;
  mesh.triangles = sim->model().triangles;
  if (scene.garment)  // each panel's triangles are one run, in the panels' order
    for (const PanelRange& p : sim->model().panels)
      for (Index t = 0; t < mesh.triangles.cols(); ++t)
        if (mesh.triangles(0, t) >= p.first) {
          mesh.groups.emplace_back(p.name, t);
          break;
        }
  // each seam as a group of two polylines, its sides
  for (const ClothModel::SeamLine& s : sim->model().seam_lines) mesh.lines.push_back({s.name, {s.side_a, s.side_b}});
  const GarmentDesc* garment = scene.garment ? &*scene.garment : nullptr;
  const bool weld = welds_seams(scene);
  // a garment with seams: its two stages (sim/assembly)
  std::optional<Assembly> assembly;
  if (garment && sim->forces().find<SeamForce>() != nullptr) {
    AssemblySettings a;
    a.gap_tolerance_m = garment->gap_tolerance_m;
    a.weld = weld;
    a.weld_gap_m = garment->weld_gap_m;
    a.gravity_m_s2 = scene.gravity_m_s2.value_or(Vec3::Zero());
    a.air_drag_N_s_per_m3 = scene.air_drag_N_s_per_m3.value_or(0);
    assembly.emplace(*sim, a);
  }
  const SeamForce* seams = assembly ? &assembly->seams() : nullptr;
  const std::int64_t drape_frames = scene.frame_count();
  const std::int64_t assembly_frames =
      garment && seams ? std::max<std::int64_t>(1, std::llround(std::ceil(garment->max_assembly_s * scene.frame_rate_hz))) : 0;
  Progress progress("simulate " + scene.name, assembly_frames + drape_frames, options.quiet);
  std::int64_t k = resumed ? point.frame : 0;
  // the frame the drape stage began after (-1: the assembly is still running)
  std::int64_t drape_from = resumed ? point.drape_from : -1;
  if (resumed) progress.resume_from(k, sim->step_count());
  // wall-clock times per frame go to their own file beside the cache, which stays
  // byte-identical from run to run
  std::string timings = resumed ? point.timings : "frame,t_s,wall_s,contact_wall_s\n";
  double wall_before = 0;
  // checkpoints: after a frame, once options.checkpoint_s of wall time has passed since
  // the last (every frame when frames take longer)
  double checkpoint_at = 0;
  bool checkpoints = options.checkpoint_s >= 0;
  const auto checkpoint = [&]() {
    if (!checkpoints || progress.elapsed_s() < checkpoint_at + options.checkpoint_s) return;
    RunPoint p{scene.hash, k, drape_from, manifest.json().dump(), timings};
    StateArchive a = StateArchive::writer();
    try {
      archive_run(a, p, *sim);
    } catch (const std::runtime_error& e) {
      checkpoints = false;  // this run cannot be resumed: say so once, and go on
      if (!options.quiet) std::fprintf(stderr, "simulate %s: %s\n", scene.name.c_str(), e.what());
      return;
    }
    write_file_atomic(cache / kCheckpointFile, a.bytes());
    checkpoint_at = progress.elapsed_s();
  };
  // steps to frame k, checks it, records it, writes it
  // the thread count per frame, by measurement (the results do not depend on it)
  ThreadGovernor governor(options.adapt_threads ? omp_get_max_threads() : 1);
  auto frame = [&](int stage) {
    governor.begin_frame();
    const double wall_start = progress.elapsed_s();
    const std::int64_t steps_start = sim->step_count();
    sim->advance_to(Real(k) / scene.frame_rate_hz);
    governor.end_frame(progress.elapsed_s() - wall_start, sim->step_count() - steps_start);
    // pairs that closed stitched, closed stitches welded (the energy re-based)
    if (assembly) assembly->after_frame();
    const FrameMetrics m = sim->measure_and_check();
    mesh.positions_m = sim->state().x_m;
    mesh.normals = vertex_normals(mesh.positions_m, mesh.triangles);
    const std::string file = frame_file_name(k);
    manifest.add_frame(k, file, m, mesh.positions_m);
    if (garment) {
      manifest.annotate_frame("stage", stage);
      if (seams) {
        const std::vector<Real> gaps = assembly->gaps_m();
        nlohmann::json g = nlohmann::json::object();
        for (std::size_t s = 0; s < gaps.size(); ++s) g[seams->pairs().seam_names[s]] = gaps[s];
        manifest.annotate_frame("seam_gaps_m", g);
        manifest.annotate_frame("stitched_pairs", seams->stitched());
        if (weld) manifest.annotate_frame("welded_pairs", seams->welded());
      }
    }
    // the manifest first: it never trails the frames on disk (a reader of a cache that is
    // not complete takes a listed frame that is not there yet as not written)
    manifest.write(cache / "manifest.json");
    write_obj_frame(cache / file, mesh, "drape cache " + scene.name + " frame " + std::to_string(k));
    char row[128];
    std::snprintf(row, sizeof row, "%lld,%.9g,%.6f,%.6f\n", static_cast<long long>(k), m.t_s,
                  progress.elapsed_s() - wall_before, std::max(0.0, m.contact_wall_s));
    wall_before = progress.elapsed_s();
    timings += row;
    write_file_atomic(out / "timings.csv", timings);
    progress.update(k, sim->state().t_s, sim->step_count());
  };
  // an ending other than completion, said in the manifest; the frames so far are kept
  const auto stop = [&](const std::string& status, const std::string& what, std::int64_t kept) {
    manifest.set_status(status, what);
    manifest.write(cache / "manifest.json");
    fs::remove(cache / kCheckpointFile);
    std::fprintf(stderr, "%s: %s\n%lld frames written so far are kept in %s\n", scene.path.c_str(), what.c_str(),
                 static_cast<long long>(kept), cache.c_str());
  };
  try {
    if (assembly_frames > 0 && drape_from < 0) {
      // stage 1: the seams pull the panels together, until every pair is stitched
      bool closed = k > 0 && assembly->closed();
      while (!closed) {
        if (k == assembly_frames) {
          const std::string what = "assembly: seams still open after " + fmt_seconds(garment->max_assembly_s) + " s: " +
                                   assembly->open_seams() +
                                   " (tolerance " + fmt_seconds(1000 * garment->gap_tolerance_m) +
                                   " mm; raise [assembly] max_time_s or pull_N_per_m, or place the panels closer)";
          stop("assembly_failed", what, k);
          return kExitAssemblyFailed;
        }
        ++k;
        frame(1);
        closed = assembly->closed();
        if (!closed) checkpoint();
      }
      // stage 2: the drape, under the scene's gravity and drag, seams held as stitches
      assembly->begin_drape();
      nlohmann::json a;
      a["assembly_frames"] = k;
      a["closed_at_s"] = Real(k) / scene.frame_rate_hz;
      a["seams"] = seams->pairs().seam_names;
      a["pairs"] = seams->pairs().size();
      a["friction_scale"] = garment->assembly_friction_scale;
      manifest.set("assembly", a);
      // the frames the run writes: the assembly's, then the drape's
      manifest.set("frame_count", k + drape_frames);
      if (!options.quiet)
        std::fprintf(stderr, "simulate %s: every seam closed at %.3f s (frame %lld); draping for %.3f s\n", scene.name.c_str(),
                     Real(k) / scene.frame_rate_hz, static_cast<long long>(k), scene.duration_s);
      drape_from = k;
    }
    if (drape_from < 0) drape_from = 0;
    for (std::int64_t j = k - drape_from + 1; j <= drape_frames; ++j) {
      ++k;
      frame(2);
      if (j < drape_frames) checkpoint();
    }
  } catch (const DivergenceError& e) {
    stop(dynamic_cast<const SolverError*>(&e) != nullptr ? "solver_failed" : "diverged", e.what(), k - 1);
    return kExitDiverged;
  } catch (const std::exception& e) {
    // a full disk, a file that cannot be written: the run can go on from its checkpoint
    try {
      manifest.set_status("interrupted", e.what());
      manifest.write(cache / "manifest.json");
    } catch (const std::exception&) {
    }
    throw;
  }
  // the multigrid as it was built (its levels' rows, cost and memory)
  const auto* implicit = dynamic_cast<const LinearlyImplicit*>(&sim->integrator());
  if (implicit != nullptr && implicit->solver().amg().ready()) {
    const PcgSolver& cg = implicit->solver();
    nlohmann::json rows = nlohmann::json::array();
    for (int k = 0; k < cg.amg().levels(); ++k) rows.push_back(cg.amg().rows(k));
    nlohmann::json amg = {{"level_rows", rows},
                          {"memory_bytes", cg.amg().memory_bytes()},
                          {"builds", cg.amg_builds()},
                          {"refreshes", cg.amg_refreshes()}};
    if (cg.switched_after() > 0) amg["from_solve"] = cg.switched_after() + 1;
    nlohmann::json components = manifest.json()["components"];
    components["solver"]["amg"] = amg;
    manifest.set("components", components);
    if (!options.quiet && cg.switched_after() > 0)
      std::fprintf(stderr,
                   "simulate %s: SSOR needed more than cg_max_iterations in too many solves; the multigrid took over "
                   "from solve %lld on\n",
                   scene.name.c_str(), static_cast<long long>(cg.switched_after() + 1));
    if (!options.quiet)
      std::fprintf(stderr, "simulate %s: multigrid of %d levels (%s rows), %.1f MB, refreshed %lld times\n",
                   scene.name.c_str(), cg.amg().levels(), rows.dump().c_str(), cg.amg().memory_bytes() / 1e6,
                   static_cast<long long>(cg.amg_refreshes()));
  }
  manifest.set_status("complete");
  manifest.write(cache / "manifest.json");
  fs::remove(cache / kCheckpointFile);
  if (cache != target) {
    // the new result takes the earlier one's place (cache.old only between the renames)
    fs::rename(target, out / "cache.old");
    fs::rename(cache, target);
    fs::remove_all(out / "cache.old");
  }
  progress.finish(k, sim->state().t_s, sim->step_count());
  // (on stderr, not in the manifest: it depends on the machine's load, the caches do not)
  if (!options.quiet && governor.most() > 1)
    std::fprintf(stderr, "simulate %s: %lld frames on %d threads, %lld on one (the faster count, measured)\n",
                 scene.name.c_str(), static_cast<long long>(governor.frames_on(governor.most())), governor.most(),
                 static_cast<long long>(governor.frames_on(1)));
  if (sim->solver_over_cap_steps() > 0)
    std::fprintf(stderr,
                 "warning: %s: %lld of %lld steps needed more than cg_max_iterations = %d CG iterations (each "
                 "converged within %d; manifest cg_over_cap_steps): a shorter step or cg_preconditioner = \"amg\" "
                 "converges sooner\n",
                 scene.path.c_str(), static_cast<long long>(sim->solver_over_cap_steps()),
                 static_cast<long long>(sim->step_count()), scene.solver.cg_max_iterations,
                 kCgHardCapFactor * scene.solver.cg_max_iterations);
  if (!options.quiet && !sim->integrator().adaptive() && sim->rejected_steps() > 0)
    std::fprintf(stderr,
                 "simulate %s: %lld steps retried as two halves (a link strained past step_retry_strain = %g, a "
                 "particle pushed half a link deep into a body, or a solve past its hard cap; manifest "
                 "rejected_steps)\n",
                 scene.name.c_str(), static_cast<long long>(sim->rejected_steps()), scene.retry_strain());
  if (!options.quiet && !sim->colliders().empty())
    std::fprintf(stderr, "simulate %s: contact search and response %.2f s of %.2f s (%.0f %%)\n", scene.name.c_str(),
                 sim->contact_time_s(), progress.elapsed_s(),
                 progress.elapsed_s() > 0 ? 100 * sim->contact_time_s() / progress.elapsed_s() : 0.0);
  return kExitOk;
}

}  // namespace drape
