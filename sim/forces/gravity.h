// Gravity: a uniform acceleration field acting on every particle's mass.
#pragma once

#include "sim/forces/force.h"

namespace drape {

/// f_i += m_i g; potential energy -sum_i m_i g . x_i (J).
class GravityForce final : public Force {
 public:
  explicit GravityForce(const Vec3& g_m_s2) : g_(g_m_s2) {}
  std::string name() const override { return "gravity"; }
  void set_acceleration(const Vec3& g_m_s2) { g_ = g_m_s2; }
  const Vec3& acceleration() const { return g_; }
  void archive_state(StateArchive& a) override { a.io("gravity_m_s2", g_); }
  void add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X& v,
                 Matrix3X& f) const override;
  Real potential_energy(const ClothModel& model, const Matrix3X& x) const override;
  /// Constant force: zero Jacobians.
  void add_jacobian(const ClothModel&, const Matrix3X&, const Matrix3X&, Real, Real,
                    SystemMatrix&) const override {}

 private:
  Vec3 g_;
};

}  // namespace drape
