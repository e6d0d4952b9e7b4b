#include "pipeline/jobs/catalogue.h"

#include <omp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pipeline/cache/manifest.h"
#include "pipeline/draw/data_map.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/jobs/compare.h"
#include "pipeline/jobs/progress.h"
#include "pipeline/jobs/simulate.h"
#include "pipeline/scene/toml_reader.h"
#include "render/gl/renderer.h"

namespace drape {

namespace fs = std::filesystem;
using namespace toml_input;

namespace {

std::string image_name(const CatalogueJob& job, const CatalogueView& v) { return job.id + "__" + v.name + ".png"; }

// area-averaged reduction so the longer side is at most `edge` pixels
render::Image thumbnail(const render::Image& img, int edge) {
  const double s = std::max(1.0, double(std::max(img.width, img.height)) / edge);
  render::Image t;
  t.width = std::max(1, int(img.width / s));
  t.height = std::max(1, int(img.height / s));
  t.rgba.assign(static_cast<size_t>(t.width) * static_cast<size_t>(t.height) * 4, 255);
  for (int y = 0; y < t.height; ++y)
    for (int x = 0; x < t.width; ++x) {
      const int x0 = int(x * s), x1 = std::max(x0 + 1, int((x + 1) * s)), y0 = int(y * s), y1 = std::max(y0 + 1, int((y + 1) * s));
      double sum[3] = {0, 0, 0};
      int n = 0;
      for (int yy = y0; yy < std::min(y1, img.height); ++yy)
        for (int xx = x0; xx < std::min(x1, img.width); ++xx, ++n)
          for (int c = 0; c < 3; ++c) sum[c] += img.pixel(xx, yy)[c];
      for (int c = 0; c < 3; ++c)
        t.rgba[(static_cast<size_t>(y) * static_cast<size_t>(t.width) + static_cast<size_t>(x)) * 4 + static_cast<size_t>(c)] =
            static_cast<std::uint8_t>(sum[c] / std::max(1, n) + 0.5);
    }
  return t;
}

fs::path job_dir(const CatalogueManifest& m, const CatalogueJob& job) { return m.output / "jobs" / job.id; }

// the stamp of a finished job with this hash whose images are all there
bool job_done(const CatalogueManifest& m, const CatalogueJob& job) {
  const fs::path stamp = job_dir(m, job) / "done.json";
  if (!fs::exists(stamp)) return false;
  try {
    const nlohmann::json j = read_manifest(stamp);
    if (j.at("hash").get<std::string>() != job.hash) return false;
  } catch (const std::exception&) {
    return false;
  }
  for (const CatalogueView& v : m.views)
    if (!fs::exists(m.output / "images" / image_name(job, v)) || !fs::exists(m.output / "thumbs" / image_name(job, v)))
      return false;
  return true;
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : c == '"' ? "&quot;" : std::string(1, c);
  return o;
}

// index.json and index.html from the jobs' stamps and errors
void write_index(const CatalogueManifest& m, const std::vector<CatalogueJob>& jobs) {
  const std::optional<SlurmSubmission> submission = read_submission(m.output / "slurm");
  nlohmann::json index = {{"manifest", m.path.string()}, {"jobs", nlohmann::json::array()}, {"images", nlohmann::json::array()}};
  std::string cards, failures;
  for (const CatalogueJob& job : jobs) {
    const fs::path dir = job_dir(m, job);
    const bool done = job_done(m, job);
    const std::string error = fs::exists(dir / "error.txt") ? read_file(dir / "error.txt") : "";
    const std::string status = done ? "done" : !error.empty() ? "failed" : "missing";
    // a job run as a Slurm task: its log, relative to the index
    const fs::path log = submission ? submission->log_of(m.output / "slurm", job.id) : fs::path();
    const std::string log_link = log.empty() ? "" : fs::relative(log, m.output).string();
    index["jobs"].push_back({{"id", job.id}, {"garment", job.garment->name}, {"fabric", job.fabric->name},
                             {"size", job.size->name}, {"scene", job.garment->scene}, {"status", status},
                             {"error", error}, {"hash", job.hash}, {"slurm_log", log_link}});
    if (!error.empty() && !done)
      failures += "<li><b>" + html_escape(job.id) + "</b>: <code>" + html_escape(error) + "</code> (<a href=\"jobs/" +
                  html_escape(job.id) + "/error.txt\">error.txt</a>" +
                  (log_link.empty() ? "" : ", <a href=\"" + html_escape(log_link) + "\">Slurm log</a>") + ")</li>\n";
    if (!done) continue;
    for (const CatalogueView& v : m.views) {
      const std::string file = image_name(job, v);
      const int w = v.width_px > 0 ? v.width_px : m.width_px, h = v.height_px > 0 ? v.height_px : m.height_px;
      index["images"].push_back({{"file", "images/" + file}, {"thumbnail", "thumbs/" + file}, {"job", job.id},
                                 {"garment", job.garment->name}, {"fabric", job.fabric->name}, {"size", job.size->name},
                                 {"view", v.name}, {"camera", v.camera}, {"width_px", w}, {"height_px", h},
                                 {"map", v.map}, {"studio", v.studio}, {"hide_body", v.hide_body}});
      cards += "<figure><a href=\"images/" + file + "\"><img src=\"thumbs/" + file + "\" alt=\"" + html_escape(file) +
               "\"></a><figcaption>" + html_escape(job.garment->name + " / " + job.fabric->name + " / " + job.size->name +
                                                   " / " + v.name) +
               "</figcaption></figure>\n";
    }
  }
  fs::create_directories(m.output);
  write_file_atomic(m.output / "index.json", index.dump(1) + "\n");
  const std::string html =
      "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>drape catalogue</title>\n"
      "<style>body{font-family:sans-serif;background:#f4f4f4}figure{display:inline-block;margin:6px;text-align:center}"
      "img{max-width:256px;max-height:256px;border:1px solid #ccc;background:#fff}.fail{color:#a00}</style></head><body>\n"
      "<h1>drape catalogue</h1>\n<p>" + html_escape(m.path.string()) + ": " + std::to_string(index["images"].size()) +
      " images of " + std::to_string(jobs.size()) + " jobs</p>\n" +
      (failures.empty() ? "" : "<h2 class=\"fail\">Failed jobs</h2>\n<ul class=\"fail\">\n" + failures + "</ul>\n") + cards +
      "</body></html>\n";
  write_file_atomic(m.output / "index.html", html);
}

}  // namespace

std::vector<CatalogueJob> catalogue_jobs(const CatalogueManifest& m) {
  // what every job's pictures depend on besides its own scene, fabric and size
  std::ostringstream views;
  views << m.width_px << "x" << m.height_px;
  for (const CatalogueView& v : m.views)
    views << "|" << v.name << "," << v.camera << "," << v.width_px << "x" << v.height_px << "," << v.studio << v.hide_body
          << v.fit_garment << "," << v.map << "," << v.map_max;
  std::vector<CatalogueJob> out;
  for (const CatalogueGarment& g : m.garments) {
    const SceneDesc scene = parse_scene_file(g.scene);
    const std::string scene_hash = scene.hash + "|" + scene.render_hash;
    // a size that changes the dress form needs one in the garment's scene
    const bool has_form = std::any_of(scene.colliders.begin(), scene.colliders.end(),
                                      [](const ColliderDesc& c) { return c.type == ColliderType::dress_form; });
    for (const CatalogueSize& s : m.sizes)
      if ((s.height_m || s.bust_m || s.waist_m || s.hip_m) && !has_form)
        throw SceneError(m.path.string(), s.line, s.key,
                         "size '" + s.name + "' changes the dress form, but garment '" + g.name + "' (" + g.scene +
                             ") has no dress_form collider to resize");
    for (const CatalogueFabric& f : m.fabrics)
      for (const CatalogueSize& s : m.sizes) {
        CatalogueJob j;
        j.id = g.name + "__" + f.name + "__" + s.name;
        j.garment = &g;
        j.fabric = &f;
        j.size = &s;
        std::ostringstream key;
        key.precision(17);
        key << scene_hash << "|" << (f.file.empty() ? "" : fnv1a64_hex(read_file(f.file)))
            << "|" << Vec3(f.color_srgb.value_or(Vec3::Constant(-1))).transpose() << "|"
            << (f.texture.empty() ? "" : fnv1a64_hex(read_file(f.texture))) << "|" << f.texture_tile_m << "|"
            << s.height_m.value_or(0) << "," << s.bust_m.value_or(0) << "," << s.waist_m.value_or(0) << ","
            << s.hip_m.value_or(0) << "|" << views.str();
        j.hash = "fnv1a64:" + fnv1a64_hex(key.str());
        out.push_back(j);
      }
  }
  return out;
}

SceneDesc job_scene(const CatalogueJob& job) {
  SceneDesc s = parse_scene_file(job.garment->scene);
  // the fabric file's quantities replace the scene's; what it leaves out (damping,
  // friction, thickness: the scene's choices) stays
  // and its [look] is the fabric's own (the garment scene's preset's does not carry over)
  if (!job.fabric->file.empty()) {
    s.render.cloth_look = FabricLook{};
    s.sheet.fabric = load_fabric_file(job.fabric->file, &s.sheet.fabric, &s.render.cloth_look);
  }
  const CatalogueSize& z = *job.size;
  const bool resizes = z.height_m || z.bust_m || z.waist_m || z.hip_m;
  bool has_form = false;
  for (ColliderDesc& c : s.colliders) {
    if (c.type != ColliderType::dress_form) continue;
    has_form = true;
    if (z.height_m) c.dress_form.height_m = *z.height_m;
    if (z.bust_m) c.dress_form.bust_m = *z.bust_m;
    if (z.waist_m) c.dress_form.waist_m = *z.waist_m;
    if (z.hip_m) c.dress_form.hip_m = *z.hip_m;
  }
  if (resizes && !has_form)
    throw std::invalid_argument("size '" + z.name + "': " + job.garment->scene + " has no dress_form to resize");
  return s;
}

bool run_catalogue_job(const CatalogueManifest& m, const CatalogueJob& job, bool quiet) {
  const fs::path dir = job_dir(m, job);
  if (job_done(m, job)) return false;
  // a half-finished job's simulation goes on from its checkpoint (the same inputs), its
  // pictures are drawn again
  fs::create_directories(dir);
  fs::remove(dir / "done.json");
  fs::remove(dir / "error.txt");
  const SceneDesc scene = job_scene(job);
  Progress clock("job " + job.id, 1, true, 1.0, false);
  SimulateOptions so;
  so.quiet = quiet;
  so.output_dir = dir.string();
  so.resume = true;
  const int status = run_simulate(scene, so);
  if (status != kExitOk)
    throw std::runtime_error("the simulation of " + job.garment->scene + " stopped (exit status " + std::to_string(status) +
                             "; see " + (dir / "cache" / "manifest.json").string() + ")");
  const double sim_s = clock.elapsed_s();
  nlohmann::json images = nlohmann::json::array();
  for (const CatalogueView& v : m.views) {
    StillOptions o;
    o.output_dir = dir.string();
    o.camera = v.camera;
    o.width = v.width_px > 0 ? v.width_px : m.width_px;
    o.height = v.height_px > 0 ? v.height_px : m.height_px;
    o.fit_garment = v.fit_garment;
    o.map = v.map;
    o.map_max = v.map_max;
    o.look.studio = v.studio;
    o.look.hide_body = v.hide_body;
    o.look.cloth_srgb = job.fabric->color_srgb;
    o.look.texture_file = v.map.empty() ? job.fabric->texture : "";
    o.look.texture_tile_m = job.fabric->texture_tile_m;
    const PreparedStill p = prepare_still(scene, o);
    render::Renderer renderer(p.settings);
    const render::Image img = render_still(renderer, p);
    write_png_file(m.output / "images" / image_name(job, v), img);
    write_png_file(m.output / "thumbs" / image_name(job, v), thumbnail(img, 256));
    images.push_back("images/" + image_name(job, v));
  }
  const nlohmann::json stamp = {{"id", job.id}, {"hash", job.hash}, {"scene", job.garment->scene},
                                {"images", images}, {"simulate_wall_s", sim_s}, {"total_wall_s", clock.elapsed_s()}};
  write_file_atomic(dir / "done.json", stamp.dump(1) + "\n");
  return true;
}

namespace {

// a job run here, its error (if it throws) in jobs/<id>/error.txt before it goes on up
bool run_job_reporting(const CatalogueManifest& m, const CatalogueJob& job, bool quiet) {
  try {
    return run_catalogue_job(m, job, quiet);
  } catch (const std::exception& e) {
    try {
      fs::create_directories(job_dir(m, job));
      write_file_atomic(job_dir(m, job) / "error.txt", e.what());
    } catch (...) {
    }
    throw;
  }
}

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n') c = ' ';
  return s.size() > 200 ? s.substr(0, 200) + "..." : s;
}

// --status: each job done, failed (its error) or missing, and where it is in the queue
int print_status(const CatalogueManifest& m, const std::vector<CatalogueJob>& jobs) {
  const fs::path state = m.output / "slurm";
  const std::optional<SlurmSubmission> sub = read_submission(state);
  SlurmQueue queue;
  std::string queue_note;
  if (sub) {
    try {
      queue = slurm_queue(*sub);
    } catch (const std::exception& e) {
      queue_note = std::string(" (the queue could not be read: ") + e.what() + ")";
    }
  }
  int done = 0, failed = 0, queued = 0, missing = 0;
  for (const CatalogueJob& j : jobs) {
    const fs::path dir = job_dir(m, j);
    std::string line;
    if (job_done(m, j)) {
      line = "done";
      ++done;
    } else if (queue.tasks.count(j.id)) {
      line = queue.tasks.at(j.id) + " (Slurm)";
      ++queued;
    } else if (fs::exists(dir / "error.txt")) {
      line = "failed: " + one_line(read_file(dir / "error.txt"));
      ++failed;
    } else {
      line = "missing";
      ++missing;
    }
    const fs::path log = sub ? sub->log_of(state, j.id) : fs::path();
    std::printf("%-40s %s%s\n", j.id.c_str(), line.c_str(), log.empty() || line == "done" ? "" : ("  [log " + log.string() + "]").c_str());
  }
  std::printf("%zu jobs: %d done, %d failed, %d queued, %d missing%s\n", jobs.size(), done, failed, queued, missing,
              queue_note.c_str());
  return kExitOk;
}

// the jobs not done as Slurm job arrays (one task each) and the index after them; with
// --wait, polls the queue until every task ended
int run_on_slurm(const fs::path& manifest, const CatalogueManifest& m, const std::vector<CatalogueJob>& jobs,
                 const std::vector<const CatalogueJob*>& todo, const CatalogueOptions& o) {
  const fs::path state = m.output / "slurm";
  // a submission still queued is not submitted again beside itself
  if (const std::optional<SlurmSubmission> old = read_submission(state)) {
    const SlurmQueue q = slurm_queue(*old);
    if (!q.tasks.empty() || q.after_queued)
      throw std::runtime_error("catalogue: " + std::to_string(q.tasks.size()) + " tasks of the Slurm submission in " +
                               state.string() + " are still queued; see --status, wait for them (--wait) or --cancel them");
  }
  fs::create_directories(m.output);
  if (todo.empty()) {
    write_index(m, jobs);
    if (!o.quiet) std::fprintf(stderr, "catalogue %s: every job is done; nothing submitted\n", manifest.string().c_str());
    return kExitOk;
  }
  for (const CatalogueJob* j : todo) fs::remove(job_dir(m, *j) / "error.txt");
  // the tasks start where this command runs (--chdir), so the manifest and the output
  // folder are named as given and the index reads as the local pool's
  const std::string exe = fs::canonical("/proc/self/exe").string();
  const std::string man = manifest.string(), out = m.output.string();
  TaskBatch batch;
  batch.name = "drape-catalogue";
  for (const CatalogueJob* j : todo) batch.ids.push_back(j->id);
  batch.task_argv = {exe, "catalogue", man, "-o", out, "-q", "--job"};
  batch.after_argv = {exe, "catalogue", man, "-o", out, "-q", "--index-only"};
  batch.state_dir = fs::absolute(state);
  const SlurmSubmission sub = slurm_submit(batch, o.slurm);
  for (const auto& a : sub.arrays) std::printf("array %s %zu tasks\n", a.job_id.c_str(), a.tasks.size());
  std::printf("index %s\n", sub.after_job_id.c_str());
  std::fflush(stdout);
  if (!o.quiet)
    std::fprintf(stderr, "catalogue %s: %zu jobs submitted to Slurm (%zu already done), logs in %s\n", manifest.string().c_str(),
                 todo.size(), jobs.size() - todo.size(), (state / "logs").string().c_str());
  if (!o.wait) return kExitOk;
  // poll until no task and no index job is queued; done and failed from the files
  Progress clock("catalogue", 1, true, 1.0, false);
  std::string last;
  double last_print = -10;
  int done = 0, failed = 0;
  int squeue_failures = 0;
  while (true) {
    SlurmQueue q;
    try {
      q = slurm_queue(sub);
      squeue_failures = 0;
    } catch (const std::exception& e) {
      // a controller restarting or busy: try again for half a minute before giving up
      if (++squeue_failures > 30) throw;
      if (!o.quiet && squeue_failures == 1) std::fprintf(stderr, "catalogue: %s; trying again\n", e.what());
      ::usleep(1000 * 1000);
      continue;
    }
    int pending = 0, running = 0;
    done = failed = 0;
    for (const CatalogueJob* j : todo) {
      if (job_done(m, *j)) ++done;
      else if (q.tasks.count(j->id)) (q.tasks.at(j->id) == "pending" ? pending : running) += 1;
      else if (fs::exists(job_dir(m, *j) / "error.txt")) ++failed;
    }
    const bool over = q.tasks.empty() && !q.after_queued;
    char line[200];
    std::snprintf(line, sizeof line, "catalogue on Slurm: %zu tasks: %d pending, %d running, %d done, %d failed%s", todo.size(),
                  pending, running, done, failed, over ? "" : q.tasks.empty() ? "; the index job queued" : "");
    if (!o.quiet && (line != last || clock.elapsed_s() - last_print > 10)) {
      std::fprintf(stderr, "%s (%.0f s)\n", line, clock.elapsed_s());
      last = line;
      last_print = clock.elapsed_s();
    }
    if (over) break;
    ::usleep(500 * 1000);
  }
  // a task that left the queue with neither its stamp nor an error was killed (a time
  // limit, a preemption, scancel): say so, with its log
  bool lost = false;
  for (const CatalogueJob* j : todo)
    if (!job_done(m, *j) && !fs::exists(job_dir(m, *j) / "error.txt")) {
      fs::create_directories(job_dir(m, *j));
      write_file_atomic(job_dir(m, *j) / "error.txt",
                        "the Slurm task ended with neither its result nor an error (killed by the scheduler: a time "
                        "limit, a preemption or scancel?); its log: " + sub.log_of(state, j->id).string());
      lost = true;
      ++failed;
    }
  if (lost) write_index(m, jobs);
  if (!o.quiet) {
    std::fprintf(stderr, "catalogue %s: %d jobs done on Slurm, %zu already done, %d failed, %.1f s -> %s\n",
                 manifest.string().c_str(), done, jobs.size() - todo.size(), failed, clock.elapsed_s(),
                 (m.output / "index.html").string().c_str());
    for (const CatalogueJob* j : todo)
      if (!job_done(m, *j) && fs::exists(job_dir(m, *j) / "error.txt"))
        std::fprintf(stderr, "catalogue: job %s failed: %s (log %s)\n", j->id.c_str(), one_line(read_file(job_dir(m, *j) / "error.txt")).c_str(),
                     sub.log_of(state, j->id).string().c_str());
  }
  return done == static_cast<int>(todo.size()) ? kExitOk : kExitFailure;
}

}  // namespace

