#include "sim/pattern/panel_grid.h"
#include "sim/core/det_math.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace drape {

namespace {

Real cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

[[noreturn]] void fail(const std::string& panel, const std::string& what) {
  throw PatternError("panel '" + panel + "': " + what);
}

// the point of the outline closest to x: its arc length from point 0, and the distance
struct OutlinePoint {
  Real sigma = 0, distance = std::numeric_limits<Real>::infinity();
  Vec2 at = Vec2::Zero();
};

OutlinePoint closest_on_outline(const Outline& o, const std::vector<Real>& cum, const Vec2& x) {
  const PolygonPoint p = closest_on_polygon(o.points, x);
  const Vec2 side = o.points[size_t((p.side + 1) % o.size())] - o.points[size_t(p.side)];
  return {cum[size_t(p.side)] + p.t * side.norm(), p.distance, p.at};
}

// arc length of each outline point from point 0 (cum[n] = perimeter)
std::vector<Real> cumulative_lengths(const Outline& o) {
  std::vector<Real> cum(size_t(o.size()) + 1, 0);
  for (Index i = 0; i < o.size(); ++i)
    cum[size_t(i) + 1] = cum[size_t(i)] + (o.points[size_t((i + 1) % o.size())] - o.points[size_t(i)]).norm();
  return cum;
}

// the named edges of the outline on the grid: every present node on the outline (within
// tol of it) whose arc position falls in the edge's range
void assign_edges(const Outline& o, PanelGrid& g, Real tol) {
  const std::vector<Real> cum = cumulative_lengths(o);
  const Real perimeter = cum.back();
  std::vector<Index> on;
  std::vector<Real> sigma;
  for (Index k = 0; k < g.count_u * g.count_v; ++k) {
    if (!g.present[size_t(k)]) continue;
    const OutlinePoint p = closest_on_outline(o, cum, g.uv_m.col(k));
    if (p.distance > tol) continue;
    on.push_back(k);
    sigma.push_back(p.sigma);
  }
  for (const OutlineEdge& e : o.edges) {
    GridEdge ge;
    ge.name = e.name;
    const Real start = cum[size_t(e.from)];
    ge.length_m = std::fmod(cum[size_t(e.to)] - start + perimeter, perimeter);
    std::vector<std::pair<Real, Index>> found;
    for (std::size_t q = 0; q < on.size(); ++q) {
      Real rel = std::fmod(sigma[q] - start + perimeter, perimeter);
      if (rel > perimeter - tol) rel -= perimeter;  // just before the start: the start
      if (rel >= -tol && rel <= ge.length_m + tol) found.emplace_back(std::clamp(rel, Real(0), ge.length_m), on[q]);
    }
    std::sort(found.begin(), found.end());
    for (const auto& [s, k] : found) {
      ge.nodes.push_back(k);
      ge.s.push_back(s);
    }
    if (ge.nodes.size() < 2)
      fail(o.panel, "edge '" + e.name + "' has " + std::to_string(ge.nodes.size()) +
                        " grid node(s) on it; make the grid finer or the edge longer");
    g.edges.push_back(std::move(ge));
  }
}

// the smallest of the signed areas of cell (i, j)'s triangles: the two the mesh uses
// ((i,j)-(i+1,j)-(i+1,j+1), (i,j)-(i+1,j+1)-(i,j+1)) and, with both_diagonals, the two
// of the other diagonal as well
Real cell_least_area(const PanelGrid& g, Index i, Index j, bool both_diagonals) {
  const Vec2 a = g.uv_m.col(g.lattice(i, j)), b = g.uv_m.col(g.lattice(i + 1, j)), c = g.uv_m.col(g.lattice(i + 1, j + 1)),
             d = g.uv_m.col(g.lattice(i, j + 1));
  Real least = std::min(cross2(b - a, c - a), cross2(c - a, d - a)) / 2;
  if (both_diagonals) least = std::min({least, cross2(b - a, d - a) / 2, cross2(c - b, d - b) / 2});
  return least;
}

}  // namespace

