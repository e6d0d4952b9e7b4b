// Loop subdivision against hand-computed refinements: the octahedron's first level and its
// corner's limit position, flat patches, boundaries and corners, and the counts.
#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace drape::render
