// ClothState: the changing part of a simulation (time, positions, velocities).
#pragma once

#include "sim/core/types.h"

namespace drape {

/// State at time t: positions (m) and velocities (m/s), one column per particle.
struct ClothState {
  Real t_s = 0;
  Matrix3X x_m;
  Matrix3X v_m_per_s;
};

}  // namespace drape
