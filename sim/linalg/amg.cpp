#include "sim/linalg/amg.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "sim/core/check.h"
#include "sim/linalg/pcg.h"

namespace drape {

namespace {

// a level of more rows than this that no longer coarsens is smoothed, not factored
constexpr Index kDenseLimitRows = 1000;
// power iterations for rho(D^-1 A): from a fixed start when the hierarchy is built, from
// the last vector when it is refreshed
constexpr int kPowerIterations = 10, kRefreshPowerIterations = 3;
// the most block rows an aggregate may gather (its QR runs in fixed-size storage)
constexpr Index kMaxAggregateRows = 32;
// a diagonal block with |det| under this times |block|_F^3 is treated as singular, and
// its eigenvalues under kSingularEigenvalue times its largest as zero
constexpr Real kSingularBlock = 1e-12, kSingularEigenvalue = 1e-10;

std::size_t u(Index i) { return static_cast<std::size_t>(i); }

// The inverse of a diagonal block; where the block is singular to round-off, its
// pseudo-inverse. A coarse row is singular where the held-particle filter emptied its
// prolongator column wholly or in part (an aggregate of particles resting on the body
// with about one normal loses its translation along it): the Galerkin operator has
// nothing in that direction, and the smoother must leave it alone, not divide by zero.
Mat3 block_inverse(const Mat3& d) {
  const Real scale = d.squaredNorm();
  const Real det = d.determinant();
  if (std::abs(det) > kSingularBlock * scale * std::sqrt(scale)) return d.inverse();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(Mat3(0.5 * (d + d.transpose())));
  const Vec3 lambda = eig.eigenvalues();  // increasing
  Mat3 inv = Mat3::Zero();
  for (int k = 0; k < 3; ++k)
    if (lambda[k] > kSingularEigenvalue * lambda[2])
      inv.noalias() += (eig.eigenvectors().col(k) / lambda[k]) * eig.eigenvectors().col(k).transpose();
  return inv;
}

// the chunk ranges of n rows: `wanted` equal ones, at most one per kMinChunkRows rows
std::vector<Index> chunk_ranges(Index n, Index wanted) {
  const Index count = std::max<Index>(1, std::min(wanted, n / PcgSolver::kMinChunkRows));
  std::vector<Index> start(u(count) + 1);
  for (Index c = 0; c <= count; ++c) start[u(c)] = static_cast<Index>((static_cast<long long>(n) * c) / count);
  return start;
}

Index tasks(const std::vector<Index>& start) { return static_cast<Index>(start.size()) - 1; }

// rows [first, last) of task t of `count` equal tasks over n rows
Index task_first(Index n, Index count, Index t) {
  return static_cast<Index>((static_cast<long long>(n) * t) / count);
}

// the cycle's copy of n values
void to_single(const Real* from, float* to, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) to[k] = static_cast<float>(from[k]);
}

bool held_row(const Matrix3X* normal, Index i) { return normal != nullptr && normal->col(i).squaredNorm() > 0; }

}  // namespace

void BlockRect::multiply_rows(const Real* x, Real* y, Index first, Index last, bool add) const {
  kernels::sparse_rows(start.data(), col.data(), val.data(), x, y, first, last, add);
}

void SmoothedAggregation::lay_out(Level& level, const BlockCsr& a, Index chunks) {
  const Index n = a.rows();
  level.n = n;
  level.chunk_start = chunk_ranges(n, chunks);
  level.lower_begin.assign(u(n), 0);
  level.upper_end.assign(u(n), 0);
  for (Index c = 0; c < tasks(level.chunk_start); ++c) {
    const Index first = level.chunk_start[u(c)], last = level.chunk_start[u(c) + 1];
    for (Index i = first; i < last; ++i) {
      Index lo = a.row_start(i), hi = a.row_start(i + 1);
      while (lo < a.diag(i) && a.col(lo) < first) ++lo;
      while (hi > a.diag(i) + 1 && a.col(hi - 1) >= last) --hi;
      level.lower_begin[u(i)] = lo;
      level.upper_end[u(i)] = hi;
    }
  }
  level.smoother.assign(u(n), kernels::DiagonalFactor32{});
  level.smoother64.assign(u(n), kernels::DiagonalFactor{});
  level.l1_64.setZero(3, n);
  level.x64.setZero(3, n);
  level.b64.setZero(3, n);
  level.t64.setZero(3, n);
  level.inv_diag.assign(u(n), kernels::DiagonalFactor{});
  level.a32.assign(9 * u(a.nonzero_blocks()) + BlockCsr::kPadding, 0.f);
  level.partial.assign(2 * u(tasks(level.chunk_start)), 0);
  level.l1.setZero(3, n);
  level.power_y.setZero(3, n);
  level.x.setZero(3, n);
  level.b.setZero(3, n);
  level.t.setZero(3, n);
}

