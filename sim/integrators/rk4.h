// Classic fourth-order Runge-Kutta on the first-order system (x, v)' = (v, a(x, v)).
#pragma once

#include "sim/integrators/integrator.h"

namespace drape {

/// Four force evaluations per step; stable for omega h <= 2 sqrt(2) on the undamped
/// oscillator (docs/model.md), where it damps slightly.
class Rk4 final : public Integrator {
 public:
  std::string name() const override { return "rk4"; }
  int order() const override { return 4; }
  Real stability_limit() const override { return 2.8284271247461903; }
  StepResult step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h_s,
                  Workspace& ws) override;
};

}  // namespace drape
