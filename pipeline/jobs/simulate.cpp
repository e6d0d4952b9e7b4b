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
#include "sim/forces/hold_force.h"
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

// the mesh every frame writes: the model's triangles and metre uvs; a garment's panels
// as groups (each panel's triangles are one run, in the panels' order); each seam as a
// group of two polylines, its sides
MeshFrame frame_mesh(const SceneDesc& scene, const ClothModel& model) {
  MeshFrame mesh;
  mesh.uv_m = model.rest_uv_m;
  mesh.triangles = model.triangles;
  if (scene.garment)
    for (const PanelRange& p : model.panels)
      for (Index t = 0; t < mesh.triangles.cols(); ++t)
        if (mesh.triangles(0, t) >= p.first) {
          mesh.groups.emplace_back(p.name, t);
          break;
        }
  for (const ClothModel::SeamLine& s : model.seam_lines) mesh.lines.push_back({s.name, {s.side_a, s.side_b}});
  return mesh;
}

// the multigrid as it was built (its levels' rows, cost and memory): into the manifest's
// components, and on stderr
void report_multigrid(const SceneDesc& scene, const Simulator& sim, Manifest& manifest, bool quiet) {
  const auto* implicit = dynamic_cast<const LinearlyImplicit*>(&sim.integrator());
  if (implicit == nullptr || !implicit->solver().amg().ready()) return;
  const PcgSolver& cg = implicit->solver();
  nlohmann::json rows = nlohmann::json::array();
  for (int k = 0; k < cg.amg().levels(); ++k) rows.push_back(cg.amg().rows(k));
  nlohmann::json amg = {{"level_rows", rows},
                        {"memory_bytes", cg.amg().memory_bytes()},
                        {"builds", cg.amg_builds()},
                        {"refreshes", cg.amg_refreshes()},
                        {"double_precision_solves", cg.amg_double_solves()}};
  if (cg.switched_after() > 0) amg["from_solve"] = cg.switched_after() + 1;
  nlohmann::json components = manifest.json()["components"];
  components["solver"]["amg"] = amg;
  manifest.set("components", components);
  if (quiet) return;
  if (cg.switched_after() > 0)
    std::fprintf(stderr,
                 "simulate %s: SSOR needed more than cg_max_iterations in too many solves; the multigrid took over "
                 "from solve %lld on\n",
                 scene.name.c_str(), static_cast<long long>(cg.switched_after() + 1));
  std::fprintf(stderr, "simulate %s: multigrid of %d levels (%s rows), %.1f MB, refreshed %lld times\n",
               scene.name.c_str(), cg.amg().levels(), rows.dump().c_str(), cg.amg().memory_bytes() / 1e6,
               static_cast<long long>(cg.amg_refreshes()));
  if (cg.amg_double_solves() > 0)
    std::fprintf(stderr,
                 "simulate %s: %lld multigrid solves passed cg_max_iterations and finished with the cycle in double "
                 "(manifest solver.amg.double_precision_solves)\n",
                 scene.name.c_str(), static_cast<long long>(cg.amg_double_solves()));
}

// the run's closing lines on stderr: threads, steps over the CG cap, retried steps, contact
// time (on stderr, not in the manifest: the thread choice depends on the machine's load,
// the caches do not)
void report_run(const SceneDesc& scene, const Simulator& sim, const ThreadGovernor& governor, double wall_s, bool quiet) {
  if (!quiet && governor.most() > 1)
    std::fprintf(stderr, "simulate %s: %lld frames on %d threads, %lld on one (the faster count, measured)\n",
                 scene.name.c_str(), static_cast<long long>(governor.frames_on(governor.most())), governor.most(),
                 static_cast<long long>(governor.frames_on(1)));
  if (sim.solver_over_cap_steps() > 0)
    std::fprintf(stderr,
                 "warning: %s: %lld of %lld steps needed more than cg_max_iterations = %d CG iterations (each "
                 "converged within %d; manifest cg_over_cap_steps): a shorter step or cg_preconditioner = \"amg\" "
                 "converges sooner\n",
                 scene.path.c_str(), static_cast<long long>(sim.solver_over_cap_steps()),
                 static_cast<long long>(sim.step_count()), scene.solver.cg_max_iterations,
                 kCgHardCapFactor * scene.solver.cg_max_iterations);
  if (!quiet && !sim.integrator().adaptive() && sim.rejected_steps() > 0)
    std::fprintf(stderr,
                 "simulate %s: %lld steps retried as two halves (a link strained past step_retry_strain = %g, a "
                 "particle pushed half a link deep into a body, or a solve past its hard cap; manifest "
                 "rejected_steps)\n",
                 scene.name.c_str(), static_cast<long long>(sim.rejected_steps()), scene.retry_strain());
  if (!quiet && !sim.colliders().empty())
    std::fprintf(stderr, "simulate %s: contact search and response %.2f s of %.2f s (%.0f %%)\n", scene.name.c_str(),
                 sim.contact_time_s(), wall_s, wall_s > 0 ? 100 * sim.contact_time_s() / wall_s : 0.0);
}