int run_catalogue(const fs::path& manifest, const CatalogueOptions& o) {
  const CatalogueManifest m = load_catalogue(manifest, o.output);
  const std::vector<CatalogueJob> jobs = catalogue_jobs(m);
  if (o.list_jobs) {
    for (const CatalogueJob& j : jobs) std::printf("%s\n", j.id.c_str());
    return kExitOk;
  }
  if (o.index_only) {
    write_index(m, jobs);
    return kExitOk;
  }
  if (o.status) return print_status(m, jobs);
  if (o.cancel) {
    const std::optional<SlurmSubmission> s = read_submission(m.output / "slurm");
    if (!s) throw std::invalid_argument("--cancel: no Slurm submission in " + (m.output / "slurm").string());
    slurm_cancel_pending(*s);
    // the cancel lands within a scheduling pass: wait (10 s at most) for no task pending
    SlurmQueue q;
    for (int k = 0; k < 50; ++k) {
      q = slurm_queue(*s);
      if (std::none_of(q.tasks.begin(), q.tasks.end(), [](const auto& t) { return t.second == "pending"; })) break;
      ::usleep(200 * 1000);
    }
    std::fprintf(stderr, "catalogue: the pending tasks of Slurm job%s", s->arrays.size() > 1 ? "s" : "");
    for (const auto& a : s->arrays) std::fprintf(stderr, " %s", a.job_id.c_str());
    if (!q.tasks.empty()) {
      std::fprintf(stderr, " cancelled; %zu running ones finish, then the index job %s\n", q.tasks.size(), s->after_job_id.c_str());
    } else {
      // nothing left to wait for: the index job goes too (it may be held with the tasks),
      // the index is written here
      if (q.after_queued) slurm_cancel_job(s->after_job_id);
      write_index(m, jobs);
      std::fprintf(stderr, " cancelled; none running: the index job %s cancelled, %s written\n", s->after_job_id.c_str(),
                   (m.output / "index.html").string().c_str());
    }
    return kExitOk;
  }
  if (o.force)
    for (const CatalogueJob& j : jobs) fs::remove(job_dir(m, j) / "done.json");
  // one job here and now (a cluster task): no pool, no index
  if (!o.only_job.empty()) {
    const auto it = std::find_if(jobs.begin(), jobs.end(), [&](const CatalogueJob& j) { return j.id == o.only_job; });
    if (it == jobs.end()) throw std::invalid_argument("--job: no job '" + o.only_job + "' in " + manifest.string());
    const int threads = threads_from_slurm();  // a Slurm task: the threads it was given
    if (threads > 0) std::fprintf(stderr, "catalogue: job %s on %d threads (SLURM_CPUS_PER_TASK)\n", it->id.c_str(), threads);
    const bool ran = run_job_reporting(m, *it, o.quiet);
    if (!o.quiet) std::fprintf(stderr, "catalogue: job %s %s\n", it->id.c_str(), ran ? "done" : "already done");
    return kExitOk;
  }

  std::vector<const CatalogueJob*> todo;
  for (const CatalogueJob& j : jobs)
    if (!job_done(m, j)) todo.push_back(&j);
  const int skipped = static_cast<int>(jobs.size() - todo.size());
  if (o.executor == "slurm") return run_on_slurm(manifest, m, jobs, todo, o);
  int workers = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
  workers = std::max(1, std::min<int>(workers, static_cast<int>(todo.size())));
  fs::create_directories(m.output);
  // the jobs run here: an earlier Slurm submission's record (whose logs the index links)
  // no longer says where they ran
  fs::remove(m.output / "slurm" / "submission.json");
  Progress progress("catalogue", static_cast<std::int64_t>(todo.size()), o.quiet, 1.0, false, "job");
  int finished = 0;
  TaskBatch batch;
  batch.name = "catalogue";
  for (const CatalogueJob* j : todo) batch.ids.push_back(j->id);
  // the worker: one job, its error in error.txt
  batch.run_task = [&](std::size_t i) { run_job_reporting(m, *todo[i], true); };
  batch.task_ended = [&](std::size_t i, bool ok) {
    if (!ok && !fs::exists(job_dir(m, *todo[i]) / "error.txt")) {
      fs::create_directories(job_dir(m, *todo[i]));
      write_file_atomic(job_dir(m, *todo[i]) / "error.txt", "the job's process ended abnormally");
    }
    ++finished;
    progress.update(finished, 0, finished);
  };
  const int failed = todo.empty() ? 0 : run_local_pool(batch, workers);
  progress.end_line();
  write_index(m, jobs);
  if (!o.quiet) {
    std::fprintf(stderr, "catalogue %s: %d jobs run, %d already done, %d failed, %d processes, %.1f s -> %s\n",
                 manifest.string().c_str(), finished - failed, skipped, failed, todo.empty() ? 0 : workers,
                 progress.elapsed_s(), (m.output / "index.html").string().c_str());
  }
  for (const CatalogueJob& j : jobs)
    if (fs::exists(job_dir(m, j) / "error.txt") && !job_done(m, j))
      std::fprintf(stderr, "catalogue: job %s failed: %s\n", j.id.c_str(), read_file(job_dir(m, j) / "error.txt").c_str());
  return failed ? kExitFailure : kExitOk;
}

}  // namespace drape
