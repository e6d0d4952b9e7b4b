// A garment's free edges drawn on the pattern's outline: boundary vertices moved to the
// outline's nearest point through the local uv-to-position map (exact for an affine
// panel), seams and far vertices left alone, and the pictures' cloth then covering the
// outline's area.
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/draw/true_outline.h"

namespace drape {
namespace {

// a grid of cells of 0.1 m over [0, 0.9] x [0, 0.9] in the rest layout, the cell at the
// top right corner dropped (a step), placed in 3D by an affine map: turned, scaled by
// 1.1, tilted out of the plane, moved
struct Panel {
  MeshFrame frame;
  Eigen::Matrix<Real, 3, 2> a;
  Vec3 b = Vec3(0.3, 1.2, -0.4);
  Vec3 place(const Vec2& u) const { return a * u + b; }
  Panel() {
    a << 1.1 * std::cos(0.3), -1.1 * std::sin(0.3), 1.1 * std::sin(0.3), 1.1 * std::cos(0.3), 0.2, -0.1;
    const int m = 10;  // nodes a side
    frame.positions_m.resize(3, m * m);
    frame.uv_m.resize(2, m * m);
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const Vec2 u(0.1 * i, 0.1 * j);
        frame.uv_m.col(j * m + i) = u;
        frame.positions_m.col(j * m + i) = place(u);
      }
    std::vector<Eigen::Matrix<Index, 3, 1>> tris;
    for (int j = 0; j + 1 < m; ++j)
      for (int i = 0; i + 1 < m; ++i) {
        if (i == m - 2 && j == m - 2) continue;  // the dropped cell
        const Index p = j * m + i;
        tris.push_back({p, p + 1, p + m + 1});
        tris.push_back({p, p + m + 1, p + m});
      }
    frame.triangles.resize(3, static_cast<Index>(tris.size()));
    for (std::size_t t = 0; t < tris.size(); ++t) frame.triangles.col(static_cast<Index>(t)) = tris[t];
    frame.groups = {{"front", 0}};
  }
  std::vector<float> positions() const {
    std::vector<float> p;
    for (Index v = 0; v < frame.positions_m.cols(); ++v)
      for (int k = 0; k < 3; ++k) p.push_back(float(frame.positions_m(k, v)));
    return p;
  }
  std::vector<float> uvs() const {
    std::vector<float> p;
    for (Index v = 0; v < frame.uv_m.cols(); ++v)
      for (int k = 0; k < 2; ++k) p.push_back(float(frame.uv_m(k, v)));
    return p;
  }
};

// the outline: the square [0, 0.95]^2, its top right corner cut off along x + y = 1.8
const std::vector<PanelOutline> kOutline{{"front", {{0, 0}, {0.95, 0}, {0.95, 0.85}, {0.85, 0.95}, {0, 0.95}}}};

TEST(TrueOutline, FreeEdgesMoveOntoTheOutlineThroughThePanelsMap) {
  const Panel p;
  std::vector<float> pos = p.positions(), uv = p.uvs();
  const OutlineSnap s = snap_boundary_to_outlines(p.frame, kOutline, 0.15, pos, uv);
  // the boundary: the step's corner (0.8, 0.8) on it, (0.9, 0.9) on no triangle; the
  // vertices on the left and bottom sides are on the outline already
  int on_outline = 0;
  for (Index v = 0; v < p.frame.positions_m.cols(); ++v) {
    const Vec2 u0 = p.frame.uv_m.col(v);
    const Vec2 u(uv[size_t(2 * v)], uv[size_t(2 * v + 1)]);
    const Vec3 x(pos[size_t(3 * v)], pos[size_t(3 * v + 1)], pos[size_t(3 * v + 2)]);
    // every vertex, moved or not, is where the affine map puts its (new) uv
    EXPECT_LT((x - p.place(u)).norm(), 1e-6) << v;
    if ((u - u0).norm() > 1e-6) {
      ++on_outline;
      const bool right = std::abs(u.x() - 0.95) < 1e-6, top = std::abs(u.y() - 0.95) < 1e-6,
                 cut = std::abs(u.x() + u.y() - 1.8) < 1e-6;
      EXPECT_TRUE(right || top || cut) << "(" << u.x() << ", " << u.y() << ")";
    }
  }
  // the right side's (0.9, 0.1..0.8) and the top's (0.1..0.8, 0.9) ((0.9, 0) and (0, 0.9)
  // lie on the outline's bottom and left sides), and the step's corner (0.8, 0.8) onto the cut
  EXPECT_EQ(on_outline, 8 + 8 + 1);
  EXPECT_EQ(s.moved, 17);
  // the longest: the step's corner to the cut, (1.8 - 1.6) / sqrt(2)
  EXPECT_NEAR(s.largest_m, 0.2 / std::sqrt(2.0), 1e-12);
}

TEST(TrueOutline, SeamsFarVerticesAndOtherPanelsStay) {
  Panel p;
  // the right side (x = 0.9) is sewn
  MeshFrame::Lines seam{"side", {{}}};
  for (int j = 0; j < 9; ++j) seam.polylines[0].push_back(j * 10 + 9);
  p.frame.lines.push_back(seam);
  std::vector<float> pos = p.positions(), uv = p.uvs();
  OutlineSnap s = snap_boundary_to_outlines(p.frame, kOutline, 0.15, pos, uv);
  EXPECT_EQ(s.moved, 9);  // the top's 8 and the step's corner
  for (int j = 0; j < 9; ++j) EXPECT_FLOAT_EQ(uv[size_t(2 * (j * 10 + 9))], 0.9f);
  // a limit under every distance moves nothing
  pos = p.positions();
  uv = p.uvs();
  s = snap_boundary_to_outlines(p.frame, kOutline, 0.04, pos, uv);
  EXPECT_EQ(s.moved, 0);
  // an outline of another panel's name: nothing
  s = snap_boundary_to_outlines(p.frame, {{"back", kOutline[0].points}}, 0.15, pos, uv);
  EXPECT_EQ(s.moved, 0);
  EXPECT_EQ(pos, p.positions());
}

}  // namespace
}  // namespace drape