// One run of run_simulate(): the cache folder it writes (resumed or fresh), the frames of
// the assembly's stage and the drape's, the checkpoints between them, and the ending.
class SimulationRun {
 public:
  SimulationRun(const SceneDesc& scene, const SimulateOptions& options)
      : scene_(scene),
        options_(options),
        sim_(build_simulation(scene)),  // bad input fails here, before the folder is locked
        out_(output_dir_for(scene, options)),
        target_(out_ / "cache"),
        staging_(out_ / "cache.next"),
        lock_(out_),
        governor_(options.adapt_threads ? omp_get_max_threads() : 1) {
    add_assembly();
  }

  int run() {
    open_cache();
    warn_unstable_step();
    manifest_.emplace(scene_, *sim_);
    if (resumed_) manifest_->replace(nlohmann::json::parse(point_.manifest));
    mesh_ = frame_mesh(scene_, sim_->model());
    seams_ = assembly_ ? &assembly_->seams() : nullptr;
    hold_ = sim_->mutable_forces().find<HoldForce>();
    drape_frames_ = scene_.frame_count();
    assembly_frames_ =
        seams_ ? std::max<std::int64_t>(1, std::llround(std::ceil(scene_.garment->max_assembly_s * scene_.frame_rate_hz))) : 0;
    progress_.emplace("simulate " + scene_.name, assembly_frames_ + drape_frames_, options_.quiet);
    k_ = resumed_ ? point_.frame : 0;
    drape_from_ = resumed_ ? point_.drape_from : -1;
    if (resumed_) progress_->resume_from(k_, sim_->step_count());
    timings_ = resumed_ ? point_.timings : "frame,t_s,wall_s,contact_wall_s\n";
    try {
      if (assembly_frames_ > 0 && drape_from_ < 0 && !assemble()) return kExitAssemblyFailed;
      if (drape_from_ < 0) drape_from_ = 0;
      for (std::int64_t j = k_ - drape_from_ + 1; j <= drape_frames_; ++j) {
        ++k_;
        frame(2);
        if (j < drape_frames_) checkpoint();
      }
    } catch (const DivergenceError& e) {
      stop(dynamic_cast<const SolverError*>(&e) != nullptr ? "solver_failed" : "diverged", e.what(), k_ - 1);
      return kExitDiverged;
    } catch (const std::exception& e) {
      // a full disk, a file that cannot be written: the run can go on from its checkpoint
      try {
        manifest_->set_status("interrupted", e.what());
        manifest_->write(cache_ / "manifest.json");
      } catch (const std::exception&) {
      }
      throw;
    }
    complete();
    return kExitOk;
  }

 private:
  // the simulator, and for a garment with seams its two stages (sim/assembly), which set
  // it up for stage 1 (a checkpoint read after this brings back the stage it was in)
  void add_assembly() {
    assembly_.reset();
    if (scene_.garment && sim_->forces().find<SeamForce>() != nullptr) assembly_.emplace(*sim_, assembly_settings(scene_));
  }

  // resumes from a checkpoint in cache.next or cache when asked and possible; else starts a
  // fresh cache: cache.next beside a complete earlier cache (it takes that one's place only
  // when complete itself), cache otherwise
  void open_cache() {
    // the folder swap in complete(), when a run died between its two renames
    if (!fs::exists(target_) && fs::exists(out_ / "cache.old")) fs::rename(out_ / "cache.old", target_);
    fs::remove_all(out_ / "cache.old");
    std::string why_not;
    if (options_.resume) {
      for (const fs::path& dir : {staging_, target_}) {
        if (!fs::exists(dir / kCheckpointFile)) continue;
        if (read_checkpoint(dir, scene_, *sim_, point_, why_not)) {
          cache_ = dir;
          break;
        }
        sim_ = build_simulation(scene_);  // a failed read may have left part of a state
        add_assembly();
      }
      if (cache_.empty() && !options_.quiet && !why_not.empty())
        std::fprintf(stderr, "simulate %s: not resumed (%s): from the start\n", scene_.name.c_str(), why_not.c_str());
    }
    resumed_ = !cache_.empty();
    if (!resumed_) {
      cache_ = holds_complete_cache(target_) ? staging_ : target_;
      clear_cache(cache_);
      return;
    }
    // frames past the checkpoint are written again, with the same bytes
    remove_stale_temporaries(cache_);
    if (!options_.quiet)
      std::fprintf(stderr, "simulate %s: resumed from the checkpoint at frame %lld (t = %.4g s) in %s\n",
                   scene_.name.c_str(), static_cast<long long>(point_.frame), sim_->state().t_s, cache_.c_str());
  }

