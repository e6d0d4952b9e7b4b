// Runge-Kutta-Merson with its embedded error estimate and step control (docs/model.md,
// section 3; docs/model.md, "Facts the code relies on").
#pragma once

#include "sim/integrators/integrator.h"

namespace drape {

/// With y = (x, v) and k_i = h f(...):
///   k1 = h f(y),  k2 = h f(y + k1/3),  k3 = h f(y + k1/6 + k2/6),
///   k4 = h f(y + k1/8 + 3 k3/8),  k5 = h f(y + k1/2 - 3 k3/2 + 2 k4),
///   y_new = y + k1/6 + 2 k4/3 + k5/6,  error = |2 k1 - 9 k3 + 8 k4 - k5| / 30.
/// Five force evaluations per step. The error is the largest over the particles of the
/// position part's length (m). Classic control: a step whose error exceeds the
/// tolerance is rejected (state unchanged) and retried at half the step; a step under
/// tolerance / 64 is accepted and the next one doubled. Fourth order; stable for omega h
/// up to about 3.46 on the undamped oscillator (docs/model.md).
class Merson final : public Integrator {
 public:
  /// tolerance_m: the largest accepted local position error per step, m (infinite:
  /// every step accepted, a fixed-step method).
  explicit Merson(Real tolerance_m) : tol_(tolerance_m) {}
  std::string name() const override { return "merson"; }
  int order() const override { return 4; }
  Real stability_limit() const override { return 3.46; }
  bool adaptive() const override { return true; }
  StepResult step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h_s,
                  Workspace& ws) override;

 private:
  Real tol_;
};

/// Fills ws.rk[0..9] with Merson's stages k1..k5 (position part, velocity part) at
/// `state` for step h. Five force evaluations.
void merson_stages(const ClothModel& model, const ForceSet& forces, const ClothState& state, Real h,
                   Workspace& ws);

/// Merson's method with stability control (E. A. Novikov's approach, docs/model.md
/// "Integrators"). Each step also estimates v = h rho(J), the step times the largest
/// rate of the problem, from the stages it has anyway: k3 - k2 ~ (hJ)^2 k1 / 18, so
/// v = sqrt(18 |k3 - k2| / |k1|) (no extra force evaluation). The next step is Merson's
/// accuracy choice, capped so that v stays under 0.9 x 3.46 (Merson's stability
/// interval). When that cap, not accuracy, has set the step three times in a row, it
/// switches to a first-order formula y + sum c_i k_i from the same five stages whose
/// stability polynomial is the damped Chebyshev polynomial T5(w0 + w1 z) / T5(w0)
/// (real stability interval about 48 instead of 3.5), kept while its own error estimate
/// (1/2 - a2) h^2 y'' ~ 3 (1/2 - a2) (k2 - k1) is under the tolerance, with steps capped at
/// 0.9 x 48 / rho. It
/// widens the stable interval on the negative real axis only: stiff modes that are
/// damped gain, undamped stiff springs (eigenvalues near the imaginary axis) do not,
/// and there the first-order formula's error check sends it back to Merson.
class MersonStiff final : public Integrator {
 public:
  /// damping: the Chebyshev polynomial's damping parameter (w0 = 1 + damping / 25).
  explicit MersonStiff(Real tolerance_m, Real damping = 0.05);
  std::string name() const override { return "merson_stiff"; }
  int order() const override { return 4; }
  Real stability_limit() const override { return 3.46; }
  bool adaptive() const override { return true; }
  StepResult step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h_s,
                  Workspace& ws) override;

  /// The real stability interval of the first-order formula (|R(-x)| <= 1 for x below).
  Real chebyshev_interval() const { return cheb_interval_; }
  /// The coefficients c_1..c_5 of the first-order formula.
  const Eigen::Matrix<Real, 5, 1>& chebyshev_weights() const { return cheb_; }
  /// v = h rho(J) estimated in the last step.
  Real last_stiffness_estimate() const { return last_stiffness_; }
  std::int64_t merson_steps() const { return merson_steps_; }
  std::int64_t chebyshev_steps() const { return cheb_steps_; }
  void archive_state(StateArchive& a, const ClothModel&, const Workspace&) override {
    a.io("merson_chebyshev_weights", cheb_);
    a.io("merson_chebyshev_interval", cheb_interval_);
    a.io("merson_chebyshev_a2", cheb_a2_);
    a.io("merson_chebyshev", chebyshev_);
    a.io("merson_stability_bound_steps", stability_bound_steps_);
    a.io("merson_last_stiffness", last_stiffness_);
    a.io("merson_steps", merson_steps_);
    a.io("merson_chebyshev_steps", cheb_steps_);
  }

 private:
  static constexpr Real kSafety = 0.9;
  static constexpr int kSwitchAfter = 3;
  Real tol_;
  Eigen::Matrix<Real, 5, 1> cheb_;
  Real cheb_interval_ = 0;
  Real cheb_a2_ = 0;  // the z^2 coefficient of its stability polynomial
  bool chebyshev_ = false;
  int stability_bound_steps_ = 0;
  Real last_stiffness_ = 0;
  std::int64_t merson_steps_ = 0, cheb_steps_ = 0;
};

}  // namespace drape
