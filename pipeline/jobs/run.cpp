#include "pipeline/jobs/run.h"

#include <cstdio>

#include "pipeline/cache/manifest.h"
#include "pipeline/jobs/simulate.h"

namespace drape {

namespace fs = std::filesystem;

bool cache_is_current(const SceneDesc& scene, const std::string& output_dir, std::string* why) {
  auto stale = [&](const std::string& reason) {
    if (why) *why = reason;
    return false;
  };
  try {
    const CacheInfo c = load_cache(fs::path(output_dir) / "cache");
    if (c.status != "complete") return stale("the last simulation did not complete (status \"" + c.status + "\")");
    if (c.scene_hash != scene.hash) {
      std::string what;
      for (const std::string& change : key_changes(scene, c.key)) what += (what.empty() ? "" : "; ") + change;
      return stale(what.empty() ? std::string("its inputs changed") : what);
    }
    // a garment's assembly adds a number of frames known only once it has run
    if (!scene.garment && static_cast<std::int64_t>(c.files.size()) != scene.frame_count())
      return stale("it holds " + std::to_string(c.files.size()) + " frames, the scene makes " +
                   std::to_string(scene.frame_count()));
    for (const std::string& f : c.files)
      if (!fs::exists(c.dir / f)) return stale((c.dir / f).string() + " is missing");
    return true;
  } catch (const std::exception& e) {
    return stale(e.what());
  }
}

bool frames_are_current(const SceneDesc& scene, const std::string& output_dir) {
  const fs::path frames = fs::path(output_dir) / "frames", manifest = fs::path(output_dir) / "cache/manifest.json";
  try {
    if (!fs::exists(frames / "render.json") || !fs::exists(manifest)) return false;
    const nlohmann::json stamp = read_manifest(frames / "render.json");
    const auto cached = static_cast<std::int64_t>(read_manifest(manifest).at("frames").size());
    if (stamp.value("cache_hash", std::string()) != scene.hash ||
        stamp.value("render_hash", std::string()) != scene.render_hash || !stamp.value("complete", false) ||
        stamp.at("width_px") != scene.render.width_px ||
        stamp.at("height_px") != scene.render.height_px || stamp.at("frames") != cached)
      return false;
    const auto cache_time = fs::last_write_time(manifest);
    for (std::int64_t k = 1; k <= cached; ++k) {
      const fs::path png = frames / png_name(k);
      if (!fs::exists(png) || fs::last_write_time(png) < cache_time) return false;
    }
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

bool video_is_current(const SceneDesc& scene, const std::string& output_dir) {
  const fs::path mp4 = fs::path(output_dir) / (scene.name + ".mp4");
  const fs::path stamp = fs::path(output_dir) / "frames/render.json";
  std::error_code ec;
  return fs::exists(mp4, ec) && fs::exists(stamp, ec) && fs::last_write_time(mp4) >= fs::last_write_time(stamp);
}

int run_all(const SceneDesc& scene, const StageOptions& o, bool force) {
  const std::string out = output_dir_for(scene, {o.quiet, o.output_dir});
  auto skip = [&](const char* stage) {
    if (!o.quiet) std::fprintf(stderr, "%s %s: up to date, skipped (--force redoes it)\n", stage, scene.name.c_str());
  };
  // each stage redoes everything after it
  bool redo = force;
  std::string why;
  if (!redo && cache_is_current(scene, out, &why)) {
    skip("simulate");
  } else {
    if (!redo && !o.quiet && fs::exists(fs::path(out) / "cache" / "manifest.json"))
      std::fprintf(stderr, "simulate %s: again: %s\n", scene.name.c_str(), why.c_str());
    redo = true;
    SimulateOptions so;
    so.quiet = o.quiet;
    so.output_dir = o.output_dir;
    so.resume = !force;  // an interrupted run of the same inputs goes on from its checkpoint
    so.checkpoint_s = o.checkpoint_s;
    const int status = run_simulate(scene, so);
    if (status != kExitOk) return status;
  }
  if (!redo && frames_are_current(scene, out)) {
    skip("render");
  } else {
    redo = true;
    run_render(scene, o);
  }
  if (!redo && video_is_current(scene, out)) {
    skip("encode");
  } else {
    run_encode(scene, o);
  }
  return kExitOk;
}

}  // namespace drape
