// The drape command: the subcommands of pipeline/cli/ (one table entry each), dispatched.
#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "pipeline/cli/subcommand.h"
#include "pipeline/io/atomic_file.h"

int main(int argc, char** argv) {
  drape::install_signal_cleanup();  // SIGINT/SIGTERM leave no temporary file
  CLI::App app{"drape: sews, drapes and renders garments from their cutting patterns.\n"
               "Exit status: 0 success, 1 I/O, render or internal failure, 2 bad input, 3 the simulation diverged or "
               "a solve failed (frames written so far are kept), 4 a garment's seams did not close in its assembly time."};
  app.set_version_flag("--version", std::string("drape ") + DRAPE_VERSION);
  app.require_subcommand(1);

  struct Entry {
    CLI::App* app;
    drape::cli::Runner run;
    int failure_status;
  };
  std::vector<Entry> entries;
  std::vector<std::string> names;  // every name and alias a first word may be
  for (const drape::cli::Subcommand& c : drape::cli::subcommands()) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    for (const std::string& alias : c.aliases) sub->alias(alias);
    entries.push_back({sub, c.setup(*sub), c.failure_status});
    names.push_back(c.name);
    names.insert(names.end(), c.aliases.begin(), c.aliases.end());
  }

  // a first word that is no subcommand: say which word and what would be
  if (argc > 1 && argv[1][0] != '-' && std::find(names.begin(), names.end(), argv[1]) == names.end()) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    std::fprintf(stderr, "error: unknown subcommand '%s'; expected one of: %s\n", argv[1], list.c_str());
    return drape::kExitInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? drape::kExitOk : drape::kExitInput;
  }
  for (const Entry& e : entries)
    if (e.app->parsed()) return drape::cli::guarded(e.run, e.failure_status);
  return drape::kExitInput;  // require_subcommand(1) makes this unreachable
}