void SmoothedAggregation::factor_smoother(Level& level, const BlockCsr& a) {
  const Index count = tasks(level.chunk_start);
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index c = 0; c < count; ++c)
    for (Index i = level.chunk_start[u(c)]; i < level.chunk_start[u(c) + 1]; ++i) {
      const Mat3 d = a.block(a.diag(i));
      // l1: the absolute row sums of the blocks this chunk's sweep leaves out
      Vec3 l1 = Vec3::Zero();
      for (Index s = a.row_start(i); s < level.lower_begin[u(i)]; ++s) l1 += a.block(s).cwiseAbs().rowwise().sum();
      for (Index s = level.upper_end[u(i)]; s < a.row_start(i + 1); ++s) l1 += a.block(s).cwiseAbs().rowwise().sum();
      const Mat3 inv = block_inverse(d);
      level.inv_diag[u(i)].set(inv);
      const Mat3 smoother = l1.isZero() ? inv : block_inverse(d + Mat3(l1.asDiagonal()));
      level.smoother64[u(i)].set(smoother);
      level.smoother[u(i)].set(smoother);
      level.l1_64.col(i) = l1;
      level.l1.col(i) = l1.cast<float>();
      to_single(a.values() + 9 * u(a.row_start(i)), level.a32.data() + 9 * u(a.row_start(i)),
                9 * u(a.row_start(i + 1) - a.row_start(i)));
    }
}

std::vector<Index> SmoothedAggregation::aggregate(const Level& level, const BlockCsr& a) const {
  const Index nodes = static_cast<Index>(level.node_start.size()) - 1;
  // the node graph: |A_IJ|_F over the blocks between two nodes' rows
  std::vector<Real> diag_norm(u(nodes), 0);
  std::vector<Index> nb_start(u(nodes) + 1, 0), nb;
  std::vector<Real> nb_weight;
  std::vector<Index> slot_of(u(nodes), -1);
  for (Index g = 0; g < nodes; ++g) {
    const std::size_t base = nb.size();
    for (Index i = level.node_start[u(g)]; i < level.node_start[u(g) + 1]; ++i)
      for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s) {
        const Index h = level.node_of[u(a.col(s))];
        const Real w = a.block(s).squaredNorm();
        if (h == g) {
          diag_norm[u(g)] += w;
          continue;
        }
        if (slot_of[u(h)] < 0) {
          slot_of[u(h)] = static_cast<Index>(nb.size());
          nb.push_back(h);
          nb_weight.push_back(0);
        }
        nb_weight[u(slot_of[u(h)])] += w;
      }
    for (std::size_t k = base; k < nb.size(); ++k) slot_of[u(nb[k])] = -1;
    nb_start[u(g) + 1] = static_cast<Index>(nb.size());
  }
  for (Real& d : diag_norm) d = std::sqrt(d);
  // strong neighbours, and each one's strength
  std::vector<Index> strong_start(u(nodes) + 1, 0), strong;
  std::vector<Real> strength;
  const Real theta = options_.strength_theta;
  for (Index g = 0; g < nodes; ++g) {
    for (Index k = nb_start[u(g)]; k < nb_start[u(g) + 1]; ++k) {
      const Index h = nb[u(k)];
      const Real w = std::sqrt(nb_weight[u(k)]), scale = std::sqrt(diag_norm[u(g)] * diag_norm[u(h)]);
      if (w > theta * scale) {
        strong.push_back(h);
        strength.push_back(w / scale);
      }
    }
    strong_start[u(g) + 1] = static_cast<Index>(strong.size());
  }
  std::vector<Index> agg(u(nodes), -1), size;
  const auto rows_of = [&](Index g) { return level.node_start[u(g) + 1] - level.node_start[u(g)]; };
  // 1: a root whose strong neighbours are all free takes them
  for (Index g = 0; g < nodes; ++g) {
    if (agg[u(g)] >= 0 || strong_start[u(g)] == strong_start[u(g) + 1]) continue;
    bool free = true;
    Index rows = rows_of(g);
    for (Index k = strong_start[u(g)]; k < strong_start[u(g) + 1] && free; ++k) {
      free = agg[u(strong[u(k)])] < 0;
      rows += rows_of(strong[u(k)]);
    }
    if (!free || rows > kMaxAggregateRows) continue;
    agg[u(g)] = static_cast<Index>(size.size());
    for (Index k = strong_start[u(g)]; k < strong_start[u(g) + 1]; ++k) agg[u(strong[u(k)])] = agg[u(g)];
    size.push_back(rows);
  }
  // 2: the rest join the first pass's aggregate they are most strongly tied to
  const std::vector<Index> first_pass = agg;
  for (Index g = 0; g < nodes; ++g) {
    if (agg[u(g)] >= 0) continue;
    Real best = 0;
    Index to = -1;
    for (Index k = strong_start[u(g)]; k < strong_start[u(g) + 1]; ++k) {
      const Index h = first_pass[u(strong[u(k)])];
      if (h >= 0 && strength[u(k)] > best && size[u(h)] + rows_of(g) <= kMaxAggregateRows) {
        best = strength[u(k)];
        to = h;
      }
    }
    if (to < 0) continue;
    agg[u(g)] = to;
    size[u(to)] += rows_of(g);
  }
  // 3: what is left, with its free strong neighbours
  for (Index g = 0; g < nodes; ++g) {
    if (agg[u(g)] >= 0 || strong_start[u(g)] == strong_start[u(g) + 1]) continue;
    const Index id = static_cast<Index>(size.size());
    agg[u(g)] = id;
    size.push_back(rows_of(g));
    for (Index k = strong_start[u(g)]; k < strong_start[u(g) + 1]; ++k) {
      const Index h = strong[u(k)];
      if (agg[u(h)] < 0 && size[u(id)] + rows_of(h) <= kMaxAggregateRows) {
        agg[u(h)] = id;
        size[u(id)] += rows_of(h);
      }
    }
  }
  return agg;
}

