// The one reader of a cache folder for later stages: its manifest (what was simulated,
// under which key, how far it got) and its frames, each checked whole.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pipeline/cache/obj_cache.h"
#include "render/scene/draw_list.h"

namespace drape {

/// What a cache folder holds, from its manifest.
struct CacheInfo {
  std::filesystem::path dir;
  std::string scene_hash;   ///< the key it was simulated under (SceneDesc::hash)
  std::string files_hash;   ///< the same without the command-line overrides (SceneDesc::files_hash)
  nlohmann::json key;       ///< the key's parts (key_json), for saying what changed
  std::string status;
  Index particles = 0;
  Index triangles = 0;
  std::vector<std::string> files;  ///< frame files in order (frame k is files[k-1])
  render::Box bounds;              ///< the cloth's box over every frame, m
};

/// Reads `<output>/cache/manifest.json`. Throws std::runtime_error naming the file when
/// it is missing or malformed, or lists no frames.
CacheInfo load_cache(const std::filesystem::path& cache_dir);

/// Reads frame k (1-based) and checks it is whole: the manifest's vertex and triangle
/// counts, finite coordinates. Throws std::runtime_error naming the file otherwise.
MeshFrame load_frame_checked(const CacheInfo& cache, std::int64_t k);

/// The cloth box a preset camera frames: the cache's box over every frame, or with
/// `last_frame` ([render] frame_over = "last") the last frame's.
render::Box framing_bounds(const CacheInfo& cache, bool last_frame);

}  // namespace drape
