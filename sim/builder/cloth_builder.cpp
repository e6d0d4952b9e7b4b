#include "sim/builder/cloth_builder.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "sim/core/check.h"
#include "sim/core/det_math.h"

namespace drape {

namespace {
Real cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace


void ClothBuilder::add_sheet(const SheetSpec& sheet) {
  DRAPE_CHECK(sheet.count_u >= 2 && sheet.count_v >= 2);
  DRAPE_CHECK(sheet.width_m > 0 && sheet.height_m > 0);
  DRAPE_CHECK(sheet.fabric.density_kg_m2 > 0);
  // a full rectangle of even spacing, its rest layout from (0, 0), centred by the placement
  PanelSpec p;
  p.name = sheet.name;
  p.fabric = sheet.fabric;
  p.grain_angle_deg = sheet.grain_angle_deg;
  p.in_plane = sheet.in_plane;
  PanelGrid& g = p.grid;
  g.count_u = sheet.count_u;
  g.count_v = sheet.count_v;
  g.uv_m.resize(2, g.count_u * g.count_v);
  g.present.assign(static_cast<std::size_t>(g.count_u * g.count_v), 1);
  const Real du = sheet.width_m / Real(sheet.count_u - 1), dv = sheet.height_m / Real(sheet.count_v - 1);
  for (Index v = 0; v < g.count_v; ++v)
    for (Index u = 0; u < g.count_u; ++u) g.uv_m.col(g.lattice(u, v)) << Real(u) * du, Real(v) * dv;
  p.placement.origin_m = sheet.center_m - sheet.rotation * Vec3(sheet.width_m / 2, sheet.height_m / 2, 0);
  p.placement.rotation = sheet.rotation;
  for (const auto& [u, v] : sheet.pins) {
    DRAPE_CHECK(u >= 0 && u < sheet.count_u && v >= 0 && v < sheet.count_v);
    p.pins.push_back(g.lattice(u, v));
  }
  panels_.push_back(std::move(p));
}

void ClothBuilder::add_panel(PanelSpec panel) {
  DRAPE_CHECK(panel.fabric.density_kg_m2 > 0);
  DRAPE_CHECK(panel.grid.uv_m.cols() == panel.grid.count_u * panel.grid.count_v);
  DRAPE_CHECK(panel.grid.num_nodes() > 0);
  panels_.push_back(std::move(panel));
}

Vec3 PanelPlacement::place(const Eigen::Matrix<Real, 2, 1>& p) const {
  if (kind == Kind::flat) return origin_m + rotation * Vec3(p.x(), p.y(), 0);
  const Real theta = angle_deg * M_PI / 180 + p.x() / radius_m;
  return Vec3(origin_m.x() + radius_m * det::sin(theta), origin_m.y() + p.y(), origin_m.z() + radius_m * det::cos(theta));
}

namespace {

// the constants of one cell: its spacing (means of opposite edges) and the grain's angle
// to its u direction; consecutive cells of one shape share one evaluation
class CellConstants {
 public:
  using Mode = PanelSpec::OffGrainCells;
  CellConstants(const Fabric& f, Real grain_rad, Mode mode, bool all_membrane)
      : fabric_(f), grain_(grain_rad), mode_(mode), all_membrane_(all_membrane) {}
  const GridConstants& at(const Vec2& p00, const Vec2& p10, const Vec2& p11, const Vec2& p01) {
    const Real du = ((p10 - p00).norm() + (p11 - p01).norm()) / 2, dv = ((p01 - p00).norm() + (p11 - p10).norm()) / 2;
    const Vec2 u = (p10 - p00) + (p11 - p01);
    const Real angle = grain_ - det::atan2(u.y(), u.x());
    if (!(valid_ && du == du_ && dv == dv_ && angle == angle_)) {
      Real used = angle;
      squashed_ = membrane_ = false;
      if (all_membrane_) {
        k_ = hinge_constants(fabric_, du, dv, angle);
        membrane_ = true;
      } else if (mode_ == Mode::error) {
        k_ = map_to_grid(fabric_, du, dv, angle);
      } else if (mode_ == Mode::membrane) {
        try {
          k_ = map_to_grid(fabric_, du, dv, angle);
        } catch (const std::invalid_argument&) {
          k_ = hinge_constants(fabric_, du, dv, angle);  // the membrane elements carry the rest
          membrane_ = true;
        }
      } else {
        try {
          k_ = map_to_grid_nearest(fabric_, du, dv, angle, used);
        } catch (const std::invalid_argument&) {
          // so elongated that no angle fits (a uniform grid's boundary cell squashed onto
          // the outline): fitted as the square of its area, which fits at every angle
          const Real side = std::sqrt(du * dv);
          k_ = map_to_grid_nearest(fabric_, side, side, angle, used);
          squashed_ = true;
        }
      }
      error_ = std::abs(angle - used);
      du_ = du, dv_ = dv, angle_ = angle, valid_ = true;
    }
    if (error_ > 0 || squashed_) {
      ++off_grain;
      worst_error = std::max(worst_error, error_);
    }
    if (squashed_) ++squashed;
    if (membrane_) ++membranes;
    ++evaluated;
    return k_;
  }
  /// whether the last cell's in-plane stiffness is left to membrane elements (its
  /// constants hold its hinges only)
  bool membrane() const { return membrane_; }
  Index off_grain = 0;   ///< cells fitted at another angle than theirs, or as squares
  Index squashed = 0;    ///< of those, cells fitted as the square of their area
  Index membranes = 0;   ///< cells left to membrane elements
  Index evaluated = 0;   ///< every cell
  Real worst_error = 0;  ///< the largest difference, rad

