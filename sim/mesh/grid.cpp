#include "sim/mesh/grid.h"

#include "sim/core/check.h"

namespace drape {

GridLinks grid_links(Index first, Index count_u, Index count_v) {
  DRAPE_CHECK(count_u >= 2 && count_v >= 2);
  auto id = [&](Index u, Index v) { return first + u + count_u * v; };
  GridLinks out;
  for (Index v = 0; v < count_v; ++v) {
    for (Index u = 0; u < count_u; ++u) {
      // along u, links on the bottom and top rows carry half a strip; along v, the
      // links on the left and right columns
      const Real wu = (v == 0 || v == count_v - 1) ? 0.5 : 1.0;
      const Real wv = (u == 0 || u == count_u - 1) ? 0.5 : 1.0;
      // stretch: direct neighbours along weft and warp
      if (u + 1 < count_u) out.stretch.push_back({id(u, v), id(u + 1, v), 0, wu});
      if (v + 1 < count_v) out.stretch.push_back({id(u, v), id(u, v + 1), 1, wv});
      // shear: both diagonals of the cell above and to the right
      if (u + 1 < count_u && v + 1 < count_v) {
        out.shear.push_back({id(u, v), id(u + 1, v + 1), 2, 1.0});
        out.shear.push_back({id(u + 1, v), id(u, v + 1), 3, 1.0});
      }
      // bend: second neighbours along weft and warp, hinged at the particle between
      if (u + 2 < count_u) out.bend.push_back({id(u, v), id(u + 1, v), id(u + 2, v), 0, wu});
      if (v + 2 < count_v) out.bend.push_back({id(u, v), id(u, v + 1), id(u, v + 2), 1, wv});
    }
  }
  return out;
}

Eigen::Matrix<Index, 3, Eigen::Dynamic> grid_triangles(Index first, Index count_u,
                                                       Index count_v) {
  DRAPE_CHECK(count_u >= 2 && count_v >= 2);
  auto id = [&](Index u, Index v) { return first + u + count_u * v; };
  Eigen::Matrix<Index, 3, Eigen::Dynamic> tri(3, 2 * (count_u - 1) * (count_v - 1));
  Index t = 0;
  for (Index v = 0; v + 1 < count_v; ++v) {
    for (Index u = 0; u + 1 < count_u; ++u) {
      tri.col(t++) << id(u, v), id(u + 1, v), id(u + 1, v + 1);
      tri.col(t++) << id(u, v), id(u + 1, v + 1), id(u, v + 1);
    }
  }
  return tri;
}

}  // namespace drape
