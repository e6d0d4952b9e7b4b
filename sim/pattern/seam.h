// Seams between panel edges: which particles meet which (docs/model.md, section 5).
#pragma once

#include <string>
#include <vector>

#include "sim/core/cloth_model.h"
#include "sim/forces/seam_force.h"
#include "sim/pattern/panel_grid.h"

namespace drape {

/// One side of a seam: an edge of a panel, or the part of it between from_m and to_m
/// (arc length from the edge's first point, m; to_m < 0: to its end), walked from its
/// first point to its last, or the other way when reversed.
struct SeamSide {
  std::string panel, edge;
  Real from_m = 0, to_m = -1;
  bool reversed = false;
};

struct SeamSpec {
  std::string name;
  SeamSide a, b;
  /// sides of different lengths on purpose (a gather or an ease, the longer side eased
  /// in): not warned about
  bool gathered = false;
};

/// The particles along one side, in the seam's direction: particle indices and each
/// one's position along the side as a fraction in [0, 1].
struct SeamSideNodes {
  std::vector<Index> particles;
  std::vector<Real> f;
  std::vector<Index> inward;  ///< each node's grid neighbour into the panel (-1: none)
  Real length_m = 0;
};

/// The nodes of a side on a built panel (model.panels[panel] meshed as `grid`). Throws
/// PatternError naming the seam, the panel and the edge for a missing edge, a range off
/// the edge, or fewer than 2 nodes in the range.
SeamSideNodes seam_side(const std::string& seam, const PanelRange& panel, const PanelGrid& grid, const SeamSide& side);

/// Pairs two sides: every node of the side with fewer nodes (a, when equal) meets the
/// point at the same fraction along the other, between its two nearest nodes. Each
/// pair's pull is pull_N_per_m times the length of seam it stands for (half a spacing
/// at the ends). Each pair also gets the thread across the seam that SeamForce bends
/// once the pair is stitched: from a's inward neighbour to that of b's nearer node, its
/// stiffness bend_N_m times the pair's length of seam over spacing_m (a hinge of the
/// cloth's own, per unit width). Appends to `out` as seam number `seam_index`.
void pair_seam(Index seam_index, const SeamSideNodes& a, const SeamSideNodes& b, Real pull_N_per_m,
               Real stiffness_N_per_m, Real damping_N_s_per_m, Real bend_N_m, Real spacing_m, SeamPairs& out);


/// Checks that no stretch of an edge is used by two seams (a seam of three layers,
/// not supported yet); throws PatternError naming both seams and the edge.
void check_single_layer(const std::vector<SeamSpec>& seams, const std::vector<std::vector<Real>>& edge_lengths_by_seam);

}  // namespace drape
