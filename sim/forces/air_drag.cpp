#include "sim/forces/air_drag.h"

namespace drape {

void AirDragForce::add_force(const ClothModel& model, const Matrix3X&, const Matrix3X& v,
                             Matrix3X& f) const {
  for (Index p = 0; p < model.num_particles; ++p) f.col(p) -= c_ * model.area_m2[p] * v.col(p);
}

}  // namespace drape
