#include "sim/integrators/rk4.h"

namespace drape {

StepResult Rk4::step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h,
                     Workspace& ws) {
  const Matrix3X& x = state.x_m;
  const Matrix3X& v = state.v_m_per_s;
  // stage 1 at (x, v): slopes (v, a1)
  compute_accelerations(model, forces, x, v, ws);
  ws.sum_dx_m = v;
  ws.sum_dv_m_s = ws.accel_m_s2;
  // stage 2 at (x + h/2 v, v + h/2 a1); stage 3 likewise from stage 2's slopes
  ws.x_stage_m = x + (h / 2) * v;
  ws.v_stage_m_s = v + (h / 2) * ws.accel_m_s2;
  for (int stage = 2; stage <= 3; ++stage) {
    compute_accelerations(model, forces, ws.x_stage_m, ws.v_stage_m_s, ws);
    ws.sum_dx_m.noalias() += 2 * ws.v_stage_m_s;
    ws.sum_dv_m_s.noalias() += 2 * ws.accel_m_s2;
    const Real c = stage == 2 ? h / 2 : h;
    ws.x_stage_m = x + c * ws.v_stage_m_s;
    ws.v_stage_m_s = v + c * ws.accel_m_s2;
  }
  // stage 4 at (x + h v3, v + h a3)
  compute_accelerations(model, forces, ws.x_stage_m, ws.v_stage_m_s, ws);
  ws.sum_dx_m.noalias() += ws.v_stage_m_s;
  ws.sum_dv_m_s.noalias() += ws.accel_m_s2;
  state.x_m.noalias() += (h / 6) * ws.sum_dx_m;
  state.v_m_per_s.noalias() += (h / 6) * ws.sum_dv_m_s;
  state.t_s += h;
  return {true, h, 0};
}

}  // namespace drape