// T and the next level's near-null space and positions from this level's: per aggregate,
// the QR factors of its rows' near-null vectors (rotations about its centroid, for their
// scale), Q into T, Q^T B (about the origin: one global mode on every level) onto the
// next level's rows
void SmoothedAggregation::tentative(Level& level, Level& next) {
  const Index aggregates = static_cast<Index>(level.member_start.size()) - 1;
  using Block = Eigen::Matrix<Real, Eigen::Dynamic, 6, Eigen::ColMajor, 3 * kMaxAggregateRows, 6>;
  using Basis = Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 3 * kMaxAggregateRows, 6>;
  const Index count = tasks(level.chunk_start);
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index t = 0; t < count; ++t)
    for (Index g = task_first(aggregates, count, t); g < task_first(aggregates, count, t + 1); ++g) {
      // the centroid of the members
      Vec3 c = Vec3::Zero();
      Index rows = 0;
      for (Index k = level.member_start[u(g)]; k < level.member_start[u(g) + 1]; ++k) {
        const Index node = level.members[u(k)];
        c += level.position.col(node);
        rows += level.node_start[u(node) + 1] - level.node_start[u(node)];
      }
      c /= Real(level.member_start[u(g) + 1] - level.member_start[u(g)]);
      next.position.col(g) = c;
      Block b(3 * rows, 6), shifted(3 * rows, 6);
      Index r = 0;
      Mat3 skew_c;
      skew_c << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
      for (Index k = level.member_start[u(g)]; k < level.member_start[u(g) + 1]; ++k) {
        const Index node = level.members[u(k)];
        for (Index i = level.node_start[u(node)]; i < level.node_start[u(node) + 1]; ++i, ++r) {
          b.middleRows<3>(3 * r) = level.nullspace[u(i)];
          shifted.middleRows<3>(3 * r) = level.nullspace[u(i)];
          // a rotation about c: the rotation about the origin less its motion of c
          shifted.block<3, 3>(3 * r, 3) += level.nullspace[u(i)].leftCols<3>() * skew_c;
        }
      }
      const Index first = level.coarse_start[u(g)], width = 3 * (level.coarse_start[u(g) + 1] - first);
      Eigen::HouseholderQR<Block> qr(shifted);
      Basis q = qr.householderQ() * Basis::Identity(3 * rows, width);
      r = 0;
      for (Index k = level.member_start[u(g)]; k < level.member_start[u(g) + 1]; ++k) {
        const Index node = level.members[u(k)];
        for (Index i = level.node_start[u(node)]; i < level.node_start[u(node) + 1]; ++i, ++r)
          for (Index cc = 0; cc < width / 3; ++cc) level.tent[2 * u(i) + u(cc)] = q.block<3, 3>(3 * r, 3 * cc);
      }
      const Eigen::Matrix<Real, Eigen::Dynamic, 6, Eigen::ColMajor, 6, 6> coarse = q.transpose() * b;
      for (Index cc = 0; cc < width / 3; ++cc) next.nullspace[u(first + cc)] = coarse.middleRows<3>(3 * cc);
    }
}

