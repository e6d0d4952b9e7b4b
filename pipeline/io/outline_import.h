// Panel outlines from pattern files: DXF polylines (LWPOLYLINE, POLYLINE; the seed's
// AutoCAD route) and SVG paths (what pattern tools export).
#pragma once

#include <string>
#include <vector>

#include "sim/pattern/outline.h"

namespace drape {

/// An outline as read: its corner points (the polyline's vertices, the path's segment
/// ends), in metres, and the points that flattening each side's curve put after each
/// corner (empty for straight sides).
struct ImportedOutline {
  std::vector<Vec2> points;
  std::vector<std::vector<Vec2>> inner;
};

/// Reads the first closed outline of a file by its extension: ".dxf" (the first
/// LWPOLYLINE or POLYLINE, on `layer` when not empty; bulges flattened as arcs) or
/// ".svg" (the first <path>, the one with id `layer` when not empty; commands M, L, H, V,
/// C, S, Q, T and Z in absolute and relative form, curves flattened; y turned to point
/// up). Coordinates times unit_m give metres. Throws std::runtime_error naming the file
/// for a missing file, no outline, an open polyline or path, or an unsupported command.
ImportedOutline import_outline(const std::string& path, Real unit_m, Real tolerance_m, const std::string& layer = "");

}  // namespace drape
