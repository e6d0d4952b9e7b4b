// ClothBuilder: sheets + fabric + pins -> an immutable ClothModel.
#pragma once

#include <string>
#include <vector>

#include "sim/core/cloth_model.h"
#include "sim/fabric/fabric.h"

namespace drape {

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
};

/// Collects sheets, then finalize() lays out particles, masses and the 12-neighbour links.
class ClothBuilder {
 public:
  /// Adds a sheet; its particles follow those of the sheets added before it.
  void add_sheet(const SheetSpec& sheet);
  /// Builds the model. Particle mass = density x the area the particle represents
  /// (a full du x dv cell inside, half on an edge, a quarter at a corner); link and
  /// hinge constants from map_to_grid() for the sheet's spacing, halved along edges.
  /// Throws std::invalid_argument when a fabric cannot be mapped.
  ClothModel finalize() const;

 private:
  std::vector<SheetSpec> sheets_;
};

/// Rotation matrix from angles in degrees about x, then y, then z (fixed axes):
/// R = Rz(rz) Ry(ry) Rx(rx).
Eigen::Matrix<Real, 3, 3> rotation_from_degrees(const Vec3& angles_deg);

}  // namespace drape