void SmoothedAggregation::build_transfer(Level& level, const BlockCsr& a, Index nc) {
  const Index n = level.n;
  const std::vector<Index>& agg = level.aggregate;
  const auto agg_of_row = [&](Index i) { return agg[u(level.node_of[u(i)])]; };
  // T's blocks per row: its aggregate's rows
  level.tent.assign(2 * u(n), Mat3::Zero());
  level.tent_count.assign(u(n), 0);
  for (Index i = 0; i < n; ++i) {
    const Index g = agg_of_row(i);
    if (g >= 0) level.tent_count[u(i)] = level.coarse_start[u(g) + 1] - level.coarse_start[u(g)];
  }
  // P: row i has blocks for the rows of every aggregate among its neighbours (the
  // smoothing's reach)
  BlockRect& p = level.p;
  p.rows = n;
  p.cols = nc;
  p.start.assign(1, 0);
  p.col.clear();
  level.p_slot_of_a.assign(u(a.nonzero_blocks()), -1);
  level.own_slot.assign(u(n), -1);
  std::vector<Index> row;
  for (Index i = 0; i < n; ++i) {
    row.clear();
    for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s) {
      const Index g = agg_of_row(a.col(s));
      if (g < 0) continue;
      for (Index c = level.coarse_start[u(g)]; c < level.coarse_start[u(g) + 1]; ++c) row.push_back(c);
    }
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    const Index base = static_cast<Index>(p.col.size());
    p.col.insert(p.col.end(), row.begin(), row.end());
    p.start.push_back(static_cast<Index>(p.col.size()));
    const auto slot = [&](Index g) {
      return base + static_cast<Index>(std::lower_bound(row.begin(), row.end(), level.coarse_start[u(g)]) - row.begin());
    };
    for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s) {
      const Index g = agg_of_row(a.col(s));
      if (g >= 0) level.p_slot_of_a[u(s)] = slot(g);
    }
    if (agg_of_row(i) >= 0) level.own_slot[u(i)] = slot(agg_of_row(i));
  }
  p.val.assign(9 * p.col.size() + BlockCsr::kPadding, 0);
  level.p32.assign(p.val.size(), 0.f);
  // R = P^T, and where each P block lands in it
  BlockRect& r = level.r;
  r.rows = nc;
  r.cols = n;
  r.start.assign(u(nc) + 1, 0);
  for (Index g : p.col) ++r.start[u(g) + 1];
  for (Index g = 0; g < nc; ++g) r.start[u(g) + 1] += r.start[u(g)];
  r.col.assign(p.col.size(), 0);
  level.r_slot_of_p.assign(p.col.size(), 0);
  std::vector<Index> fill(r.start.begin(), r.start.end() - 1);
  for (Index i = 0; i < n; ++i)
    for (Index s = p.start[u(i)]; s < p.start[u(i) + 1]; ++s) {
      const Index t = fill[u(p.col[u(s)])]++;
      r.col[u(t)] = i;
      level.r_slot_of_p[u(s)] = t;
    }
  r.val.assign(9 * r.col.size() + BlockCsr::kPadding, 0);
  level.r32.assign(r.val.size(), 0.f);
  // A P: row i has the union of its neighbours' P rows
  BlockRect& ap = level.ap;
  ap.rows = n;
  ap.cols = nc;
  ap.start.assign(1, 0);
  ap.col.clear();
  for (Index i = 0; i < n; ++i) {
    row.clear();
    for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s) {
      const Index j = a.col(s);
      row.insert(row.end(), p.col.begin() + p.start[u(j)], p.col.begin() + p.start[u(j) + 1]);
    }
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    ap.col.insert(ap.col.end(), row.begin(), row.end());
    ap.start.push_back(static_cast<Index>(ap.col.size()));
  }
  ap.val.assign(9 * ap.col.size() + BlockCsr::kPadding, 0);
}

Real SmoothedAggregation::spectral_radius(Level& level, const BlockCsr& a, int iterations) {
  // power iterations on D^-1 A, the first time from a fixed start; the Rayleigh quotient
  // x.Ax / x.Dx
  const Index n = level.n, count = tasks(level.chunk_start);
  Matrix3X& x = level.power;
  Matrix3X& y = level.power_y;
  if (x.cols() != n) {
    x.resize(3, n);
    for (Index i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) x(c, i) = 1 + Real((7 * i + 3 * c) % 11) / 11;
  }
  std::vector<Real>& num = level.partial;  // #2 chunks: x.Ax, then x.Dx, per chunk
  Real* den = num.data() + count;
  Real rho = 1;
  for (int it = 0; it < iterations; ++it) {
#pragma omp parallel for schedule(static) if (count > 1)
    for (Index c = 0; c < count; ++c) {
      const Index f = level.chunk_start[u(c)], l = level.chunk_start[u(c) + 1];
      kernels::multiply_rows(a, x.data(), y.data(), f, l);
      Real sn = 0, sd = 0;
      for (Index i = f; i < l; ++i) {
        sn += x.col(i).dot(y.col(i));
        sd += x.col(i).dot(a.block(a.diag(i)) * x.col(i));
      }
      num[c] = sn;
      den[c] = sd;
    }
    Real sn = 0, sd = 0;
    for (Index c = 0; c < count; ++c) {
      sn += num[c];
      sd += den[c];
    }
    if (!(sd > 0)) break;
    rho = sn / sd;
    // x = D^-1 y, scaled to its largest entry
#pragma omp parallel for schedule(static) if (count > 1)
    for (Index c = 0; c < count; ++c)
      kernels::diag_times(level.inv_diag.data(), y.data(), x.data(), level.chunk_start[u(c)], level.chunk_start[u(c) + 1]);
    const Real scale = x.cwiseAbs().maxCoeff();
    if (!(scale > 0)) break;
    x /= scale;
  }
  return rho;
}

