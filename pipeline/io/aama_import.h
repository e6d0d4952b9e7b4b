// Cutting patterns from garment CAD: DXF-AAMA and ASTM D6673 files (every piece of a
// style, one BLOCK each, placed by INSERT), read into pieces with their cut and sew
// lines, turn points, notches, grain and mirror lines, and each piece's outline with its
// edges numbered between turn points (docs/files.md: "AAMA/ASTM pattern files").
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "sim/pattern/outline.h"

namespace drape {

/// A notch (layer 4, or an ASTM notch type on layers 80-87): where it sits, m, and its
/// angle (group 50), degrees.
struct AamaNotch {
  Vec2 at_m = Vec2::Zero();
  Real angle_deg = 0;
  int layer = 4;
};

/// One piece (one size of it) as the file gives it, in metres in the file's frame (the
/// INSERT's position, rotation and scale applied), lines counter-clockwise, a half piece
/// (mirror line) unfolded.
struct AamaPiece {
  std::string block;        ///< the BLOCK's name
  std::string name;         ///< "Piece Name:" (the block's name when the file gives none)
  std::string size;         ///< "Size:" ("" when none)
  int quantity = 1;         ///< "Quantity:"
  std::string annotation, category, fabric;
  int line = 0;             ///< the BLOCK's line in the file
  std::vector<Vec2> cut_m;  ///< the cut line (layer 1; seam allowance included)
  std::vector<Vec2> sew_m;  ///< the sew line (layer 14); empty when the file has none
  std::vector<Vec2> turn_points_m;  ///< layer 2
  std::vector<AamaNotch> notches;
  std::optional<std::array<Vec2, 2>> grain_m;  ///< layer 7: the grain line's two ends
  bool unfolded = false;    ///< a mirror line (layer 6) was given and the piece unfolded about it
};

/// A style: its pieces and the text that describes it.
struct AamaStyle {
  std::string file;
  std::string style_name, sample_size;  ///< "Style Name:", "Sample Size:"
  std::string units;        ///< "Units:" as written ("METRIC", "ENGLISH"; "" when none)
  std::string version;      ///< an ASTM file's version line ("ASTM/D6673/..."; "" in AAMA files)
  Real unit_m = 0;          ///< one file unit, m
  std::vector<AamaPiece> pieces;
  std::vector<std::string> warnings;  ///< an implausible piece size for the unit
};

/// Reads every piece of the file. unit_m > 0 states the file's unit (a scene's `units`,
/// for exporters that write centimetres under METRIC); 0 takes it from the "Units:" text
/// (METRIC: millimetres, ENGLISH: inches). Throws std::runtime_error naming the file, the
/// block and the entity (its handle and line) for: no unit, an unknown unit, a cut or sew
/// chain that does not close, a piece without a boundary or with two, a mirror line that
/// is not an edge of the piece, no pieces.
AamaStyle read_aama(const std::string& path, Real unit_m = 0);

/// Whether a DXF file is a pattern file of pieces (has a BLOCK with an entity on layer 1
/// and a "Piece Name:" text) rather than a drawing of one outline.
bool is_aama_file(const std::string& path);

/// A piece's outline for a panel: its points counter-clockwise, its edges numbered 1..n
/// between turn points, and its notches numbered 1..m as inserted points.
struct AamaOutline {
  std::vector<Vec2> points;     ///< m
  std::vector<Index> corners;   ///< the turn points' indices; edge k runs from corners[k-1] to corners[k mod n]
  std::vector<Index> notches;   ///< notch k's index (k from 1: notches[k-1])
  bool sew = false;             ///< the sew line (false: the cut line)
  bool corners_by_angle = false;  ///< the file has no turn points: corners where the outline turns by 20 degrees or more
};

/// The outline of a piece's sew line (sew_line true; the piece must have one) or cut line.
/// Turn points become the corners (on the sew line: its point nearest each turn point),
/// edge 1 starting at the lowest corner (the leftmost of the lowest, 0.1 mm apart), so
/// the numbering does not depend on where the file's polyline starts or how it winds.
/// Notches are projected onto the outline and inserted as points, numbered from edge 1's
/// start. Throws std::runtime_error naming the piece for fewer than 2 corners, a turn point
/// not on the cut line (1 mm) or a sew line asked of a piece without one.
AamaOutline aama_outline(const AamaPiece& piece, bool sew_line);

/// Each edge's length, m (edge k: [k-1]).
std::vector<Real> aama_edge_lengths(const AamaOutline& o);

/// `text` in lower case (ASCII): piece names, sizes and text keys match in any case.
std::string aama_lower(std::string text);

/// A piece drawn as SVG (mm, y up as in the file): the cut line, the sew line, the
/// outline's edge numbers, notches and grain line.
std::string aama_piece_svg(const AamaPiece& piece, const AamaOutline& o);

}  // namespace drape
