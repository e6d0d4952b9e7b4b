// Panels from cutting patterns: outline checks, the 4-boundary (Coons) and uniform grids,
// panels built into cloth, and seams pairing and closing.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/builder/cloth_builder.h"
#include "sim/forces/seam_force.h"
#include "sim/forces/spring_force.h"
#include "sim/pattern/panel_grid.h"
#include "sim/pattern/seam.h"
#include "sim/simulator.h"
#include "tests/support/sim_models.h"

namespace drape {
namespace {
using test::TwoPanels;
using test::two_panels;

Outline polygon(const std::string& name, std::vector<Vec2> points, std::vector<OutlineEdge> edges = {}) {
  Outline o;
  o.panel = name;
  o.points = std::move(points);
  o.edges = std::move(edges);
  return o;
}

Outline rectangle(Real w, Real h) {
  Outline o = polygon("rect", {{0, 0}, {w, 0}, {w, h}, {0, h}},
                      {{"bottom", 0, 1}, {"right", 1, 2}, {"top", 2, 3}, {"left", 3, 0}});
  validate_outline(o);
  return o;
}

// distance from x to the outline's boundary
Real distance_to_outline(const Outline& o, const Vec2& x) {
  Real best = 1e300;
  for (Index i = 0; i < o.size(); ++i) {
    const Vec2 a = o.points[size_t(i)], b = o.points[size_t((i + 1) % o.size())];
    const Real t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (x - a - t * (b - a)).norm());
  }
  return best;
}

// the area the grid's present cells cover (each as its two mesh triangles), m^2
Real grid_area(const PanelGrid& g) {
  Real area = 0;
  for (Index j = 0; j + 1 < g.count_v; ++j)
    for (Index i = 0; i + 1 < g.count_u; ++i) {
      if (!g.cell_present(i, j)) continue;
      const Vec2 a = g.uv_m.col(g.lattice(i, j)), b = g.uv_m.col(g.lattice(i + 1, j)), c = g.uv_m.col(g.lattice(i + 1, j + 1)),
                 d = g.uv_m.col(g.lattice(i, j + 1));
      area += ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x() + (c - a).x() * (d - a).y() - (c - a).y() * (d - a).x()) / 2;
    }
  return area;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const PatternError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Outline, BadOutlinesNameThePanelAndTheProblem) {
  auto check = [](Outline o) { return message_of([&] { validate_outline(o); }); };
  EXPECT_NE(check(polygon("two", {{0, 0}, {1, 0}})).find("panel 'two': an outline needs at least 3 points"), std::string::npos);
  EXPECT_NE(check(polygon("flat", {{0, 0}, {1, 0}, {2, 0}})).find("panel 'flat': the outline has zero area"), std::string::npos);
  EXPECT_NE(check(polygon("bowtie", {{0, 0}, {2, 2}, {2, 0}, {0, 1}})).find("panel 'bowtie': the outline intersects itself"),
            std::string::npos);
  EXPECT_NE(check(polygon("dup", {{0, 0}, {1, 0}, {1, 0}, {0, 1}})).find("coincide"), std::string::npos);
  EXPECT_NE(check(polygon("e", {{0, 0}, {1, 0}, {0, 1}}, {{"hem", 0, 5}})).find("edge 'hem' runs from point 0 to 5"),
            std::string::npos);
  EXPECT_NE(check(polygon("e", {{0, 0}, {1, 0}, {0, 1}}, {{"hem", 1, 1}})).find("edge 'hem' starts and ends"), std::string::npos);
  EXPECT_NE(check(polygon("e", {{0, 0}, {1, 0}, {0, 1}}, {{"hem", 0, 1}, {"hem", 1, 2}})).find("named twice"), std::string::npos);
  // a seam on an edge that does not exist
  const Outline r = rectangle(1, 1);
  EXPECT_NE(message_of([&] { r.edge("waist"); }).find("panel 'rect': no edge named 'waist' (its edges: bottom, right, top, left)"),
            std::string::npos);
  // a clockwise outline is turned, its edges kept on the same points
  Outline cw = polygon("cw", {{0, 0}, {0, 1}, {2, 1}, {2, 0}}, {{"left", 0, 1}, {"top", 1, 2}});
  validate_outline(cw);
  EXPECT_GT(cw.signed_area_m2(), 0);
  EXPECT_NEAR(cw.signed_area_m2(), 2.0, 1e-15);
  const std::vector<Vec2> top = cw.edge_points(cw.edge("top"));
  ASSERT_EQ(top.size(), 2u);  // the same two points, now walked the other way
  EXPECT_EQ(top.front(), Vec2(2, 1));
  EXPECT_EQ(top.back(), Vec2(0, 1));
  // written closed: the repeated first point is dropped
  Outline closed = polygon("c", {{0, 0}, {1, 0}, {0, 1}, {0, 0}});
  validate_outline(closed);
  EXPECT_EQ(closed.size(), 3);
}