void SmoothedAggregation::compute_transfer(Level& level, const BlockCsr& a, const Matrix3X* held_normal) {
  level.omega = Real(4) / (3 * spectral_radius(level, a, level.omega > 0 ? kRefreshPowerIterations : kPowerIterations));
  const Index count = tasks(level.chunk_start);
  BlockRect& p = level.p;
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index c = 0; c < count; ++c)
    for (Index i = level.chunk_start[u(c)]; i < level.chunk_start[u(c) + 1]; ++i) {
      // P_i = T_i - omega D_i^-1 (A T)_i, filtered on a held row
      for (Index s = p.start[u(i)]; s < p.start[u(i) + 1]; ++s) p.block(s).setZero();
      for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s) {
        const Index base = level.p_slot_of_a[u(s)], j = a.col(s);
        if (base < 0) continue;
        const Mat3 b = a.block(s);
        for (Index c = 0; c < level.tent_count[u(j)]; ++c) p.block(base + c).noalias() += b * level.tent[2 * u(j) + u(c)];
      }
      Mat3 dinv;
      for (int col = 0; col < 3; ++col)
        for (int row = 0; row < 3; ++row) dinv(row, col) = level.inv_diag[u(i)].v[4 * col + row];
      const Mat3 scale = -level.omega * dinv;
      for (Index s = p.start[u(i)]; s < p.start[u(i) + 1]; ++s) p.block(s) = scale * p.block(s);
      for (Index c = 0; c < level.tent_count[u(i)]; ++c) p.block(level.own_slot[u(i)] + c) += level.tent[2 * u(i) + u(c)];
      if (held_row(held_normal, i)) {
        const Vec3 nn = held_normal->col(i);
        const Mat3 filt = Mat3::Identity() - nn * nn.transpose();
        for (Index s = p.start[u(i)]; s < p.start[u(i) + 1]; ++s) p.block(s) = filt * p.block(s);
      }
      for (Index s = p.start[u(i)]; s < p.start[u(i) + 1]; ++s) {
        const Index rs = level.r_slot_of_p[u(s)];
        level.r.block(rs) = p.block(s).transpose();
        to_single(p.val.data() + 9 * u(s), level.p32.data() + 9 * u(s), 9);
        to_single(level.r.val.data() + 9 * u(rs), level.r32.data() + 9 * u(rs), 9);
      }
    }
}

void SmoothedAggregation::galerkin(Level& level, const BlockCsr& a, BlockCsr& coarse) {
  const Index count = tasks(level.chunk_start);
  const BlockRect& p = level.p;
  const BlockRect& r = level.r;
  BlockRect& ap = level.ap;
  // A P, row by row: each row's blocks scattered by column into its slots
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index c = 0; c < count; ++c) {
    std::vector<Index>& pos = position_[u(c)];
    for (Index i = level.chunk_start[u(c)]; i < level.chunk_start[u(c) + 1]; ++i) {
      for (Index t = ap.start[u(i)]; t < ap.start[u(i) + 1]; ++t) {
        pos[u(ap.col[u(t)])] = t;
        ap.block(t).setZero();
      }
      for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s) {
        const Index j = a.col(s);
        const Mat3 b = a.block(s);
        for (Index w = p.start[u(j)]; w < p.start[u(j) + 1]; ++w) ap.block(pos[u(p.col[u(w)])]).noalias() += b * p.block(w);
      }
    }
  }
  // P^T (A P), coarse row by coarse row
  const Index nc = coarse.rows();
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index c = 0; c < count; ++c) {
    std::vector<Index>& pos = position_[u(c)];
    for (Index g = task_first(nc, count, c); g < task_first(nc, count, c + 1); ++g) {
      for (Index t = coarse.row_start(g); t < coarse.row_start(g + 1); ++t) {
        pos[u(coarse.col(t))] = t;
        coarse.block(t).setZero();
      }
      for (Index s = r.start[u(g)]; s < r.start[u(g) + 1]; ++s) {
        const Index i = r.col[u(s)];
        const Mat3 b = r.block(s);
        for (Index w = ap.start[u(i)]; w < ap.start[u(i) + 1]; ++w)
          coarse.block(pos[u(ap.col[u(w)])]).noalias() += b * ap.block(w);
      }
    }
  }
}

void SmoothedAggregation::factor_coarsest(const BlockCsr& a) {
  const Index n = a.rows();
  if (n > kDenseLimitRows) return;  // smoothed instead (cycle())
  coarse_dense_.setZero();
  for (Index i = 0; i < n; ++i)
    for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s) coarse_dense_.block<3, 3>(3 * i, 3 * a.col(s)) = a.block(s);
  coarse_llt_.compute(coarse_dense_);
  if (coarse_llt_.info() != Eigen::Success) {
    // positive definite in exact arithmetic; a shift of round-off's size where not
    const Real shift = 1e-12 * coarse_dense_.diagonal().cwiseAbs().maxCoeff();
    coarse_dense_.diagonal().array() += shift;
    coarse_llt_.compute(coarse_dense_);
  }
}

void SmoothedAggregation::finest_nullspace(const Matrix3X* position_m) {
  Level& level = levels_[0];
  const bool rotations = options_.rotations && position_m != nullptr;
  if (rotations) level.position = *position_m;
  for (Index i = 0; i < level.n; ++i) {
    // a translation t moves the row by t, a rotation w by w x x = -[x]_x w
    level.nullspace[u(i)].leftCols<3>().setIdentity();
    if (!rotations) {
      level.nullspace[u(i)].rightCols<3>().setZero();
      continue;
    }
    const Vec3 x = level.position.col(i);
    level.nullspace[u(i)].rightCols<3>() << 0, x.z(), -x.y(), -x.z(), 0, x.x(), x.y(), -x.x(), 0;
  }
}

