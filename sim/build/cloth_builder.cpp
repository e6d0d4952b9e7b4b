#include "sim/build/cloth_builder.h"

#include <cmath>

#include <Eigen/Geometry>

#include "sim/core/check.h"
#include "sim/mesh/grid.h"

namespace drape {

void ClothBuilder::add_sheet(const SheetSpec& sheet) {
  DRAPE_CHECK(sheet.count_u >= 2 && sheet.count_v >= 2);
  DRAPE_CHECK(sheet.width_m > 0 && sheet.height_m > 0);
  DRAPE_CHECK(sheet.fabric.density_kg_m2 > 0);
  sheets_.push_back(sheet);
}

namespace {

// appends one grid family of a sheet to a link set with the fabric's constants
void append_links(const std::vector<GridLink>& links, const Matrix3X& x, Real k, Real c,
                  LinkSet& out) {
  for (const GridLink& l : links) {
    out.i.push_back(l.a);
    out.j.push_back(l.b);
    out.rest_length_m.push_back((x.col(l.b) - x.col(l.a)).norm());
    out.stiffness_N_per_m.push_back(k);
    out.damping_N_s_per_m.push_back(c);
    out.axis.push_back(l.axis);
  }
}

}  // namespace

ClothModel ClothBuilder::finalize() const {
  ClothModel m;
  Index n = 0;
  for (const SheetSpec& s : sheets_) n += s.count_u * s.count_v;
  m.num_particles = n;
  m.mass_kg.setZero(n);
  m.area_m2.setZero(n);
  m.pinned.assign(static_cast<size_t>(n), 0);
  m.rest_position_m.setZero(3, n);
  m.rest_uv_m.setZero(2, n);
  m.links = {LinkSet{"stretch", {}, {}, {}, {}, {}, {}},
             LinkSet{"shear", {}, {}, {}, {}, {}, {}},
             LinkSet{"bend", {}, {}, {}, {}, {}, {}}};
  std::vector<Eigen::Matrix<Index, 3, Eigen::Dynamic>> tris;
  Index first = 0, num_tris = 0;
  for (const SheetSpec& s : sheets_) {
    const Real du = s.width_m / Real(s.count_u - 1);
    const Real dv = s.height_m / Real(s.count_v - 1);
    // rest layout, placement and the area each particle stands for
    for (Index v = 0; v < s.count_v; ++v) {
      for (Index u = 0; u < s.count_u; ++u) {
        const Index p = first + u + s.count_u * v;
        const Real lu = u * du, lv = v * dv;
        m.rest_uv_m.col(p) << lu, lv;
        const Vec3 local(lu - s.width_m / 2, lv - s.height_m / 2, 0);
        m.rest_position_m.col(p) = s.center_m + s.rotation * local;
        const Real wu = (u == 0 || u == s.count_u - 1) ? 0.5 : 1.0;
        const Real wv = (v == 0 || v == s.count_v - 1) ? 0.5 : 1.0;
        m.area_m2[p] = wu * du * wv * dv;
        m.mass_kg[p] = s.fabric.density_kg_m2 * m.area_m2[p];
      }
    }
    // the 12-neighbour links
    const GridLinks g = grid_links(first, s.count_u, s.count_v);
    const Fabric& f = s.fabric;
    append_links(g.stretch, m.rest_position_m, f.stretch_N_per_m, f.damping_N_s_per_m, m.links[0]);
    append_links(g.shear, m.rest_position_m, f.shear_N_per_m, f.damping_N_s_per_m, m.links[1]);
    append_links(g.bend, m.rest_position_m, f.bend_N_per_m, f.damping_N_s_per_m, m.links[2]);
    // pins
    for (const auto& [u, v] : s.pins) {
      DRAPE_CHECK(u >= 0 && u < s.count_u && v >= 0 && v < s.count_v);
      m.pinned[static_cast<size_t>(first + u + s.count_u * v)] = 1;
    }
    tris.push_back(grid_triangles(first, s.count_u, s.count_v));
    num_tris += static_cast<Index>(tris.back().cols());
    m.panels.push_back({s.name, first, s.count_u, s.count_v});
    first += s.count_u * s.count_v;
  }
  // drop empty families (a 2 x 2 sheet has no bend links), join the triangles
  std::vector<LinkSet> kept;
  for (LinkSet& s : m.links)
    if (s.size() > 0) kept.push_back(std::move(s));
  m.links = std::move(kept);
  m.triangles.resize(3, num_tris);
  Index t = 0;
  for (const auto& block : tris) {
    m.triangles.middleCols(t, block.cols()) = block;
    t += static_cast<Index>(block.cols());
  }
  m.inv_mass_per_kg.setZero(n);
  for (Index p = 0; p < n; ++p)
    m.inv_mass_per_kg[p] = m.pinned[static_cast<size_t>(p)] ? 0 : 1 / m.mass_kg[p];
  return m;
}

Eigen::Matrix<Real, 3, 3> rotation_from_degrees(const Vec3& angles_deg) {
  const Vec3 r = angles_deg * (M_PI / 180.0);
  using AA = Eigen::AngleAxis<Real>;
  return (AA(r.z(), Vec3::UnitZ()) * AA(r.y(), Vec3::UnitY()) * AA(r.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

}  // namespace drape
