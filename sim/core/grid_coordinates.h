// Where each particle sits on its panel's grid, for rules that exempt grid neighbours
// (repulsion, self-contact), and the spatial hash both use.
#pragma once

#include <algorithm>
#include <cmath>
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

  /// How many rows and columns apart grid neighbours may be.
  static constexpr Index kReach = 2;

  /// True when i and j are on one panel within two rows and two columns (the
  /// 12-neighbourhood and its corners, which the links and hinges already handle).
  bool neighbours(Index i, Index j) const {
    const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
    return panel[a] == panel[b] && panel[a] >= 0 && std::abs(u[a] - u[b]) <= kReach && std::abs(v[a] - v[b]) <= kReach;
  }

  /// Calls visit(j) for every particle j != i that neighbours(i, j) (none for a particle
  /// in no panel); `model` is the one these coordinates were made from.
  template <typename Visit>
  void for_each_neighbour(const ClothModel& model, Index i, Visit&& visit) const {
    const auto a = static_cast<std::size_t>(i);
    if (panel[a] < 0) return;
    const PanelRange& r = model.panels[static_cast<std::size_t>(panel[a])];
    for (Index dv = -kReach; dv <= kReach; ++dv)
      for (Index du = -kReach; du <= kReach; ++du) {
        const Index uu = u[a] + du, vv = v[a] + dv;
        if (uu < 0 || vv < 0 || uu >= r.count_u || vv >= r.count_v) continue;
        const Index j = r.node[static_cast<std::size_t>(uu + r.count_u * vv)];
        if (j >= 0 && j != i) visit(j);
      }
  }
};

/// Teschner et al. 2003's hash of an integer cell, masked to a power-of-two table.
inline std::size_t spatial_hash(long cx, long cy, long cz, std::size_t mask) {
  return (static_cast<std::size_t>(cx * 73856093L) ^ static_cast<std::size_t>(cy * 19349663L) ^
          static_cast<std::size_t>(cz * 83492791L)) & mask;
}

/// The particles sorted by the hashed cube (edge cell_m) they lie in: a power-of-two
/// table of at least twice the particle count, filled by counting sort into flat
/// arrays sized once, so build() allocates nothing. A hash collision can list two
/// cubes in one table cell, so callers check what they find.
class ParticleHash {
 public:
  ParticleHash(Index particles, Real cell_m) : cell_(cell_m) {
    const auto n = static_cast<std::size_t>(particles);
    std::size_t cells = 16;
    while (cells < 2 * n) cells *= 2;
    mask_ = cells - 1;
    cell_of_.assign(n, 0);
    sorted_.assign(n, 0);
    start_.assign(cells + 1, 0);
  }

  /// Sorts the particles at x (3 x N) by table cell.
  void build(const Matrix3X& x) {
    std::fill(start_.begin(), start_.end(), 0);
    for (std::size_t i = 0; i < cell_of_.size(); ++i) {
      const auto p = static_cast<Index>(i);
      cell_of_[i] = table_cell(coord(x(0, p)), coord(x(1, p)), coord(x(2, p)));
      ++start_[cell_of_[i] + 1];
    }
    for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    // place each particle at the next free slot of its cell, then restore the offsets
    for (std::size_t i = 0; i < cell_of_.size(); ++i) sorted_[static_cast<std::size_t>(start_[cell_of_[i]]++)] = static_cast<Index>(i);
    for (std::size_t c = start_.size() - 1; c > 0; --c) start_[c] = start_[c - 1];
    start_[0] = 0;
  }

  Real cell() const { return cell_; }
  /// The integer cube coordinate of a position component, m.
  long coord(Real x_m) const { return static_cast<long>(std::floor(x_m / cell_)); }
  /// The table cell of cube (cx, cy, cz).
  std::size_t table_cell(long cx, long cy, long cz) const { return spatial_hash(cx, cy, cz, mask_); }
  /// Calls visit(p) for each particle listed in table cell c (as of the last build()).
  template <typename Visit>
  void for_each_in(std::size_t c, Visit&& visit) const {
    for (Index k = start_[c]; k < start_[c + 1]; ++k) visit(sorted_[static_cast<std::size_t>(k)]);
  }

 private:
  Real cell_;
  std::size_t mask_ = 0;
  std::vector<std::size_t> cell_of_;  // #N table cell of each particle
  std::vector<Index> sorted_;         // #N particles ordered by cell
  std::vector<Index> start_;          // #cells+1 offsets into sorted_
};

}  // namespace drape
