// Loop subdivision against hand-computed refinements: the octahedron's first level and its
// corner's limit position, flat patches, boundaries and corners, and the counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "render/scene/draw_list.h"
#include "render/scene/subdivision.h"

namespace drape::render {
namespace {

// the octahedron with vertices at +-1 on the axes, faces counter-clockwise seen from outside
void octahedron(std::vector<float>& p, std::vector<std::uint32_t>& t) {
  p = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
  t = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
}

float radius(const std::vector<float>& p, std::size_t v) {
  return std::sqrt(p[3 * v] * p[3 * v] + p[3 * v + 1] * p[3 * v + 1] + p[3 * v + 2] * p[3 * v + 2]);
}

TEST(LoopSubdivision, TheOctahedronsFirstLevelIsLoopsRuleByHand) {
  std::vector<float> p;
  std::vector<std::uint32_t> t;
  octahedron(p, t);
  const LoopSubdivision s(t, 6, 1);
  // 6 vertices + 12 edge points, 4 x 8 triangles
  EXPECT_EQ(s.vertex_count(), 18u);
  EXPECT_EQ(s.indices().size(), 3u * 32);
  const std::vector<float> q = s.refine(p, 3);
  // a vertex of valence 4: beta = (5/8 - (3/8 + cos(pi/2)/4)^2)/4 = 0.12109375, its 4
  // neighbours sum to 0, so it moves to (1 - 4 beta) = 0.515625 of its radius
  for (std::size_t v = 0; v < 6; ++v) EXPECT_NEAR(radius(q, v), 0.515625f, 1e-6f) << v;
  EXPECT_NEAR(q[0], 0.515625f, 1e-6f);
  // an edge point: 3/8 of each end plus 1/8 of each opposite vertex (which cancel): at
  // (0.375, 0.375, 0) for the edge +x +y, radius 0.375 sqrt(2)
  for (std::size_t v = 6; v < 18; ++v) EXPECT_NEAR(radius(q, v), 0.375f * std::sqrt(2.0f), 1e-6f) << v;
  // the refined triangles keep the coarse orientation: outward normals
  for (std::size_t k = 0; k < s.indices().size(); k += 3) {
    const auto at = [&](std::size_t i) {
      const std::uint32_t v = s.indices()[k + i];
      return std::array<float, 3>{q[3 * v], q[3 * v + 1], q[3 * v + 2]};
    };
    const auto a = at(0), b = at(1), c = at(2);
    const float ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2], vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    const float nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    EXPECT_GT(nx * (a[0] + b[0] + c[0]) + ny * (a[1] + b[1] + c[1]) + nz * (a[2] + b[2] + c[2]), 0) << k / 3;
  }
}

TEST(LoopSubdivision, DeeperLevelsTakeTheOctahedronsCornerToLoopsLimitPosition) {
  std::vector<float> p;
  std::vector<std::uint32_t> t;
  octahedron(p, t);
  // Loop's limit position of a vertex of valence n: (1 - n chi) v + chi sum of its
  // neighbours, chi = 1 / (3 / (8 beta) + n); 0.436364 for valence 4 (the neighbours cancel).
  // Level by level the corner vertex (vertex 0 keeps its index) closes in on it, each step
  // by the subdominant eigenvalue's factor or faster
  const double beta = (0.625 - 0.375 * 0.375) / 4, chi = 1 / (3 / (8 * beta) + 4), limit = 1 - 4 * chi;
  double last_gap = 1 - limit;
  for (int levels = 1; levels <= 3; ++levels) {
    const LoopSubdivision s(t, 6, levels);
    EXPECT_EQ(s.indices().size(), 24u * (1u << (2 * levels)));
    const double gap = std::abs(double(s.refine(p, 3)[0]) - limit);
    std::printf("level %d: corner at %.6f, the limit %.6f\n", levels, double(s.refine(p, 3)[0]), limit);
    EXPECT_LT(gap, 0.6 * last_gap) << levels;
    last_gap = gap;
  }
  EXPECT_LT(last_gap, 0.003);  // measured 0.0016
}

TEST(LoopSubdivision, AFlatPatchStaysFlatItsBoundaryOnItsLinesAndItsCornersFixed) {
  // a 4 x 4 grid of squares on [0, 1]^2 in z = 0.2 x - 0.1 y + 0.3, each cut into two triangles
  const int n = 5;
  std::vector<float> p;
  std::vector<std::uint32_t> t;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float x = float(i) / (n - 1), y = float(j) / (n - 1);
      p.insert(p.end(), {x, y, 0.2f * x - 0.1f * y + 0.3f});
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const std::uint32_t a = std::uint32_t(j * n + i), b = a + 1, c = a + n, d = c + 1;
      t.insert(t.end(), {a, b, d, a, d, c});
    }
  std::vector<float> rest;  // the patch's own layout as its uvs: its 4 corners turn by 90 degrees
  for (std::size_t v = 0; v < p.size(); v += 3) rest.insert(rest.end(), {p[v], p[v + 1]});
  const LoopSubdivision s(t, std::size_t(n * n), 2, rest);
  const std::vector<float> q = s.refine(p, 3);
  int on_boundary = 0;
  for (std::size_t v = 0; v < s.vertex_count(); ++v) {
    const float x = q[3 * v], y = q[3 * v + 1], z = q[3 * v + 2];
    EXPECT_NEAR(z, 0.2f * x - 0.1f * y + 0.3f, 1e-6f) << v;
    EXPECT_GE(x, -1e-6f);
    EXPECT_LE(x, 1 + 1e-6f);
    EXPECT_GE(y, -1e-6f);
    EXPECT_LE(y, 1 + 1e-6f);
    if (std::abs(x) < 1e-6f || std::abs(x - 1) < 1e-6f || std::abs(y) < 1e-6f || std::abs(y - 1) < 1e-6f) ++on_boundary;
  }
  // the boundary keeps its 4 x 16 points on the square's sides (a crease: its points move
  // along it only)
  EXPECT_EQ(on_boundary, 64);
  // the four corners stay put (the layout turns by 90 degrees there)
  for (const std::size_t v : {std::size_t(0), std::size_t(n - 1), std::size_t(n * (n - 1)), std::size_t(n * n - 1)}) {
    EXPECT_NEAR(q[3 * v], p[3 * v], 1e-6f) << v;
    EXPECT_NEAR(q[3 * v + 1], p[3 * v + 1], 1e-6f) << v;
  }
  // without the layout a corner of one triangle stays, one of two is rounded off the sides
  const std::vector<float> r = LoopSubdivision(t, std::size_t(n * n), 1).refine(p, 3);
  EXPECT_NEAR(r[3 * (n - 1)], 1.0f, 1e-6f);  // (1, 0): one triangle
  EXPECT_GT(r[0], 0.01f);                    // (0, 0): two triangles, rounded inwards
  // uvs (2 a vertex) refine by the same stencils; bad input is refused
  std::vector<float> uv(2 * std::size_t(n * n), 0.5f);
  for (float u : s.refine(uv, 2)) EXPECT_NEAR(u, 0.5f, 1e-6f);
  EXPECT_THROW(s.refine(uv, 3), std::invalid_argument);
  EXPECT_THROW(LoopSubdivision(t, 3, 1), std::invalid_argument);
  EXPECT_THROW(LoopSubdivision(t, std::size_t(n * n), 4), std::invalid_argument);
  EXPECT_THROW(LoopSubdivision(t, std::size_t(n * n), 1, {0.0f, 1.0f}), std::invalid_argument);
}

