// The simulate stage: scene -> per-frame OBJ caches and manifest.json.
#pragma once

#include <string>

#include "pipeline/scene/scene.h"

namespace drape {

struct SimulateOptions {
  bool quiet = false;        ///< no progress lines
  std::string output_dir;    ///< overrides the scene's output folder when not empty
  /// each frame on 1 thread or on omp_get_max_threads(), whichever recent frames ran
  /// faster on (ThreadGovernor; the caches are the same bits either way); false: the most
  bool adapt_threads = true;
};

/// Exit statuses of the drape command.
enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitInput = 2, kExitDiverged = 3, kExitAssemblyFailed = 4 };

/// Simulates `scene` and writes `<output>/cache/frame_NNNN.obj` (frames 1..F at
/// t = k / frame_rate_hz) and `<output>/cache/manifest.json`, each atomically; the
/// manifest is rewritten after every frame, so it always describes the frames on disk.
/// Previous frames in the cache folder are removed first. Returns kExitOk, or
/// kExitDiverged after writing the frames done so far and a manifest with status
/// "diverged"; throws std::runtime_error on I/O failure. A garment runs in two stages
/// (the seams pulled closed with the assembly's gravity and drag, then the drape), both
/// writing frames; the manifest gives each frame's stage and seam gaps. When seams are
/// still open after the assembly's time limit it returns kExitAssemblyFailed, naming
/// them, with the frames so far kept and status "assembly_failed".
int run_simulate(const SceneDesc& scene, const SimulateOptions& options);

/// The folder results go to for these options.
std::string output_dir_for(const SceneDesc& scene, const SimulateOptions& options);

}  // namespace drape
