// AirDrag: linear drag of still air on the area each particle represents.
#pragma once

#include "sim/forces/force.h"

namespace drape {

/// f_i -= c A_i v_i, with c in N.s/m^3 (force per unit area per unit speed) and A_i the
/// particle's area in m^2, so the drag on a sheet does not depend on its resolution.
/// Dissipative: no potential energy.
class AirDragForce final : public Force {
 public:
  explicit AirDragForce(Real c_N_s_per_m3) : c_(c_N_s_per_m3) {}
  std::string name() const override { return "air_drag"; }
  void set_coefficient(Real c_N_s_per_m3) { c_ = c_N_s_per_m3; }
  Real coefficient() const { return c_; }
  void archive_state(StateArchive& a) override { a.io("air_drag_N_s_per_m3", c_); }
  void add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X& v,
                 Matrix3X& f) const override;
  Real potential_energy(const ClothModel&, const Matrix3X&) const override { return 0; }
  /// df_i/dv_i = -c A_i I; no position dependence.
  void add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X& v, Real alpha,
                    Real beta, SystemMatrix& a) const override;

 private:
  Real c_;
};

}  // namespace drape
