// `drape catalogue MANIFEST`: garments x fabrics x sizes, each simulated once, every view
// rendered from its cache; jobs on a local pool of processes, resumable, with an index.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/jobs/executor.h"
#include "pipeline/jobs/render.h"
#include "pipeline/scene/scene.h"

namespace drape {

struct CatalogueGarment {
  std::string name;
  std::string scene;  ///< scene file, resolved against the manifest's folder
};

struct CatalogueFabric {
  std::string name;
  std::string file;                   ///< a fabric file ([fabric] table), resolved; empty: the scene's own
  std::optional<Vec3> color_srgb;     ///< the fabric's colour in pictures
  std::string texture;                ///< its image, resolved; empty: none
  Real texture_tile_m = 0.1;
};

struct CatalogueSize {
  std::string name;
  std::optional<Real> height_m, bust_m, waist_m, hip_m;  ///< dress-form measurements that change, m
  std::string key;  ///< where the manifest gives it ("sizes[0]") and its line (0: the default size)
  int line = 0;
};

struct CatalogueView {
  std::string name;
  std::string camera = "front";
  int width_px = 0, height_px = 0;  ///< 0: the manifest's
  bool studio = true, hide_body = false, fit_garment = true;
  std::string map;                  ///< data map, empty: the fabric's look
  Real map_max = 0;
};

struct CatalogueManifest {
  std::filesystem::path path;
  std::filesystem::path output;  ///< results folder
  int width_px = 1024, height_px = 1024;
  std::vector<CatalogueGarment> garments;
  std::vector<CatalogueFabric> fabrics;
  std::vector<CatalogueSize> sizes;  ///< at least one (an implicit "base" when none given)
  std::vector<CatalogueView> views;
};

/// One simulation and its pictures.
struct CatalogueJob {
  std::string id;  ///< "<garment>__<fabric>__<size>"
  const CatalogueGarment* garment = nullptr;
  const CatalogueFabric* fabric = nullptr;
  const CatalogueSize* size = nullptr;
  std::string hash;  ///< of everything the job's results depend on: scene, fabric, size, views
};

/// Reads a manifest. Throws SceneError naming the file, the line and the key: unknown
/// keys, no garment / fabric / view, duplicate names, missing files, bad cameras, maps.
CatalogueManifest load_catalogue(const std::filesystem::path& path, const std::string& output_override = "");

/// Every job, in manifest order (garments, then fabrics, then sizes).
std::vector<CatalogueJob> catalogue_jobs(const CatalogueManifest& m);

/// The scene of a job: the garment's, with the fabric and the size applied.
SceneDesc job_scene(const CatalogueJob& job);

/// Runs one job in this process: simulate into `<output>/jobs/<id>/`, render each view
/// to `<output>/images/<id>__<view>.png` and its thumbnail, then write the job's stamp
/// `jobs/<id>/done.json` last. A job whose stamp holds its hash (and whose images exist)
/// is skipped: returns false; true when it ran. Throws on failure (the stamp stays absent).
bool run_catalogue_job(const CatalogueManifest& m, const CatalogueJob& job, bool quiet);

struct CatalogueOptions {
  int jobs = 0;              ///< worker processes; 0: one per core
  bool quiet = false;
  bool force = false;        ///< redo finished jobs too
  std::string only_job;      ///< run just this job here (a cluster task), then stop
  bool list_jobs = false;    ///< print the job ids, one per line, and stop
  bool index_only = false;   ///< only write the index from the finished jobs
  std::string output;        ///< overrides the manifest's output folder
  std::string executor = "local";  ///< "local" (a pool of processes) or "slurm" (job arrays)
  SlurmOptions slurm;        ///< how tasks are submitted (executor "slurm")
  bool wait = false;         ///< slurm: poll until every task ended, then exit 0 only if all succeeded
  bool status = false;       ///< print each job's state (done, failed, missing; queued on Slurm) and stop
  bool cancel = false;       ///< cancel the recorded Slurm submission's pending tasks and stop
};

/// The command. Jobs run in `jobs` worker processes, or (executor "slurm") as Slurm job
/// arrays, one task per unfinished job, with the index as a job after them
/// (`<output>/slurm/`: the task lists, the task script, the logs, submission.json); a
/// failing job does not stop the others: its error goes to jobs/<id>/error.txt, the index
/// (with its Slurm log) and the summary at the end. Writes `<output>/index.json` and
/// `<output>/index.html`. Returns 0 when every job finished (on Slurm without --wait: when
/// the tasks were submitted), 1 when some failed.
int run_catalogue(const std::filesystem::path& manifest, const CatalogueOptions& options);

}  // namespace drape
