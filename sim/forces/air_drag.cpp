#include "sim/forces/air_drag.h"

namespace drape {

void AirDragForce::add_force(const ClothModel& model, const Matrix3X&, const Matrix3X& v,
                             Matrix3X& f) const {
  for (Index p = 0; p < model.num_particles; ++p) f.col(p) -= c_ * model.area_m2[p] * v.col(p);
}

void AirDragForce::add_jacobian(const ClothModel& model, const Matrix3X&, const Matrix3X&, Real,
                                Real beta, SystemMatrix& a) const {
  for (Index p = 0; p < model.num_particles; ++p)
    a.matrix.block(a.matrix.diag(p)).diagonal().array() += beta * c_ * model.area_m2[p];
}

}  // namespace drape
