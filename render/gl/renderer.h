// Renderer: draws a DrawList offscreen into an sRGB image (OpenGL 3.3 core).
#pragma once

#include <memory>

#include "render/gl/context.h"
#include "render/image/image.h"
#include "render/scene/draw_list.h"

namespace drape::render {

struct RenderSettings {
  int width = 1280, height = 720;  ///< pixels, 1..16384
  int msaa = 4;                    ///< samples per pixel: 1, 2 or 4 (llvmpipe's maximum)
  bool shadows = true;             ///< shadow map for the light with casts_shadow
  int shadow_map_px = 2048;        ///< shadow map edge, pixels
  /// Where a planar backdrop is in open view (nothing occludes or shadows it there), the
  /// occlusion is not estimated and the backdrop takes its one lit colour (RenderStats).
  /// false: every pass over the whole picture, for comparisons; the picture is the same.
  bool open_view_shortcut = true;
};

/// Where the last picture's passes ran (Renderer::last_stats), in pixels: what the parts of
/// the picture in open view (a planar backdrop that nothing occludes or shadows there) saved.
struct RenderStats {
  long long picture_px = 0;        ///< width x height
  long long backdrop_lit_px = 0;   ///< the one-sample backdrop pass's lit pixels (0: no such pass); the rest took its one colour
  long long occlusion_px = 0;      ///< occlusion pixels estimated (of occlusion_total_px; 0: no occlusion)
  long long occlusion_total_px = 0;
};

/// Owns a context, its shaders and framebuffers. Per picture: a depth pass from the
/// shadow-casting light, a lit pass whose linear colour GL encodes into a multisampled
/// 8-bit sRGB target (GL_FRAMEBUFFER_SRGB), a resolve that averages the samples in
/// linear light, and a read-back, top row first.
class Renderer {
 public:
  /// Creates the context (OSMesa) and the GL objects. Throws RenderError.
  explicit Renderer(const RenderSettings& settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws the list. Meshes without normals get smooth normals. Throws RenderError on
  /// a GL failure and std::invalid_argument on an inconsistent list.
  Image render(const DrawList& list);

  const RenderSettings& settings() const { return settings_; }
  const RenderStats& last_stats() const { return stats_; }
  std::string context_description() const { return context_->description(); }

 private:
  struct Gl;
  RenderSettings settings_;
  RenderStats stats_;
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<Gl> gl_;
};

}  // namespace drape::render