 private:
  const Fabric& fabric_;
  Real grain_;
  Mode mode_;
  bool all_membrane_;
  bool valid_ = false;
  Real du_ = 0, dv_ = 0, angle_ = 0, error_ = 0;
  bool squashed_ = false, membrane_ = false;
  GridConstants k_;
};

// a membrane element on the rest-layout triangle (a, b, c): its rest
// shape's inverse and the fabric's stiffness in the layout's axes; a triangle of no area
// (three nodes on one line of the outline) carries nothing and is left out
void add_membrane(ClothModel& m, Index a, Index b, Index c, const std::array<Real, 6>& stiffness) {
  const Vec2 eb = m.rest_uv_m.col(b) - m.rest_uv_m.col(a), ec = m.rest_uv_m.col(c) - m.rest_uv_m.col(a);
  const Real det = cross2(eb, ec);  // negative where the layout is mirrored: the inverse holds
  if (!(std::abs(det) > 1e-12 * (eb.squaredNorm() + ec.squaredNorm()))) return;
  MembraneSet& t = m.membranes;
  t.a.push_back(a);
  t.b.push_back(b);
  t.c.push_back(c);
  t.area_m2.push_back(std::abs(det) / 2);
  // [eb ec]^-1 = [ec.y -ec.x; -eb.y eb.x] / det, column-major
  t.rest_inverse.push_back({ec.y() / det, -eb.y() / det, -ec.x() / det, eb.x() / det});
  t.stiffness_N_per_m.push_back(stiffness);
}

// a link appended to a family
void add_link(const ClothModel& m, LinkSet& set, Index a, Index b, Real k, Real damping, std::uint8_t axis,
              Real compression = 1) {
  set.i.push_back(a);
  set.j.push_back(b);
  set.rest_length_m.push_back((m.rest_uv_m.col(b) - m.rest_uv_m.col(a)).norm());
  set.stiffness_N_per_m.push_back(k);
  set.damping_N_s_per_m.push_back(damping);
  set.axis.push_back(axis);
  set.compression.push_back(compression);
}

// A panel's cells: each one's constants at its own grain angle (kc, by cell), a quarter of
// its area to each corner, its two shear links and its two triangles
std::vector<GridConstants> add_cells(ClothModel& m, const PanelSpec& s, const PanelRange& range, CellConstants& cells,
                                     std::vector<Eigen::Matrix<Index, 3, 1>>& tris) {
  const PanelGrid& g = s.grid;
  const Index nu = g.count_u, nv = g.count_v;
  auto id = [&](Index i, Index j) { return range.at(i, j); };
  auto uv = [&](Index i, Index j) { return Vec2(g.uv_m.col(g.lattice(i, j))); };
  std::vector<GridConstants> kc(static_cast<size_t>(std::max<Index>(0, (nu - 1) * (nv - 1))));
  const Real c = s.fabric.damping_N_s_per_m;
  const std::array<Real, 6> sheet_stiffness = membrane_stiffness(s.fabric, s.grain_angle_deg * M_PI / 180);
  // the panel's orientation in its layout (the sum of its cells' signed areas): a cell
  // with a triangle facing the other way is folded, and no material fits it (a triangle
  // of no area is left out by add_membrane)
  Real orientation = 0;
  for (Index j = 0; j + 1 < nv; ++j)
    for (Index i = 0; i + 1 < nu; ++i)
      if (g.cell_present(i, j)) orientation += cross2(uv(i + 1, j) - uv(i, j), uv(i, j + 1) - uv(i, j));
  LinkSet& shear = m.links[1];
  for (Index j = 0; j + 1 < nv; ++j)
    for (Index i = 0; i + 1 < nu; ++i) {
      if (!g.cell_present(i, j)) continue;
      const Vec2 p00 = uv(i, j), p10 = uv(i + 1, j), p11 = uv(i + 1, j + 1), p01 = uv(i, j + 1);
      const GridConstants& k = [&]() -> const GridConstants& {
        try {
          return cells.at(p00, p10, p11, p01);
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument("panel '" + s.name + "', cell (" + std::to_string(i) + ", " + std::to_string(j) +
                                      "): " + e.what() +
                                      " (off_grain_cells = \"membrane\" in [garment] gives such cells membrane "
                                      "elements, \"nearest\" fits them at the nearest angle that works)");
        }
      }();
      kc[size_t(i + (nu - 1) * j)] = k;
      const Real area = (cross2(p10 - p00, p11 - p00) + cross2(p11 - p00, p01 - p00)) / 2;
      for (Index q : {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)}) m.area_m2[q] += area / 4;
      if (k.shear_N_per_m > 0 || k.shear_minus_N_per_m > 0) {
        add_link(m, shear, id(i, j), id(i + 1, j + 1), k.shear_N_per_m, c, 2);
        add_link(m, shear, id(i + 1, j), id(i, j + 1), k.shear_minus_N_per_m, c, 3);
      }
      tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      if (cells.membrane()) {
        const Real s0 = cross2(p10 - p00, p11 - p00), s1 = cross2(p11 - p00, p01 - p00);
        if (s0 * orientation < 0 || s1 * orientation < 0 || !std::isfinite(s0 * s1))
          throw std::invalid_argument("panel '" + s.name + "', cell (" + std::to_string(i) + ", " + std::to_string(j) +
                                      "): the cell is folded (its two triangles do not face the way the panel "
                                      "does): the grid's corners or outline fold it over");
        add_membrane(m, id(i, j), id(i + 1, j), id(i + 1, j + 1), sheet_stiffness);
        add_membrane(m, id(i, j), id(i + 1, j + 1), id(i, j + 1), sheet_stiffness);
      }
    }
  return kc;
}

// A panel's stretch links along the lattice's rows and columns, each with its share of the
// cells beside it, and the bend hinge at each link's far end, to the next node on
void add_stretch_and_hinges(ClothModel& m, const PanelSpec& s, const PanelRange& range,
                            const std::vector<GridConstants>& kc) {
  const PanelGrid& g = s.grid;
  const Index nu = g.count_u, nv = g.count_v;
  const Real c = s.fabric.damping_N_s_per_m;
  LinkSet& stretch = m.links[0];
  auto id = [&](Index i, Index j) { return range.at(i, j); };
  auto cell = [&](Index i, Index j) -> const GridConstants* {
    return g.cell_present(i, j) ? &kc[size_t(i + (nu - 1) * j)] : nullptr;
  };
  // a stretch link's share of the cells beside it: (weight, constant, hinge constant)
  struct Share {
    Real weight = 0, k = 0, bend = 0, friction = 0;
  };
  auto u_link = [&](Index i, Index j) {  // (i, j) - (i + 1, j)
    Share sh;
    for (const GridConstants* k : {cell(i, j - 1), cell(i, j)})
      if (k)
        sh.weight += 0.5, sh.k += 0.5 * k->stretch_u_N_per_m, sh.bend += 0.5 * k->bend_u_N_m,
            sh.friction += 0.5 * k->bend_u_friction_N_m;
    return sh;
  };
  auto v_link = [&](Index i, Index j) {  // (i, j) - (i, j + 1)
    Share sh;
    for (const GridConstants* k : {cell(i - 1, j), cell(i, j)})
      if (k)
        sh.weight += 0.5, sh.k += 0.5 * k->stretch_v_N_per_m, sh.bend += 0.5 * k->bend_v_N_m,
            sh.friction += 0.5 * k->bend_v_friction_N_m;
    return sh;
  };
  for (Index j = 0; j < nv; ++j)
    for (Index i = 0; i < nu; ++i) {
      if (id(i, j) < 0) continue;
      for (int axis = 0; axis < 2; ++axis) {
        const Index i1 = axis == 0 ? i + 1 : i, j1 = axis == 0 ? j : j + 1;
        if (id(i1, j1) < 0) continue;
        const Share sh = axis == 0 ? u_link(i, j) : v_link(i, j);
        if (sh.weight == 0) continue;  // two nodes with no cell between them
        add_link(m, stretch, id(i, j), id(i1, j1), sh.k, sh.weight * c, std::uint8_t(axis), s.fabric.compression_ratio);
        const Index i2 = axis == 0 ? i + 2 : i, j2 = axis == 0 ? j : j + 2;
        if (id(i2, j2) < 0) continue;
        const Share next_sh = axis == 0 ? u_link(i1, j1) : v_link(i1, j1);
        if (next_sh.weight == 0) continue;
        const Real kb = (sh.bend + next_sh.bend) / 2;
        if (kb <= 0) continue;
        const Index a = id(i, j), mid = id(i1, j1), b = id(i2, j2);
        m.hinges.a.push_back(a);
        m.hinges.m.push_back(mid);
        m.hinges.b.push_back(b);
        m.hinges.stiffness_N_m.push_back(kb);
        m.hinges.rest_length_m.push_back((m.rest_uv_m.col(mid) - m.rest_uv_m.col(a)).norm() +
                                         (m.rest_uv_m.col(b) - m.rest_uv_m.col(mid)).norm());
        m.hinges.axis.push_back(std::uint8_t(axis));
        // the friction moment, reached after the angle changes by the stick curvature
        // times the hinge's half span (its angle is the curvature times that)
        const Real friction = (sh.friction + next_sh.friction) / 2;
        m.hinges.friction_N_m.push_back(friction);
        m.hinges.stick_N_m.push_back(
            friction > 0 ? friction / (s.fabric.bending_stick_curvature_per_m * 0.5 * m.hinges.rest_length_m.back()) : 0);
      }
    }
}

// a hinge whose middle and one end are pinned is the root of a clamped thread: the clamp
// holds the slope on one side only, so the central difference of the slopes sees half the
// root curvature; the ghost-point (mirrored) clamp doubles its stiffness
void clamp_pinned_hinges(ClothModel& m) {
  for (Index k = 0; k < m.hinges.size(); ++k) {
    const bool pa = m.pinned[size_t(m.hinges.a[k])], pm = m.pinned[size_t(m.hinges.m[k])],
               pb = m.pinned[size_t(m.hinges.b[k])];
    if (pm && pa != pb) {
      m.hinges.stiffness_N_m[k] *= 2;
      if (m.hinges.hysteresis()) m.hinges.friction_N_m[k] *= 2, m.hinges.stick_N_m[k] *= 2;
    }
  }
}

}  // namespace

ClothModel ClothBuilder::finalize() const {
  ClothModel m;
  Index n = 0;
  for (const PanelSpec& s : panels_) n += s.grid.num_nodes();
  m.num_particles = n;
  m.mass_kg.setZero(n);
  m.area_m2.setZero(n);
  m.pinned.assign(static_cast<size_t>(n), 0);
  m.rest_position_m.setZero(3, n);
  m.rest_uv_m.setZero(2, n);
  m.links = {LinkSet{"stretch", {}, {}, {}, {}, {}, {}, {}},
             LinkSet{"shear", {}, {}, {}, {}, {}, {}, {}}};
  std::vector<Eigen::Matrix<Index, 3, 1>> tris;
  Index first = 0;
  for (const PanelSpec& s : panels_) {
    const PanelGrid& g = s.grid;
    const Index nu = g.count_u, nv = g.count_v;
    PanelRange range{s.name, first, nu, nv, std::vector<Index>(static_cast<size_t>(nu * nv), -1)};
    Index next = first;
    for (Index k = 0; k < nu * nv; ++k)
      if (g.present[size_t(k)]) {
        range.node[size_t(k)] = next;
        m.rest_uv_m.col(next) = g.uv_m.col(k);
        m.rest_position_m.col(next) = s.placement.place(g.uv_m.col(k));
        ++next;
      }
    CellConstants cells(s.fabric, s.grain_angle_deg * M_PI / 180, s.off_grain_cells,
                        s.in_plane == PanelSpec::InPlane::membrane);
    const std::vector<GridConstants> kc = add_cells(m, s, range, cells, tris);
    add_stretch_and_hinges(m, s, range, kc);
    for (Index p = first; p < next; ++p) m.mass_kg[p] = s.fabric.density_kg_m2 * m.area_m2[p];
    for (Index k : s.pins) {
      DRAPE_CHECK(k >= 0 && k < nu * nv && range.node[size_t(k)] >= 0);
      m.pinned[static_cast<size_t>(range.node[size_t(k)])] = 1;
    }
    range.cells_off_grain = cells.off_grain;
    range.worst_grain_error_rad = cells.worst_error;
    range.cells_squashed = cells.squashed;
    range.cells_membrane = cells.membranes;
    range.cells = cells.evaluated;
    m.panels.push_back(std::move(range));
    first = next;
  }
  // drop empty families (a fabric without shear rigidity), join the triangles
  std::vector<LinkSet> kept;
  for (LinkSet& s : m.links)
    if (s.size() > 0) kept.push_back(std::move(s));
  m.links = std::move(kept);
  // no hinge with a friction moment: the bending is elastic, and no state is kept for it
  if (std::none_of(m.hinges.friction_N_m.begin(), m.hinges.friction_N_m.end(), [](Real f) { return f > 0; })) {
    m.hinges.friction_N_m.clear();
    m.hinges.stick_N_m.clear();
  }
  m.triangles.resize(3, static_cast<Index>(tris.size()));
  for (std::size_t t = 0; t < tris.size(); ++t) m.triangles.col(static_cast<Index>(t)) = tris[t];
  clamp_pinned_hinges(m);
  m.inv_mass_per_kg.setZero(n);
  for (Index p = 0; p < n; ++p)
    m.inv_mass_per_kg[p] = m.pinned[static_cast<size_t>(p)] ? 0 : 1 / m.mass_kg[p];
  return m;
}

}  // namespace drape
