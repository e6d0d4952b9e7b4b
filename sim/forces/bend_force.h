// BendForce: the model's hinges (angle bending of the threads).
#pragma once

#include "sim/forces/force.h"

namespace drape {

/// Applies hinge_forces() to every hinge of model.hinges.
class BendForce final : public Force {
 public:
  std::string name() const override { return "bending"; }
  void add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X& v,
                 Matrix3X& f) const override;
  Real potential_energy(const ClothModel& model, const Matrix3X& x) const override;
  /// hinge_stiffness() of every hinge (no velocity dependence).
  void add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X& v, Real alpha,
                    Real beta, SystemMatrix& a) const override;
};

/// Energy stored in the model's hinges at positions x, J.
Real bending_energy(const ClothModel& model, const Matrix3X& x);

}  // namespace drape
