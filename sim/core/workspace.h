// Workspace: every buffer a step needs, sized once from the model.
#pragma once

#include <array>
#include <vector>

#include "sim/core/cloth_model.h"
#include "sim/core/contacts.h"
#include "sim/core/welds.h"

namespace drape {

/// Scratch for one simulation. resize() allocates; the step loop only reuses.
struct Workspace {
  Matrix3X force_N;        ///< 3 x N force accumulator
  Matrix3X accel_m_s2;     ///< 3 x N accelerations
  Matrix3X accel_prev_m_s2;  ///< 3 x N accelerations of the previous step (leapfrog predictor)
  Matrix3X v_pred_m_s;     ///< 3 x N predicted velocities for velocity-dependent forces
  Matrix3X x_prev_m;       ///< 3 x N positions before the step (continuous contact)
  Matrix3X x_stage_m;      ///< 3 x N positions of a Runge-Kutta stage
  Matrix3X v_stage_m_s;    ///< 3 x N velocities of a Runge-Kutta stage
  Matrix3X sum_dx_m;       ///< 3 x N weighted sum of the stages' position slopes
  Matrix3X sum_dv_m_s;     ///< 3 x N weighted sum of the stages' velocity slopes
  std::array<Matrix3X, 10> rk;  ///< 3 x N stage slopes of embedded Runge-Kutta methods
  Contacts contacts;       ///< what the colliders found in the last step
  /// Particles welded together (Simulator::weld()): every method moves each group as one.
  Welds welds;
  bool accel_prev_valid = false;

  void resize(Index n) {
    force_N.setZero(3, n);
    accel_m_s2.setZero(3, n);
    accel_prev_m_s2.setZero(3, n);
    v_pred_m_s.setZero(3, n);
    x_prev_m.setZero(3, n);
    x_stage_m.setZero(3, n);
    v_stage_m_s.setZero(3, n);
    sum_dx_m.setZero(3, n);
    sum_dv_m_s.setZero(3, n);
    for (Matrix3X& k : rk) k.setZero(3, n);
    contacts.resize(n);
    welds.resize(n);
    accel_prev_valid = false;
  }
};

}  // namespace drape
