// Repulsion: a minimum distance between particles of the cloth that are not neighbours
// (SEED_NOTES section 1), found with a spatial hash; the hook for self-collision.
#pragma once

#include <vector>

#include "sim/core/grid_coordinates.h"
#include "sim/forces/force.h"

namespace drape {

/// Pairs (i, j) closer than d = distance_m, other than grid neighbours of one panel
/// within two rows and two columns (the 12-neighbourhood and its corners, which the
/// links and hinges already handle), repel with f = k (d - |xij|) along xij:
/// energy k (d - |xij|)^2 / 2. Buffers are sized once for the model; evaluation
/// allocates nothing (counting sort into hash cells of edge d).
class RepulsionForce final : public Force {
 public:
  RepulsionForce(const ClothModel& model, Real distance_m, Real stiffness_N_per_m);
  std::string name() const override { return "repulsion"; }
  void add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X& v,
                 Matrix3X& f) const override;
  Real potential_energy(const ClothModel& model, const Matrix3X& x) const override;
  /// A repelling pair is a compressed spring: its stiffness k n n^T (the transverse part
  /// clamped at 0, as for springs). Pairs come and go while the matrix pattern is fixed,
  /// so only the diagonal blocks (i, i) and (j, j) get it; the (i, j) coupling is left
  /// out. Still positive semidefinite; the implicit step sees the pair as two particles
  /// each tied to a fixed point.
  void add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X& v, Real alpha,
                    Real beta, SystemMatrix& a) const override;

  /// Calls visit(i, j, |xij|) once for every repelling pair (i < j). For tests.
  template <typename Visit>
  void for_each_pair(const ClothModel& model, const Matrix3X& x, Visit&& visit) const;

  /// True when i and j are neighbours that never repel.
  bool excluded(Index i, Index j) const;

 private:
  void build_cells(const Matrix3X& x) const;
  std::size_t cell_hash(long cx, long cy, long cz) const;

  Real d_, k_;
  GridCoordinates grid_;  // for the exclusion rule
  mutable std::vector<std::size_t> cell_of_;    // #N hash cell of each particle
  mutable std::vector<Index> sorted_;           // #N particles ordered by cell
  mutable std::vector<Index> start_;            // #cells+1 offsets into sorted_
  std::size_t mask_ = 0;
};

template <typename Visit>
void RepulsionForce::for_each_pair(const ClothModel& model, const Matrix3X& x, Visit&& visit) const {
  build_cells(x);
  const Real inv = 1 / d_;
  for (Index i = 0; i < model.num_particles; ++i) {
    const long cx = static_cast<long>(std::floor(x(0, i) * inv));
    const long cy = static_cast<long>(std::floor(x(1, i) * inv));
    const long cz = static_cast<long>(std::floor(x(2, i) * inv));
    // the 27 cells around; a hash collision can list a cell twice, so skip repeats
    std::size_t seen[27];
    int n_seen = 0;
    for (long dz = -1; dz <= 1; ++dz)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dx = -1; dx <= 1; ++dx) {
          const std::size_t c = cell_hash(cx + dx, cy + dy, cz + dz);
          bool repeat = false;
          for (int s = 0; s < n_seen; ++s) repeat |= seen[s] == c;
          if (repeat) continue;
          seen[n_seen++] = c;
          for (Index k = start_[c]; k < start_[c + 1]; ++k) {
            const Index j = sorted_[static_cast<std::size_t>(k)];
            if (j <= i || excluded(i, j)) continue;
            const Real dist = (x.col(j) - x.col(i)).norm();
            if (dist < d_) visit(i, j, dist);
          }
        }
  }
}

}  // namespace drape