TEST(Outline, CurvesFlattenWithinTheirTolerance) {
  // a quarter circle as an arc (bulge tan(pi/8)) and as its usual cubic approximation
  const Real tol = 1e-4;
  std::vector<Vec2> arc{{1, 0}};
  flatten_arc(Vec2(1, 0), Vec2(0, 1), std::tan(M_PI / 8), tol, arc);
  for (const Vec2& p : arc) EXPECT_NEAR(p.norm(), 1.0, 1e-12);
  for (std::size_t k = 1; k < arc.size(); ++k) {  // every chord's midpoint within tol of the circle
    EXPECT_LE(1 - ((arc[k] + arc[k - 1]) / 2).norm(), tol * 1.0001);
  }
  EXPECT_GT(arc.size(), 5u);
  const Real kappa = 4 * (std::sqrt(2.0) - 1) / 3;
  std::vector<Vec2> cubic{{1, 0}};
  flatten_cubic(Vec2(1, 0), Vec2(1, kappa), Vec2(kappa, 1), Vec2(0, 1), tol, cubic);
  for (const Vec2& p : cubic) EXPECT_NEAR(p.norm(), 1.0, 3e-4);  // the cubic itself is 2.7e-4 off the circle
  EXPECT_EQ(cubic.back(), Vec2(0, 1));
  // resampling by arc length: equal steps along an L
  const std::vector<Vec2> r = resample_by_arc_length({{0, 0}, {1, 0}, {1, 1}}, 5);
  ASSERT_EQ(r.size(), 5u);
  EXPECT_LT((r[1] - Vec2(0.5, 0)).norm(), 1e-15);
  EXPECT_LT((r[2] - Vec2(1, 0)).norm(), 1e-15);
  EXPECT_LT((r[3] - Vec2(1, 0.5)).norm(), 1e-15);
}

// A curve that would need more than kMaxCurvePieces pieces is refused at once, not
// flattened for ever: an arc of near-infinite radius (bulge 1e300), a tolerance far below
// the curve's size. At the limit a curve still flattens.
TEST(Outline, CurvesThatWouldFlattenWithoutBoundAreRefused) {
  std::vector<Vec2> pts{{0, 0}};
  EXPECT_THROW(flatten_arc(Vec2(0, 0), Vec2(1, 0), 1e300, 1e-3, pts), std::runtime_error);
  EXPECT_THROW(flatten_arc(Vec2(0, 0), Vec2(1, 0), 1.0, 1e-30, pts), std::runtime_error);
  EXPECT_THROW(flatten_cubic(Vec2(0, 0), Vec2(0.3, 0.5), Vec2(0.7, 0.5), Vec2(1, 0), 1e-30, pts), std::runtime_error);
  pts.assign(1, Vec2(0, 0));
  flatten_arc(Vec2(0, 0), Vec2(1, 0), 1.0, 1e-6, pts);  // a half circle at a micrometre
  EXPECT_GT(pts.size(), 100u);
  EXPECT_LE(static_cast<int>(pts.size()), kMaxCurvePieces + 1);
  pts.assign(1, Vec2(0, 0));
  flatten_cubic(Vec2(0, 0), Vec2(0.3, 0.5), Vec2(0.7, 0.5), Vec2(1, 0), 1e-6, pts);
  EXPECT_LE(static_cast<int>(pts.size()), kMaxCurvePieces + 1);
  EXPECT_EQ(pts.back(), Vec2(1, 0));
}