bool PanelGrid::cell_present(Index i, Index j) const {
  if (i < 0 || j < 0 || i + 1 >= count_u || j + 1 >= count_v) return false;
  if (!cut.empty() && cut[size_t(i + (count_u - 1) * j)]) return false;
  return present[size_t(lattice(i, j))] && present[size_t(lattice(i + 1, j))] && present[size_t(lattice(i + 1, j + 1))] &&
         present[size_t(lattice(i, j + 1))];
}

Index PanelGrid::num_nodes() const {
  return static_cast<Index>(std::count(present.begin(), present.end(), std::uint8_t(1)));
}

const GridEdge& PanelGrid::edge(const std::string& panel, const std::string& name) const {
  for (const GridEdge& e : edges)
    if (e.name == name) return e;
  fail(panel, "no edge named '" + name + "'");
}

Real smallest_cell_triangle_area(const PanelGrid& g) {
  Real least = std::numeric_limits<Real>::infinity();
  for (Index j = 0; j + 1 < g.count_v; ++j)
    for (Index i = 0; i + 1 < g.count_u; ++i)
      if (g.cell_present(i, j)) least = std::min(least, cell_least_area(g, i, j, false));
  return least;
}

namespace {

// the candidates nearest the corners of the outline's box in the grain's frame
Corners nearest_box_corners(const Outline& o, Real grain, const std::vector<Index>& candidates) {
  // in the grain's frame: x along the weft
  const Real c = det::cos(-grain), s = det::sin(-grain);
  std::vector<Vec2> q;
  Eigen::AlignedBox<Real, 2> box;
  for (const Vec2& p : o.points) {
    q.emplace_back(c * p.x() - s * p.y(), s * p.x() + c * p.y());
    box.extend(q.back());
  }
  const Vec2 targets[4] = {box.min(), Vec2(box.max().x(), box.min().y()), box.max(), Vec2(box.min().x(), box.max().y())};
  Corners out{};
  for (int k = 0; k < 4; ++k) {
    Real best = std::numeric_limits<Real>::infinity();
    for (Index i : candidates) {
      const Real d = (q[size_t(i)] - targets[k]).squaredNorm();
      if (d < best) {
        best = d;
        out[size_t(k)] = i;
      }
    }
  }
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
      if (out[size_t(a)] == out[size_t(b)])
        fail(o.panel, "cannot choose four distinct corners automatically (point " + std::to_string(out[size_t(a)]) +
                          " is nearest two corners of the bounding box); give corners");
  return out;
}

}  // namespace

Corners automatic_corners(const Outline& o, Real grain) {
  std::vector<Index> all(size_t(o.size()));
  for (Index i = 0; i < o.size(); ++i) all[size_t(i)] = i;
  return nearest_box_corners(o, grain, all);
}

ChosenCorners choose_corners(const Outline& o, Real grain, const GridResolution& res, int smoothing) {
  const Corners box = automatic_corners(o, grain);
  try {
    return {box, false, coons_grid(o, box, res, smoothing)};
  } catch (const PatternError& first) {
    std::vector<Index> ends;
    for (const OutlineEdge& e : o.edges)
      if (std::find(ends.begin(), ends.end(), e.from) == ends.end()) ends.push_back(e.from);
    if (ends.size() < 4) throw;
    Corners at_ends{};
    try {
      at_ends = nearest_box_corners(o, grain, ends);
    } catch (const PatternError&) {
      throw first;
    }
    try {
      // coons_grid also refuses corners out of counter-clockwise order
      return {at_ends, true, coons_grid(o, at_ends, res, smoothing)};
    } catch (const PatternError& second) {
      const std::string a = first.what(), b = second.what();
      const bool fold = a.find("folds over") != std::string::npos;
      throw PatternError(a + (a != b ? "; on the edge ends nearest the box's corners: " + b
                              : fold ? "; the edge ends nearest the box's corners fold it at the same cell"
                                     : "; the same on the edge ends nearest the box's corners"));
    }
  }
}

