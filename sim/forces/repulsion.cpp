#include "sim/forces/repulsion.h"

#include <cmath>
#include <cstdlib>

#include "sim/core/check.h"

namespace drape {

RepulsionForce::RepulsionForce(const ClothModel& model, Real distance_m, Real stiffness_N_per_m)
    : d_(distance_m), k_(stiffness_N_per_m), grid_(model) {
  DRAPE_CHECK(d_ > 0 && k_ >= 0);
  const auto n = static_cast<std::size_t>(model.num_particles);
  // a power-of-two table at least twice the particle count
  std::size_t cells = 16;
  while (cells < 2 * n) cells *= 2;
  mask_ = cells - 1;
  cell_of_.assign(n, 0);
  sorted_.assign(n, 0);
  start_.assign(cells + 1, 0);
}

bool RepulsionForce::excluded(Index i, Index j) const { return grid_.neighbours(i, j); }

std::size_t RepulsionForce::cell_hash(long cx, long cy, long cz) const { return spatial_hash(cx, cy, cz, mask_); }

void RepulsionForce::build_cells(const Matrix3X& x) const {
  // counting sort of the particles by hash cell
  const Real inv = 1 / d_;
  const std::size_t n = cell_of_.size();
  std::fill(start_.begin(), start_.end(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto col = static_cast<Index>(i);
    cell_of_[i] = cell_hash(static_cast<long>(std::floor(x(0, col) * inv)),
                            static_cast<long>(std::floor(x(1, col) * inv)),
                            static_cast<long>(std::floor(x(2, col) * inv)));
    ++start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  // place each particle at the next free slot of its cell, then restore the offsets
  for (std::size_t i = 0; i < n; ++i) sorted_[static_cast<std::size_t>(start_[cell_of_[i]]++)] = static_cast<Index>(i);
  for (std::size_t c = start_.size() - 1; c > 0; --c) start_[c] = start_[c - 1];
  start_[0] = 0;
}

void RepulsionForce::add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X&,
                               Matrix3X& f) const {
  for_each_pair(model, x, [&](Index i, Index j, Real dist) {
    if (dist <= 0) return;
    const Vec3 n = (x.col(j) - x.col(i)) / dist;
    const Vec3 push = k_ * (d_ - dist) * n;
    f.col(i) -= push;
    f.col(j) += push;
  });
}

void RepulsionForce::add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X&,
                                  Real alpha, Real, SystemMatrix& a) const {
  for_each_pair(model, x, [&](Index i, Index j, Real dist) {
    if (dist <= 0) return;
    const Vec3 n = (x.col(j) - x.col(i)) / dist;
    const Mat3 b = (alpha * k_) * n * n.transpose();
    a.a.block(a.a.diag(i)) += b;
    a.a.block(a.a.diag(j)) += b;
  });
}

Real RepulsionForce::potential_energy(const ClothModel& model, const Matrix3X& x) const {
  Real e = 0;
  for_each_pair(model, x, [&](Index, Index, Real dist) { e += 0.5 * k_ * (d_ - dist) * (d_ - dist); });
  return e;
}

}  // namespace drape