// A refined vertex draws on the coarse vertices of its stencil: the octahedron's first
// level, an original vertex on itself and its 4 neighbours, an edge point on the edge's
// ends and the two opposite vertices; out of range refused
TEST(LoopSubdivision, ARefinedVertexDrawsOnItsStencilsCoarseVerticesAlone) {
  std::vector<float> p;
  std::vector<std::uint32_t> t;
  octahedron(p, t);
  const LoopSubdivision s(t, 6, 1);
  std::vector<char> all(6, 1), no_top(6, 1), tip(6, 0);
  no_top[4] = 0;
  tip[0] = 1;
  EXPECT_TRUE(s.draws_only_on(0, all));
  EXPECT_FALSE(s.draws_only_on(0, tip));  // vertex 0 and its neighbours 2, 3, 4, 5
  EXPECT_FALSE(s.draws_only_on(0, no_top));
  no_top[4] = 1, no_top[1] = 0;  // vertex 1 is opposite 0: not in its stencil
  EXPECT_TRUE(s.draws_only_on(0, no_top));
  EXPECT_THROW(s.draws_only_on(s.vertex_count(), all), std::invalid_argument);
  EXPECT_THROW(s.draws_only_on(0, std::vector<char>(5, 1)), std::invalid_argument);
}

// Two panels in the plane z = 0 sewn along the curve x = 0.03 sin(pi y / 0.4), y in [0, 0.4]:
// the left one has 9 vertices along it, the right one 7 (a grid of nu columns each); the
// sides' boundaries, each refined on its own, part by a fraction of a millimetre
struct SewnPanels {
  Mesh mesh;
  std::vector<std::uint32_t> left_side, right_side;
};
SewnPanels sewn_panels(float apart_m = 0) {
  SewnPanels out;
  const auto seam_x = [](float y) { return 0.03f * std::sin(float(M_PI) * y / 0.4f); };
  const int nu = 4;
  for (int panel = 0; panel < 2; ++panel) {
    const int nv = panel == 0 ? 9 : 7;
    const auto first = static_cast<std::uint32_t>(out.mesh.positions.size() / 3);
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const float u = float(i) / (nu - 1), y = 0.4f * float(j) / float(nv - 1), c = seam_x(y);
        const float x = panel == 0 ? -0.2f + u * (0.2f + c) : c + apart_m + u * (0.2f - c);
        out.mesh.positions.insert(out.mesh.positions.end(), {x, y, 0.0f});
        out.mesh.normals.insert(out.mesh.normals.end(), {0.0f, 0.0f, 1.0f});
        out.mesh.uvs.insert(out.mesh.uvs.end(), {x + 0.5f * float(panel), y});  // apart in the layout
        if (panel == 0 && i == nu - 1) out.left_side.push_back(first + static_cast<std::uint32_t>(j * nu + i));
        if (panel == 1 && i == 0) out.right_side.push_back(first + static_cast<std::uint32_t>(j * nu + i));
      }
    for (int j = 0; j + 1 < nv; ++j)
      for (int i = 0; i + 1 < nu; ++i) {
        const std::uint32_t a = first + static_cast<std::uint32_t>(j * nu + i), b = a + 1, c = a + nu, d = c + 1;
        out.mesh.indices.insert(out.mesh.indices.end(), {a, b, d, a, d, c});
      }
  }
  out.mesh.seams = {{out.left_side, out.right_side}};
  return out;
}

