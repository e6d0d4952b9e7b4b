// manifest.json of a cache folder: what was simulated, with what, and per-frame metrics.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "pipeline/scene/scene.h"
#include "sim/simulator.h"

namespace drape {

/// Builds and rewrites a cache's manifest. Holds no wall-clock times, so reruns of the
/// same scene give the same bytes.
class Manifest {
 public:
  /// Records the scene, the integrator, the step and the components that exist.
  Manifest(const SceneDesc& scene, const Simulator& sim);
  /// Appends one frame: its file name, time, metrics and the bounding box of the
  /// positions x (3 x N, m) as "bounds_m": [[min x, y, z], [max x, y, z]].
  void add_frame(std::int64_t index, const std::string& file, const FrameMetrics& m,
                 const Matrix3X& x);
  /// Sets "status" ("running", "complete" or "diverged") and, if not empty, "error".
  void set_status(const std::string& status, const std::string& error = "");
  /// Writes the manifest atomically.
  void write(const std::filesystem::path& path) const;
  const nlohmann::json& json() const { return j_; }
  /// Takes `j` as the whole manifest (a resumed run's, as its checkpoint kept it).
  void replace(nlohmann::json j) { j_ = std::move(j); }
  /// Sets a key of the last frame added (a garment's stage and seam gaps).
  void annotate_frame(const std::string& key, const nlohmann::json& value) { j_["frames"].back()[key] = value; }
  /// Sets a top-level key.
  void set(const std::string& key, const nlohmann::json& value) { j_[key] = value; }

 private:
  nlohmann::json j_;
};

/// Reads a manifest; throws std::runtime_error naming the file if it is missing or not JSON.
nlohmann::json read_manifest(const std::filesystem::path& path);

}  // namespace drape
