#include "sim/forces/repulsion.h"

#include <cmath>
#include <cstdlib>

#include "sim/core/check.h"

namespace drape {

RepulsionForce::RepulsionForce(const ClothModel& model, Real distance_m, Real stiffness_N_per_m)
    : d_(distance_m), k_(stiffness_N_per_m), grid_(model), cells_(model.num_particles, distance_m) {
  DRAPE_CHECK(d_ > 0 && k_ >= 0);
}

bool RepulsionForce::excluded(Index i, Index j) const { return grid_.neighbours(i, j); }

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
    a.matrix.block(a.matrix.diag(i)) += b;
    a.matrix.block(a.matrix.diag(j)) += b;
  });
}

Real RepulsionForce::potential_energy(const ClothModel& model, const Matrix3X& x) const {
  Real e = 0;
  for_each_pair(model, x, [&](Index, Index, Real dist) { e += 0.5 * k_ * (d_ - dist) * (d_ - dist); });
  return e;
}

}  // namespace drape