// `coarse` as `s` refines it: its indices, positions and uvs (no normals)
Mesh refined(const Mesh& coarse, const LoopSubdivision& s) {
  Mesh shown = coarse;
  shown.indices = s.indices();
  shown.positions = s.refine(coarse.positions, 3);
  shown.uvs = s.refine(coarse.uvs, 2);
  shown.normals.clear();
  return shown;
}

// the largest distance from a vertex of polyline a to polyline b
float widest_gap(const Mesh& m, const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  auto at = [&](std::uint32_t v) { return Vec3f(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]); };
  float widest = 0;
  for (std::uint32_t v : a) {
    float best = 1e30f;
    for (size_t i = 0; i + 1 < b.size(); ++i) {
      const Vec3f p = at(b[i]), e = at(b[i + 1]) - p;
      const float u = std::clamp((at(v) - p).dot(e) / e.squaredNorm(), 0.0f, 1.0f);
      best = std::min(best, (p + u * e - at(v)).norm());
    }
    widest = std::max(widest, best);
  }
  return widest;
}

// the shown vertices on a seam side's refined boundary, in order along it: those at the
// panel's seam edge (x near the curve), sorted by y
std::vector<std::uint32_t> side_along(const Mesh& m, int panel_sign) {
  std::vector<std::pair<float, std::uint32_t>> on;
  for (std::size_t v = 0; 3 * v < m.positions.size(); ++v) {
    const float x = m.positions[3 * v], y = m.positions[3 * v + 1];
    const float c = 0.03f * std::sin(float(M_PI) * y / 0.4f);
    const bool left = m.uvs[2 * v] < 0.15f;  // the left panel's layout
    if (std::abs(x - c) < 3e-3f && left == (panel_sign < 0)) on.emplace_back(y, static_cast<std::uint32_t>(v));
  }
  std::sort(on.begin(), on.end());
  std::vector<std::uint32_t> out;
  for (const auto& e : on) out.push_back(e.second);
  return out;
}

