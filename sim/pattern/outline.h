// Outline: a cutting-pattern panel's closed boundary in the pattern's plane (metres),
// with named edges, validated.
#pragma once

#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "sim/core/types.h"

namespace drape {

using Vec2 = Eigen::Matrix<Real, 2, 1>;
using Matrix2X = Eigen::Matrix<Real, 2, Eigen::Dynamic>;

/// A bad outline or seam: the message names the panel and, where it applies, the edge.
class PatternError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A named stretch of the outline: the points from `from` to `to`, walking forward
/// (wrapping past the last point), in the order the outline's points are given.
struct OutlineEdge {
  OutlineEdge(std::string edge_name = "", Index first = 0, Index last = 0, std::string edge_label = "")
      : name(std::move(edge_name)), from(first), to(last), label(std::move(edge_label)) {}
  std::string name;
  Index from = 0, to = 0;
  std::string label;  ///< what the edge is for ("lower_interface": a waist), "" where none
};

/// A closed polygon (the last point joins the first) of at least 3 points, m.
struct Outline {
  std::string panel;                ///< the panel's name, for messages
  std::vector<Vec2> points;         ///< the corners of the polygon, m
  std::vector<OutlineEdge> edges;   ///< named edges (may leave parts of the outline unnamed)

  Index size() const { return static_cast<Index>(points.size()); }
  /// Twice the signed area is 2 * area(); positive when the points run counter-clockwise.
  Real signed_area_m2() const;
  /// Total length of the boundary, m.
  Real perimeter_m() const;
  /// The edge with this name; throws PatternError naming the panel and the edge when
  /// there is none.
  const OutlineEdge& edge(const std::string& name) const;
  /// The polyline of an edge, from its first to its last point.
  std::vector<Vec2> edge_points(const OutlineEdge& e) const;
  /// Whether x lies inside the polygon (even-odd rule; points on the boundary may go
  /// either way).
  bool contains(const Vec2& x) const;
};

/// Checks an outline and puts it counter-clockwise (reversing the points and remapping
/// the edges of a clockwise one). Throws PatternError naming the panel (and the edge)
/// for fewer than 3 points, repeated consecutive points, zero area, a self-intersecting
/// boundary (two non-adjacent sides that touch or cross), edges whose points are out
/// of range or which run from a point to itself, and duplicate edge names. A final
/// point equal to the first is dropped (a polygon written closed). Returns true when it
/// reversed the points (point i is then point (n - i) mod n).
bool validate_outline(Outline& outline);

/// Appends a cubic Bezier segment from p0 (already in `out`) through controls c1, c2 to
/// p3, flattened so that no point of the curve is farther than tolerance_m from the
/// polyline (subdivision until the control polygon is flat within the tolerance).
void flatten_cubic(const Vec2& p0, const Vec2& c1, const Vec2& c2, const Vec2& p3, Real tolerance_m,
                   std::vector<Vec2>& out);

/// Appends a circular arc from p0 (already in `out`) to p1 bulging by `bulge` (DXF's
/// convention: tan of a quarter of the included angle, positive counter-clockwise),
/// flattened to tolerance_m (the sagitta of each piece).
void flatten_arc(const Vec2& p0, const Vec2& p1, Real bulge, Real tolerance_m, std::vector<Vec2>& out);

/// The most pieces one curve may be flattened into; flatten_cubic() and flatten_arc()
/// throw std::runtime_error when the tolerance would need more (a tolerance far below
/// the curve's size, or an arc of near-infinite radius: bulge 1e300), rather than run
/// without bound.
constexpr int kMaxCurvePieces = 16384;

/// A polyline resampled to n >= 2 points at equal arc-length steps, ends kept.
std::vector<Vec2> resample_by_arc_length(const std::vector<Vec2>& polyline, Index n);

/// Length of a polyline, m.
Real polyline_length(const std::vector<Vec2>& polyline);

/// The point of the closed polygon `points` nearest x: the side it lies on (from point
/// `side` to the next), the fraction t (0..1) along it, the point and its distance (the
/// first side wins a tie; a side of no length is its start point).
struct PolygonPoint {
  Index side = 0;
  Real t = 0;
  Vec2 at = Vec2::Zero();
  Real distance = std::numeric_limits<Real>::infinity();
};
PolygonPoint closest_on_polygon(const std::vector<Vec2>& points, const Vec2& x);

}  // namespace drape