void SmoothedAggregation::setup(const BlockCsr& a, Index chunks, const Matrix3X* held_normal,
                                const Matrix3X* position_m) {
  rows_ = a.rows();
  blocks_ = a.nonzero_blocks();
  const bool rotations = options_.rotations && position_m != nullptr;
  DRAPE_CHECK(position_m == nullptr || position_m->cols() == a.rows());
  levels_.clear();
  levels_.reserve(u(std::max(1, options_.max_levels)));
  levels_.emplace_back();
  {
    Level& fine = levels_[0];
    lay_out(fine, a, chunks);
    factor_smoother(fine, a);
    fine.node_start.resize(u(a.rows()) + 1);
    fine.node_of.resize(u(a.rows()));
    for (Index i = 0; i <= a.rows(); ++i) fine.node_start[u(i)] = i;
    for (Index i = 0; i < a.rows(); ++i) fine.node_of[u(i)] = i;
    fine.position.setZero(3, a.rows());
    fine.nullspace.assign(u(a.rows()), Null::Zero());
    finest_nullspace(position_m);
  }
  position_.assign(u(tasks(levels_[0].chunk_start)), {});
  while (levels_.back().n > options_.coarsest_rows && levels_.size() < u(std::max(1, options_.max_levels))) {
    const std::size_t k = levels_.size() - 1;
    Level& level = levels_[k];
    const BlockCsr& ak = op(k, a);
    std::vector<Index> agg = restoring() && k < restore_aggregate_.size() ? restore_aggregate_[k] : aggregate(level, ak);
    const Index aggregates = agg.empty() ? 0 : *std::max_element(agg.begin(), agg.end()) + 1;
    // the aggregates' members and rows on the next level: 2 (translations and rotations)
    // where it has 2 rows or more, else 1
    std::vector<Index> member_start(u(aggregates) + 1, 0), rows(u(aggregates), 0);
    for (std::size_t g = 0; g < agg.size(); ++g)
      if (agg[g] >= 0) {
        ++member_start[u(agg[g]) + 1];
        rows[u(agg[g])] += level.node_start[g + 1] - level.node_start[g];
      }
    for (Index g = 0; g < aggregates; ++g) member_start[u(g) + 1] += member_start[u(g)];
    std::vector<Index> coarse_start(u(aggregates) + 1, 0);
    for (Index g = 0; g < aggregates; ++g)
      coarse_start[u(g) + 1] = coarse_start[u(g)] + (rotations && rows[u(g)] >= 2 ? 2 : 1);
    const Index nc = coarse_start.back();
    if (nc == 0 || nc > level.n * 17 / 20) break;  // no longer coarsens
    level.members.assign(member_start.back(), 0);
    std::vector<Index> fill(member_start.begin(), member_start.end() - 1);
    for (std::size_t g = 0; g < agg.size(); ++g)
      if (agg[g] >= 0) level.members[u(fill[u(agg[g])]++)] = static_cast<Index>(g);
    level.member_start = std::move(member_start);
    level.coarse_start = coarse_start;
    level.aggregate = std::move(agg);
    build_transfer(level, ak, nc);
    // the coarse pattern: row g has the union of its members' A P rows
    std::vector<std::pair<Index, Index>> pairs;
    std::vector<Index> row;
    for (Index g = 0; g < nc; ++g) {
      row.clear();
      for (Index s = level.r.start[u(g)]; s < level.r.start[u(g) + 1]; ++s) {
        const Index i = level.r.col[u(s)];
        row.insert(row.end(), level.ap.col.begin() + level.ap.start[u(i)], level.ap.col.begin() + level.ap.start[u(i) + 1]);
      }
      std::sort(row.begin(), row.end());
      row.erase(std::unique(row.begin(), row.end()), row.end());
      for (Index h : row)
        if (h > g) pairs.emplace_back(g, h);
    }
    levels_.emplace_back();
    Level& next = levels_[k + 1];
    next.own = BlockCsr(nc, pairs);
    next.node_start = coarse_start;
    next.node_of.resize(u(nc));
    for (Index g = 0; g < aggregates; ++g)
      for (Index c = coarse_start[u(g)]; c < coarse_start[u(g) + 1]; ++c) next.node_of[u(c)] = g;
    next.position.setZero(3, aggregates);
    next.nullspace.assign(u(nc), Null::Zero());
    for (auto& pos : position_) pos.assign(u(std::max<Index>(nc, static_cast<Index>(pos.size()))), -1);
    tentative(level, next);
    compute_transfer(level, ak, k == 0 ? held_normal : nullptr);
    galerkin(level, ak, next.own);
    lay_out(next, next.own, chunks);
    factor_smoother(next, next.own);
  }
  const Index nc = levels_.back().n;
  if (nc <= kDenseLimitRows) {
    coarse_dense_.setZero(3 * nc, 3 * nc);
    coarse_llt_ = Eigen::LLT<Eigen::MatrixXd>(3 * nc);
    coarse_rhs_.setZero(3 * nc);
  }
  factor_coarsest(op(levels_.size() - 1, a));
  if (restoring()) {
    if (static_cast<int>(levels_.size()) != restore_levels_)
      throw std::runtime_error("checkpoint: the multigrid's aggregates give " + std::to_string(levels_.size()) +
                               " levels, the checkpoint had " + std::to_string(restore_levels_));
    for (std::size_t k = 0; k < levels_.size(); ++k) levels_[k].power = restore_power_[k];
    restore_levels_ = 0;
    restore_aggregate_.clear();
    restore_power_.clear();
  }
}

