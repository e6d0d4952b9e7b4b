// GarmentCode's pattern files (the `*_specification.json` of Korosteleva et al.'s
// GarmentCode and GarmentCodeData), read into the pattern drape sews: docs/garments.md,
// "GarmentCode patterns", has the format as drape reads it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sim/pattern/outline.h"
#include "sim/pattern/seam.h"

namespace drape {

/// One edge's curve, in metres: a cubic Bezier's two control points (GarmentCode's
/// quadratic curves as the cubic they equal) or a circular arc's bulge (DXF's: tan of a
/// quarter of the included angle, positive counter-clockwise, so the arc lies to the
/// right of the chord from its start to its end).
struct SourceCurve {
  Index after = 0;                  ///< the curve runs from corner `after` to the next
  std::vector<Vec2> controls_m;     ///< two points: a cubic; none: an arc
  Real bulge = 0;
};

/// A GarmentCode panel in metres: its corners in loop order (corner k starts edge k), the
/// curved edges, each edge's label ("" where none), where it is placed (world = R (x, y,
/// 0) + translation, R = Rz Ry Rx of rotation_deg).
struct SourcePanel {
  std::string name;
  int line = 0;                     ///< where the panel's key is in the file
  std::vector<Vec2> points_m;
  std::vector<SourceCurve> curves;
  std::vector<std::string> edge_labels;
  Vec3 translation_m = Vec3::Zero();
  Vec3 rotation_deg = Vec3::Zero();
};

/// A GarmentCode pattern: its panels (in its panel_order) and its stitches as seams
/// (edge k of a panel is named "e<k>"; a stitch's first side walks its edge forward and
/// its second backward, the start of one meeting the end of the other, or both forward
/// for "right_wrong"; every stitch may gather).
struct SourcePattern {
  std::string file;
  std::vector<SourcePanel> panels;
  std::vector<SeamSpec> seams;
};

/// Parses a GarmentCode specification. Throws SceneError naming the file, the line, the
/// key (the panel, edge or stitch) and what was expected: JSON that does not parse, a
/// missing panel, an edge index out of range, an edge loop that does not close, an edge in
/// two stitches, an unknown curvature type, an arc whose radius is below half its chord.
SourcePattern parse_garmentcode(const std::string& text, const std::string& file);

/// The file at `path` parsed as above; a missing or unreadable file is a SceneError too.
SourcePattern read_garmentcode_file(const std::string& path);

/// The name of edge k of a GarmentCode panel: "e<k>".
std::string garmentcode_edge_name(std::size_t k);

/// The pattern as drape's own pattern file (TOML): the same corners, curves, edges,
/// placements and seams, each panel with outer_side = "winding", numbers written to round
/// trip, so that it builds the same model as the JSON.
std::string pattern_toml(const SourcePattern& pattern);

}  // namespace drape
