// A garment's free edges drawn on its pattern's true outline: the grid clipped to an
// outline has steps where cells were dropped; for drawing only, each free boundary vertex
// moves to its panel outline's nearest point, in 3D through the local map from the rest
// layout to the cloth (the cache is unchanged). docs/rendering.md, "Clean garment edges".
#pragma once

#include <string>
#include <vector>

#include "pipeline/cache/obj_cache.h"
#include "sim/pattern/outline.h"

namespace drape {

/// A panel's outline in its rest layout (the cache's uvs), m, by the panel's group name.
struct PanelOutline {
  std::string panel;
  std::vector<Vec2> points;  ///< closed polygon
};

/// What snap_boundary_to_outlines() did.
struct OutlineSnap {
  Index moved = 0;       ///< vertices moved onto the outline
  Real largest_m = 0;    ///< the longest move in the rest layout, m
};

/// Moves each boundary vertex of each panel group of `frame` (a vertex on an edge of one
/// triangle of the group) that is on no seam polyline to the nearest point of that
/// panel's outline, when it lies between 1e-6 m and `max_m` from it in the rest layout:
/// its uv becomes that point and its position moves by J d, d the uv move and J the
/// uv-area-weighted mean over its triangles of each one's map from uv to position (exact
/// for a panel mapped affinely). positions (3N) and uvs (2N) are the draw mesh's, in the
/// frame's vertex order; groups without an outline are left as they are.
OutlineSnap snap_boundary_to_outlines(const MeshFrame& frame, const std::vector<PanelOutline>& outlines, Real max_m,
                                      std::vector<float>& positions, std::vector<float>& uvs);

}  // namespace drape
