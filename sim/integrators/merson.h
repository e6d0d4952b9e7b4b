// Runge-Kutta-Merson with its embedded error estimate and step control (SEED_NOTES
// section 3; PHYSICS_NOTES "Integrators").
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
/// up to about 3.46 on the undamped oscillator (PHYSICS_NOTES).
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

}  // namespace drape
