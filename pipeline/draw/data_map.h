// Data maps of a cached frame: per-vertex stretch (over the rest layout the cache's
// texture coordinates hold) and distance to the body, and the cloth coloured by them.
#pragma once

#include <string>
#include <vector>

#include "pipeline/cache/obj_cache.h"
#include "pipeline/scene/scene.h"
#include "render/scene/draw_list.h"

namespace drape {

/// What a map shows: stretch in % over rest (the largest principal stretch, or along the
/// weft or the warp), or the distance to the nearest body surface in mm.
enum class MapKind { stretch, stretch_weft, stretch_warp, distance };

/// "stretch", "stretch_weft", "stretch_warp", "distance".
inline std::vector<std::string> map_kind_names() { return {"stretch", "stretch_weft", "stretch_warp", "distance"}; }

/// The kind of a name from map_kind_names(); throws std::invalid_argument otherwise.
MapKind map_kind(const std::string& name);

/// The legend's title: "STRETCH %", "WEFT STRETCH %", "WARP STRETCH %", "DISTANCE MM".
std::string map_title(MapKind kind);

/// The scale's top when none is asked for: 5 % for stretch, 50 mm for distance.
double default_map_max(MapKind kind);

/// Per-vertex values of the map on `frame` at time t_s. Stretch: each triangle's
/// deformation gradient F from its rest triangle (uv, m) to its positions; the largest
/// singular value of F minus 1 (stretch), or |F d| - 1 along the weft d = (cos g, sin g)
/// and the warp (-sin g, cos g) of the pattern, g the panel's (or sheet's) grain angle
/// (stretch_weft, stretch_warp); vertices take the area-weighted mean of their
/// triangles, in %. Distance: to the nearest surface of the scene's spheres and mesh or
/// dress-form bodies (posed or blended at t_s), in mm, capped at `cap_mm`; planes (the
/// floor) count only in a scene with no other collider. Throws std::invalid_argument when
/// the frame has no texture coordinates (stretch) or the scene no collider (distance).
std::vector<double> map_values(const SceneDesc& scene, const MeshFrame& frame, MapKind kind, double t_s,
                               double cap_mm = 1e9);

/// Linear vertex colours (3 per vertex) for values on the scale [lo, hi]
/// (render::map_color_srgb, decoded from sRGB).
std::vector<float> map_colors_linear(const std::vector<double>& values, double lo, double hi);

}  // namespace drape
