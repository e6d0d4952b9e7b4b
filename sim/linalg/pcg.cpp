#include "sim/linalg/pcg.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace drape {

namespace {

// the sum of term(k) over k < n in a fixed order: four running sums (k mod 4, so that
// the adds need not wait on each other), the remainder into the first, then
// (s0 + s1) + (s2 + s3); term may also update the arrays it reads
template <class Term>
Real ordered_sum(Index n, Term term) {
  Real s[4] = {0, 0, 0, 0};
  Index k = 0;
  for (; k + 4 <= n; k += 4)
    for (int l = 0; l < 4; ++l) s[l] += term(k + l);
  for (; k < n; ++k) s[0] += term(k);
  return (s[0] + s[1]) + (s[2] + s[3]);
}

// a . b over the columns [first, last) of two 3 x n matrices
Real dot_cols(const Matrix3X& a, const Matrix3X& b, Index first, Index last) {
  const Real* pa = a.data() + 3 * first;
  const Real* pb = b.data() + 3 * first;
  return ordered_sum(3 * (last - first), [&](Index k) { return pa[k] * pb[k]; });
}

// q += t over the columns [first, last), then p . q
Real add_and_dot(Matrix3X& q, const Matrix3X& t, const Matrix3X& p, Index first, Index last) {
  Real* pq = q.data() + 3 * first;
  const Real* pt = t.data() + 3 * first;
  const Real* pp = p.data() + 3 * first;
  return ordered_sum(3 * (last - first), [&](Index k) {
    pq[k] += pt[k];
    return pp[k] * pq[k];
  });
}

// d += alpha p, r -= alpha q, z -= alpha w over the columns [first, last), then r . z:
// one pass instead of four
Real step_and_dot(Real alpha, const Matrix3X& p, const Matrix3X& q, const Matrix3X& w, Matrix3X& d, Matrix3X& r,
                  Matrix3X& z, Index first, Index last) {
  const Index o = 3 * first;
  const Real *pp = p.data() + o, *pq = q.data() + o, *pw = w.data() + o;
  Real *pd = d.data() + o, *pr = r.data() + o, *pz = z.data() + o;
  return ordered_sum(3 * (last - first), [&](Index k) {
    pd[k] += alpha * pp[k];
    pr[k] -= alpha * pq[k];
    pz[k] -= alpha * pw[k];
    return pr[k] * pz[k];
  });
}

}  // namespace

void PcgSolver::archive_state(StateArchive& a) {
  if (!a.loading() && amg_.ready() && amg_refresh_ > 1)
    throw std::runtime_error(
        "no checkpoint: with cg_amg_refresh > 1 the multigrid's lagged levels are state a checkpoint does not carry");
  a.io("cg_preconditioner", kind_);
  a.io("cg_solves", solves_);
  a.io("cg_over_cap", over_cap_);
  a.io("cg_switched_after", switched_after_);
  a.io("cg_solves_since_refresh", solves_since_refresh_);
  a.io("cg_iterations_after_refresh", iterations_after_refresh_);
  a.io("cg_last_iterations", last_iterations_);
  a.io("cg_amg_builds", amg_builds_);
  a.io("cg_amg_refreshes", amg_refreshes_);
  a.io("cg_amg_double_solves", amg_double_solves_);
  amg_.archive_state(a);
}

void PcgSolver::resize(Index n, Index chunks_wanted) {
  r_.setZero(3, n);
  z_.setZero(3, n);
  p_.setZero(3, n);
  q_.setZero(3, n);
  t_.setZero(3, n);
  d_.setZero(3, n);
  w_.setZero(3, n);
  inv_diag_.assign(static_cast<std::size_t>(n), Mat3::Identity());
  factor_.assign(static_cast<std::size_t>(n), kernels::DiagonalFactor{});
  gdiag_.assign(static_cast<std::size_t>(n), kernels::DiagonalFactor{});
  lower_begin_.assign(static_cast<std::size_t>(n), 0);
  upper_end_.assign(static_cast<std::size_t>(n), 0);
  const Index count = std::max<Index>(1, std::min(chunks_wanted, n / kMinChunkRows));
  chunk_start_.resize(static_cast<std::size_t>(count) + 1);
  for (Index c = 0; c <= count; ++c)
    chunk_start_[static_cast<std::size_t>(c)] = static_cast<Index>((static_cast<long long>(n) * c) / count);
  partial_.assign(4 * static_cast<std::size_t>(count), 0);
  chunk_coupled_.assign(static_cast<std::size_t>(count), 0);
  kind_ = switched_after_ > 0 ? Preconditioner::amg : resolve(requested_, n);
  // a new pattern: the hierarchy is built again by the next solve
  amg_.reset(amg_options_);
  filtered_ = BlockCsr();
  solves_since_refresh_ = iterations_after_refresh_ = last_iterations_ = 0;
  amg_builds_ = amg_refreshes_ = amg_double_solves_ = 0;
}

