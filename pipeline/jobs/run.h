// `drape run`: simulate, render and encode, each skipped when its outputs are current.
#pragma once

#include "pipeline/jobs/render.h"

namespace drape {

/// True when `<output>/cache` holds a complete simulation of this exact scene file
/// (same hash) with every frame present.
bool cache_is_current(const SceneDesc& scene, const std::string& output_dir);
/// True when `<output>/frames` holds a complete render of this scene's current cache
/// at the scene's size, every PNG newer than the cache's manifest.
bool frames_are_current(const SceneDesc& scene, const std::string& output_dir);
/// True when the MP4 exists and is newer than the render's stamp.
bool video_is_current(const SceneDesc& scene, const std::string& output_dir);

/// Runs the stages in order, skipping the current ones unless `force`. Returns the exit
/// status of the first stage that does not succeed.
int run_all(const SceneDesc& scene, const StageOptions& options, bool force);

}  // namespace drape