void SmoothedAggregation::archive_state(StateArchive& a) {
  std::int64_t levels = a.loading() ? 0 : static_cast<std::int64_t>(levels_.size());
  a.io("amg_levels", levels);
  if (!a.loading()) {
    for (std::size_t k = 0; k < levels_.size(); ++k) {
      std::vector<Index> agg = k + 1 < levels_.size() ? levels_[k].aggregate : std::vector<Index>();
      a.io("amg_aggregate", agg);
      a.io("amg_power", levels_[k].power);
    }
    return;
  }
  if (levels < 0 || levels > 64) throw std::runtime_error("checkpoint: a damaged multigrid level count");
  levels_.clear();
  rows_ = blocks_ = -1;
  restore_levels_ = static_cast<int>(levels);
  restore_aggregate_.assign(static_cast<std::size_t>(levels), {});
  restore_power_.assign(static_cast<std::size_t>(levels), Matrix3X());
  for (std::size_t k = 0; k < static_cast<std::size_t>(levels); ++k) {
    a.io("amg_aggregate", restore_aggregate_[k]);
    a.io("amg_power", restore_power_[k]);
  }
  restore_aggregate_.resize(restore_levels_ > 0 ? static_cast<std::size_t>(restore_levels_ - 1) : 0);
}

void SmoothedAggregation::refresh_finest(const BlockCsr& a) {
  DRAPE_CHECK(built_for(a));
  factor_smoother(levels_[0], a);
  if (levels_.size() == 1) factor_coarsest(a);
}

void SmoothedAggregation::refresh(const BlockCsr& a, const Matrix3X* held_normal, const Matrix3X* position_m) {
  DRAPE_CHECK(built_for(a));
  factor_smoother(levels_[0], a);
  finest_nullspace(position_m);
  for (std::size_t k = 0; k + 1 < levels_.size(); ++k) {
    tentative(levels_[k], levels_[k + 1]);
    compute_transfer(levels_[k], op(k, a), k == 0 ? held_normal : nullptr);
    galerkin(levels_[k], op(k, a), levels_[k + 1].own);
    factor_smoother(levels_[k + 1], levels_[k + 1].own);
  }
  factor_coarsest(op(levels_.size() - 1, a));
}

void SmoothedAggregation::cycle(std::size_t k, const BlockCsr& finest) {
  // in single precision: the pattern from the level's operator, the values from its copy
  Level& level = levels_[k];
  const BlockCsr& a = op(k, finest);
  const float* val = level.a32.data();
  const Index count = tasks(level.chunk_start);
  const auto first = [&](Index c) { return level.chunk_start[u(c)]; };
  const auto last = [&](Index c) { return level.chunk_start[u(c) + 1]; };
  const auto cols = [&](Matrix3Xf& m, Index c) { return m.middleCols(first(c), last(c) - first(c)); };
  const bool coarsest = k + 1 == levels_.size();
  if (coarsest && level.n <= kDenseLimitRows) {
    coarse_rhs_ = Eigen::Map<const Eigen::VectorXf>(level.b.data(), 3 * level.n).cast<Real>();
    coarse_llt_.solveInPlace(coarse_rhs_);
    Eigen::Map<Eigen::VectorXf>(level.x.data(), 3 * level.n) = coarse_rhs_.cast<float>();
    return;
  }
  // x = (D + L)^-1 b chunk by chunk (the forward l1 Gauss-Seidel sweep from zero); t = b - A x
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index c = 0; c < count; ++c) {
    kernels::ssor_forward(a, val, level.lower_begin.data(), level.smoother.data(), level.b.data(), level.x.data(),
                          first(c), last(c));
  }
  // its residual from the blocks the sweep did not use (every x it needs written first)
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index c = 0; c < count; ++c)
    kernels::sweep_residual(a, val, level.lower_begin.data(), level.l1.data(), level.x.data(), level.t.data(), first(c),
                            last(c));
  if (!coarsest) {
    // the coarse correction: b_c = R t, x += P x_c
    Level& next = levels_[k + 1];
    const Index nc = next.n;
    const BlockRect& p = level.p;
    const BlockRect& r = level.r;
#pragma omp parallel for schedule(static) if (count > 1)
    for (Index c = 0; c < count; ++c)
      kernels::sparse_rows(r.start.data(), r.col.data(), level.r32.data(), level.t.data(), next.b.data(),
                           task_first(nc, count, c), task_first(nc, count, c + 1), false);
    cycle(k + 1, finest);
#pragma omp parallel for schedule(static) if (count > 1)
    for (Index c = 0; c < count; ++c) {
      kernels::sparse_rows(p.start.data(), p.col.data(), level.p32.data(), next.x.data(), level.x.data(), first(c),
                           last(c), true);
    }
#pragma omp parallel for schedule(static) if (count > 1)
    for (Index c = 0; c < count; ++c) {
      kernels::sparse_rows(a.row_starts(), a.cols(), val, level.x.data(), level.t.data(), first(c), last(c), false);
      cols(level.t, c) = cols(level.b, c) - cols(level.t, c);
    }
  }
  // x += (D + U)^-1 t (the backward sweep: the cycle is symmetric)
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index c = 0; c < count; ++c) {
    kernels::upper_solve(a, val, level.upper_end.data(), level.smoother.data(), level.t.data(), level.t.data(),
                         first(c), last(c));
    cols(level.x, c) += cols(level.t, c);
  }
}

