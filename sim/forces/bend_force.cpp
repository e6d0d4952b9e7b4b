#include "sim/forces/bend_force.h"

#include "sim/forces/bend_kernel.h"

namespace drape {

void BendForce::add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X&,
                          Matrix3X& f) const {
  const HingeSet& h = model.hinges;
  Vec3 fa, fm, fb;
  for (Index k = 0; k < h.size(); ++k) {
    hinge_forces(x.col(h.a[k]), x.col(h.m[k]), x.col(h.b[k]), h.stiffness_N_m[k], fa, fm, fb);
    f.col(h.a[k]) += fa;
    f.col(h.m[k]) += fm;
    f.col(h.b[k]) += fb;
  }
}

Real BendForce::potential_energy(const ClothModel& model, const Matrix3X& x) const {
  return bending_energy(model, x);
}

void BendForce::add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X&,
                             Real alpha, Real, SystemMatrix& a) const {
  const HingeSet& h = model.hinges;
  Mat3 blocks[3][3];
  for (Index k = 0; k < h.size(); ++k) {
    hinge_stiffness(x.col(h.a[k]), x.col(h.m[k]), x.col(h.b[k]), h.stiffness_N_m[k], blocks);
    const Index* slots = a.hinge_slots.data() + 9 * k;
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) a.a.block(slots[3 * p + q]) += alpha * blocks[p][q];
  }
}

Real bending_energy(const ClothModel& model, const Matrix3X& x) {
  const HingeSet& h = model.hinges;
  Real e = 0;
  for (Index k = 0; k < h.size(); ++k)
    e += hinge_energy(x.col(h.a[k]), x.col(h.m[k]), x.col(h.b[k]), h.stiffness_N_m[k]);
  return e;
}

}  // namespace drape
