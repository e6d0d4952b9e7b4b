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
  /// continue an interrupted run of the same inputs from its checkpoint (when there is
  /// none, or it is for other inputs, start from the beginning and say why)
  bool resume = false;
  /// wall time between checkpoints, s: one after the first frame that ends this long after
  /// the last (so every frame when frames take longer); 0: after every frame; negative: none
  double checkpoint_s = 1.0;
};

/// The checkpoint file in a cache folder while a run is on (removed when it ends).
inline constexpr const char* kCheckpointFile = "checkpoint.bin";

/// Exit statuses of the drape command.
enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitInput = 2, kExitDiverged = 3, kExitAssemblyFailed = 4 };

/// Simulates `scene` and writes `<output>/cache/frame_NNNN.obj` (frames 1..F at
/// t = k / frame_rate_hz) and `<output>/cache/manifest.json`, each atomically; the
/// manifest is rewritten before every frame, so it lists every frame on disk (and at most
/// one more, being written). Every options.checkpoint_s the full state goes to
/// `checkpoint.bin` beside them, from which options.resume continues a run that was
/// killed, with the same bytes as a run that was not. Previous frames in the cache folder
/// are removed first; where it holds a complete cache, the new run writes into
/// `<output>/cache.next` and takes its place only once complete. The folder is locked
/// while the run writes it (DirectoryLock). Returns kExitOk, or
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