TEST(CoonsGrid, ReproducesTheFourBoundariesAndTheRequestedCounts) {
  // a panel with a curved (flattened Bezier) hem and slanted sides
  std::vector<Vec2> pts{{0, 0}};
  flatten_cubic(Vec2(0, 0), Vec2(0.2, -0.05), Vec2(0.4, -0.05), Vec2(0.6, 0), 1e-4, pts);
  const Index hem_end = Index(pts.size()) - 1;
  pts.push_back({0.5, 0.7});
  pts.push_back({0.1, 0.7});
  Outline o = polygon("curved", pts, {{"hem", 0, hem_end}, {"right", hem_end, hem_end + 1}, {"waist", hem_end + 1, hem_end + 2},
                                      {"left", hem_end + 2, 0}});
  validate_outline(o);
  const Corners c{0, hem_end, hem_end + 1, hem_end + 2};
  const PanelGrid g = coons_grid(o, c, {0, 13, 17});
  EXPECT_EQ(g.count_u, 13);
  EXPECT_EQ(g.count_v, 17);
  EXPECT_EQ(g.num_nodes(), 13 * 17);
  // every boundary node lies on the outline, at equal arc-length steps along its chain
  auto on = [&](Index i, Index j) { return distance_to_outline(o, g.uv_m.col(g.lattice(i, j))); };
  for (Index i = 0; i < g.count_u; ++i) {
    EXPECT_LT(on(i, 0), 1e-12);
    EXPECT_LT(on(i, g.count_v - 1), 1e-12);
  }
  for (Index j = 0; j < g.count_v; ++j) {
    EXPECT_LT(on(0, j), 1e-12);
    EXPECT_LT(on(g.count_u - 1, j), 1e-12);
  }
  const Real step_waist = (g.uv_m.col(g.lattice(1, g.count_v - 1)) - g.uv_m.col(g.lattice(0, g.count_v - 1))).norm();
  EXPECT_NEAR(step_waist, 0.4 / 12, 1e-12);
  const Real side = std::hypot(0.1, 0.7);
  EXPECT_NEAR((g.uv_m.col(g.lattice(0, 1)) - g.uv_m.col(g.lattice(0, 0))).norm(), side / 16, 1e-12);
  EXPECT_GT(smallest_cell_triangle_area(g), 0);
  // the named edges carry their nodes in order, from the edge's first point
  const GridEdge& hem = g.edge("curved", "hem");
  EXPECT_EQ(hem.nodes.size(), 13u);
  EXPECT_EQ(hem.nodes.front(), g.lattice(0, 0));
  EXPECT_EQ(hem.nodes.back(), g.lattice(12, 0));
  const GridEdge& waist = g.edge("curved", "waist");  // runs right to left, as the outline does
  EXPECT_EQ(waist.nodes.front(), g.lattice(12, 16));
  EXPECT_NEAR(waist.s.back(), 0.4, 1e-12);
  // counts from a spacing: the longer of bottom and top over the spacing, plus one
  const PanelGrid s = coons_grid(o, c, {0.05, 0, 0});
  EXPECT_EQ(s.count_u, Index(std::lround(polyline_length(o.edge_points(o.edge("hem"))) / 0.05)) + 1);
  EXPECT_EQ(s.count_v, Index(std::lround(side / 0.05)) + 1);
}

