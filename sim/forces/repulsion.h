// Repulsion: a minimum distance between particles of the cloth that are not neighbours
// (docs/model.md, section 1), found with a spatial hash; the hook for self-collision.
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
  Real d_, k_;
  GridCoordinates grid_;         // for the exclusion rule
  mutable ParticleHash cells_;   // cubes of edge d
};

template <typename Visit>
void RepulsionForce::for_each_pair(const ClothModel& model, const Matrix3X& x, Visit&& visit) const {
  cells_.build(x);
  for (Index i = 0; i < model.num_particles; ++i) {
    const long cx = cells_.coord(x(0, i)), cy = cells_.coord(x(1, i)), cz = cells_.coord(x(2, i));
    // the 27 cells around; a hash collision can list a cell twice, so skip repeats
    std::size_t seen[27];
    int n_seen = 0;
    for (long dz = -1; dz <= 1; ++dz)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dx = -1; dx <= 1; ++dx) {
          const std::size_t c = cells_.table_cell(cx + dx, cy + dy, cz + dz);
          bool repeat = false;
          for (int s = 0; s < n_seen; ++s) repeat |= seen[s] == c;
          if (repeat) continue;
          seen[n_seen++] = c;
          cells_.for_each_in(c, [&](Index j) {
            if (j <= i || excluded(i, j)) return;
            const Real dist = (x.col(j) - x.col(i)).norm();
            if (dist < d_) visit(i, j, dist);
          });
        }
  }
}

}  // namespace drape