namespace {

// The tips of an outline's narrow V notches (a dart cut into an edge): points where the
// outline turns back on itself by more than 150 degrees into the panel, i.e. whose two
// edges meet at under 30 degrees with the panel outside that angle
std::vector<Index> notch_tips(const Outline& o) {
  std::vector<Index> tips;
  const Index n = o.size();
  const Real turn = o.signed_area_m2() >= 0 ? 1 : -1;
  for (Index i = 0; i < n; ++i) {
    const Vec2 p = o.points[size_t((i + n - 1) % n)], q = o.points[size_t(i)], r = o.points[size_t((i + 1) % n)];
    const Vec2 a = p - q, b = r - q;
    if (!(a.norm() > 0 && b.norm() > 0)) continue;
    const Real angle = std::acos(std::clamp(a.dot(b) / (a.norm() * b.norm()), Real(-1), Real(1)));
    if (turn * cross2(q - p, r - q) < 0 && angle < M_PI / 6) tips.push_back(i);
  }
  return tips;
}

// The chain of outline points from a to b (forward; from b back to a when `backwards`)
// resampled to n points: at equal arc-length steps within each stretch between the ends
// of named edges that lie inside the chain (where one seam ends and the next begins), so
// that every such point is a node; the stretches share the n - 1 steps in proportion to
// their lengths (largest remainders), at least one each. Equal steps over the whole chain
// where it has no such point, n - 1 is smaller than the number of stretches, or not `keep`.
std::vector<Vec2> resample_keeping_edge_ends(const Outline& o, Index a, Index b, Index n, bool backwards, bool keep) {
  std::vector<Vec2> chain = o.edge_points({"", a, b});
  std::vector<char> edge_end(chain.size(), 0);
  for (std::size_t j = 1; keep && j + 1 < chain.size(); ++j) {
    const Index at = (a + Index(j)) % o.size();
    for (const OutlineEdge& e : o.edges) edge_end[j] = edge_end[j] || e.from == at || e.to == at;
  }
  if (backwards) {
    std::reverse(chain.begin(), chain.end());
    std::reverse(edge_end.begin(), edge_end.end());
  }
  std::vector<std::size_t> cuts{0};
  for (std::size_t j = 1; j + 1 < chain.size(); ++j)
    if (edge_end[j]) cuts.push_back(j);
  cuts.push_back(chain.size() - 1);
  const std::size_t pieces = cuts.size() - 1;
  if (pieces == 1 || Index(pieces) > n - 1) return resample_by_arc_length(chain, n);
  std::vector<std::vector<Vec2>> stretch(pieces);
  std::vector<Real> length(pieces);
  Real total = 0;
  for (std::size_t q = 0; q < pieces; ++q) {
    stretch[q].assign(chain.begin() + std::ptrdiff_t(cuts[q]), chain.begin() + std::ptrdiff_t(cuts[q + 1]) + 1);
    total += length[q] = polyline_length(stretch[q]);
  }
  // one step each, the spare ones by the lengths' shares and their largest remainders
  const Index spare = n - 1 - Index(pieces);
  std::vector<Index> steps(pieces, 1);
  std::vector<std::pair<Real, std::size_t>> remainder;
  Index given = 0;
  for (std::size_t q = 0; q < pieces; ++q) {
    const Real share = Real(spare) * length[q] / total;
    const Index whole = static_cast<Index>(std::floor(share));
    steps[q] += whole;
    given += whole;
    remainder.emplace_back(-(share - Real(whole)), q);
  }
  std::sort(remainder.begin(), remainder.end());
  for (Index k = 0; k < spare - given; ++k) ++steps[remainder[size_t(k)].second];
  std::vector<Vec2> out;
  for (std::size_t q = 0; q < pieces; ++q) {
    const std::vector<Vec2> r = resample_by_arc_length(stretch[q], steps[q] + 1);
    out.insert(out.end(), r.begin() + (q == 0 ? 0 : 1), r.end());
  }
  return out;
}

PanelGrid coons_grid_resampled(const Outline& o, const Corners& k, const GridResolution& res, int smoothing,
                               bool keep_edge_ends);

}  // namespace

PanelGrid coons_grid(const Outline& o, const Corners& k, const GridResolution& res, int smoothing) {
  try {
    return coons_grid_resampled(o, k, res, smoothing, true);
  } catch (const PatternError&) {
    // the grid with every chain at equal steps, which may not fold where the one with the
    // edge ends kept does (or fails as it did: then its message)
    PanelGrid g = coons_grid_resampled(o, k, res, smoothing, false);
    g.edge_ends_dropped = true;
    return g;
  }
}