// A side of the grid that runs over two named edges (a corner chosen inside an edge, as
// GarmentCode's panels get them) has a node at the point where one edge ends and the next
// begins, so that seams on the two edges each end on a node: the side's steps are shared
// between its stretches by length (largest remainder), each stretch at equal steps.
TEST(CoonsGrid, TheEndOfAnEdgeInsideASideIsANode) {
  // the bottom side runs over `hem_a` (0.37 m) and `hem_b` (0.63 m)
  Outline o = polygon("split_hem", {{0, 0}, {0.37, 0}, {1, 0}, {1, 0.5}, {0, 0.5}},
                      {{"hem_a", 0, 1}, {"hem_b", 1, 2}, {"right", 2, 3}, {"top", 3, 4}, {"left", 4, 0}});
  validate_outline(o);
  const PanelGrid g = coons_grid(o, {0, 2, 3, 4}, {0, 11, 6});
  // 10 steps: 8 spare shared 2.96 / 5.04, the larger remainder to hem_a: 4 and 6 steps
  for (Index i = 0; i <= 4; ++i) EXPECT_LT((g.uv_m.col(g.lattice(i, 0)) - Vec2(0.37 * Real(i) / 4, 0)).norm(), 1e-12) << i;
  for (Index i = 4; i <= 10; ++i)
    EXPECT_LT((g.uv_m.col(g.lattice(i, 0)) - Vec2(0.37 + 0.63 * Real(i - 4) / 6, 0)).norm(), 1e-12) << i;
  // the top, one edge, keeps its equal steps
  for (Index i = 0; i <= 10; ++i)
    EXPECT_LT((g.uv_m.col(g.lattice(i, 5)) - Vec2(0.1 * Real(i), 0.5)).norm(), 1e-12) << i;
  EXPECT_GT(smallest_cell_triangle_area(g), 0);
  EXPECT_NEAR(grid_area(g), o.signed_area_m2(), 1e-12);
  // each edge begins and ends on a node
  const GridEdge& a = g.edge("split_hem", "hem_a");
  const GridEdge& b = g.edge("split_hem", "hem_b");
  ASSERT_EQ(a.nodes.size(), 5u);
  ASSERT_EQ(b.nodes.size(), 7u);
  EXPECT_EQ(a.nodes.back(), b.nodes.front());
  EXPECT_NEAR(a.s.back(), 0.37, 1e-12);
  EXPECT_NEAR(b.s.back(), 0.63, 1e-12);
  // fewer steps than stretches: equal steps over the side, and an edge with too few
  // nodes is named
  Outline three = polygon("three", {{0, 0}, {0.3, 0}, {0.6, 0}, {1, 0}, {1, 0.5}, {0, 0.5}},
                          {{"p", 0, 1}, {"q", 1, 2}, {"r", 2, 3}, {"right", 3, 4}, {"top", 4, 5}, {"left", 5, 0}});
  validate_outline(three);
  EXPECT_NE(message_of([&] { coons_grid(three, {0, 3, 4, 5}, {0, 3, 4}); }).find("panel 'three': edge 'p' has 1 grid node(s)"),
            std::string::npos);
  const PanelGrid four = coons_grid(three, {0, 3, 4, 5}, {0, 4, 4});  // 3 steps, one a stretch
  EXPECT_LT((four.uv_m.col(four.lattice(1, 0)) - Vec2(0.3, 0)).norm(), 1e-12);
  EXPECT_LT((four.uv_m.col(four.lattice(2, 0)) - Vec2(0.6, 0)).norm(), 1e-12);
}

TEST(CoonsGrid, OnARectangleEqualsTheUniformGrid) {
  const Outline r = rectangle(0.6, 0.4);
  const PanelGrid c = coons_grid(r, automatic_corners(r, 0), {0.05, 0, 0});
  const PanelGrid u = uniform_grid(r, 0.05, 0);
  ASSERT_EQ(c.count_u, 13);
  ASSERT_EQ(c.count_v, 9);
  ASSERT_EQ(u.num_nodes(), c.num_nodes());
  // the uniform lattice has one spare row and column outside; match node by node
  Index matched = 0;
  for (Index j = 0; j < c.count_v; ++j)
    for (Index i = 0; i < c.count_u; ++i) {
      EXPECT_LT((c.uv_m.col(c.lattice(i, j)) - Vec2(0.05 * i, 0.05 * j)).norm(), 1e-12);
      const Index k = u.lattice(i, j);
      if (u.present[size_t(k)] && (u.uv_m.col(k) - c.uv_m.col(c.lattice(i, j))).norm() < 1e-12) ++matched;
    }
  EXPECT_EQ(matched, c.num_nodes());
}

TEST(CoonsGrid, ATrapezoidHasNoFoldedCellAndAFoldingOutlineIsRejected) {
  Outline t = polygon("a_line", {{0, 0}, {0.8, 0}, {0.55, 0.6}, {0.25, 0.6}});
  validate_outline(t);
  const PanelGrid g = coons_grid(t, automatic_corners(t, 0), {0.02, 0, 0});
  EXPECT_GT(smallest_cell_triangle_area(g), 0);
  // area is kept: the cells tile the trapezoid
  EXPECT_NEAR(grid_area(g), t.signed_area_m2(), 1e-12);
  // a U: the top chain dips down the notch, and interpolation folds the cells beside it
  Outline u = polygon("u_shape", {{0, 0}, {3, 0}, {3, 1}, {2, 1}, {2, 0.1}, {1, 0.1}, {1, 1}, {0, 1}});
  validate_outline(u);
  const std::string m = message_of([&] { coons_grid(u, {0, 1, 2, 7}, {0, 31, 11}); });
  EXPECT_NE(m.find("panel 'u_shape': the 4-boundary grid folds over at cell"), std::string::npos) << m;
  // corners out of order
  EXPECT_NE(message_of([&] { coons_grid(t, {1, 0, 2, 3}, {0.05, 0, 0}); }).find("counter-clockwise order"), std::string::npos);
}

