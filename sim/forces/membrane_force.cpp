#include "sim/forces/membrane_force.h"

#include <cmath>

#include "sim/linalg/system_matrix.h"

namespace drape {

void membrane_element(const MembraneSet& set, Index k, const Matrix3X& x, bool with_stiffness,
                      MembraneElement& out) {
  const Index p[3] = {set.a[k], set.b[k], set.c[k]};
  const std::array<Real, 4>& r = set.rest_inverse[static_cast<std::size_t>(k)];  // D^-1, column-major
  const std::array<Real, 6>& c = set.stiffness_N_per_m[static_cast<std::size_t>(k)];
  const Real area = set.area_m2[static_cast<std::size_t>(k)];
  // g[n][alpha] = dF(:, alpha) / dx_n: the rows of D^-1 for b and c, minus their sum for a
  Real g[3][2];
  g[1][0] = r[0], g[1][1] = r[2];
  g[2][0] = r[1], g[2][1] = r[3];
  g[0][0] = -(g[1][0] + g[2][0]), g[0][1] = -(g[1][1] + g[2][1]);
  const Vec3 eb = x.col(p[1]) - x.col(p[0]), ec = x.col(p[2]) - x.col(p[0]);
  const Vec3 f0 = eb * g[1][0] + ec * g[2][0], f1 = eb * g[1][1] + ec * g[2][1];
  const Real e0 = 0.5 * (f0.dot(f0) - 1), e1 = 0.5 * (f1.dot(f1) - 1), e2 = f0.dot(f1);
  const Real s11 = c[0] * e0 + c[2] * e1 + c[4] * e2;
  const Real s22 = c[2] * e0 + c[1] * e1 + c[5] * e2;
  const Real s12 = c[4] * e0 + c[5] * e1 + c[3] * e2;
  out.energy_J = 0.5 * area * (e0 * s11 + e1 * s22 + e2 * s12);
  for (int n = 0; n < 3; ++n)
    out.force_N[n] = -area * (f0 * (s11 * g[n][0] + s12 * g[n][1]) + f1 * (s12 * g[n][0] + s22 * g[n][1]));
  if (!with_stiffness) return;
  // the stress's tensile part for the geometric term: S+ = lambda+ v v^T when the two
  // eigenvalues differ in sign, S when both are positive, 0 when neither is
  Real q11 = s11, q22 = s22, q12 = s12;
  const Real mean = 0.5 * (s11 + s22), half = std::sqrt(0.25 * (s11 - s22) * (s11 - s22) + s12 * s12);
  const Real hi = mean + half, lo = mean - half;
  if (hi <= 0) {
    q11 = q22 = q12 = 0;
  } else if (lo < 0) {
    // eigenvector of hi: (hi - s22, s12) or (s12, hi - s11), whichever is longer
    Real vx = hi - s22, vy = s12;
    if (std::abs(s12) + std::abs(hi - s11) > std::abs(vx) + std::abs(vy)) vx = s12, vy = hi - s11;
    const Real norm2 = vx * vx + vy * vy;
    q11 = hi * vx * vx / norm2, q22 = hi * vy * vy / norm2, q12 = hi * vx * vy / norm2;
  }
  // B_n: the strain's gradient at corner n, rows de0/dx_n, de1/dx_n, de2/dx_n
  Vec3 b[3][3], cb[3][3];
  for (int n = 0; n < 3; ++n) {
    b[n][0] = g[n][0] * f0;
    b[n][1] = g[n][1] * f1;
    b[n][2] = g[n][0] * f1 + g[n][1] * f0;
    cb[n][0] = c[0] * b[n][0] + c[2] * b[n][1] + c[4] * b[n][2];
    cb[n][1] = c[2] * b[n][0] + c[1] * b[n][1] + c[5] * b[n][2];
    cb[n][2] = c[4] * b[n][0] + c[5] * b[n][1] + c[3] * b[n][2];
  }
  for (int n = 0; n < 3; ++n)
    for (int m = 0; m < 3; ++m) {
      const Real geometric = g[n][0] * (q11 * g[m][0] + q12 * g[m][1]) + g[n][1] * (q12 * g[m][0] + q22 * g[m][1]);
      out.stiffness[n][m] = area * (b[n][0] * cb[m][0].transpose() + b[n][1] * cb[m][1].transpose() +
                                    b[n][2] * cb[m][2].transpose() + geometric * Mat3::Identity());
    }
}

void MembraneForce::add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X&, Matrix3X& f) const {
  const MembraneSet& s = model.membranes;
  MembraneElement e;
  for (Index k = 0; k < s.size(); ++k) {
    membrane_element(s, k, x, false, e);
    f.col(s.a[k]) += e.force_N[0];
    f.col(s.b[k]) += e.force_N[1];
    f.col(s.c[k]) += e.force_N[2];
  }
}

Real MembraneForce::potential_energy(const ClothModel& model, const Matrix3X& x) const {
  const MembraneSet& s = model.membranes;
  MembraneElement e;
  Real sum = 0;
  for (Index k = 0; k < s.size(); ++k) {
    membrane_element(s, k, x, false, e);
    sum += e.energy_J;
  }
  return sum;
}

void MembraneForce::add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X&, Real alpha, Real,
                                 SystemMatrix& a) const {
  const MembraneSet& s = model.membranes;
  DRAPE_CHECK(static_cast<Index>(a.membrane_slots.size()) == 9 * s.size());
  MembraneElement e;
  for (Index k = 0; k < s.size(); ++k) {
    membrane_element(s, k, x, true, e);
    const Index* slot = a.membrane_slots.data() + 9 * k;
    for (int n = 0; n < 3; ++n)
      for (int m = 0; m < 3; ++m) a.matrix.block(slot[3 * n + m]) += alpha * e.stiffness[n][m];
  }
}

}  // namespace drape