  void warn_unstable_step() const {
    if (options_.quiet || sim_->step_s() <= sim_->stable_step_s()) return;
    std::fprintf(stderr,
                 sim_->stable_step_s() > 0
                     ? "warning: step %.3g s exceeds the stable step bound %.3g s of these links for %s; "
                       "the run may diverge\n"
                     : "warning: step %.3g s: no step is stable (bound %.3g s) for %s on undamped links; "
                       "the run may diverge\n",
                 sim_->step_s(), sim_->stable_step_s(), sim_->integrator().name().c_str());
  }

  // stage 1: frames until every seam pair is stitched, then stage 2 begins; false (the
  // manifest says "assembly_failed", the frames so far kept) when the time runs out
  bool assemble() {
    const GarmentDesc& garment = *scene_.garment;
    bool closed = k_ > 0 && assembly_->closed();
    while (!closed) {
      if (k_ == assembly_frames_) {
        const std::string what = "assembly: seams still open after " + fmt_seconds(garment.max_assembly_s) + " s: " +
                                 assembly_->open_seams() + " (tolerance " + fmt_seconds(1000 * garment.gap_tolerance_m) +
                                 " mm; raise [assembly] max_time_s or pull_N_per_m, or place the panels closer)";
        stop("assembly_failed", what, k_);
        return false;
      }
      ++k_;
      frame(1);
      closed = assembly_->closed();
      if (!closed) checkpoint();
    }
    // stage 2: the drape, under the scene's gravity and drag, seams held as stitches
    assembly_->begin_drape();
    nlohmann::json a;
    a["assembly_frames"] = k_;
    a["closed_at_s"] = Real(k_) / scene_.frame_rate_hz;
    a["seams"] = seams_->pairs().seam_names;
    a["pairs"] = seams_->pairs().size();
    a["friction_scale"] = garment.assembly_friction_scale;
    a["pull_scale"] = seams_->pull_scale();  // the pull's scale when the last seam closed
    manifest_->set("assembly", a);
    // the frames the run writes: the assembly's, then the drape's
    manifest_->set("frame_count", k_ + drape_frames_);
    if (!options_.quiet)
      std::fprintf(stderr, "simulate %s: every seam closed at %.3f s (frame %lld); draping for %.3f s\n",
                   scene_.name.c_str(), Real(k_) / scene_.frame_rate_hz, static_cast<long long>(k_), scene_.duration_s);
    drape_from_ = k_;
    return true;
  }

  // steps to frame k_, checks it, records it, writes it; the thread count per frame by
  // measurement (the results do not depend on it)
  void frame(int stage) {
    governor_.begin_frame();
    const double wall_start = progress_->elapsed_s();
    const std::int64_t steps_start = sim_->step_count();
    if (assembly_ && stage == 1) assembly_->before_frame(sim_->state().t_s);
    if (hold_ && hold_->active() && sim_->state().t_s >= scene_.garment->hold->until_s * (1 - 1e-12)) {
      hold_->release();
      sim_->rebase_energy();
    }
    sim_->advance_to(Real(k_) / scene_.frame_rate_hz);
    governor_.end_frame(progress_->elapsed_s() - wall_start, sim_->step_count() - steps_start);
    // pairs that closed stitched, closed stitches welded (the energy re-based)
    if (assembly_) assembly_->after_frame();
    const FrameMetrics m = sim_->measure_and_check();
    mesh_.positions_m = sim_->state().x_m;
    mesh_.normals = vertex_normals(mesh_.positions_m, mesh_.triangles);
    const std::string file = frame_file_name(k_);
    manifest_->add_frame(k_, file, m, mesh_.positions_m);
    if (scene_.garment) annotate_garment(stage);
    // the manifest first: it never trails the frames on disk (a reader of a cache that is
    // not complete takes a listed frame that is not there yet as not written)
    manifest_->write(cache_ / "manifest.json");
    write_obj_frame(cache_ / file, mesh_, "drape cache " + scene_.name + " frame " + std::to_string(k_));
    // wall-clock times per frame go to their own file beside the cache, which stays
    // byte-identical from run to run
    char row[128];
    std::snprintf(row, sizeof row, "%lld,%.9g,%.6f,%.6f\n", static_cast<long long>(k_), m.t_s,
                  progress_->elapsed_s() - wall_before_, std::max(0.0, m.contact_wall_s));
    wall_before_ = progress_->elapsed_s();
    timings_ += row;
    write_file_atomic(out_ / "timings.csv", timings_);
    progress_->update(k_, sim_->state().t_s, sim_->step_count());
  }