TEST(UniformGrid, ACircleKeepsItsOutlineSmooth) {
  std::vector<Vec2> pts;
  for (int k = 0; k < 64; ++k) pts.emplace_back(0.2 * std::cos(2 * M_PI * k / 64), 0.2 * std::sin(2 * M_PI * k / 64));
  Outline o = polygon("disc", pts, {{"rim", 0, 63}});
  validate_outline(o);
  const Real h = 0.02;
  const PanelGrid g = uniform_grid(o, h, 0);
  // every node is inside or on the outline; the boundary nodes sit on it (not a staircase)
  Index on_outline = 0;
  for (Index k = 0; k < g.count_u * g.count_v; ++k) {
    if (!g.present[size_t(k)]) continue;
    const Vec2 x = g.uv_m.col(k);
    const Real d = distance_to_outline(o, x);
    EXPECT_TRUE(o.contains(x) || d < 1e-12);
    on_outline += d < 1e-12 ? 1 : 0;
  }
  // the rim is 2 pi 0.2 = 1.26 m long, 63 spacings of 2 cm: most of its crossings
  // with the lattice leave a node on it
  EXPECT_GT(on_outline, 40);
  EXPECT_GT(smallest_cell_triangle_area(g), 0.05 * h * h - 1e-15);
  // the mesh covers the disc within a small fraction (clipped corners lose a little)
  EXPECT_NEAR(grid_area(g) / o.signed_area_m2(), 1.0, 0.02);
  EXPECT_GE(g.edge("disc", "rim").nodes.size(), size_t(on_outline - 2));
}

Outline darted_panel() {
  Outline o = polygon("darted", {{0, 0}, {0.4, 0}, {0.4, 0.3}, {0.222, 0.3}, {0.207, 0.15}, {0.192, 0.3}, {0, 0.3}},
                      {{"bottom", 0, 1}, {"right", 1, 2}, {"top_right", 2, 3}, {"leg_right", 3, 4}, {"leg_left", 4, 5},
                       {"top_left", 5, 6}, {"left", 6, 0}});
  validate_outline(o);
  return o;
}

// the dart of darted_panel() on a grid of spacing about h: cut out, its legs with nodes
// all along them and never joined by a cell, the rest meshed
void expect_the_dart_cut_out(const PanelGrid& g, const Outline& o, Real h) {
  auto in_triangle = [](const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
    auto side = [](const Vec2& u, const Vec2& v, const Vec2& w) { return (v - u).x() * (w - u).y() - (v - u).y() * (w - u).x(); };
    return side(a, b, p) > 0 && side(b, c, p) > 0 && side(c, a, p) > 0;
  };
  const GridEdge &left = g.edge("darted", "leg_left"), &right = g.edge("darted", "leg_right");
  // each leg has nodes of its own all along it: the legs are 15.2 cm long and nearly
  // along the grid's columns, so a node every row but where a node falls within a
  // millimetre inside the leg and its partner on the leg is dropped with the flattened
  // cell between them (gaps under 2.2 spacings), from within 1.6 spacings of the top to
  // within 3 cm (or two spacings) of the apex, where the V is 6 mm wide, and a node on
  // the apex itself. leg_left runs from the apex up, leg_right from the top down
  for (const GridEdge* e : {&left, &right}) {
    ASSERT_GE(e->nodes.size(), 2u) << e->name;
    const bool up = e == &left;
    EXPECT_LT(up ? e->s.front() : e->length_m - e->s.back(), 1e-9) << e->name;
    EXPECT_LT(up ? e->length_m - e->s.back() : e->s.front(), 1.6 * h) << e->name;
    for (std::size_t k = 1; k < e->s.size(); ++k) {
      const Real from_apex = up ? e->s[k - 1] : e->length_m - e->s[k];
      if (from_apex > 0.03) {
        EXPECT_LT(e->s[k] - e->s[k - 1], 2.2 * h) << e->name << " node " << k;
      }
    }
  }
  auto on = [](const GridEdge& e, Index k) { return std::find(e.nodes.begin(), e.nodes.end(), k) != e.nodes.end(); };
  Index covered = 0, joined = 0;
  for (Index j = 0; j + 1 < g.count_v; ++j)
    for (Index i = 0; i + 1 < g.count_u; ++i) {
      if (!g.cell_present(i, j)) continue;
      const Index q[4] = {g.lattice(i, j), g.lattice(i + 1, j), g.lattice(i + 1, j + 1), g.lattice(i, j + 1)};
      const Vec2 a = g.uv_m.col(q[0]), b = g.uv_m.col(q[1]), c = g.uv_m.col(q[2]), d = g.uv_m.col(q[3]);
      // the V's middle line, from 2.5 cm above the apex (where it is 5 mm wide; nearer
      // the apex a cell may still span it while no side of it strays more than a tenth
      // of the spacing outside) to the top: inside the cut
      for (Real y = 0.175; y < 0.2999; y += 0.002)
        if (in_triangle({0.207, y}, a, b, c) || in_triangle({0.207, y}, a, c, d)) ++covered;
      // a corner on one leg and another on the other (the apex node is on both)
      bool l = false, r = false;
      for (Index k : q) {
        const bool kl = on(left, k), kr = on(right, k);
        if (kl && kr) continue;
        l = l || kl;
        r = r || kr;
      }
      joined += l && r ? 1 : 0;
    }
  EXPECT_EQ(covered, 0);
  EXPECT_EQ(joined, 0);
  // the rest of the panel is meshed: the cells cover the outline's area within 4 %
  // (the V's last centimetres above the apex and the clipped corners)
  EXPECT_NEAR(grid_area(g) / o.signed_area_m2(), 1.0, 0.04);
}

