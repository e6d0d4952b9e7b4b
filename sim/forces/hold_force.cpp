#include "sim/forces/hold_force.h"

namespace drape {

void HoldForce::add_force(const ClothModel&, const Matrix3X& x, const Matrix3X& v, Matrix3X& f) const {
  if (!active_) return;
  for (Index p : particles_) f(1, p) += -k_ * (x(1, p) - y0_) - c_ * v(1, p);
}

Real HoldForce::potential_energy(const ClothModel&, const Matrix3X& x) const {
  if (!active_) return 0;
  Real e = 0;
  for (Index p : particles_) e += Real(0.5) * k_ * (x(1, p) - y0_) * (x(1, p) - y0_);
  return e;
}

void HoldForce::add_jacobian(const ClothModel&, const Matrix3X&, const Matrix3X&, Real alpha, Real beta,
                             SystemMatrix& a) const {
  if (!active_) return;
  for (Index p : particles_) a.matrix.block(a.matrix.diag(p))(1, 1) += alpha * k_ + beta * c_;
}

}  // namespace drape