namespace {

PanelGrid coons_grid_resampled(const Outline& o, const Corners& k, const GridResolution& res, int smoothing,
                               bool keep_edge_ends) {
  // an outline with V notches (darts): the grid on the outline with their tips left out
  // (each V bridged by its chord), then clipped to the true outline like a uniform grid,
  // which cuts the V out again (clip_to_outline)
  if (const std::vector<Index> tips = notch_tips(o); !tips.empty()) {
    Outline filled;
    filled.panel = o.panel;
    std::vector<Index> index_in_filled(size_t(o.size()), -1);
    for (Index i = 0; i < o.size(); ++i)
      if (std::find(tips.begin(), tips.end(), i) == tips.end()) {
        index_in_filled[size_t(i)] = static_cast<Index>(filled.points.size());
        filled.points.push_back(o.points[size_t(i)]);
      }
    Corners fk{};
    for (int c = 0; c < 4; ++c) {
      if (k[size_t(c)] < 0 || k[size_t(c)] >= o.size()) break;  // the check below names it
      fk[size_t(c)] = index_in_filled[size_t(k[size_t(c)])];
      if (fk[size_t(c)] < 0)
        fail(o.panel, "corner point " + std::to_string(k[size_t(c)]) + " is the tip of a notch (a dart); choose another");
    }
    if (std::all_of(k.begin(), k.end(), [&](Index c) { return c >= 0 && c < o.size(); })) {
      PanelGrid g = coons_grid_resampled(filled, fk, res, smoothing, keep_edge_ends);
      // the spacing the clip works to: the given one, or the grid's mean cell side
      const Real h = res.count_u > 0 || res.count_v > 0
                         ? std::sqrt(filled.signed_area_m2() / Real((g.count_u - 1) * (g.count_v - 1)))
                         : res.spacing_m;
      clip_to_outline(g, o, h);
      return g;
    }
  }
  const Index n = o.size();
  for (Index c : k)
    if (c < 0 || c >= n)
      fail(o.panel, "corner point " + std::to_string(c) + " is not on the outline (points 0 to " + std::to_string(n - 1) + ")");
  auto forward = [n](Index a, Index b) { return (b - a + n) % n; };
  const Index total = forward(k[0], k[1]) + forward(k[1], k[2]) + forward(k[2], k[3]) + forward(k[3], k[0]);
  if (total != n || forward(k[0], k[1]) == 0 || forward(k[1], k[2]) == 0 || forward(k[2], k[3]) == 0 ||
      forward(k[3], k[0]) == 0)
    fail(o.panel, "corners must be four distinct outline points in counter-clockwise order "
                  "(bottom-left, bottom-right, top-right, top-left)");
  auto chain = [&](Index a, Index b) { return o.edge_points({"", a, b}); };
  // bottom and right run with the outline (counter-clockwise), top and left against it
  const std::vector<Vec2> bottom = chain(k[0], k[1]), right = chain(k[1], k[2]);
  std::vector<Vec2> top = chain(k[2], k[3]), left = chain(k[3], k[0]);
  std::reverse(top.begin(), top.end());   // k[3] -> k[2]
  std::reverse(left.begin(), left.end()); // k[0] -> k[3]
  PanelGrid g;
  auto count = [&](Index given, Real length) {
    if (given > 0) return given;
    return std::max<Index>(2, static_cast<Index>(std::lround(length / res.spacing_m)) + 1);
  };
  g.count_u = count(res.count_u, std::max(polyline_length(bottom), polyline_length(top)));
  g.count_v = count(res.count_v, std::max(polyline_length(left), polyline_length(right)));
  if (g.count_u < 2 || g.count_v < 2) fail(o.panel, "a grid needs at least 2 nodes along each side");
  // each chain resampled in the direction it runs in the grid
  const bool keep = keep_edge_ends;
  const std::vector<Vec2> B = resample_keeping_edge_ends(o, k[0], k[1], g.count_u, false, keep),
                          R = resample_keeping_edge_ends(o, k[1], k[2], g.count_v, false, keep),
                          T = resample_keeping_edge_ends(o, k[2], k[3], g.count_u, true, keep),  // k[3] -> k[2]
                          L = resample_keeping_edge_ends(o, k[3], k[0], g.count_v, true, keep);  // k[0] -> k[3]
  const Vec2 p00 = B.front(), p10 = B.back(), p01 = T.front(), p11 = T.back();
  g.uv_m.resize(2, g.count_u * g.count_v);
  g.present.assign(size_t(g.count_u * g.count_v), 1);
  for (Index j = 0; j < g.count_v; ++j)
    for (Index i = 0; i < g.count_u; ++i) {
      const Real u = Real(i) / Real(g.count_u - 1), v = Real(j) / Real(g.count_v - 1);
      g.uv_m.col(g.lattice(i, j)) = (1 - v) * B[size_t(i)] + v * T[size_t(i)] + (1 - u) * L[size_t(j)] + u * R[size_t(j)] -
                                    ((1 - u) * (1 - v) * p00 + u * (1 - v) * p10 + (1 - u) * v * p01 + u * v * p11);
    }
  // boundary rows and columns exactly on the chains (the formula gives them up to rounding)
  for (Index i = 0; i < g.count_u; ++i) {
    g.uv_m.col(g.lattice(i, 0)) = B[size_t(i)];
    g.uv_m.col(g.lattice(i, g.count_v - 1)) = T[size_t(i)];
  }
  for (Index j = 0; j < g.count_v; ++j) {
    g.uv_m.col(g.lattice(0, j)) = L[size_t(j)];
    g.uv_m.col(g.lattice(g.count_u - 1, j)) = R[size_t(j)];
  }
  for (int sweep = 0; sweep < smoothing; ++sweep) {
    const Matrix2X old = g.uv_m;
    for (Index j = 1; j + 1 < g.count_v; ++j)
      for (Index i = 1; i + 1 < g.count_u; ++i)
        g.uv_m.col(g.lattice(i, j)) = (old.col(g.lattice(i - 1, j)) + old.col(g.lattice(i + 1, j)) +
                                       old.col(g.lattice(i, j - 1)) + old.col(g.lattice(i, j + 1))) / 4;
  }
  for (Index j = 0; j + 1 < g.count_v; ++j)
    for (Index i = 0; i + 1 < g.count_u; ++i)
      if (const Real area = cell_least_area(g, i, j, false); !(area > 0))
        fail(o.panel, "the 4-boundary grid folds over at cell (" + std::to_string(i) + ", " + std::to_string(j) +
                          ") (a triangle of area " + std::to_string(area) +
                          " m^2): choose other corners, a uniform grid, or split the panel");
  assign_edges(o, g, 1e-9 * std::max<Real>(1, o.perimeter_m()));
  return g;
}

}  // namespace

