// Explicit (forward) Euler and symplectic (semi-implicit) Euler: the cheap baselines.
#pragma once

#include "sim/integrators/integrator.h"

namespace drape {

/// x_{n+1} = x_n + h v_n,  v_{n+1} = v_n + h a(x_n, v_n). First order; unstable for any
/// step on undamped oscillation (its amplification factor is sqrt(1 + (omega h)^2)).
class ExplicitEuler final : public Integrator {
 public:
  std::string name() const override { return "explicit_euler"; }
  int order() const override { return 1; }
  Real stability_limit() const override { return 0; }
  StepResult step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h_s,
                  Workspace& ws) override;
};

/// v_{n+1} = v_n + h a(x_n, v_n),  x_{n+1} = x_n + h v_{n+1}. First order, symplectic
/// (bounded energy error), stable for omega h < 2.
class SymplecticEuler final : public Integrator {
 public:
  std::string name() const override { return "symplectic_euler"; }
  int order() const override { return 1; }
  Real stability_limit() const override { return 2; }
  StepResult step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h_s,
                  Workspace& ws) override;
};

}  // namespace drape
