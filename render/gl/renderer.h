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
  std::string context_description() const { return context_->description(); }

 private:
  struct Gl;
  RenderSettings settings_;
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<Gl> gl_;
};

}  // namespace drape::render