// Subdivided on their own, the two sides of a curved seam part by about half a millimetre
// (their control polygons differ, and Loop's boundary rule moves each vertex inwards by a
// share of its polygon's sagitta); close_seams moves each side's boundary points halfway to
// the other's and the widest gap falls to the refined chords' sagitta. A vertex on two
// seams' sides stays; a seam whose sides lie farther apart than half its spacing is the
// simulation's and stays open; bad indices throw
TEST(CloseSeams, TheTwoSidesOfACurvedSeamSubdividedApartMeetAgain) {
  const SewnPanels sewn = sewn_panels();
  const Mesh& coarse = sewn.mesh;
  for (const int levels : {1, 2}) {
    const LoopSubdivision s(coarse.indices, coarse.positions.size() / 3, levels, coarse.uvs);
    Mesh shown = refined(coarse, s);
    const std::vector<std::uint32_t> left = side_along(shown, -1), right = side_along(shown, 1);
    const std::size_t per_edge = levels == 1 ? 2 : 4;
    ASSERT_EQ(left.size(), 8 * per_edge + 1);  // 8 coarse edges, their points, and the end
    ASSERT_EQ(right.size(), 6 * per_edge + 1);
    const float before = std::max(widest_gap(shown, left, right), widest_gap(shown, right, left));
    EXPECT_GT(before, 2e-4f);
    EXPECT_LT(before, 1e-3f);
    EXPECT_EQ(close_seams(coarse, &s, shown), static_cast<int>(left.size() + right.size()));
    // what is left is the sagitta of the refined chords on the curve: a quarter of a
    // coarse chord's at one level, a sixteenth at two
    const float after = std::max(widest_gap(shown, left, right), widest_gap(shown, right, left));
    EXPECT_LT(after, (levels == 1 ? 0.3f : 0.1f) * before) << levels << " levels, before " << before;
  }
  // unrefined, the two coarse polylines (9 and 7 vertices on one curve) zigzag about each
  // other by their chords' sagitta, which moving their vertices does not take away
  Mesh flat = coarse;
  const float flat_before = std::max(widest_gap(flat, sewn.left_side, sewn.right_side), widest_gap(flat, sewn.right_side, sewn.left_side));
  EXPECT_EQ(close_seams(coarse, nullptr, flat), 9 + 7);
  EXPECT_LE(std::max(widest_gap(flat, sewn.left_side, sewn.right_side), widest_gap(flat, sewn.right_side, sewn.left_side)),
            flat_before);
  // a second seam over the top three vertices of each side: those lie on two sides (a
  // corner where seams meet) and stay, the other 6 + 4 move
  Mesh two = coarse;
  two.seams.emplace_back(std::vector<std::uint32_t>(sewn.left_side.end() - 3, sewn.left_side.end()),
                         std::vector<std::uint32_t>(sewn.right_side.end() - 3, sewn.right_side.end()));
  Mesh cornered = coarse;
  EXPECT_EQ(close_seams(two, nullptr, cornered), 6 + 4);
  for (const std::vector<std::uint32_t>& side : {two.seams[1].first, two.seams[1].second})
    for (std::uint32_t v : side)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(cornered.positions[3 * v + c], coarse.positions[3 * v + c]) << v;
  // the right panel 4 cm off (the seam's spacing is 5.8 cm): left open
  const SewnPanels apart = sewn_panels(0.04f);
  Mesh open = apart.mesh;
  EXPECT_EQ(close_seams(apart.mesh, nullptr, open), 0);
  EXPECT_EQ(open.positions, apart.mesh.positions);
  // bad input
  Mesh bad = coarse;
  bad.seams = {{{0, 999}, sewn.right_side}};
  EXPECT_THROW(close_seams(bad, nullptr, flat), std::invalid_argument);
  bad.seams = {{{0}, sewn.right_side}};
  EXPECT_THROW(close_seams(bad, nullptr, flat), std::invalid_argument);
}

