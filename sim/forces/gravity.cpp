#include "sim/forces/gravity.h"

namespace drape {

void GravityForce::add_force(const ClothModel& model, const Matrix3X&, const Matrix3X&,
                             Matrix3X& f) const {
  for (Index p = 0; p < model.num_particles; ++p) f.col(p) += model.mass_kg[p] * g_;
}

Real GravityForce::potential_energy(const ClothModel& model, const Matrix3X& x) const {
  Real e = 0;
  for (Index p = 0; p < model.num_particles; ++p) e -= model.mass_kg[p] * g_.dot(x.col(p));
  return e;
}

}  // namespace drape