// a dart narrower than the grid: a 40 x 30 cm panel with a V cut 3 cm wide and 15 cm
// deep from its top edge (GarmentCode's pencil skirt's darts are 2.9 cm by 19-21 cm),
// its middle at x = 20.7 cm, between lattice columns at each spacing (a column on the
// middle line would snap onto one leg only, leaving the other without nodes). Its two
// legs are sewn to each other, so no cell may join them across the V, and each needs
// nodes all along it (a row of the lattice passing over the V without a node inside it
// would otherwise leave a hole one cell wide when the dart is closed).
TEST(UniformGrid, ADartNarrowerThanTheGridIsCutNotBridged) {
  const Outline o = darted_panel();
  for (const Real h : {0.02, 0.0125, 0.011}) {
    SCOPED_TRACE("spacing " + std::to_string(h));
    expect_the_dart_cut_out(uniform_grid(o, h, 0), o, h);
  }
}

// The same panel on the 4-boundary grid: its top chain runs down and up the V, which
// folds a Coons grid, so the grid is laid over the V's chord and the V cut out as on
// the uniform grid. The panel's outline corners (points 0, 1, 2, 6) are the grid's;
// the dart's tip may not be a corner
TEST(CoonsGrid, ADartIsGriddedOverItsChordAndCutOut) {
  const Outline o = darted_panel();
  for (const Real h : {0.02, 0.0125, 0.011}) {
    SCOPED_TRACE("spacing " + std::to_string(h));
    const PanelGrid g = coons_grid(o, {0, 1, 2, 6}, {h, 0, 0});
    EXPECT_EQ(g.count_u, std::lround(0.4 / h) + 1);
    expect_the_dart_cut_out(g, o, h);
  }
  EXPECT_NE(message_of([&] { coons_grid(o, {0, 1, 4, 6}, {0.02, 0, 0}); }).find("is the tip of a notch"), std::string::npos);
}