// Moved halfway, the two sides' polylines still cross between their vertices (each bends at
// its own), leaving slivers of background between them where they part; close_seams fills
// those with triangles of the two sides: every edge along one side that stays a boundary
// edge has the other panel just beyond it (the panels overlap there), every edge is used
// once each way (the fill faces as the panels do), and a seam left open gets none. The
// panels lie in z = 0, wound counter-clockwise
TEST(CloseSeams, TheSliversBetweenTheTwoSidesAreFilledSoNoCrackIsLeft) {
  const SewnPanels sewn = sewn_panels();
  const Mesh& coarse = sewn.mesh;
  const auto check = [&](const Mesh& shown, const std::vector<std::uint32_t>& left, const std::vector<std::uint32_t>& right,
                         const std::string& what) {
    std::vector<char> side(shown.positions.size() / 3, 0);
    for (std::uint32_t v : left) side[v] = 1;
    for (std::uint32_t v : right) side[v] = 2;
    const auto xy = [&](std::uint32_t v) { return Eigen::Vector2f(shown.positions[3 * v], shown.positions[3 * v + 1]); };
    const auto covered = [&](const Eigen::Vector2f& p) {
      const auto cross = [](const Eigen::Vector2f& a, const Eigen::Vector2f& b) { return a.x() * b.y() - a.y() * b.x(); };
      for (size_t t = 0; t + 2 < shown.indices.size(); t += 3) {
        const Eigen::Vector2f a = xy(shown.indices[t]), b = xy(shown.indices[t + 1]), c = xy(shown.indices[t + 2]);
        if (cross(b - a, p - a) >= 0 && cross(c - b, p - b) >= 0 && cross(a - c, p - c) >= 0) return true;
      }
      return false;
    };
    int open = 0, along_a_side = 0;
    for (const auto& [a, b] : boundary_edges(shown.indices)) {
      if (!side[a] || side[a] != side[b]) continue;
      ++along_a_side;
      const Eigen::Vector2f e = xy(b) - xy(a), outward(e.y(), -e.x());  // the panel lies to the left
      if (!covered(0.5f * (xy(a) + xy(b)) + 1e-5f * outward.normalized())) ++open;
    }
    EXPECT_EQ(open, 0) << what << ": of " << along_a_side << " boundary edges along a side";
    std::vector<std::pair<std::uint32_t, std::uint32_t>> directed;
    for (size_t t = 0; t + 2 < shown.indices.size(); t += 3)
      for (size_t k = 0; k < 3; ++k) directed.emplace_back(shown.indices[t + k], shown.indices[t + (k + 1) % 3]);
    std::sort(directed.begin(), directed.end());
    EXPECT_EQ(std::adjacent_find(directed.begin(), directed.end()), directed.end()) << what << ": an edge used twice one way";
  };
  Mesh flat = coarse;
  close_seams(coarse, nullptr, flat);
  EXPECT_GT(flat.indices.size(), coarse.indices.size());
  check(flat, sewn.left_side, sewn.right_side, "unrefined");
  for (const int levels : {1, 2}) {
    const LoopSubdivision s(coarse.indices, coarse.positions.size() / 3, levels, coarse.uvs);
    Mesh shown = refined(coarse, s);
    const std::vector<std::uint32_t> left = side_along(shown, -1), right = side_along(shown, 1);
    close_seams(coarse, &s, shown);
    check(shown, left, right, std::to_string(levels) + " levels");
  }
  const SewnPanels apart = sewn_panels(0.04f);
  Mesh open = apart.mesh;
  close_seams(apart.mesh, nullptr, open);
  EXPECT_EQ(open.indices, apart.mesh.indices);
}

}  // namespace
}  // namespace drape::render
