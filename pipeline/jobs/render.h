// The render stage (cache -> PNG frames), the encode stage (PNG frames -> MP4) and stills.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/cache/cache_reader.h"
#include "pipeline/cache/obj_cache.h"
#include "pipeline/draw/draw_scene.h"
#include "pipeline/scene/scene.h"
#include "render/gl/renderer.h"
#include "render/scene/draw_list.h"

namespace drape {

struct StageOptions {
  bool quiet = false;        ///< no progress lines
  std::string output_dir;    ///< overrides the scene's output folder when not empty
  int jobs = 0;              ///< render processes; 0 = one per core
  /// render and encode a cache whose simulation did not complete (diverged, stopped,
  /// killed): its frames so far; without it such a cache is an error
  bool partial = false;
  /// the simulate stage's wall time between checkpoints, s (SimulateOptions::checkpoint_s)
  double checkpoint_s = 1.0;
};

/// Renders every cached frame to `<output>/frames/NNNN.png` (frame k -> k) at the
/// scene's [render] size, in `jobs` processes, each with its own OSMesa context; each PNG
/// written atomically, then `frames/render.json` (scene hash, frame count, size). Old
/// PNGs are removed first. Returns kExitOk; throws std::runtime_error on failure.
int run_render(const SceneDesc& scene, const StageOptions& options);

/// Encodes `<output>/frames/*.png` into `<output>/<scene name>.mp4` (H.264 yuv420p,
/// BT.709, +faststart, the scene's frame rate, one video frame per PNG), through a
/// temporary file renamed at the end. Throws std::runtime_error on failure.
int run_encode(const SceneDesc& scene, const StageOptions& options);

struct StillOptions {
  std::int64_t frame = 0;    ///< cache frame, 1-based; 0 = the last one
  std::string camera;        ///< preset name; empty = the scene's camera
  int width = 0, height = 0; ///< pixels, 1..4096; 0 = the scene's size
  std::string out_path;      ///< the PNG to write
  std::string output_dir;    ///< overrides the scene's output folder when not empty
  std::string map;           ///< data map on the cloth (map_kind_names()); empty: its colours
  double map_min = 0;        ///< the map scale's bottom (% or mm)
  double map_max = 0;        ///< its top; 0: default_map_max()
  bool map_shaded = false;   ///< light the map's colours (default: drawn flat, as the legend)
  bool legend = true;        ///< draw the map's legend into the image
  CatalogueLook look;        ///< backdrop, body, fabric colour or texture
  bool fit_garment = false;  ///< a preset camera frames this frame's cloth alone (default: the clip's cloth and bodies)
  bool quiet = false;        ///< no progress lines (turntables)
  std::string draw_list_dir; ///< also write the draw list there (write_draw_list); empty: not
};

/// A still ready to draw: the draw list with its look and map, the renderer settings,
/// the framed box and the legend to letter afterwards.
struct PreparedStill {
  render::RenderSettings settings;
  render::DrawList list;
  render::Box box;          ///< what the preset camera framed
  float fov_deg = 35;
  struct Legend {
    std::string title;
    float lo = 0, hi = 1;
    int decimals = 0;
  };
  std::optional<Legend> legend;
};

/// Reads the cache and prepares one frame's still. Throws like run_still.
PreparedStill prepare_still(const SceneDesc& scene, const StillOptions& options);

/// Draws a prepared still (and its legend).
render::Image render_still(render::Renderer& renderer, const PreparedStill& still);

/// Renders one cached frame to one PNG (written atomically). With a map, the cloth
/// shows the map's colours (flat unless map_shaded) and the legend is drawn where it
/// hides no cloth (legend_position, from a second pass of the cloth alone). Throws
/// std::runtime_error (std::invalid_argument for bad options) on failure.
int run_still(const SceneDesc& scene, const StillOptions& options);

struct TurntableOptions {
  StillOptions still;        ///< the frame, size, look and map (its camera is replaced)
  int frames = 120;          ///< pictures in one turn, >= 2
  double fps = 30;           ///< clip frame rate, Hz
  double elevation_deg = 12; ///< the orbit's height: degrees above the horizontal
  double start_deg = 0;      ///< first view's azimuth: 0 from the front, 90 from the right
  std::string out_path;      ///< the MP4 to write
};

/// A turntable: the camera orbiting one cached frame (the last by default) in
/// `frames` steps of one turn, each view framing the still's box, encoded as H.264 MP4
/// (through a temporary file renamed at the end). Throws std::invalid_argument for bad
/// options, std::runtime_error on failure.
int run_turntable(const SceneDesc& scene, const TurntableOptions& options);

/// File name of frame k's PNG: "NNNN.png".
std::string png_name(std::int64_t k);

}  // namespace drape
