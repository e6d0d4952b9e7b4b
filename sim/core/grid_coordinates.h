// Where each particle sits on its panel's grid, for rules that exempt grid neighbours
// (repulsion, self-contact), and the spatial hash both use.
#pragma once

#include <cstdlib>
#include <vector>

#include "sim/core/cloth_model.h"

namespace drape {

/// Panel and (u, v) grid coordinates of every particle (-1: in no panel).
struct GridCoordinates {
  std::vector<Index> panel, u, v;

  explicit GridCoordinates(const ClothModel& model) {
    const auto n = static_cast<std::size_t>(model.num_particles);
    panel.assign(n, -1);
    u.assign(n, 0);
    v.assign(n, 0);
    for (Index p = 0; p < static_cast<Index>(model.panels.size()); ++p) {
      const PanelRange& r = model.panels[static_cast<std::size_t>(p)];
      for (Index k = 0; k < r.count_u * r.count_v; ++k) {
        if (r.node[static_cast<std::size_t>(k)] < 0) continue;
        const auto i = static_cast<std::size_t>(r.node[static_cast<std::size_t>(k)]);
        panel[i] = p;
        u[i] = k % r.count_u;
        v[i] = k / r.count_u;
      }
    }
  }

  /// True when i and j are on one panel within two rows and two columns (the
  /// 12-neighbourhood and its corners, which the links and hinges already handle).
  bool neighbours(Index i, Index j) const {
    const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
    return panel[a] == panel[b] && panel[a] >= 0 && std::abs(u[a] - u[b]) <= 2 && std::abs(v[a] - v[b]) <= 2;
  }
};

/// Teschner et al. 2003's hash of an integer cell, masked to a power-of-two table.
inline std::size_t spatial_hash(long cx, long cy, long cz, std::size_t mask) {
  return (static_cast<std::size_t>(cx * 73856093L) ^ static_cast<std::size_t>(cy * 19349663L) ^
          static_cast<std::size_t>(cz * 83492791L)) & mask;
}

}  // namespace drape
