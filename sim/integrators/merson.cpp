#include "sim/integrators/merson.h"

#include <algorithm>
#include <cmath>

namespace drape {

StepResult Merson::step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h,
                        Workspace& ws) {
  const Matrix3X& x = state.x_m;
  const Matrix3X& v = state.v_m_per_s;
  Matrix3X &k1x = ws.rk[0], &k1v = ws.rk[1], &k3x = ws.rk[2], &k3v = ws.rk[3], &k4x = ws.rk[4],
           &k4v = ws.rk[5], &kx = ws.rk[6], &kv = ws.rk[7];
  Matrix3X &px = ws.x_stage_m, &pv = ws.v_stage_m_s;
  // k = h f(p): position slope h v_p, velocity slope h a(p)
  auto slope = [&](const Matrix3X& sx, const Matrix3X& sv, Matrix3X& out_x, Matrix3X& out_v) {
    compute_accelerations(model, forces, sx, sv, ws);
    out_x = h * sv;
    out_v = h * ws.accel_m_s2;
  };
  slope(x, v, k1x, k1v);
  px = x + k1x / 3;
  pv = v + k1v / 3;
  slope(px, pv, kx, kv);  // k2
  px = x + k1x / 6 + kx / 6;
  pv = v + k1v / 6 + kv / 6;
  slope(px, pv, k3x, k3v);
  px = x + k1x / 8 + 3 * k3x / 8;
  pv = v + k1v / 8 + 3 * k3v / 8;
  slope(px, pv, k4x, k4v);
  px = x + k1x / 2 - 3 * k3x / 2 + 2 * k4x;
  pv = v + k1v / 2 - 3 * k3v / 2 + 2 * k4v;
  slope(px, pv, kx, kv);  // k5
  // the embedded estimate, position part, largest over the particles
  ws.sum_dx_m = (2 * k1x - 9 * k3x + 8 * k4x - kx) / 30;
  Real err = 0;
  for (Index p = 0; p < ws.sum_dx_m.cols(); ++p) err = std::max(err, ws.sum_dx_m.col(p).norm());
  if (std::isfinite(tol_) && err > tol_) return {false, h / 2, err};
  state.x_m.noalias() += k1x / 6 + 2 * k4x / 3 + kx / 6;
  state.v_m_per_s.noalias() += k1v / 6 + 2 * k4v / 3 + kv / 6;
  state.t_s += h;
  return {true, (std::isfinite(tol_) && err < tol_ / 64) ? 2 * h : h, err};
}

}  // namespace drape
