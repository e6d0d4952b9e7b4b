#include <cstdio>
#include <memory>

#include "pipeline/cli/subcommand.h"
#include "pipeline/io/atomic_file.h"
#include "pipeline/scene/garmentcode_file.h"

namespace drape::cli {

std::vector<Subcommand> pattern_commands() {
  std::vector<Subcommand> c;
  c.push_back({"pattern",
               "Pattern files: `pattern convert SPEC.json -o pattern.toml` writes a GarmentCode specification as "
               "drape's own pattern file (the same panels, curves, placements and seams, to edit)",
               [](CLI::App& sub) {
                 struct Args {
                   std::string input, output;
                 };
                 auto a = std::make_shared<Args>();
                 sub.require_subcommand(1);
                 CLI::App* convert = sub.add_subcommand("convert", "GarmentCode *_specification.json -> drape pattern TOML");
                 convert->add_option("spec", a->input, "GarmentCode pattern, e.g. dress_specification.json")->required();
                 convert->add_option("-o,--output", a->output, "The pattern file to write (TOML)")->required();
                 return Runner([a] {
                   const SourcePattern pattern = read_garmentcode_file(a->input);
                   write_file_atomic(a->output, pattern_toml(pattern));
                   std::fprintf(stderr, "pattern %s: %zu panels, %zu seams -> %s\n", a->input.c_str(), pattern.panels.size(),
                                pattern.seams.size(), a->output.c_str());
                   return 0;
                 });
               }});
  return c;
}

}  // namespace drape::cli
