// Rotations given as angles in degrees, built from deterministic sines and cosines
// (det_math.h: Eigen's AngleAxis uses libm's, whose last bit depends on the CPU).
#pragma once

#include <cmath>

#include "sim/core/det_math.h"
#include "sim/core/types.h"

namespace drape {

/// Rotation matrix from angles in degrees about x, then y, then z (fixed axes):
/// R = Rz(rz) Ry(ry) Rx(rx).
inline Eigen::Matrix<Real, 3, 3> rotation_from_degrees(const Vec3& angles_deg) {
  const Vec3 r = angles_deg * (M_PI / 180.0);
  Real s[3], c[3];
  for (int i = 0; i < 3; ++i) det::sincos(r[i], s[i], c[i]);
  Eigen::Matrix<Real, 3, 3> rx, ry, rz;
  rx << 1, 0, 0, 0, c[0], -s[0], 0, s[0], c[0];
  ry << c[1], 0, s[1], 0, 1, 0, -s[1], 0, c[1];
  rz << c[2], -s[2], 0, s[2], c[2], 0, 0, 0, 1;
  return rz * ry * rx;
}

}  // namespace drape