PanelGrid uniform_grid(const Outline& o, Real h, Real grain) {
  if (!(h > 0)) fail(o.panel, "the grid spacing must be positive");
  const Real c = det::cos(grain), s = det::sin(grain);
  auto to_grain = [&](const Vec2& p) { return Vec2(c * p.x() + s * p.y(), -s * p.x() + c * p.y()); };
  auto from_grain = [&](const Vec2& q) { return Vec2(c * q.x() - s * q.y(), s * q.x() + c * q.y()); };
  Eigen::AlignedBox<Real, 2> box;
  for (const Vec2& p : o.points) box.extend(to_grain(p));
  PanelGrid g;
  g.count_u = static_cast<Index>(std::floor(box.sizes().x() / h + 1e-9)) + 2;
  g.count_v = static_cast<Index>(std::floor(box.sizes().y() / h + 1e-9)) + 2;
  const Index total = g.count_u * g.count_v;
  if (total > 50'000'000) fail(o.panel, "the grid spacing is too fine for the panel's size");
  g.uv_m.resize(2, total);
  for (Index j = 0; j < g.count_v; ++j)
    for (Index i = 0; i < g.count_u; ++i) g.uv_m.col(g.lattice(i, j)) = from_grain(box.min() + h * Vec2(Real(i), Real(j)));
  clip_to_outline(g, o, h);
  return g;
}

