// Rectangular particle grids: the 12-neighbour links and the render triangles.
#pragma once

#include <vector>

#include "sim/core/types.h"

namespace drape {

/// One link of a grid: particles a and b, its axis (0 along u, 1 along v, 2 the diagonal
/// (+u, +v), 3 the diagonal (-u, +v)) and
/// the share of a full strip of cloth it stands for (1/2 along a sheet's edge, else 1).
struct GridLink {
  Index a, b;
  std::uint8_t axis;
  Real weight;
};

/// A bend triple: a and b are second neighbours, m the particle between them.
struct GridHinge {
  Index a, m, b;
  std::uint8_t axis;
  Real weight;
};

/// The links of a count_u x count_v grid whose particle (u, v) has index
/// first + u + count_u * v. Each undirected link appears once, so an interior particle
/// has 4 stretch (u +-1, v +-1), 4 shear (diagonals) and 4 bend (u +-2, v +-2) partners
/// (Provot 1995; docs/model.md, section 1); edge particles have fewer. Links and hinges
/// running along an edge get weight 1/2: they carry a strip half as wide.
struct GridLinks {
  std::vector<GridLink> stretch;
  std::vector<GridLink> shear;
  std::vector<GridHinge> bend;
};

/// Builds the three link families of the grid. count_u, count_v >= 2.
GridLinks grid_links(Index first, Index count_u, Index count_v);

/// Two triangles per grid cell, counter-clockwise seen from the side the rest layout's
/// +u x +v points to. Returns 3 x (2 (count_u-1) (count_v-1)) particle indices.
Eigen::Matrix<Index, 3, Eigen::Dynamic> grid_triangles(Index first, Index count_u,
                                                       Index count_v);

}  // namespace drape
