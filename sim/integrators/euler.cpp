#include "sim/integrators/euler.h"

namespace drape {

StepResult ExplicitEuler::step(const ClothModel& model, const ForceSet& forces, ClothState& state,
                               Real h, Workspace& ws) {
  compute_accelerations(model, forces, state.x_m, state.v_m_per_s, ws);
  state.x_m.noalias() += h * state.v_m_per_s;
  state.v_m_per_s.noalias() += h * ws.accel_m_s2;
  state.t_s += h;
  return {true, h, 0};
}

StepResult SymplecticEuler::step(const ClothModel& model, const ForceSet& forces, ClothState& state,
                                 Real h, Workspace& ws) {
  compute_accelerations(model, forces, state.x_m, state.v_m_per_s, ws);
  state.v_m_per_s.noalias() += h * ws.accel_m_s2;
  state.x_m.noalias() += h * state.v_m_per_s;
  state.t_s += h;
  return {true, h, 0};
}

}  // namespace drape
