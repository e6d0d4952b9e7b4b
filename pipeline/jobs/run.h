// `drape run`: simulate, render and encode, each skipped when its outputs are current.
#pragma once

#include "pipeline/jobs/render.h"

namespace drape {

/// True when `<output>/cache` holds a complete simulation under this scene's key
/// (SceneDesc::hash: every input file, the overrides, drape's build) with every frame
/// present; else false, with what differs in `why` when given ("body mesh body.obj
/// changed", "--dt 5e-05 (was not given)").
bool cache_is_current(const SceneDesc& scene, const std::string& output_dir, std::string* why = nullptr);
/// True when `<output>/frames` holds a complete render of a complete cache simulated
/// under this scene's key, at the scene's size, every PNG newer than the cache's manifest.
bool frames_are_current(const SceneDesc& scene, const std::string& output_dir);
/// True when the MP4 exists and is newer than the render's stamp.
bool video_is_current(const SceneDesc& scene, const std::string& output_dir);

/// Runs the stages in order, skipping the current ones unless `force`. Returns the exit
/// status of the first stage that does not succeed.
int run_all(const SceneDesc& scene, const StageOptions& options, bool force);

}  // namespace drape