void clip_to_outline(PanelGrid& g, const Outline& o, Real h) {
  const Index total = g.count_u * g.count_v;
  const std::vector<Real> cum = cumulative_lengths(o);
  const Real tol = 1e-9 * std::max<Real>(1, o.perimeter_m());
  std::vector<std::uint8_t> inside(size_t(total), 0);
  for (Index k = 0; k < total; ++k)
    inside[size_t(k)] = o.contains(g.uv_m.col(k)) || closest_on_outline(o, cum, g.uv_m.col(k)).distance <= tol;
  // cells with a node inside; their outside nodes move onto the outline
  std::vector<std::uint8_t> touched(size_t(total), 0);
  for (Index j = 0; j + 1 < g.count_v; ++j)
    for (Index i = 0; i + 1 < g.count_u; ++i) {
      const Index a = g.lattice(i, j), b = a + 1, cc = a + 1 + g.count_u, d = a + g.count_u;
      if (inside[size_t(a)] || inside[size_t(b)] || inside[size_t(cc)] || inside[size_t(d)])
        touched[size_t(a)] = touched[size_t(b)] = touched[size_t(cc)] = touched[size_t(d)] = 1;
    }
  // each touched node's place on the outline (arc length from point 0) when it lies on
  // it, and whether it lies within a spacing of it (only cells with such a corner can
  // bridge a slit)
  std::vector<Real> sigma(size_t(total), -1);
  std::vector<std::uint8_t> near(size_t(total), 0);
  for (Index k = 0; k < total; ++k) {
    if (!touched[size_t(k)]) continue;
    const OutlinePoint p = closest_on_outline(o, cum, g.uv_m.col(k));
    if (!inside[size_t(k)]) {
      g.uv_m.col(k) = p.at;
      sigma[size_t(k)] = p.sigma;
    } else if (p.distance <= tol) {
      sigma[size_t(k)] = p.sigma;
    }
    near[size_t(k)] = p.distance < h;
  }
  const Real perimeter = cum.back();
  // a notch's tip (a dart's apex) is a node: the node nearest it, within three quarters
  // of a spacing, moves onto it, so that the V's two legs meet at a node of their own
  // instead of ending a cell short of the tip
  for (Index t : notch_tips(o)) {
    const Vec2 tip = o.points[size_t(t)];
    Index best = -1;
    Real best_d = 0.75 * h;
    for (Index k = 0; k < total; ++k) {
      if (!touched[size_t(k)]) continue;
      const Real d = (g.uv_m.col(k) - tip).norm();
      if (d < best_d) best = k, best_d = d;
    }
    if (best < 0) continue;
    g.uv_m.col(best) = tip;
    sigma[size_t(best)] = cum[size_t(t)];
    inside[size_t(best)] = 1;
  }
  // a segment between two nodes of a cell that strays outside the outline: some point of
  // it outside by more than a tenth of the spacing (across a dart's V)
  auto strays = [&](Index p, Index q) {
    const Vec2 x = g.uv_m.col(p), y = g.uv_m.col(q);
    for (int k = 1; k < 8; ++k) {
      const Vec2 z = x + (Real(k) / 8) * (y - x);
      if (!o.contains(z) && closest_on_outline(o, cum, z).distance > 0.1 * h) return true;
    }
    return false;
  };
  // ... or joins two points on the outline more than twice their distance apart along it,
  // with its midpoint outside (the two sides of a V narrower than that)
  auto splits = [&](Index p, Index q) {
    const Vec2 x = g.uv_m.col(p), y = g.uv_m.col(q);
    const Real chord = (y - x).norm();
    if (!(chord > tol) || sigma[size_t(p)] < 0 || sigma[size_t(q)] < 0 || o.contains((x + y) / 2)) return false;
    const Real along = std::abs(sigma[size_t(p)] - sigma[size_t(q)]);
    return std::min(along, perimeter - along) > 2 * chord;
  };
  auto segments = [&](Index i, Index j) {
    const Index a = g.lattice(i, j), b = a + 1, cc = a + 1 + g.count_u, d = a + g.count_u;
    return std::array<std::pair<Index, Index>, 6>{{{a, b}, {b, cc}, {cc, d}, {d, a}, {a, cc}, {b, d}}};
  };
  auto near_cell = [&](Index i, Index j) {
    const Index a = g.lattice(i, j), b = a + 1, cc = a + 1 + g.count_u, d = a + g.count_u;
    return near[size_t(a)] || near[size_t(b)] || near[size_t(cc)] || near[size_t(d)];
  };
  // where the lattice passes over a V with no node inside it (or one, moved onto the
  // nearer side), a cell's side strays across it from an inside node: such nodes move
  // onto the outline (their closest point, on their own side), so that each side of the
  // V has nodes of its own to be sewn
  std::vector<std::uint8_t> beside(size_t(total), 0);
  for (Index j = 0; j + 1 < g.count_v; ++j)
    for (Index i = 0; i + 1 < g.count_u; ++i) {
      if (!near_cell(i, j)) continue;
      for (const auto& [p, q] : segments(i, j))
        if (((inside[size_t(p)] && sigma[size_t(p)] < 0) || (inside[size_t(q)] && sigma[size_t(q)] < 0)) && strays(p, q))
          for (Index r : {p, q})
            if (inside[size_t(r)] && sigma[size_t(r)] < 0) beside[size_t(r)] = 1;
    }
  for (Index k = 0; k < total; ++k)
    if (beside[size_t(k)]) {
      const OutlinePoint p = closest_on_outline(o, cum, g.uv_m.col(k));
      g.uv_m.col(k) = p.at;
      sigma[size_t(k)] = p.sigma;
    }
  auto leaves = [&](Index p, Index q) { return strays(p, q) || splits(p, q); };
  auto bridges = [&](Index i, Index j) {
    if (!near_cell(i, j)) return false;
    for (const auto& [p, q] : segments(i, j))
      if (leaves(p, q)) return true;
    return false;
  };
  // keep the cells that had a node inside, stayed well shaped (no triangle under a tenth
  // of a full cell's half) and bridge no slit, and the nodes of kept cells
  g.present.assign(size_t(total), 0);
  g.cut.assign(size_t((g.count_u - 1) * (g.count_v - 1)), 0);
  const Real min_area = 0.05 * h * h;
  for (Index j = 0; j + 1 < g.count_v; ++j)
    for (Index i = 0; i + 1 < g.count_u; ++i) {
      const Index a = g.lattice(i, j), b = a + 1, cc = a + 1 + g.count_u, d = a + g.count_u;
      if (!(inside[size_t(a)] || inside[size_t(b)] || inside[size_t(cc)] || inside[size_t(d)])) continue;
      if (cell_least_area(g, i, j, true) < min_area) continue;
      if (bridges(i, j)) {
        g.cut[size_t(i + (g.count_u - 1) * j)] = 1;
        continue;
      }
      g.present[size_t(a)] = g.present[size_t(b)] = g.present[size_t(cc)] = g.present[size_t(d)] = 1;
    }
  // a node kept by one cell may complete a neighbouring cell that was dropped: such cells
  // count as present (cell_present), so check them too: cut those that bridge a slit, and
  // drop nodes until none folds
  for (bool changed = true; changed;) {
    changed = false;
    for (Index j = 0; j + 1 < g.count_v; ++j)
      for (Index i = 0; i + 1 < g.count_u; ++i) {
        if (!g.cell_present(i, j)) continue;
        if (bridges(i, j)) {
          g.cut[size_t(i + (g.count_u - 1) * j)] = 1;
          changed = true;
          continue;
        }
        if (cell_least_area(g, i, j, true) >= min_area) continue;
        const Index a = g.lattice(i, j), b = a + 1, cc = a + 1 + g.count_u, d = a + g.count_u;
        // drop the corner that is not inside the outline (it was moved), one at a time
        for (Index q : {a, b, cc, d})
          if (!inside[size_t(q)]) {
            g.present[size_t(q)] = 0;
            changed = true;
            break;
          }
        if (!changed) g.present[size_t(a)] = 0, changed = true;
      }
  }
  // nodes left without a cell go
  std::vector<std::uint8_t> used(size_t(total), 0);
  for (Index j = 0; j + 1 < g.count_v; ++j)
    for (Index i = 0; i + 1 < g.count_u; ++i)
      if (g.cell_present(i, j))
        for (Index q : {g.lattice(i, j), g.lattice(i + 1, j), g.lattice(i + 1, j + 1), g.lattice(i, j + 1)}) used[size_t(q)] = 1;
  g.present = used;
  if (g.num_nodes() == 0) fail(o.panel, "no grid cell fits inside the outline at spacing " + std::to_string(h) + " m");
  g.edges.clear();
  assign_edges(o, g, tol);
}

}  // namespace drape
