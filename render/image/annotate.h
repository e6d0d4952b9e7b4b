// Data maps drawn over rendered images: the colour scale of a map (strain, distance to
// the body) and its legend, lettered with plot.h's 5 x 7 font.
#pragma once

#include <string>

#include "render/image/image.h"
#include "render/image/vec3f.h"

namespace drape::render {

/// The map colour scale: t in [0, 1] (clamped) to sRGB, dark blue -> blue -> cyan ->
/// green -> yellow -> red, piecewise linear between those six stops (a rainbow-like scale
/// as garment CAD strain maps use; each stop is a distinct hue, so values read back).
Vec3f map_color_srgb(float t);

/// The legend of a map: a vertical colour bar at the image's right edge with ticks and
/// labels at min, max and three values between, `title` above it (for example
/// "STRETCH %" or "DISTANCE MM"), on a translucent dark panel. Labels print with
/// `decimals` digits after the point.
void draw_legend(Image& image, const std::string& title, float min_value, float max_value, int decimals);

}  // namespace drape::render
