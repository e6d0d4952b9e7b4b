#include <memory>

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
                 return Runner([a] { return run_catalogue(a->manifest, a->o); });
               }});
  return c;
}

}  // namespace drape::cli
