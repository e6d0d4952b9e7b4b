#include "sim/integrators/leapfrog.h"

namespace drape {

StepResult Leapfrog::step(const ClothModel& model, const ForceSet& forces, ClothState& state,
                          Real h, Workspace& ws) {
  Matrix3X& x = state.x_m;
  Matrix3X& v = state.v_m_per_s;
  // the predictor needs an acceleration: take it at the current state on the first step
  if (!ws.accel_prev_valid) {
    compute_accelerations(model, forces, x, v, ws);
    ws.accel_prev_m_s2 = ws.accel_m_s2;
  }
  // drift to the half step; predict the half-step velocity
  x.noalias() += (h / 2) * v;
  ws.v_pred_m_s = v + (h / 2) * ws.accel_prev_m_s2;
  // kick with the half-step force, drift the second half
  compute_accelerations(model, forces, x, ws.v_pred_m_s, ws);
  v.noalias() += h * ws.accel_m_s2;
  x.noalias() += (h / 2) * v;
  ws.accel_prev_m_s2 = ws.accel_m_s2;
  ws.accel_prev_valid = true;
  state.t_s += h;
  return {true, h, 0};
}

}  // namespace drape
