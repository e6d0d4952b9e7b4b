// HoldForce: particles held at a height (a garment's waist edge at the body's waist).
#pragma once

#include <vector>

#include "sim/forces/force.h"

namespace drape {

/// While held, each listed particle is pulled to the height y0 by a stiff spring along y
/// alone, with a dashpot:
///   f_y = -k (y - y0) - c v_y,   energy k (y - y0)^2 / 2,
/// k in N/m and c in N.s/m per particle; the other components are free, so the edge can
/// slide round the body and close its seams. release() ends it for good (archived).
class HoldForce final : public Force {
 public:
  HoldForce(std::vector<Index> particles, Real height_m, Real k_N_per_m, Real c_N_s_per_m)
      : particles_(std::move(particles)), y0_(height_m), k_(k_N_per_m), c_(c_N_s_per_m) {}
  std::string name() const override { return "hold"; }
  void add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X& v, Matrix3X& f) const override;
  Real potential_energy(const ClothModel& model, const Matrix3X& x) const override;
  /// df_y/dy = -k, df_y/dv_y = -c on each held particle's diagonal block.
  void add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X& v, Real alpha, Real beta,
                    SystemMatrix& a) const override;
  void archive_state(StateArchive& a) override { a.io("hold_active", active_); }
  void release() { active_ = false; }
  bool active() const { return active_; }
  const std::vector<Index>& particles() const { return particles_; }
  Real height_m() const { return y0_; }

 private:
  std::vector<Index> particles_;
  Real y0_, k_, c_;
  bool active_ = true;
};

}  // namespace drape
