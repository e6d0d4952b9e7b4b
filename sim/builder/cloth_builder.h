// ClothBuilder: sheets + fabric + pins -> an immutable ClothModel.
#pragma once

#include <string>
#include <vector>

#include "sim/core/cloth_model.h"
#include "sim/core/rotation.h"
#include "sim/fabric/fabric.h"
#include "sim/pattern/panel_grid.h"

namespace drape {

/// What carries a grid cell's in-plane stiffness (PanelSpec::in_plane).
enum class InPlane { links, membrane };

/// A rectangular sheet. In its rest layout it lies in the local x-y plane, centred on
/// the origin, weft along local x (width) and warp along local y (height); it is then
/// rotated by `rotation` and moved to `center_m`.
struct SheetSpec {
  std::string name = "sheet";
  Real width_m = 1;        ///< extent along the weft, m
  Real height_m = 1;       ///< extent along the warp, m
  Index count_u = 2;       ///< particles along the weft (columns), >= 2
  Index count_v = 2;       ///< particles along the warp (rows), >= 2
  Vec3 center_m = Vec3::Zero();
  Eigen::Matrix<Real, 3, 3> rotation = Eigen::Matrix<Real, 3, 3>::Identity();
  Fabric fabric;
  /// Angle of the weft to the sheet's width (local x), degrees: 0 cuts on the grain, 45
  /// on the bias. The grid stays on the sheet's outline and takes the rotated stiffness.
  Real grain_angle_deg = 0;
  /// Pinned nodes as (u, v) grid coordinates; duplicates are allowed.
  std::vector<std::pair<Index, Index>> pins;
  InPlane in_plane = InPlane::links;  ///< as PanelSpec::in_plane
};

/// Where a panel's pattern plane (x, y in metres) goes in 3D.
struct PanelPlacement {
  /// flat: X = origin_m + rotation (x, y, 0). cylinder: around the vertical axis through
  /// origin_m, the pattern's x wrapped at radius_m from angle_deg (measured from +z
  /// towards +x, so 0 is the front of a body facing +z) and y going up from origin_m.y;
  /// either way the pattern's +z side (x cross y) faces outward.
  enum class Kind { flat, cylinder };
  Kind kind = Kind::flat;
  Vec3 origin_m = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Real radius_m = 0;
  Real angle_deg = 0;
  Vec3 place(const Eigen::Matrix<Real, 2, 1>& p) const;
};

/// A panel meshed from its outline (sim/pattern/panel_grid.h), placed in 3D.
struct PanelSpec {
  std::string name = "panel";
  PanelGrid grid;
  PanelPlacement placement;
  Fabric fabric;
  /// Angle of the weft to the pattern's x axis, degrees. Each cell takes the stiffness
  /// of the fabric at the angle between the weft and its own u direction.
  Real grain_angle_deg = 0;
  /// A cell whose links cannot carry the fabric at its angle (map_to_grid throws: a
  /// boundary cell squashed onto the outline, a cell turned far from the grain):
  /// membrane: its two triangles become membrane elements of the fabric's stiffness
  /// (ClothModel::membranes; exact for any shape and angle), its links keep their hinges;
  /// nearest: fitted at the nearest angle that works (map_to_grid_nearest); error: an
  /// std::invalid_argument naming the cell. Counted in the model's PanelRange.
  enum class OffGrainCells { membrane, nearest, error };
  OffGrainCells off_grain_cells = OffGrainCells::membrane;
  /// What carries the cells' in-plane stiffness. links: the 12-neighbour links (a cell
  /// they cannot carry as off_grain_cells says); membrane: every cell's two triangles are
  /// membrane elements and its links keep their hinges and dashpots (off_grain_cells does
  /// not apply). The links' shear diagonals resist a cell folding out of its plane (the
  /// other diagonal shortens by 1 - cos(angle / 2)), a stiffness the fabric does not have
  /// that fades with the spacing as h^4; the membrane's triangles fold freely along their
  /// edges (sim/fabric/README.md, "Diagonal folds").
  using InPlane = drape::InPlane;
  InPlane in_plane = InPlane::links;
  std::vector<Index> pins;  ///< lattice indices of pinned nodes (present ones)
};

/// Collects sheets and panels, then finalize() lays out particles, masses and the
/// 12-neighbour links.
class ClothBuilder {
 public:
  /// Adds a sheet; its particles follow those of the sheets and panels added before it.
  void add_sheet(const SheetSpec& sheet);
  /// Adds a panel (a sheet is a panel whose grid is a full rectangle of even spacing).
  void add_panel(PanelSpec panel);
  /// Builds the model. Every present cell gives a quarter of its area (in the pattern)
  /// to each corner; particle mass = density x that area (on a rectangle: a full
  /// du x dv inside, half on an edge, a quarter at a corner). Each cell's link and hinge
  /// constants come from map_to_grid() for its own spacing (the mean of its opposite
  /// edges) and grain angle (a cell the links cannot carry as PanelSpec::off_grain_cells
  /// says); a stretch link takes half the constant of each present cell
  /// beside it (so half along an edge), a shear link its cell's, a hinge the mean of its
  /// two stretch links'. Rest lengths come from the pattern, so a panel is at rest
  /// flat wherever it is placed. Throws std::invalid_argument when a fabric cannot be
  /// mapped.
  ClothModel finalize() const;

 private:
  std::vector<PanelSpec> panels_;
};

}  // namespace drape