Real PcgSolver::total(int k) const {
  Real s = 0;
  for (Index c = 0; c < chunks(); ++c) s += partial_[4 * static_cast<std::size_t>(c) + static_cast<std::size_t>(k)];
  return s;
}

bool PcgSolver::factor(const BlockCsr& a, Index first, Index last) {
  const bool ssor = kind_ == Preconditioner::ssor;
  bool coupled = false;
  for (Index i = first; i < last; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    const Mat3 d = a.block(a.diag(i));
    if (held(i)) {
      // the held row's block of S A S + n n^T, the matrix the filtered solve sees; the
      // sweeps apply w (that)^-1 S, which keeps every vector in the filtered space
      const Vec3 n = normal_->col(i);
      const Mat3 s = Mat3::Identity() - n * n.transpose(), sds = s * d * s;
      const Mat3 inv = (sds + n * n.transpose()).inverse();
      if (ssor) {
        factor_[u].set(omega_ * inv * s);
        gdiag_[u].set(sds / omega_);
      } else {
        inv_diag_[u] = inv;
      }
    } else if (ssor) {
      factor_[u].set(omega_ * d.inverse());
      gdiag_[u].set(d / omega_);
    } else {
      inv_diag_[u] = d.inverse();
    }
    Index lo = a.row_start(i), hi = a.row_start(i + 1);
    while (lo < a.diag(i) && a.col(lo) < first) ++lo;
    while (hi > a.diag(i) + 1 && a.col(hi - 1) >= last) --hi;
    lower_begin_[u] = lo;
    upper_end_[u] = hi;
    coupled = coupled || lo != a.row_start(i) || hi != a.row_start(i + 1);
  }
  return coupled;
}

void PcgSolver::precondition(Index first, Index last) {
  // block Jacobi (SSOR runs by Eisenstat's trick, solve_eisenstat)
  for (Index i = first; i < last; ++i) z_.col(i).noalias() = inv_diag_[static_cast<std::size_t>(i)] * r_.col(i);
}

Index PcgSolver::hold(Matrix3X& x, Index first, Index last) const {
  Index count = 0;
  for (Index i = first; i < last; ++i)
    if (held(i)) {
      const Vec3 n = normal_->col(i);
      x.col(i) += ((*value_)[static_cast<std::size_t>(i)] - n.dot(x.col(i))) * n;
      ++count;
    }
  return count;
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
    part(c, 3) = Real(hold(x, first(c), last(c)));
    chunk_coupled_[static_cast<std::size_t>(c)] = factor(a, first(c), last(c));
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
  if (kind_ == Preconditioner::ssor) {
    const CgResult r = solve_eisenstat(a, x, std::sqrt(total(1)), b_norm, tol, max_it);
    // automatic: over to the multigrid where SSOR keeps needing more than the soft cap
    ++solves_;
    over_cap_ += r.iterations > soft_cap_ ? 1 : 0;
    if (requested_ == Preconditioner::automatic && over_cap_ >= kSwitchSolves && kSwitchShare * over_cap_ >= solves_) {
      kind_ = Preconditioner::amg;
      switched_after_ = solves_;
    }
    return r;
  }
  if (kind_ == Preconditioner::amg) prepare_amg(a);
  return solve_preconditioned(a, x, b_norm, tol, max_it);
}

