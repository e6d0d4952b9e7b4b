// Tangent-space normal maps of woven cloth, made from a height field of the threads, for
// a cloth material's normal_map (tiled on the pattern's metre uvs).
#pragma once

#include "render/image/image.h"

namespace drape::render {

/// plain: each thread over one, under one (shirting, silk, poplin); twill: over two, under
/// two, shifted by one from thread to thread (the diagonal wale of denim, gabardine).
enum class Weave { plain, twill };

/// A size x size tile (size 8..1024) of the weave's normals, RGB = n * 0.5 + 0.5 in linear
/// 8-bit (alpha 255), the weft along +u (the image's x), the warp along +v (its y, row 0
/// at v = 0). A tile holds 2 threads each way (plain) or 4 (twill). The height field: each
/// thread a half-round ridge across its width, lifted by 0.5 where it passes over the
/// crossing thread and lowered by 0.5 where it passes under (smoothstep between
/// crossings), the higher thread showing; its normals from central differences with wrap
/// (the tile repeats without a seam), `depth` the field's height in units of the tile's side.
Image weave_normal_map(Weave weave, int size = 128, float depth = 0.03f);

}  // namespace drape::render
