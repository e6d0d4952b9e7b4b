// Leapfrog ("scheme with stepping-over", docs/model.md, section 3) in drift-kick-drift form.
#pragma once

#include "sim/integrators/integrator.h"

namespace drape {

/// One force evaluation per step, at the half step:
///   x_{n+1/2} = x_n + h/2 v_n
///   a_{n+1/2} = M^-1 F(x_{n+1/2}, v*),   v* = v_n + h/2 a_{n-1/2}
///   v_{n+1}   = v_n + h a_{n+1/2}
///   x_{n+1}   = x_{n+1/2} + h/2 v_{n+1}
/// For velocity-independent forces this is the symplectic Stormer-Verlet scheme (exact
/// for constant forces). Velocity-dependent forces (dashpots, drag) need v at the half
/// step: v* predicts it from the previous step's acceleration, an O(h^2) error that keeps
/// the method second order. Stable for omega h < 2 (undamped).
class Leapfrog final : public Integrator {
 public:
  std::string name() const override { return "leapfrog"; }
  int order() const override { return 2; }
  Real stability_limit() const override { return 2; }
  StepResult step(const ClothModel& model, const ForceSet& forces, ClothState& state,
                  Real h_s, Workspace& ws) override;
};

}  // namespace drape