  // a garment frame's stage and, with seams, each seam's gap and the pairs stitched and welded
  void annotate_garment(int stage) {
    manifest_->annotate_frame("stage", stage);
    if (seams_ == nullptr) return;
    const std::vector<Real> gaps = assembly_->gaps_m();
    nlohmann::json g = nlohmann::json::object();
    for (std::size_t s = 0; s < gaps.size(); ++s) g[seams_->pairs().seam_names[s]] = gaps[s];
    manifest_->annotate_frame("seam_gaps_m", g);
    manifest_->annotate_frame("stitched_pairs", seams_->stitched());
    if (assembly_->settings().weld) manifest_->annotate_frame("welded_pairs", seams_->welded());
  }

  // after a frame, once options.checkpoint_s of wall time has passed since the last (every
  // frame when frames take longer)
  void checkpoint() {
    if (!checkpoints_ || progress_->elapsed_s() < checkpoint_at_ + options_.checkpoint_s) return;
    RunPoint p{scene_.hash, k_, drape_from_, manifest_->json().dump(), timings_};
    StateArchive a = StateArchive::writer();
    try {
      archive_run(a, p, *sim_);
    } catch (const std::runtime_error& e) {
      checkpoints_ = false;  // this run cannot be resumed: say so once, and go on
      if (!options_.quiet) std::fprintf(stderr, "simulate %s: %s\n", scene_.name.c_str(), e.what());
      return;
    }
    write_file_atomic(cache_ / kCheckpointFile, a.bytes());
    checkpoint_at_ = progress_->elapsed_s();
  }

  // an ending other than completion, said in the manifest; the frames so far are kept
  void stop(const std::string& status, const std::string& what, std::int64_t kept) {
    manifest_->set_status(status, what);
    manifest_->write(cache_ / "manifest.json");
    fs::remove(cache_ / kCheckpointFile);
    std::fprintf(stderr, "%s: %s\n%lld frames written so far are kept in %s\n", scene_.path.c_str(), what.c_str(),
                 static_cast<long long>(kept), cache_.c_str());
  }

  // the manifest completed, the new cache in the earlier one's place, the closing lines
  void complete() {
    report_multigrid(scene_, *sim_, *manifest_, options_.quiet);
    manifest_->set_status("complete");
    manifest_->write(cache_ / "manifest.json");
    fs::remove(cache_ / kCheckpointFile);
    if (cache_ != target_) {
      // the new result takes the earlier one's place (cache.old only between the renames)
      fs::rename(target_, out_ / "cache.old");
      fs::rename(cache_, target_);
      fs::remove_all(out_ / "cache.old");
    }
    progress_->finish(k_, sim_->state().t_s, sim_->step_count());
    report_run(scene_, *sim_, governor_, progress_->elapsed_s(), options_.quiet);
  }

  const SceneDesc& scene_;
  const SimulateOptions& options_;
  std::unique_ptr<Simulator> sim_;
  const fs::path out_, target_, staging_;
  DirectoryLock lock_;  // one run at a time writes this folder's cache (and reads its checkpoint)
  ThreadGovernor governor_;
  std::optional<Assembly> assembly_;
  const SeamForce* seams_ = nullptr;
  HoldForce* hold_ = nullptr;  // [garment.hold], released at the first frame from until_s on
  RunPoint point_;
  fs::path cache_;
  bool resumed_ = false;
  std::optional<Manifest> manifest_;
  std::optional<Progress> progress_;
  MeshFrame mesh_;
  std::int64_t drape_frames_ = 0, assembly_frames_ = 0;
  std::int64_t k_ = 0;            // the last frame written
  std::int64_t drape_from_ = -1;  // the frame the drape stage began after (-1: still assembling)
  std::string timings_;
  double wall_before_ = 0;
  double checkpoint_at_ = 0;
  bool checkpoints_ = options_.checkpoint_s >= 0;
};

}  // namespace

int run_simulate(const SceneDesc& scene, const SimulateOptions& options) {
  return SimulationRun(scene, options).run();
}

}  // namespace drape
