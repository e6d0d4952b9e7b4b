// The drape command's subcommands as a table: each entry names a subcommand, says what
// it does, adds its options to its CLI11 app and returns the function that runs it once
// the command line is parsed. main.cpp only dispatches.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "pipeline/jobs/simulate.h"
#include "pipeline/scene/scene.h"

namespace drape::cli {

/// Runs a parsed subcommand; returns its exit status.
using Runner = std::function<int()>;

struct Subcommand {
  using Setup = std::function<Runner(CLI::App& sub)>;
  Subcommand(std::string name_, std::string help_, Setup setup_, std::vector<std::string> aliases_ = {})
      : name(std::move(name_)), help(std::move(help_)), setup(std::move(setup_)), aliases(std::move(aliases_)) {}
  std::string name;
  std::string help;
  /// Adds the options to `sub` (they bind to state the runner shares) and returns the runner.
  Setup setup;
  std::vector<std::string> aliases;
  /// The exit status of a failure that is neither bad input nor a divergence (compare's
  /// "they differ" is 1, so its other failures are bad input).
  int failure_status = kExitFailure;
};

/// Every subcommand, in the order --help lists them.
std::vector<Subcommand> subcommands();

/// The subcommand families (one unit each).
std::vector<Subcommand> stage_commands();       // check, simulate, render, encode, run
std::vector<Subcommand> picture_commands();     // still, turntable, export, mannequin
std::vector<Subcommand> study_commands();       // stretch-study, cusick, study
std::vector<Subcommand> regression_commands();  // compare, goldens, bless
std::vector<Subcommand> catalogue_commands();   // catalogue
std::vector<Subcommand> pattern_commands();     // pattern convert

/// Runs a command, turning its exceptions into an "error:" line on stderr and an exit
/// status: a divergence or a failed solve 3, bad input 2, anything else `other`.
int guarded(const Runner& command, int other = kExitFailure);

/// The options every scene subcommand shares: the scene file, the results folder,
/// quiet, and the step override.
struct SceneArgs {
  std::string scene_path, output_dir, dt;
  std::string frame_over;  ///< --frame-over clip|last; empty: the scene's
  bool quiet = false;
};
void add_scene(CLI::App& sub, SceneArgs& args);
/// -o/--output and -q/--quiet
void add_output(CLI::App& sub, SceneArgs& args);
/// --dt S|auto
void add_dt(CLI::App& sub, SceneArgs& args);
/// --frame-over clip|last
void add_frame_over(CLI::App& sub, SceneArgs& args);
/// The scene file read, with --dt applied (and recorded in the cache key) and --frame-over
/// (recorded in the pictures' key, SceneDesc::render_hash); throws SceneError or
/// std::invalid_argument (naming --dt) on bad input.
SceneDesc load_scene(const SceneArgs& args);

/// "1920x1080" -> width, height, each 1..4096; false when malformed.
bool parse_size(const std::string& text, int& w, int& h);

}  // namespace drape::cli