// the cycle in double: the same steps on the double numbers and kernels
void SmoothedAggregation::cycle_double(std::size_t k, const BlockCsr& finest) {
  Level& level = levels_[k];
  const BlockCsr& a = op(k, finest);
  const Index count = tasks(level.chunk_start);
  const auto first = [&](Index c) { return level.chunk_start[u(c)]; };
  const auto last = [&](Index c) { return level.chunk_start[u(c) + 1]; };
  const auto cols = [&](Matrix3X& m, Index c) { return m.middleCols(first(c), last(c) - first(c)); };
  const bool coarsest = k + 1 == levels_.size();
  if (coarsest && level.n <= kDenseLimitRows) {
    coarse_rhs_ = Eigen::Map<const VectorX>(level.b64.data(), 3 * level.n);
    coarse_llt_.solveInPlace(coarse_rhs_);
    Eigen::Map<VectorX>(level.x64.data(), 3 * level.n) = coarse_rhs_;
    return;
  }
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index c = 0; c < count; ++c)
    kernels::ssor_forward(a, level.lower_begin.data(), level.smoother64.data(), level.b64.data(), level.x64.data(),
                          first(c), last(c));
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index c = 0; c < count; ++c)
    kernels::sweep_residual(a, level.lower_begin.data(), level.l1_64.data(), level.x64.data(), level.t64.data(),
                            first(c), last(c));
  if (!coarsest) {
    Level& next = levels_[k + 1];
    const Index nc = next.n;
#pragma omp parallel for schedule(static) if (count > 1)
    for (Index c = 0; c < count; ++c)
      level.r.multiply_rows(level.t64.data(), next.b64.data(), task_first(nc, count, c), task_first(nc, count, c + 1),
                            false);
    cycle_double(k + 1, finest);
#pragma omp parallel for schedule(static) if (count > 1)
    for (Index c = 0; c < count; ++c)
      level.p.multiply_rows(next.x64.data(), level.x64.data(), first(c), last(c), true);
#pragma omp parallel for schedule(static) if (count > 1)
    for (Index c = 0; c < count; ++c) {
      kernels::multiply_rows(a, level.x64.data(), level.t64.data(), first(c), last(c));
      cols(level.t64, c) = cols(level.b64, c) - cols(level.t64, c);
    }
  }
#pragma omp parallel for schedule(static) if (count > 1)
  for (Index c = 0; c < count; ++c) {
    kernels::upper_solve(a, level.upper_end.data(), level.smoother64.data(), level.t64.data(), level.t64.data(),
                         first(c), last(c));
    cols(level.x64, c) += cols(level.t64, c);
  }
}

void SmoothedAggregation::apply(const BlockCsr& a, const Matrix3X& r, Matrix3X& z) {
  DRAPE_CHECK(built_for(a));
  if (!single_) {
    levels_[0].b64 = r;
    cycle_double(0, a);
    z = levels_[0].x64;
    return;
  }
  levels_[0].b = r.cast<float>();
  cycle(0, a);
  z = levels_[0].x.cast<Real>();
}

Real SmoothedAggregation::operator_complexity(const BlockCsr& a) const {
  Real sum = a.nonzero_blocks();
  for (std::size_t k = 1; k < levels_.size(); ++k) sum += levels_[k].own.nonzero_blocks();
  return sum / std::max<Real>(1, a.nonzero_blocks());
}

std::size_t SmoothedAggregation::memory_bytes() const {
  std::size_t bytes = 0;
  // (sizes, not capacities: the same for a hierarchy laid out again from a checkpoint)
  const auto vec = [](const auto& v) { return v.size() * sizeof(v[0]); };
  for (const Level& l : levels_) {
    bytes += vec(l.chunk_start) + vec(l.lower_begin) + vec(l.upper_end) + vec(l.smoother) + vec(l.inv_diag) +
             vec(l.aggregate) + vec(l.p_slot_of_a) + vec(l.own_slot) + vec(l.r_slot_of_p);
    for (const BlockRect* m : {&l.p, &l.r, &l.ap}) bytes += vec(m->start) + vec(m->col) + vec(m->val);
    const Index blocks = l.own.nonzero_blocks(), rows = l.own.rows();
    bytes += static_cast<std::size_t>(blocks) * (9 * sizeof(Real) + sizeof(Index)) +
             static_cast<std::size_t>(rows) * 2 * sizeof(Index);
    bytes += vec(l.a32) + vec(l.p32) + vec(l.r32) + static_cast<std::size_t>(l.l1.size()) * sizeof(float);
    bytes += vec(l.smoother64) + static_cast<std::size_t>(l.l1_64.size() + 3 * l.x64.size()) * sizeof(Real);
    bytes += static_cast<std::size_t>(3 * l.x.size()) * sizeof(float) +
             static_cast<std::size_t>(l.power.size() + l.power_y.size()) * sizeof(Real);
  }
  for (const auto& p : position_) bytes += vec(p);
  bytes += 2 * static_cast<std::size_t>(coarse_dense_.size()) * sizeof(Real);
  return bytes;
}

}  // namespace drape
