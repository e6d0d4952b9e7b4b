// Panel grids: a cutting pattern's outline meshed into a structured grid of particles,
// either the thesis' 4-boundary (Coons) grid or a uniform grid clipped to the outline
// (docs/model.md, section 2).
#pragma once

#include <array>
#include <optional>

#include "sim/pattern/outline.h"

namespace drape {

/// The particles of one named outline edge on a grid, in the edge's own direction.
struct GridEdge {
  std::string name;
  std::vector<Index> nodes;  ///< lattice indices, from the edge's first point to its last
  std::vector<Real> s;       ///< arc length of each node along the edge, m (increasing)
  Real length_m = 0;         ///< the edge's length on the outline, m
};

/// A structured grid on a panel: count_u x count_v lattice nodes, node (i, j) at index
/// i + count_u * j, each present or not, with its position in the pattern's plane. Grid
/// rows (u) run along the weft when the grid follows the grain. A cell is present when
/// its four corners are and it is not cut; every present node belongs to a present cell.
struct PanelGrid {
  Index count_u = 0, count_v = 0;
  Matrix2X uv_m;                        ///< 2 x (count_u count_v) positions in the pattern, m
  std::vector<std::uint8_t> present;    ///< #lattice: 1 where the node is a particle
  /// (count_u - 1)(count_v - 1) cells, cell (i, j) at i + (count_u - 1) j: 1 where a cell
  /// whose four corners are present is left out because it would bridge a slit of the
  /// outline (a dart narrower than the grid); empty when no cell is cut
  std::vector<std::uint8_t> cut;
  std::vector<GridEdge> edges;          ///< the outline's named edges on the grid
  /// a 4-boundary grid whose chains run over ends of named edges, built at equal steps
  /// over each chain because keeping those points as nodes folded it (coons_grid)
  bool edge_ends_dropped = false;

  Index lattice(Index i, Index j) const { return i + count_u * j; }
  bool cell_present(Index i, Index j) const;
  /// Number of present nodes.
  Index num_nodes() const;
  /// The named edge; throws PatternError when the grid has none of that name.
  const GridEdge& edge(const std::string& panel, const std::string& name) const;
};

/// How many nodes along u and v: given counts, or a spacing.
struct GridResolution {
  Real spacing_m = 0.01;   ///< target node spacing, m (used when the counts are 0)
  Index count_u = 0;       ///< nodes along the bottom and top chains (0: from the spacing)
  Index count_v = 0;       ///< nodes along the left and right chains (0: from the spacing)
};

/// Corner points (outline indices) of the 4-boundary split, counter-clockwise:
/// bottom-left, bottom-right, top-right, top-left. Bottom runs from corner 0 to 1,
/// right from 1 to 2, top from 3 to 2 and left from 0 to 3 (u along bottom and top).
using Corners = std::array<Index, 4>;

/// The four outline points nearest the corners of the outline's bounding box in the
/// grain's frame (weft along x after turning the pattern by -grain_angle_rad).
/// Throws PatternError when two of them coincide.
Corners automatic_corners(const Outline& outline, Real grain_angle_rad);

/// The corners a 4-boundary grid takes where its panel gives none, how they were chosen,
/// and the grid on them.
struct ChosenCorners {
  Corners corners{};
  bool at_edge_ends = false;  ///< the box rule's grid folded: the edge ends nearest the box's corners
  PanelGrid grid;
};

/// automatic_corners(), unless the grid on them folds (coons_grid throws) and the
/// outline has at least four named edges: then the edges' start points nearest the
/// corners of the box (a GarmentCode panel's vertices), when those are four distinct
/// points in counter-clockwise order whose grid does not fold. Returns the grid with
/// them (coons_grid with the same resolution and smoothing). Throws the box rule's
/// PatternError (with the second's, where it was tried) otherwise.
ChosenCorners choose_corners(const Outline& outline, Real grain_angle_rad, const GridResolution& res, int smoothing = 0);

/// The 4-boundary grid: the outline split at the corners into bottom, top, left and
/// right chains, bottom and top resampled to count_u nodes and left and right to count_v
/// by arc length (a chain that runs over the end of a named edge keeps that point as a
/// node, its stretches sharing the chain's steps by length, largest remainder, each at
/// equal steps, so that every seam ends on a node; equal steps over the whole chain when
/// it has fewer steps than stretches, or when the grid so made folds and the grid at equal
/// steps over every chain does not: then `edge_ends_dropped`), the interior by transfinite (Coons) interpolation with u = i/(n-1),
/// v = j/(m-1), then `smoothing` Laplacian sweeps of the interior nodes (0: none). With
/// counts from a spacing, count_u = round(longer of bottom and top / spacing) + 1 and
/// count_v likewise (at least 2). Throws PatternError naming the panel when the corners
/// are not four distinct points in counter-clockwise order or a cell folds over (a
/// triangle of non-positive area). An outline with narrow V notches (darts: a point where
/// its two edges meet at under 30 degrees with the panel outside) is gridded with their
/// tips left out, each V bridged by its chord, and the grid then clipped to the true
/// outline (clip_to_outline), which cuts the V out again; a corner may not be a tip.
PanelGrid coons_grid(const Outline& outline, const Corners& corners, const GridResolution& res, int smoothing = 0);

/// The uniform grid: a square lattice of the given spacing along the grain (u along the
/// weft, at grain_angle_rad to the pattern's x axis), through the outline's lowest-left
/// point in the grain's frame; nodes inside the outline kept, and every lattice node of
/// a cell that has a node inside moved onto the outline (its closest point), so that
/// the boundary follows the outline instead of the lattice's staircase. Cells that this
/// folds or flattens (at sharp corners) are dropped. A slit narrower than the grid (a
/// dart's V) is kept open: where the lattice passes over it with no node inside it, the
/// inside nodes whose cell sides stray across it (deeper than a tenth of the spacing
/// outside the outline) move onto the outline too, each to its own side, the node nearest
/// its tip (within 0.75 of the spacing) moves onto the tip, and cells that
/// still bridge it are cut: a side or diagonal strays outside, or joins two points on the
/// outline that lie more than twice their distance apart along it, with its midpoint
/// outside. Nodes left without a cell go. Throws PatternError when no cell remains.
PanelGrid uniform_grid(const Outline& outline, Real spacing_m, Real grain_angle_rad);

/// Clips a grid whose node positions are set (lattice nodes over and around the outline,
/// cells of about h a side) to the outline, as uniform_grid does: nodes inside kept,
/// outside nodes of cells with a node inside moved onto the outline, folded or flattened
/// cells dropped, cells bridging a slit cut, the outline's named edges found on it.
void clip_to_outline(PanelGrid& grid, const Outline& outline, Real h);

/// Signed area of each present cell's two triangles (i,j)-(i+1,j)-(i+1,j+1) and
/// (i,j)-(i+1,j+1)-(i,j+1); the smallest of all, m^2 (+inf when no cell).
Real smallest_cell_triangle_area(const PanelGrid& grid);

}  // namespace drape
