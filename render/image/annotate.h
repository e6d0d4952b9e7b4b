// Data maps drawn over rendered images: the colour scale of a map (strain, distance to
// the body) and its legend, lettered with plot.h's 5 x 7 font.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "render/image/image.h"
#include "render/image/vec3f.h"

namespace drape::render {

/// The map colour scale: t in [0, 1] (clamped) to sRGB, dark blue -> blue -> cyan ->
/// green -> yellow -> red, piecewise linear between those six stops (a rainbow-like scale
/// as garment CAD strain maps use; each stop is a distinct hue, so values read back).
Vec3f map_color_srgb(float t);

/// The legend of a map: a vertical colour bar with ticks and labels at min, max and three
/// values between, `title` above it (for example "STRETCH %" or "DISTANCE MM"), on a
/// translucent dark panel. Labels print with `decimals` digits after the point. It goes
/// where legend_position() says.
void draw_legend(Image& image, const std::string& title, float min_value, float max_value, int decimals,
                 const std::vector<std::uint8_t>& covered = {});

/// The legend panel's top-left corner: at the middle of the right edge unless `covered`
/// (width x height, row-major, nonzero where the picture shows what the legend must not
/// hide: the cloth) has pixels under it there; then the first of the top and bottom of
/// the right edge and the middle, top and bottom of the left edge that covers none, or
/// the one that covers fewest. Without a mask (empty): the middle of the right edge.
std::array<int, 2> legend_position(int width, int height, const std::string& title, float min_value,
                                   float max_value, int decimals, const std::vector<std::uint8_t>& covered = {});

}  // namespace drape::render