void PcgSolver::prepare_amg(const BlockCsr& a) {
  if (filtered_.rows() != a.rows() || filtered_.nonzero_blocks() != a.nonzero_blocks()) filtered_ = a;
  const Index chunk_count = chunks();
  const bool threads = chunk_count > 1;
  // S A S + (I - S): a held row and column lose their normal component, which the
  // identity takes over
#pragma omp parallel for schedule(static) if (threads)
  for (Index c = 0; c < chunk_count; ++c)
    for (Index i = chunk_start_[static_cast<std::size_t>(c)]; i < chunk_start_[static_cast<std::size_t>(c) + 1]; ++i) {
      const bool hi = held(i);
      const Vec3 ni = hi ? Vec3(normal_->col(i)) : Vec3::Zero();
      const Mat3 si = Mat3::Identity() - ni * ni.transpose();
      for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s) {
        const Index j = a.col(s);
        Mat3 block = a.block(s);
        if (hi) block = si * block;
        if (held(j)) {
          const Vec3 nj = normal_->col(j);
          block = block * (Mat3::Identity() - nj * nj.transpose());
        }
        if (hi && j == i) block += ni * ni.transpose();
        filtered_.block(s) = block;
      }
    }
  const bool slower = iterations_after_refresh_ > 0 && last_iterations_ > 2 * std::max(iterations_after_refresh_, 5);
  if (!amg_.built_for(filtered_)) {
    // a checkpoint's hierarchy is laid out again from its aggregates; this solve then goes
    // on as in the run that wrote it, whose hierarchy was built
    const bool restored = amg_.restoring();
    if (!restored) amg_.reset(amg_options_);
    amg_.setup(filtered_, chunk_count, normal_, position_);
    if (!restored) {
      ++amg_builds_;
      solves_since_refresh_ = 0;
      iterations_after_refresh_ = -1;
      return;
    }
  }
  if (++solves_since_refresh_ >= amg_refresh_ || slower) {
    amg_.refresh(filtered_, normal_, position_);
    ++amg_refreshes_;
  } else {
    amg_.refresh_finest(filtered_);
    return;
  }
  solves_since_refresh_ = 0;
  iterations_after_refresh_ = -1;
}

// CG from the residual r_ of x, each residual preconditioned (block Jacobi, or one
// V-cycle of the multigrid for S A S + (I - S)) and filtered; the steps p stay where
// S p = p, so S A p is the filtered system's product
CgResult PcgSolver::solve_preconditioned(const BlockCsr& a, Matrix3X& x, Real b_norm, Real tol, int max_it) {
  const Index chunk_count = chunks();
  const bool threads = chunk_count > 1;
  const auto first = [&](Index c) { return chunk_start_[static_cast<std::size_t>(c)]; };
  const auto last = [&](Index c) { return chunk_start_[static_cast<std::size_t>(c) + 1]; };
  const auto part = [&](Index c, int k) -> Real& { return partial_[4 * static_cast<std::size_t>(c) + static_cast<std::size_t>(k)]; };
  const bool multigrid = kind_ == Preconditioner::amg;
  // z = S P r; r . z summed into column k
  const auto precondition_all = [&](int k) {
    if (multigrid) amg_.apply(filtered_, r_, z_);
#pragma omp parallel for schedule(static) if (threads)
    for (Index c = 0; c < chunk_count; ++c) {
      if (!multigrid) precondition(first(c), last(c));
      filter(z_, first(c), last(c));
      part(c, k) = dot_cols(r_, z_, first(c), last(c));
    }
    return total(k);
  };
  if (multigrid) amg_.set_single_precision(true);
  Real rz = precondition_all(0);
  p_ = z_;
  CgResult out;
  out.relative_residual = std::sqrt(total(1)) / b_norm;  // |r|^2 summed by solve()
  while (out.iterations < max_it) {
    // q = S A p, p . q
#pragma omp parallel for schedule(static) if (threads)
    for (Index c = 0; c < chunk_count; ++c) {
      a.multiply_rows(p_, q_, first(c), last(c));
      filter(q_, first(c), last(c));
      part(c, 0) = dot_cols(p_, q_, first(c), last(c));
    }
    const Real pq = total(0);
    if (!(pq > 0)) {  // not positive definite along p (or NaN): stop with what we have
      out.broke_down = true;
      break;
    }
    const Real alpha = rz / pq;
    // x += alpha p, r -= alpha q, |r|^2 (and for the multigrid r . z with the last z)
#pragma omp parallel for schedule(static) if (threads)
    for (Index c = 0; c < chunk_count; ++c) {
      const Index f = first(c), n = last(c) - f;
      x.middleCols(f, n).noalias() += alpha * p_.middleCols(f, n);
      r_.middleCols(f, n).noalias() -= alpha * q_.middleCols(f, n);
      part(c, 1) = dot_cols(r_, r_, f, f + n);
      if (multigrid) part(c, 3) = dot_cols(r_, z_, f, f + n);
    }
    ++out.iterations;
    out.relative_residual = std::sqrt(total(1)) / b_norm;
    if (out.relative_residual <= tol) {
      out.converged = true;
      break;
    }
    // the multigrid's cycle runs in single precision, so it is symmetric only to float
    // round-off: the flexible (Polak-Ribiere) beta, r+ . (z+ - z) / r . z, keeps the
    // directions conjugate where the plain one would drift (the same in exact arithmetic)
    const Real r_z_last = multigrid ? total(3) : 0;
    // past the soft cap the float cycle's round-off may be what keeps the residual up (a
    // stiff, badly conditioned system): the rest of the solve takes the double cycle (the
    // flexible beta allows the change of preconditioner)
    if (multigrid && out.iterations == soft_cap_ && amg_.single_precision()) {
      amg_.set_single_precision(false);
      ++amg_double_solves_;
    }
    const Real rz_next = precondition_all(2);
    const Real beta = (rz_next - r_z_last) / rz;
    rz = rz_next;
#pragma omp parallel for schedule(static) if (threads)
    for (Index c = 0; c < chunk_count; ++c) {
      const Index f = first(c), n = last(c) - f;
      p_.middleCols(f, n) = z_.middleCols(f, n) + beta * p_.middleCols(f, n);
    }
  }
  hold(x, 0, static_cast<Index>(x.cols()));  // exactly again: the steps keep them to round-off
  if (multigrid) {
    if (iterations_after_refresh_ < 0) iterations_after_refresh_ = out.iterations;
    last_iterations_ = out.iterations;
  }
  return out;
}