TEST(Panels, ARectanglePanelBuildsTheSameClothAsASheet) {
  SheetSpec sheet;
  sheet.width_m = 0.6;
  sheet.height_m = 0.4;
  sheet.count_u = 13;
  sheet.count_v = 9;
  ClothBuilder a;
  a.add_sheet(sheet);
  const ClothModel ma = a.finalize();
  PanelSpec p;
  const Outline r = rectangle(0.6, 0.4);
  p.grid = coons_grid(r, automatic_corners(r, 0), {0, 13, 9});
  p.placement.origin_m = Vec3(-0.3, -0.2, 0);
  ClothBuilder b;
  b.add_panel(p);
  const ClothModel mb = b.finalize();
  ASSERT_EQ(ma.num_particles, mb.num_particles);
  EXPECT_LT((ma.mass_kg - mb.mass_kg).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((ma.rest_position_m - mb.rest_position_m).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_EQ(ma.links.size(), mb.links.size());
  for (std::size_t s = 0; s < ma.links.size(); ++s) {
    ASSERT_EQ(ma.links[s].size(), mb.links[s].size());
    for (Index k = 0; k < ma.links[s].size(); ++k) {
      EXPECT_EQ(ma.links[s].i[size_t(k)], mb.links[s].i[size_t(k)]);
      EXPECT_NEAR(ma.links[s].stiffness_N_per_m[size_t(k)], mb.links[s].stiffness_N_per_m[size_t(k)],
                  1e-9 * ma.links[s].stiffness_N_per_m[size_t(k)]);
    }
  }
  ASSERT_EQ(ma.hinges.size(), mb.hinges.size());
  for (Index k = 0; k < ma.hinges.size(); ++k)
    EXPECT_NEAR(ma.hinges.stiffness_N_m[size_t(k)], mb.hinges.stiffness_N_m[size_t(k)], 1e-9 * ma.hinges.stiffness_N_m[size_t(k)]);
}

TEST(Panels, MassIsDensityTimesAreaAndAPlacedPanelIsAtRest) {
  Outline t = polygon("a_line", {{0, 0}, {0.8, 0}, {0.55, 0.6}, {0.25, 0.6}});
  validate_outline(t);
  PanelSpec p;
  p.grid = coons_grid(t, automatic_corners(t, 0), {0.02, 0, 0});
  p.fabric.density_kg_m2 = 0.2;
  p.placement.rotation = rotation_from_degrees(Vec3(0, 30, 0));
  p.placement.origin_m = Vec3(0.1, 1, 0.2);
  ClothBuilder b;
  b.add_panel(p);
  const ClothModel m = b.finalize();
  EXPECT_NEAR(m.mass_kg.sum(), 0.2 * t.signed_area_m2(), 1e-12);
  EXPECT_EQ(m.triangles.cols(), 2 * (p.grid.count_u - 1) * (p.grid.count_v - 1));
  // no force at the rest layout (rest lengths from the pattern, placed rigidly)
  ForceSet forces;
  add_spring_forces(m, forces);
  Matrix3X f = Matrix3X::Zero(3, m.num_particles);
  forces.compute(m, m.rest_position_m, Matrix3X::Zero(3, m.num_particles), f);
  EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-9);
  // wrapped on a cylinder, each node is at the radius, the arc length along x kept
  p.placement.kind = PanelPlacement::Kind::cylinder;
  p.placement.origin_m = Vec3(0, 0.5, 0);
  p.placement.radius_m = 0.25;
  p.placement.angle_deg = -60;
  const Vec3 x0 = p.placement.place(Vec2(0, 0)), x1 = p.placement.place(Vec2(0.25 * M_PI / 3, 0.1));
  EXPECT_NEAR(std::hypot(x0.x(), x0.z()), 0.25, 1e-15);
  EXPECT_NEAR(x0.x(), -0.25 * std::sin(M_PI / 3), 1e-15);
  EXPECT_NEAR(x1.x(), 0, 1e-15);  // 60 degrees of arc later: the front
  EXPECT_NEAR(x1.z(), 0.25, 1e-15);
  EXPECT_NEAR(x1.y(), 0.6, 1e-15);
}

// where pair k's other side is at rest
Vec3 pair_target(const TwoPanels& t, Index k) {
  const Real w = t.pairs.w[size_t(k)];
  return (1 - w) * t.model.rest_position_m.col(t.pairs.b0[size_t(k)]) + w * t.model.rest_position_m.col(t.pairs.b1[size_t(k)]);
}

TEST(Seams, PairsHaveEqualCountsAndMeetAtTheSameFraction) {
  const TwoPanels same = two_panels(16, 16, 0.1);
  ASSERT_EQ(same.pairs.size(), 16);
  for (Index k = 0; k < same.pairs.size(); ++k) {
    // the left panel's right edge runs up; the right panel's left edge, reversed, too
    const Vec3 xa = same.model.rest_position_m.col(same.pairs.a[size_t(k)]), xb = pair_target(same, k);
    EXPECT_NEAR(xa.y(), xb.y(), 1e-12);
    EXPECT_NEAR(xb.x() - xa.x(), 0.1, 1e-12);
  }
  Real pull = 0;
  for (Real p : same.pairs.pull_N) pull += p;
  EXPECT_NEAR(pull, 5.0 * 0.3, 1e-12);  // the pull per metre over the seam's length
  // unequal counts: the sparser side drives, its nodes meet points between the other's
  const TwoPanels odd = two_panels(11, 16, 0.1);
  EXPECT_EQ(odd.pairs.size(), 11);
  for (Index k = 0; k < odd.pairs.size(); ++k)
    EXPECT_NEAR(odd.model.rest_position_m(1, odd.pairs.a[size_t(k)]), pair_target(odd, k).y(), 1e-12);
  // bad sides name the seam, the panel and the edge
  EXPECT_NE(message_of([&] { seam_side("s", odd.model.panels[0], odd.grids[0], {"left", "armhole"}); })
                .find("seam 's': panel 'left', edge 'armhole'"),
            std::string::npos);
  EXPECT_NE(message_of([&] { seam_side("s", odd.model.panels[0], odd.grids[0], {"left", "right", 0.1, 0.5}); }).find("not within"),
            std::string::npos);
  // three layers on one edge are refused
  const std::vector<SeamSpec> seams{{"one", {"left", "right"}, {"right", "left"}}, {"two", {"left", "right", 0.1, 0.2}, {"x", "y"}}};
  EXPECT_NE(message_of([&] { check_single_layer(seams, {{0.3, 0.3}, {0.3, 0.3}}); }).find("three or more layers"),
            std::string::npos);
  EXPECT_NO_THROW(check_single_layer({seams[0]}, {{0.3, 0.3}}));
}

TEST(Seams, TwoFlatPanelsCloseTheirSeamWithoutStretching) {
  TwoPanels t = two_panels(16, 16, 0.1);
  ForceSet forces;
  add_spring_forces(t.model, forces);
  auto seam = std::make_unique<SeamForce>(t.pairs);
  SeamForce* s = seam.get();
  forces.add(std::move(seam));
  Simulator sim(std::move(t.model), std::move(forces), {}, make_integrator("leapfrog"), 1e-4, DivergenceLimits{});
  // closes: every pair within 1 mm, then stitched
  Real time = 0;
  while (s->seam_gaps_m(sim.state().x_m)[0] > 1e-3 && time < 3) {
    sim.advance(100);
    time += 0.01;
    s->close_pairs(sim.state().x_m, 1e-3);
  }
  EXPECT_LT(s->seam_gaps_m(sim.state().x_m)[0], 1e-3) << "after " << time << " s";
  EXPECT_EQ(s->stitched(), 16);
  EXPECT_EQ(s->close_pairs(sim.state().x_m, 1e-3), 0);  // nothing newly uncapped
  // the panels keep their rest shape: stretch under 1 %
  const LinkSet& links = *sim.model().find_links("stretch");
  Real worst = 0;
  for (Index k = 0; k < links.size(); ++k) {
    const Real len = (sim.state().x_m.col(links.j[size_t(k)]) - sim.state().x_m.col(links.i[size_t(k)])).norm();
    worst = std::max(worst, len / links.rest_length_m[size_t(k)] - 1);
  }
  EXPECT_LT(worst, 0.01);
}

}  // namespace
}  // namespace drape

