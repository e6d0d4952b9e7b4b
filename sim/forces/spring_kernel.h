// Pure kernels of a linear spring with a dashpot along its axis.
#pragma once

#include <algorithm>
#include <cmath>

#include "sim/core/types.h"

namespace drape {

/// Force on particle i of a Hooke spring with a dashpot between particles i and j.
/// With d = xj - xi, l = |d|, n = d / l (Provot 1995, eq. 2, with damping along n):
///   f_i = [k (l - L) + c (vj - vi) . n] n,   f_j = -f_i.
/// xi, xj in m; vi, vj in m/s; L in m; k in N/m; c in N.s/m. Returns N; zero if l = 0.
// always inlined: the per-link call of the force loops dominated a step when not
[[gnu::always_inline]] inline Vec3 spring_force_on_i(const Vec3& xi, const Vec3& xj, const Vec3& vi,
                              const Vec3& vj, Real rest_m, Real k_N_per_m,
                              Real c_N_s_per_m, Real compression = 1) {
  const Vec3 d = xj - xi;
  const Real l = d.norm();
  if (l <= Real(0)) return Vec3::Zero();
  const Vec3 n = d / l;
  const Real k = l < rest_m ? k_N_per_m * compression : k_N_per_m;
  const Real tension = k * (l - rest_m) + c_N_s_per_m * n.dot(vj - vi);
  return tension * n;
}

/// Jacobian blocks of the same spring: k_block = df_i/dx_j and c_block = df_i/dv_j (then
/// df_i/dx_i = -k_block, df_i/dv_i = -c_block):
///   k_block = k [n n^T + max(0, 1 - L/l) (I - n n^T)],   c_block = c n n^T.
/// The exact transverse term k (1 - L/l) is negative for a compressed spring, which makes
/// the system indefinite; it is clamped at 0 (Choi & Ko 2002). The dependence of the
/// dashpot's direction on x is left out (Baraff & Witkin 1998). Zero if l = 0.
inline void spring_jacobian(const Vec3& xi, const Vec3& xj, Real rest_m, Real k_N_per_m,
                            Real c_N_s_per_m, Mat3& k_block, Mat3& c_block, Real compression = 1) {
  const Vec3 d = xj - xi;
  const Real l = d.norm();
  if (l <= Real(0)) {
    k_block.setZero();
    c_block.setZero();
    return;
  }
  const Vec3 n = d / l;
  const Mat3 nn = n * n.transpose();
  const Real transverse = std::max(Real(0), 1 - rest_m / l);
  const Real k = l < rest_m ? k_N_per_m * compression : k_N_per_m;
  k_block = k * (nn + transverse * (Mat3::Identity() - nn));
  c_block = c_N_s_per_m * nn;
}

/// Elastic energy k (l - L)^2 / 2 of the same spring, J.
inline Real spring_energy(const Vec3& xi, const Vec3& xj, Real rest_m, Real k_N_per_m, Real compression = 1) {
  const Real stretch = (xj - xi).norm() - rest_m;
  return Real(0.5) * (stretch < 0 ? k_N_per_m * compression : k_N_per_m) * stretch * stretch;
}

}  // namespace drape