// SSOR-preconditioned CG by Eisenstat's trick (S. C. Eisenstat, "Efficient
// implementation of a class of preconditioned conjugate gradient methods", SIAM J. Sci.
// Stat. Comput. 2 (1981) 1-4). With A = L + D + U (here the filtered S A S + (I - S),
// chunk by chunk, C the blocks between chunks), M1 = D/w + L, M2 = D/w + U and
// K = (2/w - 1) D, A = M1 + M2 - K + C, so the split system M1^-1 A M2^-1 applies as
//   t = M2^-1 p,   M1^-1 A M2^-1 p = t + M1^-1 (p - K t + C t):
// one backward and one forward sweep an iteration and no separate product with A.
// CG on it, preconditioned by D/w, makes the same iterates as SSOR-CG on A (x = x0 +
// M2^-1 of the summed steps; residual r = M1 r^). The tolerance stays on the true
// residual |r|: it is estimated from r^ . (D/w) r^ by the ratio of the last true
// value, and computed (half a product) whenever the estimate says converged.
CgResult PcgSolver::solve_eisenstat(const BlockCsr& a, Matrix3X& x, Real r0, Real b_norm, Real tol, int max_it) {
  const Index chunk_count = chunks();
  const bool threads = chunk_count > 1;
  const auto first = [&](Index c) { return chunk_start_[static_cast<std::size_t>(c)]; };
  const auto last = [&](Index c) { return chunk_start_[static_cast<std::size_t>(c) + 1]; };
  const auto part = [&](Index c, int k) -> Real& { return partial_[4 * static_cast<std::size_t>(c) + static_cast<std::size_t>(k)]; };
  const Real kappa_omega = 2 - omega_;  // K = (2/w - 1) D = (2 - w) (D/w)
  // |r|^2 over chunk c, r = M1 r^ = z^ + S L r^ (z^ = (D/w) r^)
  const auto true_residual = [&](Index c) {
    for (Index i = first(c); i < last(c); ++i) {
      Vec3 s = Vec3::Zero();
      for (Index k = lower_begin_[static_cast<std::size_t>(i)]; k < a.diag(i); ++k)
        s.noalias() += a.block(k) * r_.col(a.col(k));
      if (held(i)) s -= normal_->col(i).dot(s) * normal_->col(i);
      t_.col(i) = z_.col(i) + s;
    }
    return dot_cols(t_, t_, first(c), last(c));
  };
  // whether any block couples one chunk to another (factor() told)
  const bool coupled = std::find(chunk_coupled_.begin(), chunk_coupled_.end(), 1) != chunk_coupled_.end();

  // r^ = M1^-1 r (in place), z^ = (D/w) r^, p = z^, d = 0; r^ . z^
#pragma omp parallel for schedule(static) if (threads)
  for (Index c = 0; c < chunk_count; ++c) {
    kernels::ssor_forward(a, lower_begin_.data(), factor_.data(), r_.data(), r_.data(), first(c), last(c));
    const Index f = first(c), n = last(c) - f;
    kernels::diag_times(gdiag_.data(), r_.data(), z_.data(), f, f + n);
    p_.middleCols(f, n) = z_.middleCols(f, n);
    d_.middleCols(f, n).setZero();
    part(c, 0) = dot_cols(r_, z_, f, f + n);
  }
  Real rz = total(0);
  // |r| ~ ratio sqrt(r^ . z^), the ratio taken where |r| was last computed
  Real ratio = rz > 0 ? r0 / std::sqrt(rz) : 1;
  CgResult out;
  out.relative_residual = r0 / b_norm;
  Real beta = 0;
  while (out.iterations < max_it) {
    // p = z^ + beta p (after the first); t = M2^-1 p, chunk by chunk
    const auto backward = [&](Index c) {
      const Index f = first(c), n = last(c) - f;
      if (out.iterations > 0) p_.middleCols(f, n) = z_.middleCols(f, n) + beta * p_.middleCols(f, n);
      kernels::upper_solve(a, upper_end_.data(), factor_.data(), p_.data(), t_.data(), f, f + n);
    };
    // q = t + M1^-1 (p - K t + C t) (C t reads the other chunks' t), w = (D/w) q; p . q
    const auto forward = [&](Index c) {
      const Index f = first(c), n = last(c) - f;
      kernels::eisenstat_forward(a, lower_begin_.data(), upper_end_.data(), factor_.data(), gdiag_.data(),
                                 kappa_omega, p_.data(), t_.data(), q_.data(), w_.data(), f, f + n);
      part(c, 0) = add_and_dot(q_, t_, p_, f, f + n);  // q = t + u, p . q
    };
    if (coupled) {  // the other chunks' t first
#pragma omp parallel for schedule(static) if (threads)
      for (Index c = 0; c < chunk_count; ++c) backward(c);
#pragma omp parallel for schedule(static) if (threads)
      for (Index c = 0; c < chunk_count; ++c) forward(c);
    } else {
#pragma omp parallel for schedule(static) if (threads)
      for (Index c = 0; c < chunk_count; ++c) {
        backward(c);
        forward(c);
      }
    }
    const Real pq = total(0);
    if (!(pq > 0)) {  // not positive definite along p (or NaN): stop with what we have
      out.broke_down = true;
      break;
    }
    const Real alpha = rz / pq;
    // d += alpha p, r^ -= alpha q, z^ -= alpha (D/w) q, r^ . z^
#pragma omp parallel for schedule(static) if (threads)
    for (Index c = 0; c < chunk_count; ++c) {
      const Index f = first(c), n = last(c) - f;
      // z^ = (D/w) r^ kept by the same recurrence
      part(c, 0) = step_and_dot(alpha, p_, q_, w_, d_, r_, z_, f, f + n);
    }
    ++out.iterations;
    const Real rz_next = total(0);
    if (ratio * std::sqrt(std::max<Real>(rz_next, 0)) <= tol * b_norm || out.iterations == max_it) {
#pragma omp parallel for schedule(static) if (threads)
      for (Index c = 0; c < chunk_count; ++c) part(c, 1) = true_residual(c);
      const Real r_norm = std::sqrt(total(1));
      out.relative_residual = r_norm / b_norm;
      if (rz_next > 0) ratio = r_norm / std::sqrt(rz_next);
      if (out.relative_residual <= tol) {
        out.converged = true;
        break;
      }
    }
    beta = rz_next / rz;
    rz = rz_next;
  }
  // x += M2^-1 d
#pragma omp parallel for schedule(static) if (threads)
  for (Index c = 0; c < chunk_count; ++c) {
    const Index f = first(c), n = last(c) - f;
    kernels::upper_solve(a, upper_end_.data(), factor_.data(), d_.data(), t_.data(), f, f + n);
    x.middleCols(f, n) += t_.middleCols(f, n);
    hold(x, f, f + n);  // the held components exactly again (the steps keep them to round-off)
  }
  return out;
}

}  // namespace drape
