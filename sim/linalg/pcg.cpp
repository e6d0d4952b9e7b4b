#include "sim/linalg/pcg.h"

#include <algorithm>
#include <cmath>

namespace drape {

namespace {

// a . b over the columns [first, last) of two 3 x n matrices, in a fixed order (four
// running sums, so that the adds need not wait on each other)
Real dot_cols(const Matrix3X& a, const Matrix3X& b, Index first, Index last) {
  const Real* pa = a.data() + 3 * first;
  const Real* pb = b.data() + 3 * first;
  const Index n = 3 * (last - first);
  Real s[4] = {0, 0, 0, 0};
  Index k = 0;
  for (; k + 4 <= n; k += 4)
    for (int l = 0; l < 4; ++l) s[l] += pa[k + l] * pb[k + l];
  for (; k < n; ++k) s[0] += pa[k] * pb[k];
  return (s[0] + s[1]) + (s[2] + s[3]);
}

}  // namespace

void PcgSolver::resize(Index n, Index chunks_wanted) {
  r_.setZero(3, n);
  z_.setZero(3, n);
  p_.setZero(3, n);
  q_.setZero(3, n);
  inv_diag_.assign(static_cast<std::size_t>(n), Mat3::Identity());
  lower_begin_.assign(static_cast<std::size_t>(n), 0);
  upper_end_.assign(static_cast<std::size_t>(n), 0);
  const Index count = std::max<Index>(1, std::min(chunks_wanted, n / kMinChunkRows));
  chunk_start_.resize(static_cast<std::size_t>(count) + 1);
  for (Index c = 0; c <= count; ++c)
    chunk_start_[static_cast<std::size_t>(c)] = static_cast<Index>((static_cast<long long>(n) * c) / count);
  partial_.assign(4 * static_cast<std::size_t>(count), 0);
}

Real PcgSolver::total(int k) const {
  Real s = 0;
  for (Index c = 0; c < chunks(); ++c) s += partial_[4 * static_cast<std::size_t>(c) + static_cast<std::size_t>(k)];
  return s;
}

void PcgSolver::factor(const BlockCsr& a, Index first, Index last) {
  const Real scale = kind_ == Preconditioner::ssor ? omega_ : 1;
  for (Index i = first; i < last; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    if (held(i)) {
      // the held row's block of S A S + n n^T, the matrix the filtered solve sees
      const Vec3 n = normal_->col(i);
      const Mat3 s = Mat3::Identity() - n * n.transpose();
      inv_diag_[u] = scale * (s * a.block(a.diag(i)) * s + n * n.transpose()).inverse();
    } else {
      inv_diag_[u] = scale * a.block(a.diag(i)).inverse();
    }
    Index lo = a.row_start(i), hi = a.row_start(i + 1);
    while (lo < a.diag(i) && a.col(lo) < first) ++lo;
    while (hi > a.diag(i) + 1 && a.col(hi - 1) >= last) --hi;
    lower_begin_[u] = lo;
    upper_end_[u] = hi;
  }
}

namespace {

// s -= B y for a column-major 3 x 3 block B (s += B y with sign +1)
inline void add_block_product(const Real* b, const Real* y, Real sign, Real* s) {
  s[0] += sign * (b[0] * y[0] + b[3] * y[1] + b[6] * y[2]);
  s[1] += sign * (b[1] * y[0] + b[4] * y[1] + b[7] * y[2]);
  s[2] += sign * (b[2] * y[0] + b[5] * y[1] + b[8] * y[2]);
}

}  // namespace

void PcgSolver::precondition(const BlockCsr& a, Index first, Index last) {
  // SSOR (or block Jacobi) of S A S + (I - S): r_ is filtered, each row's sum is filtered
  // before its diagonal block's inverse (which keeps the filtered space), so z_ is too
  const auto filter_row = [&](Index i, Real* s) {
    if (!held(i)) return;
    const Real* n = normal_->data() + 3 * i;
    const Real d = n[0] * s[0] + n[1] * s[1] + n[2] * s[2];
    for (int k = 0; k < 3; ++k) s[k] -= d * n[k];
  };
  if (kind_ == Preconditioner::block_jacobi) {
    for (Index i = first; i < last; ++i) z_.col(i).noalias() = inv_diag_[static_cast<std::size_t>(i)] * r_.col(i);
    return;
  }
  Real* z = z_.data();
  const Real* r = r_.data();
  // forward sweep: y_i = w D_ii^-1 (r_i - sum_{first<=j<i} A_ij y_j), kept in z_
  for (Index i = first; i < last; ++i) {
    Real s[3] = {r[3 * i], r[3 * i + 1], r[3 * i + 2]};
    for (Index k = lower_begin_[static_cast<std::size_t>(i)]; k < a.diag(i); ++k)
      add_block_product(a.block_data(k), z + 3 * a.col(k), -1, s);
    filter_row(i, s);
    const Real* d = inv_diag_[static_cast<std::size_t>(i)].data();
    z[3 * i] = z[3 * i + 1] = z[3 * i + 2] = 0;
    add_block_product(d, s, 1, z + 3 * i);
  }
  // backward sweep: z_i = y_i - w D_ii^-1 sum_{i<j<last} A_ij z_j (the constant factor
  // (2 - w) / w of SSOR changes no CG iterate and is left out)
  for (Index i = last - 1; i >= first; --i) {
    Real s[3] = {0, 0, 0};
    for (Index k = a.diag(i) + 1; k < upper_end_[static_cast<std::size_t>(i)]; ++k)
      add_block_product(a.block_data(k), z + 3 * a.col(k), 1, s);
    filter_row(i, s);
    add_block_product(inv_diag_[static_cast<std::size_t>(i)].data(), s, -1, z + 3 * i);
  }
}

void PcgSolver::filter(Matrix3X& v, Index first, Index last) const {
  if (normal_ == nullptr) return;
  for (Index i = first; i < last; ++i)
    if (held(i)) {
      const Vec3 n = normal_->col(i);
      v.col(i) -= n.dot(v.col(i)) * n;
    }
}

CgResult PcgSolver::solve(const BlockCsr& a, const Matrix3X& b, Matrix3X& x, Real tol, int max_it) {
  const Index chunk_count = chunks();
  const bool threads = chunk_count > 1;
  const auto first = [&](Index c) { return chunk_start_[static_cast<std::size_t>(c)]; };
  const auto last = [&](Index c) { return chunk_start_[static_cast<std::size_t>(c) + 1]; };
  const auto part = [&](Index c, int k) -> Real& { return partial_[4 * static_cast<std::size_t>(c) + static_cast<std::size_t>(k)]; };

  // the held components of x set; the inverse of each diagonal block (positive definite
  // for an SPD A) and the slots inside each chunk
#pragma omp parallel for schedule(static) if (threads)
  for (Index c = 0; c < chunk_count; ++c) {
    part(c, 3) = 0;
    for (Index i = first(c); i < last(c); ++i)
      if (held(i)) {
        const Vec3 n = normal_->col(i);
        x.col(i) += ((*value_)[static_cast<std::size_t>(i)] - n.dot(x.col(i))) * n;
        part(c, 3) += 1;
      }
    factor(a, first(c), last(c));
  }
  // r = S (b - A x); |S b|^2 and |r|^2
#pragma omp parallel for schedule(static) if (threads)
  for (Index c = 0; c < chunk_count; ++c) {
    a.multiply_rows(x, q_, first(c), last(c));
    for (Index i = first(c); i < last(c); ++i) {
      r_.col(i) = b.col(i) - q_.col(i);
      z_.col(i) = b.col(i);
    }
    filter(r_, first(c), last(c));
    filter(z_, first(c), last(c));
    part(c, 0) = dot_cols(z_, z_, first(c), last(c));
    part(c, 1) = dot_cols(r_, r_, first(c), last(c));
  }
  Real b_norm = std::sqrt(total(0));
  CgResult out;
  if (b_norm == 0 && total(3) == 0) {  // nothing held: x = 0
    x.setZero();
    out.converged = true;
    return out;
  }
  // S b = 0 with held components: the held values alone drive the rest, measured against
  // the first residual
  if (b_norm == 0) b_norm = std::sqrt(total(1));
  if (b_norm == 0) {
    out.converged = true;
    return out;
  }
  out.relative_residual = std::sqrt(total(1)) / b_norm;
  if (out.relative_residual <= tol) {
    out.converged = true;
    return out;
  }
  // z = P r; p = z; r . z
#pragma omp parallel for schedule(static) if (threads)
  for (Index c = 0; c < chunk_count; ++c) {
    precondition(a, first(c), last(c));
    filter(z_, first(c), last(c));
    p_.middleCols(first(c), last(c) - first(c)) = z_.middleCols(first(c), last(c) - first(c));
    part(c, 0) = dot_cols(r_, z_, first(c), last(c));
  }
  Real rz = total(0);
  while (out.iterations < max_it) {
    // q = A p, p . q
#pragma omp parallel for schedule(static) if (threads)
    for (Index c = 0; c < chunk_count; ++c) {
      a.multiply_rows(p_, q_, first(c), last(c));
      filter(q_, first(c), last(c));
      part(c, 0) = dot_cols(p_, q_, first(c), last(c));
    }
    const Real pq = total(0);
    if (!(pq > 0)) break;  // not positive definite along p (or NaN): stop with what we have
    const Real alpha = rz / pq;
    // x += alpha p, r -= alpha q, |r|^2, z = P r, r . z
#pragma omp parallel for schedule(static) if (threads)
    for (Index c = 0; c < chunk_count; ++c) {
      const Index f = first(c), n = last(c) - f;
      x.middleCols(f, n).noalias() += alpha * p_.middleCols(f, n);
      r_.middleCols(f, n).noalias() -= alpha * q_.middleCols(f, n);
      part(c, 1) = dot_cols(r_, r_, f, f + n);
      precondition(a, f, f + n);
      filter(z_, f, f + n);
      part(c, 2) = dot_cols(r_, z_, f, f + n);
    }
    ++out.iterations;
    out.relative_residual = std::sqrt(total(1)) / b_norm;
    if (out.relative_residual <= tol) {
      out.converged = true;
      break;
    }
    const Real rz_next = total(2);
    const Real beta = rz_next / rz;
    rz = rz_next;
#pragma omp parallel for schedule(static) if (threads)
    for (Index c = 0; c < chunk_count; ++c) {
      const Index f = first(c), n = last(c) - f;
      p_.middleCols(f, n) = z_.middleCols(f, n) + beta * p_.middleCols(f, n);
    }
  }
  return out;
}

}  // namespace drape
