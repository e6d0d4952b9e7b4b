#include <memory>
#include <stdexcept>

#include "pipeline/cli/subcommand.h"
#include "pipeline/jobs/catalogue.h"

namespace drape::cli {

std::vector<Subcommand> catalogue_commands() {
  std::vector<Subcommand> c;
  c.push_back({"catalogue",
               "Garments x fabrics x sizes from a manifest: each simulated once, every view rendered from its cache, on "
               "a pool of processes; finished jobs are skipped, half-finished ones redone; writes index.html and "
               "index.json. Exit status 1 when a job failed (the others still run)",
               [](CLI::App& sub) {
                 struct Args {
                   std::string manifest;
                   CatalogueOptions o;
                 };
                 auto a = std::make_shared<Args>();
                 CatalogueOptions& o = a->o;
                 sub.add_option("manifest", a->manifest, "Catalogue manifest, e.g. scenes/catalogue/catalogue.toml")
                     ->required();
                 sub.add_option("-j,--jobs", o.jobs, "Worker processes (default: one per core)")->check(CLI::Range(0, 256));
                 sub.add_option("-o,--output", o.output, "Results folder (default: the manifest's, output/catalogue/<name>)");
                 sub.add_flag("-f,--force", o.force, "Redo finished jobs too");
                 sub.add_flag("--list-jobs", o.list_jobs, "Print the job ids, one per line (one cluster task each), and stop");
                 sub.add_option("--job", o.only_job, "Run only this job, in this process (a cluster task); no index");
                 sub.add_flag("--index-only", o.index_only, "Only write index.html and index.json from the finished jobs");
                 sub.add_flag("-q,--quiet", o.quiet, "No progress lines on stderr");
                 sub.add_option("--executor", o.executor,
                                "Where the jobs run: local (a pool of processes here) or slurm (one array task per "
                                "unfinished job through sbatch, the index as a job after them; docs/cluster.md)")
                     ->check(CLI::IsMember({"local", "slurm"}));
                 sub.add_option("--partition", o.slurm.partition, "Slurm: the partition (default: the cluster's)");
                 sub.add_option("--max-parallel", o.slurm.max_parallel, "Slurm: at most this many tasks running at once (0: no limit)")
                     ->check(CLI::Range(0, 100000));
                 sub.add_option("--time-limit", o.slurm.time_limit_min, "Slurm: each task's time limit, minutes (0: the partition's)")
                     ->check(CLI::Range(0, 10000000));
                 sub.add_option("--cpus-per-task", o.slurm.cpus_per_task,
                                "Slurm: CPUs per task; the task's simulation and render threads (default 1)")
                     ->check(CLI::Range(1, 4096));
                 sub.add_option("--max-array-size", o.slurm.max_array_size,
                                "Slurm: tasks per job array; more jobs make several arrays (default 1000, the cluster's "
                                "MaxArraySize may be lower)")
                     ->check(CLI::Range(1, 4000000));
                 sub.add_option("--sbatch-arg", o.slurm.sbatch_args, "Slurm: one more sbatch option, e.g. --sbatch-arg=--account=A (repeatable)")
                     ->allow_extra_args(false);
                 sub.add_flag("--wait", o.wait,
                              "Slurm: poll until every task ended, with a progress line; exit 0 only when every job succeeded");
                 sub.add_flag("--status", o.status, "Print each job's state (done, failed with its error, queued on Slurm, missing) and stop");
                 sub.add_flag("--cancel", o.cancel, "Cancel the recorded Slurm submission's pending tasks (running ones finish) and stop");
                 return Runner([a] {
                   const CatalogueOptions& o = a->o;
                   if (o.executor != "slurm" && (o.wait || !o.slurm.partition.empty() || o.slurm.max_parallel > 0 ||
                                                 o.slurm.time_limit_min > 0 || !o.slurm.sbatch_args.empty()))
                     throw std::invalid_argument(
                         "--wait, --partition, --max-parallel, --time-limit and --sbatch-arg need --executor slurm");
                   return run_catalogue(a->manifest, o);
                 });
               }});
  return c;
}

}  // namespace drape::cli
