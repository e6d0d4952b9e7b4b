#include "pipeline/cache/cache_reader.h"

#include <stdexcept>

#include "pipeline/cache/manifest.h"
#include "pipeline/io/atomic_file.h"

namespace drape {

namespace fs = std::filesystem;

CacheInfo load_cache(const fs::path& cache_dir) {
  const fs::path mpath = cache_dir / "manifest.json";
  if (!fs::exists(mpath))
    throw std::runtime_error(mpath.string() + ": no cache here (run `drape simulate` first)");
  const nlohmann::json m = read_manifest(mpath);
  CacheInfo c;
  c.dir = cache_dir;
  try {
    c.scene_hash = m.at("scene").at("hash").get<std::string>();
    c.key = m.at("scene").value("key", nlohmann::json::object());
    c.files_hash = c.key.value("files_hash", std::string());
    c.status = m.at("status").get<std::string>();
    // "running" with nobody writing: the run was killed
    if (c.status == "running" && !directory_locked(cache_dir.parent_path())) c.status = "interrupted";
    c.particles = m.at("particles").get<Index>();
    c.triangles = m.at("triangles").get<Index>();
    for (const auto& f : m.at("frames")) {
      c.files.push_back(f.at("file").get<std::string>());
      const auto& b = f.at("bounds_m");
      c.bounds.extend(render::Vec3f(b[0][0].get<float>(), b[0][1].get<float>(), b[0][2].get<float>()));
      c.bounds.extend(render::Vec3f(b[1][0].get<float>(), b[1][1].get<float>(), b[1][2].get<float>()));
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(mpath.string() + ": not a drape cache manifest: " + e.what());
  }
  // the manifest is written before its frame: in a cache still being written (or killed
  // between the two) the last frame listed may not be there yet
  if (c.status != "complete" && !c.files.empty() && !fs::exists(cache_dir / c.files.back())) c.files.pop_back();
  if (c.files.empty()) throw std::runtime_error(mpath.string() + ": the cache has no frames");
  return c;
}

MeshFrame load_frame_checked(const CacheInfo& cache, std::int64_t k) {
  if (k < 1 || k > static_cast<std::int64_t>(cache.files.size()))
    throw std::invalid_argument("--frame: frame " + std::to_string(k) + " is not in the cache (frames 1.." +
                                std::to_string(cache.files.size()) + ")");
  const fs::path path = cache.dir / cache.files[static_cast<size_t>(k - 1)];
  if (!fs::exists(path)) throw std::runtime_error(path.string() + ": cache frame is missing");
  MeshFrame f = read_obj_frame(path);
  if (f.positions_m.cols() != cache.particles || f.triangles.cols() != cache.triangles)
    throw std::runtime_error(path.string() + ": truncated or damaged cache frame: " +
                             std::to_string(f.positions_m.cols()) + " vertices and " +
                             std::to_string(f.triangles.cols()) + " triangles, the manifest says " +
                             std::to_string(cache.particles) + " and " + std::to_string(cache.triangles));
  if (!f.positions_m.allFinite())
    throw std::runtime_error(path.string() + ": cache frame has NaN or infinite coordinates");
  return f;
}

render::Box framing_bounds(const CacheInfo& cache, bool last_frame) {
  if (!last_frame || cache.files.empty()) return cache.bounds;
  const MeshFrame f = load_frame_checked(cache, static_cast<std::int64_t>(cache.files.size()));
  render::Box b;
  for (Index p = 0; p < f.positions_m.cols(); ++p) b.extend(f.positions_m.col(p).cast<float>());
  return b;
}

}  // namespace drape
