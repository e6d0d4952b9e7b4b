// The 12-neighbour topology, masses and placement of a built sheet.
#include <gtest/gtest.h>

#include <map>

#include "sim/builder/cloth_builder.h"
#include "sim/mesh/grid.h"

namespace drape {
namespace {

ClothModel sheet(Index nu, Index nv, Real w, Real h, Real density) {
  SheetSpec s;
  s.count_u = nu;
  s.count_v = nv;
  s.width_m = w;
  s.height_m = h;
  s.fabric.density_kg_m2 = density;
  ClothBuilder b;
  b.add_sheet(s);
  return b.finalize();
}

// partners of particle p in one family
int degree(const LinkSet& s, Index p) {
  int d = 0;
  for (Index k = 0; k < s.size(); ++k) d += (s.i[k] == p) + (s.j[k] == p);
  return d;
}

// second neighbours of p through a bending hinge
int bend_degree(const HingeSet& h, Index p) {
  int d = 0;
  for (Index k = 0; k < h.size(); ++k) d += (h.a[k] == p) + (h.b[k] == p);
  return d;
}

TEST(ClothBuilder, InteriorParticleHasTwelveNeighbours) {
  const ClothModel m = sheet(7, 6, 0.6, 0.5, 0.1);
  const Index interior = 3 + 7 * 3;  // (3, 3): at least 2 nodes from every edge
  EXPECT_EQ(degree(*m.find_links("stretch"), interior), 4);
  EXPECT_EQ(degree(*m.find_links("shear"), interior), 4);
  EXPECT_EQ(bend_degree(m.hinges, interior), 4);
  // a corner: 2 stretch, 1 shear, 2 bend
  EXPECT_EQ(degree(*m.find_links("stretch"), 0), 2);
  EXPECT_EQ(degree(*m.find_links("shear"), 0), 1);
  EXPECT_EQ(bend_degree(m.hinges, 0), 2);
}

TEST(ClothBuilder, LinkCountsAndRestLengths) {
  const Index nu = 9, nv = 5;
  const Real w = 0.8, h = 0.2;
  const ClothModel m = sheet(nu, nv, w, h, 0.1);
  const LinkSet& st = *m.find_links("stretch");
  const LinkSet& sh = *m.find_links("shear");
  const HingeSet& be = m.hinges;
  EXPECT_EQ(st.size(), (nu - 1) * nv + nu * (nv - 1));
  EXPECT_EQ(sh.size(), 2 * (nu - 1) * (nv - 1));
  EXPECT_EQ(be.size(), (nu - 2) * nv + nu * (nv - 2));
  const Real du = w / (nu - 1), dv = h / (nv - 1);
  for (Index k = 0; k < st.size(); ++k)
    EXPECT_NEAR(st.rest_length_m[k], st.axis[k] == 0 ? du : dv, 1e-15);
  for (Index k = 0; k < sh.size(); ++k) EXPECT_NEAR(sh.rest_length_m[k], std::hypot(du, dv), 1e-15);
  for (Index k = 0; k < be.size(); ++k) {
    EXPECT_NEAR(be.rest_length_m[k], be.axis[k] == 0 ? 2 * du : 2 * dv, 1e-15);
    EXPECT_EQ(be.m[k] - be.a[k], be.b[k] - be.m[k]);  // the middle particle is between
  }
  // links and hinges along an edge carry half a strip: half the interior constant
  for (Index k = 0; k < st.size(); ++k) {
    const Index row = st.i[k] / nu, col = st.i[k] % nu;
    const bool edge = st.axis[k] == 0 ? (row == 0 || row == nv - 1) : (col == 0 || col == nu - 1);
    const Real interior = st.axis[k] == 0 ? map_to_grid(Fabric{}, du, dv).stretch_u_N_per_m
                                          : map_to_grid(Fabric{}, du, dv).stretch_v_N_per_m;
    EXPECT_NEAR(st.stiffness_N_per_m[k], edge ? interior / 2 : interior, 1e-9 * interior);
  }
}

TEST(ClothBuilder, MassIsDensityTimesRepresentedArea) {
  const ClothModel m = sheet(11, 6, 1.0, 0.5, 0.15);
  EXPECT_NEAR(m.mass_kg.sum(), 0.15 * 1.0 * 0.5, 1e-15);
  const Real cell = 0.1 * 0.1;
  EXPECT_NEAR(m.mass_kg[0], 0.15 * cell / 4, 1e-15);            // corner
  EXPECT_NEAR(m.mass_kg[5], 0.15 * cell / 2, 1e-15);            // bottom edge
  EXPECT_NEAR(m.mass_kg[5 + 11 * 3], 0.15 * cell, 1e-15);       // interior
}

TEST(ClothBuilder, PlacementRotatesThenTranslates) {
  SheetSpec s;
  s.count_u = 3;
  s.count_v = 3;
  s.width_m = 2;
  s.height_m = 2;
  s.center_m = Vec3(1, 2, 3);
  s.rotation = rotation_from_degrees(Vec3(-90, 0, 0));
  ClothBuilder b;
  b.add_sheet(s);
  const ClothModel m = b.finalize();
  // the sheet lies flat: local +y (warp) goes to -z, the normal +z goes to +y
  EXPECT_NEAR((m.rest_position_m.col(4) - Vec3(1, 2, 3)).norm(), 0, 1e-12);
  EXPECT_NEAR((m.rest_position_m.col(8) - Vec3(2, 2, 2)).norm(), 0, 1e-12);
  const Vec3 e1 = m.rest_position_m.col(1) - m.rest_position_m.col(0);
  const Vec3 e2 = m.rest_position_m.col(3) - m.rest_position_m.col(0);
  EXPECT_GT(e1.cross(e2).normalized().y(), 1 - 1e-12);
}

TEST(ClothBuilder, PinsHaveZeroInverseMass) {
  SheetSpec s;
  s.count_u = 4;
  s.count_v = 4;
  s.pins = {{0, 3}, {3, 3}, {3, 3}};
  ClothBuilder b;
  b.add_sheet(s);
  const ClothModel m = b.finalize();
  for (Index p = 0; p < m.num_particles; ++p) {
    const bool pinned = p == 12 || p == 15;
    EXPECT_EQ(m.pinned[static_cast<size_t>(p)], pinned ? 1 : 0);
    EXPECT_EQ(m.inv_mass_per_kg[p] == 0, pinned);
  }
}

TEST(Grid, TrianglesCoverEveryCellCounterClockwise) {
  const auto tri = grid_triangles(0, 4, 3);
  EXPECT_EQ(tri.cols(), 2 * 3 * 2);
  // in the rest layout (u, v) every triangle has positive signed area
  for (Index t = 0; t < tri.cols(); ++t) {
    auto uv = [](Index p) { return Eigen::Vector2d(p % 4, p / 4); };
    const Eigen::Vector2d a = uv(tri(0, t)), b = uv(tri(1, t)), c = uv(tri(2, t));
    const double area2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    EXPECT_NEAR(area2, 1.0, 1e-15);
  }
}

}  // namespace
}  // namespace drape
