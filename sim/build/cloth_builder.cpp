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

// appends one grid family of a sheet to a link set; k_axis[axis] is the interior
// constant, scaled by the link's weight (its share of a full strip)
void append_links(const std::vector<GridLink>& links, const Matrix3X& x, const Real k_axis[4],
                  Real c, LinkSet& out) {
  for (const GridLink& l : links) {
    out.i.push_back(l.a);
    out.j.push_back(l.b);
    out.rest_length_m.push_back((x.col(l.b) - x.col(l.a)).norm());
    out.stiffness_N_per_m.push_back(l.weight * k_axis[l.axis]);
    out.damping_N_s_per_m.push_back(l.weight * c);
    out.axis.push_back(l.axis);
  }
}

void append_hinges(const std::vector<GridHinge>& hinges, const Matrix3X& x, Real k_u, Real k_v,
                   HingeSet& out) {
  for (const GridHinge& h : hinges) {
    const Real k = h.weight * (h.axis == 0 ? k_u : k_v);
    if (k <= 0) continue;
    out.a.push_back(h.a);
    out.m.push_back(h.m);
    out.b.push_back(h.b);
    out.stiffness_N_m.push_back(k);
    out.rest_length_m.push_back((x.col(h.m) - x.col(h.a)).norm() + (x.col(h.b) - x.col(h.m)).norm());
    out.axis.push_back(h.axis);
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
             LinkSet{"shear", {}, {}, {}, {}, {}, {}}};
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
    // the 12-neighbour links and hinges, with constants from the fabric and the spacing
    const GridLinks g = grid_links(first, s.count_u, s.count_v);
    const GridConstants k = map_to_grid(s.fabric, du, dv, s.grain_angle_deg * M_PI / 180);
    const Real k_stretch[4] = {k.stretch_u_N_per_m, k.stretch_v_N_per_m, 0, 0};
    const Real k_shear[4] = {0, 0, k.shear_N_per_m, k.shear_minus_N_per_m};
    append_links(g.stretch, m.rest_position_m, k_stretch, s.fabric.damping_N_s_per_m, m.links[0]);
    if (k.shear_N_per_m > 0 || k.shear_minus_N_per_m > 0)
      append_links(g.shear, m.rest_position_m, k_shear, s.fabric.damping_N_s_per_m, m.links[1]);
    append_hinges(g.bend, m.rest_position_m, k.bend_u_N_m, k.bend_v_N_m, m.hinges);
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
  // drop empty families (a fabric without shear rigidity), join the triangles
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
  // a hinge whose middle and one end are pinned is the root of a clamped thread: the
  // clamp holds the slope on one side only, so the central difference of the slopes
  // sees half the root curvature; the ghost-point (mirrored) clamp doubles its stiffness
  for (Index k = 0; k < m.hinges.size(); ++k) {
    const bool pa = m.pinned[size_t(m.hinges.a[k])], pm = m.pinned[size_t(m.hinges.m[k])],
               pb = m.pinned[size_t(m.hinges.b[k])];
    if (pm && pa != pb) m.hinges.stiffness_N_m[k] *= 2;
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
