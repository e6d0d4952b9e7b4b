#include "sim/linalg/pcg.h"

#include <cmath>

namespace drape {

void PcgSolver::resize(Index n) {
  r_.setZero(3, n);
  z_.setZero(3, n);
  p_.setZero(3, n);
  q_.setZero(3, n);
  inv_diag_.assign(static_cast<std::size_t>(n), Mat3::Identity());
}

void PcgSolver::precondition(const BlockCsr& a) {
  const Index n = a.rows();
  if (kind_ == Preconditioner::block_jacobi) {
    for (Index i = 0; i < n; ++i) z_.col(i).noalias() = inv_diag_[static_cast<std::size_t>(i)] * r_.col(i);
    return;
  }
  // forward sweep: y_i = w D_ii^-1 (r_i - sum_{j<i} A_ij y_j), kept in z_
  for (Index i = 0; i < n; ++i) {
    Vec3 s = r_.col(i);
    for (Index k = a.row_start(i); k < a.diag(i); ++k) s.noalias() -= a.block(k) * z_.col(a.col(k));
    z_.col(i).noalias() = omega_ * (inv_diag_[static_cast<std::size_t>(i)] * s);
  }
  // backward sweep: z_i = y_i - w D_ii^-1 sum_{j>i} A_ij z_j (the constant factor
  // (2 - w) / w of SSOR changes no CG iterate and is left out)
  for (Index i = n - 1; i >= 0; --i) {
    Vec3 s = Vec3::Zero();
    for (Index k = a.diag(i) + 1; k < a.row_start(i + 1); ++k) s.noalias() += a.block(k) * z_.col(a.col(k));
    z_.col(i).noalias() -= omega_ * (inv_diag_[static_cast<std::size_t>(i)] * s);
  }
}

CgResult PcgSolver::solve(const BlockCsr& a, const Matrix3X& b, Matrix3X& x, Real tol, int max_it) {
  const Index n = a.rows();
  // block-Jacobi: the inverse of each diagonal block (positive definite for an SPD A)
  for (Index i = 0; i < n; ++i) inv_diag_[static_cast<std::size_t>(i)] = a.block(a.diag(i)).inverse();
  const Real b_norm = b.norm();
  CgResult out;
  if (b_norm == 0) {
    x.setZero();
    out.converged = true;
    return out;
  }
  // r = b - A x; z = P r; p = z
  a.multiply(x, q_);
  r_ = b - q_;
  out.relative_residual = r_.norm() / b_norm;
  if (out.relative_residual <= tol) {
    out.converged = true;
    return out;
  }
  precondition(a);
  p_ = z_;
  Real rz = r_.cwiseProduct(z_).sum();
  while (out.iterations < max_it) {
    a.multiply(p_, q_);
    const Real pq = p_.cwiseProduct(q_).sum();
    if (!(pq > 0)) break;  // not positive definite along p (or NaN): stop with what we have
    const Real alpha = rz / pq;
    x.noalias() += alpha * p_;
    r_.noalias() -= alpha * q_;
    ++out.iterations;
    out.relative_residual = r_.norm() / b_norm;
    if (out.relative_residual <= tol) {
      out.converged = true;
      break;
    }
    precondition(a);
    const Real rz_next = r_.cwiseProduct(z_).sum();
    p_ = z_ + (rz_next / rz) * p_;
    rz = rz_next;
  }
  return out;
}

}  // namespace drape
