#include "sim/pattern/outline.h"
#include "sim/core/det_math.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <cmath>
#include <cstdio>
#include <set>

namespace drape {

namespace {
// a number for a message, to 6 significant digits
std::string short_number(Real x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

Real cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// whether the closed segments p1-p2 and q1-q2 share a point
bool segments_touch(const Vec2& p1, const Vec2& p2, const Vec2& q1, const Vec2& q2) {
  const Real d1 = cross2(q2 - q1, p1 - q1), d2 = cross2(q2 - q1, p2 - q1);
  const Real d3 = cross2(p2 - p1, q1 - p1), d4 = cross2(p2 - p1, q2 - p1);
  const Real scale = std::max({(p2 - p1).squaredNorm(), (q2 - q1).squaredNorm(), Real(1e-300)});
  const Real eps = 1e-12 * scale;
  if (((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps)))
    return true;
  // collinear or touching cases: an end of one on the other
  auto on = [&](const Vec2& a, const Vec2& b, const Vec2& x, Real d) {
    return std::abs(d) <= eps && x.x() >= std::min(a.x(), b.x()) - 1e-12 && x.x() <= std::max(a.x(), b.x()) + 1e-12 &&
           x.y() >= std::min(a.y(), b.y()) - 1e-12 && x.y() <= std::max(a.y(), b.y()) + 1e-12;
  };
  return on(q1, q2, p1, d1) || on(q1, q2, p2, d2) || on(p1, p2, q1, d3) || on(p1, p2, q2, d4);
}

[[noreturn]] void fail(const Outline& o, const std::string& what) {
  throw PatternError("panel '" + o.panel + "': " + what);
}

}  // namespace

Real Outline::signed_area_m2() const {
  Real a = 0;
  for (Index i = 0; i < size(); ++i) a += cross2(points[size_t(i)], points[size_t((i + 1) % size())]);
  return a / 2;
}

Real Outline::perimeter_m() const {
  Real l = 0;
  for (Index i = 0; i < size(); ++i) l += (points[size_t((i + 1) % size())] - points[size_t(i)]).norm();
  return l;
}

const OutlineEdge& Outline::edge(const std::string& name) const {
  for (const OutlineEdge& e : edges)
    if (e.name == name) return e;
  std::string known;
  for (const OutlineEdge& e : edges) known += (known.empty() ? "" : ", ") + e.name;
  fail(*this, "no edge named '" + name + "' (its edges: " + (known.empty() ? "none" : known) + ")");
}

std::vector<Vec2> Outline::edge_points(const OutlineEdge& e) const {
  std::vector<Vec2> out;
  for (Index i = e.from;; i = (i + 1) % size()) {
    out.push_back(points[size_t(i)]);
    if (i == e.to) break;
  }
  return out;
}

bool Outline::contains(const Vec2& x) const {
  bool in = false;
  for (Index i = 0, j = size() - 1; i < size(); j = i++) {
    const Vec2 &a = points[size_t(i)], &b = points[size_t(j)];
    if ((a.y() > x.y()) != (b.y() > x.y()) && x.x() < (b.x() - a.x()) * (x.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

bool validate_outline(Outline& o) {
  if (o.points.size() >= 2 && (o.points.back() - o.points.front()).norm() <= 1e-12) o.points.pop_back();
  if (o.size() < 3) fail(o, "an outline needs at least 3 points, got " + std::to_string(o.size()));
  for (Index i = 0; i < o.size(); ++i) {
    const Vec2& p = o.points[size_t(i)];
    if (!p.allFinite()) fail(o, "point " + std::to_string(i) + " is not a finite number");
    if ((o.points[size_t((i + 1) % o.size())] - p).norm() <= 1e-9)
      fail(o, "points " + std::to_string(i) + " and " + std::to_string((i + 1) % o.size()) + " coincide");
  }
  const Real area = o.signed_area_m2();
  if (std::abs(area) <= 1e-12 * std::max<Real>(o.perimeter_m() * o.perimeter_m(), 1e-300))
    fail(o, "the outline has zero area");
  const Index n = o.size();
  for (Index i = 0; i < n; ++i)
    for (Index j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // adjacent sides share a corner
      if (segments_touch(o.points[size_t(i)], o.points[size_t((i + 1) % n)], o.points[size_t(j)],
                         o.points[size_t((j + 1) % n)]))
        fail(o, "the outline intersects itself: side " + std::to_string(i) + "-" + std::to_string((i + 1) % n) +
                    " meets side " + std::to_string(j) + "-" + std::to_string((j + 1) % n));
    }
  std::set<std::string> names;
  for (const OutlineEdge& e : o.edges) {
    if (e.name.empty()) fail(o, "an edge has an empty name");
    if (!names.insert(e.name).second) fail(o, "edge '" + e.name + "' is named twice");
    if (e.from < 0 || e.from >= n || e.to < 0 || e.to >= n)
      fail(o, "edge '" + e.name + "' runs from point " + std::to_string(e.from) + " to " + std::to_string(e.to) +
                  ", but the outline has points 0 to " + std::to_string(n - 1));
    if (e.from == e.to) fail(o, "edge '" + e.name + "' starts and ends at point " + std::to_string(e.from));
  }
  if (area < 0) {  // clockwise: reverse, an edge a..b becomes r(b)..r(a)
    std::reverse(o.points.begin() + 1, o.points.end());
    auto r = [n](Index i) { return (n - i) % n; };
    for (OutlineEdge& e : o.edges) e = {e.name, r(e.to), r(e.from), e.label};
    return true;
  }
  return false;
}

namespace {
// depth: halvings so far; at kMaxCurvePieces' depth (2^14 pieces) the curve is refused
void flatten_cubic_at(const Vec2& p0, const Vec2& c1, const Vec2& c2, const Vec2& p3, Real tol, int depth,
                      std::vector<Vec2>& out) {
  // flat when both controls lie within the tolerance of the chord
  const Vec2 d = p3 - p0;
  const Real len = d.norm();
  const Real e1 = len > 0 ? std::abs(cross2(d, c1 - p0)) / len : (c1 - p0).norm();
  const Real e2 = len > 0 ? std::abs(cross2(d, c2 - p0)) / len : (c2 - p0).norm();
  if (std::max(e1, e2) <= tol) {
    out.push_back(p3);
    return;
  }
  if (!std::isfinite(e1) || !std::isfinite(e2) || (1 << depth) >= kMaxCurvePieces)
    throw std::runtime_error("a cubic curve needs more than " + std::to_string(kMaxCurvePieces) +
                             " pieces to stay within the flattening tolerance of " + short_number(tol) +
                             " m: a larger tolerance, or control points nearer the curve");
  // de Casteljau at t = 1/2
  const Vec2 a = (p0 + c1) / 2, b = (c1 + c2) / 2, c = (c2 + p3) / 2;
  const Vec2 ab = (a + b) / 2, bc = (b + c) / 2, m = (ab + bc) / 2;
  flatten_cubic_at(p0, a, ab, m, tol, depth + 1, out);
  flatten_cubic_at(m, bc, c, p3, tol, depth + 1, out);
}
}  // namespace

void flatten_cubic(const Vec2& p0, const Vec2& c1, const Vec2& c2, const Vec2& p3, Real tol, std::vector<Vec2>& out) {
  flatten_cubic_at(p0, c1, c2, p3, tol, 0, out);
}

void flatten_arc(const Vec2& p0, const Vec2& p1, Real bulge, Real tol, std::vector<Vec2>& out) {
  const Real chord = (p1 - p0).norm();
  if (std::abs(bulge) < 1e-12 || chord == 0) {
    out.push_back(p1);
    return;
  }
  const Real theta = 4 * det::atan(bulge);  // included angle, signed
  const Real radius = chord / (2 * det::sin(std::abs(theta) / 2));
  // centre: from the chord's midpoint along its normal
  const Vec2 mid = (p0 + p1) / 2, dir = (p1 - p0) / chord;
  const Vec2 normal(-dir.y(), dir.x());
  const Real h = radius * det::cos(std::abs(theta) / 2);
  // (to the left of the chord for a counter-clockwise arc; h < 0 past a half circle)
  const Vec2 centre = mid + (bulge > 0 ? 1 : -1) * h * normal;
  // pieces whose sagitta r (1 - cos(phi/2)) stays within the tolerance
  const Real phi_max = 2 * det::acos(std::clamp(1 - tol / radius, Real(-1), Real(1)));
  const Real wanted = std::ceil(std::abs(theta) / std::max(phi_max, Real(1e-6)));
  if (!std::isfinite(radius) || !(wanted <= kMaxCurvePieces))
    throw std::runtime_error("an arc of bulge " + short_number(bulge) + " needs more than " +
                             std::to_string(kMaxCurvePieces) + " pieces to stay within the flattening tolerance of " +
                             short_number(tol) + " m (its radius is " + short_number(radius) +
                             " m): a bulge nearer 0..1 (a half circle), or a larger tolerance");
  const int pieces = std::max(1, static_cast<int>(wanted));
  const Real a0 = det::atan2(p0.y() - centre.y(), p0.x() - centre.x());
  for (int k = 1; k < pieces; ++k) {
    const Real a = a0 + theta * Real(k) / Real(pieces);
    out.push_back(centre + radius * Vec2(det::cos(a), det::sin(a)));
  }
  out.push_back(p1);
}

Real polyline_length(const std::vector<Vec2>& p) {
  Real l = 0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

std::vector<Vec2> resample_by_arc_length(const std::vector<Vec2>& p, Index n) {
  std::vector<Vec2> out;
  const Real total = polyline_length(p);
  out.push_back(p.front());
  std::size_t seg = 1;
  Real walked = 0;  // arc length at the start of segment seg
  for (Index k = 1; k + 1 < n; ++k) {
    const Real target = total * Real(k) / Real(n - 1);
    while (seg + 1 < p.size() && walked + (p[seg] - p[seg - 1]).norm() < target) {
      walked += (p[seg] - p[seg - 1]).norm();
      ++seg;
    }
    const Real l = (p[seg] - p[seg - 1]).norm();
    const Real s = l > 0 ? std::clamp((target - walked) / l, Real(0), Real(1)) : 0;
    out.push_back(p[seg - 1] + s * (p[seg] - p[seg - 1]));
  }
  out.push_back(p.back());
  return out;
}

PolygonPoint closest_on_polygon(const std::vector<Vec2>& points, const Vec2& x) {
  PolygonPoint best;
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = points[i];
    const Vec2 d = points[(i + 1) % n] - a;
    const Real len2 = d.squaredNorm();
    const Real t = len2 > 0 ? std::clamp((x - a).dot(d) / len2, Real(0), Real(1)) : Real(0);
    const Vec2 p = a + t * d;
    const Real dist = (x - p).norm();
    if (dist < best.distance) best = {static_cast<Index>(i), t, p, dist};
  }
  return best;
}

}  // namespace drape