namespace drape {
namespace {

// the nearest point of a polygon: on a side, at a corner, on the first of two sides equally
// near, and a side of no length taken as its start
TEST(Outline, TheClosestPointOfAPolygonIsOnItsNearestSide) {
  const std::vector<Vec2> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  PolygonPoint p = closest_on_polygon(square, Vec2(1.5, 0.25));
  EXPECT_EQ(p.side, 1);
  EXPECT_DOUBLE_EQ(p.t, 0.25);
  EXPECT_DOUBLE_EQ(p.distance, 0.5);
  p = closest_on_polygon(square, Vec2(2, 2));  // beyond the corner (1, 1): side 1's end
  EXPECT_EQ(p.side, 1);
  EXPECT_DOUBLE_EQ(p.t, 1.0);
  EXPECT_DOUBLE_EQ(p.distance, std::sqrt(2.0));
  p = closest_on_polygon(square, Vec2(0.5, 0.5));  // the centre: every side 0.5 away, side 0 first
  EXPECT_EQ(p.side, 0);
  EXPECT_LT((p.at - Vec2(0.5, 0)).norm(), 1e-15);
  p = closest_on_polygon({{0, 0}, {0, 0}, {1, 0}}, Vec2(-1, 0));
  EXPECT_EQ(p.side, 0);
  EXPECT_DOUBLE_EQ(p.t, 0.0);
  EXPECT_DOUBLE_EQ(p.distance, 1.0);
}

}  // namespace
}  // namespace drape
