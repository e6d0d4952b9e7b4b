// Smoothed-aggregation algebraic multigrid (SA-AMG) on the 3 x 3-block systems of the
// implicit methods, used as the preconditioner of conjugate gradients (PcgSolver,
// Preconditioner::amg). Vanek, Mandel and Brezina, "Algebraic multigrid by smoothed
// aggregation for second and fourth order elliptic problems", Computing 56 (1996); for
// cloth, Tamstorf, Jones and McCormick, "Smoothed aggregation multigrid for cloth
// simulation", ACM TOG 34(6) (2015). docs/solvers.md says what was measured.
#pragma once

#include <Eigen/Cholesky>
#include <cstdint>
#include <vector>

#include "sim/core/state_archive.h"
#include "sim/linalg/block_csr.h"
#include "sim/linalg/block_kernels.h"

namespace drape {

/// A rectangular matrix of 3 x 3 blocks in compressed sparse row form: `rows` block rows
/// of `cols` block columns; row i holds the slots start[i] .. start[i+1]-1, with block
/// columns col[...] increasing; slot s's values are val[9s .. 9s+8], column-major.
struct BlockRect {
  Index rows = 0, cols = 0;
  std::vector<Index> start;  // #rows+1
  std::vector<Index> col;    // #blocks
  std::vector<Real> val;     // #9 blocks + BlockCsr::kPadding (the kernels read 4 lanes)
  Eigen::Map<Mat3> block(Index s) { return Eigen::Map<Mat3>(val.data() + 9 * static_cast<std::size_t>(s)); }
  Eigen::Map<const Mat3> block(Index s) const {
    return Eigen::Map<const Mat3>(val.data() + 9 * static_cast<std::size_t>(s));
  }
  Index blocks() const { return static_cast<Index>(col.size()); }
  /// y_i (+)= sum_s block(s) x_col(s) over the block rows [first, last); x is 3 x cols,
  /// y 3 x rows, column-major; add: accumulate into y instead of overwriting it.
  void multiply_rows(const Real* x, Real* y, Index first, Index last, bool add) const;
};

/// The settings of the hierarchy (the defaults are what docs/solvers.md measured).
struct AmgOptions {
  /// strength of connection: block j is a strong neighbour of row i where
  /// |A_ij|_F > theta sqrt(|A_ii|_F |A_jj|_F) (dimensionless)
  Real strength_theta = 0.08;
  /// a level of at most this many block rows is solved directly (dense Cholesky)
  Index coarsest_rows = 96;
  int max_levels = 12;
  /// the near-null space: the three translations and, where positions are given, the
  /// three rotations of each aggregate (false: translations only)
  bool rotations = false;
};

/// The hierarchy for one matrix pattern. setup() aggregates and lays out every level from
/// the matrix it is given (allocates); refresh() recomputes the numbers for a matrix of
/// the same pattern (the smoothed prolongators, the Galerkin products A_{k+1} = P^T A_k P,
/// the smoothers and the coarsest factor) and allocates nothing; apply() is one V-cycle.
///
/// - Aggregates: Vanek's three passes over the strong-neighbour graph (a root and its
///   strong neighbours; the rest joined to the aggregate they are most strongly tied to;
///   what remains grouped again), in row order, so they are the same on every run. A row
///   with no strong neighbour (a pinned particle's identity row) belongs to none: the
///   smoother solves it exactly.
/// - Tentative prolongator T: the three translations of each aggregate (the identity
///   block from each member to its aggregate), the rigid motions that cost the membrane
///   nothing; P = (I - omega D^-1 A) T with omega = 4 / (3 rho(D^-1 A)), rho estimated
///   by power iterations; the rows of held particles filtered (P_i = S_i P_i: the coarse
///   levels never move a particle into its surface, Tamstorf et al. section 5).
/// - Smoother: l1 block Gauss-Seidel (Baker, Falgout, Kolev and Yang, SIAM J. Sci.
///   Comput. 33 (2011)): the rows cut into fixed chunks, each swept on its own thread with
///   its diagonal blocks enlarged by the absolute row sums of the blocks to other chunks,
///   which keeps it convergent however the chunks cut the cloth; one forward sweep before
///   the coarse correction, one backward sweep after, so the cycle is symmetric positive
///   definite and a valid CG preconditioner.
/// - Precision: built and refreshed in double; the cycle runs on float copies of the
///   numbers it uses (the coarsest dense solve in double), which halves the bytes each
///   sweep reads, or, with set_single_precision(false), on the double numbers. apply()
///   takes and returns double; the float cycle is symmetric to float round-off, so
///   PcgSolver uses the flexible (Polak-Ribiere) beta with it, and goes over to the double
///   cycle for the rest of a solve that passes its soft cap.
/// Every sum runs in a fixed order over fixed chunks: the bits do not depend on the
/// thread count.
class SmoothedAggregation {
 public:
  using Matrix3Xf = Eigen::Matrix<float, 3, Eigen::Dynamic>;
  explicit SmoothedAggregation(AmgOptions options = {}) : options_(options) {}
  /// Drops the hierarchy (not ready() until the next setup()) and takes these settings.
  void reset(const AmgOptions& options) {
    options_ = options;
    levels_.clear();
    rows_ = blocks_ = -1;
    restore_levels_ = 0;
  }

  /// A checkpoint of the hierarchy: each level's aggregates and its power iteration's last
  /// vector, from which setup() and one refresh() give the numbers the hierarchy would
  /// have after its next refresh(), bit for bit (with a refresh every solve, all that
  /// carries from one solve to the next). A reader drops the hierarchy (not ready()) and
  /// keeps them for the next setup(), which lays the levels out from these aggregates
  /// instead of aggregating again (restoring() until then).
  void archive_state(StateArchive& a);
  bool restoring() const { return restore_levels_ > 0; }

  /// Builds the hierarchy for `a` (SPD) cut into `chunks` row chunks for threads; the
  /// rows where held_normal (3 x n, may be null) has a unit column are filtered;
  /// position_m (3 x n, m, may be null: translations only) places the rows for the
  /// rotations.
  void setup(const BlockCsr& a, Index chunks, const Matrix3X* held_normal, const Matrix3X* position_m);
  /// The numbers again for `a` (the pattern setup() saw) at these positions.
  void refresh(const BlockCsr& a, const Matrix3X* held_normal, const Matrix3X* position_m);
  /// Only the finest level's smoother for `a` (the coarse levels kept from the last
  /// refresh: a lagged hierarchy is still an SPD preconditioner).
  void refresh_finest(const BlockCsr& a);
  /// z = B r, B one V-cycle for the matrix last given (3 x n each; z must not alias r).
  void apply(const BlockCsr& a, const Matrix3X& r, Matrix3X& z);
  /// Whether apply() runs the cycle in single precision (the default) or in double (the
  /// same numbers unrounded: slower, for solves the float cycle cannot finish).
  void set_single_precision(bool single) { single_ = single; }
  bool single_precision() const { return single_; }

  bool ready() const { return !levels_.empty(); }
  /// Whether setup() was for a matrix of this many rows and blocks.
  bool built_for(const BlockCsr& a) const {
    return ready() && rows_ == a.rows() && blocks_ == a.nonzero_blocks();
  }
  int levels() const { return static_cast<int>(levels_.size()); }
  Index rows(int level) const { return levels_[static_cast<std::size_t>(level)].n; }
  /// Sum of the levels' nonzero blocks over the finest level's (the cycle's cost in
  /// products with A, about).
  Real operator_complexity(const BlockCsr& a) const;
  /// Bytes held by the hierarchy (matrices, prolongators, factors, vectors).
  std::size_t memory_bytes() const;

 private:
  using Null = Eigen::Matrix<Real, 3, 6>;  // a row's translations (3) and rotations (3)
  struct Level {
    Index n = 0;
    BlockCsr own;                       // the operator (levels below the finest)
    std::vector<Index> chunk_start;     // #chunks + 1
    std::vector<Index> lower_begin, upper_end;              // #n: slots inside the chunk
    std::vector<kernels::DiagonalFactor> inv_diag;          // #n: A_ii^-1 (P's smoothing)
    // the cycle's numbers in single precision, converted where the double ones are made
    std::vector<float> a32;             // the operator's values (#9 blocks + padding)
    std::vector<float> p32, r32;        // P's and R's values
    std::vector<kernels::DiagonalFactor32> smoother;        // #n: (A_ii + l1_i)^-1
    Matrix3Xf l1;                       // 3 x n: the absolute row sums the sweeps leave out
    // the same in double, for the cycle in double (set_single_precision(false))
    std::vector<kernels::DiagonalFactor> smoother64;
    Matrix3X l1_64;
    Matrix3X x64, b64, t64;
    // the rows in nodes (a particle; below the finest, an aggregate's 1 or 2 rows)
    std::vector<Index> node_start, node_of;  // #nodes + 1, #n
    Matrix3X position;                  // 3 x nodes, m: the particle, an aggregate's centroid
    std::vector<Null> nullspace;        // #n: the near-null space's 6 vectors on each row
    // to the next level (empty on the coarsest)
    std::vector<Index> aggregate;       // #nodes: the node's aggregate, -1 none
    std::vector<Index> member_start, members;  // #aggregates + 1, its nodes
    std::vector<Index> coarse_start;    // #aggregates + 1: its rows on the next level
    std::vector<Mat3> tent;             // #2n: T's blocks of row i, to its aggregate's rows
    std::vector<Index> tent_count;      // #n: 0, 1 or 2
    BlockRect p, r, ap;                 // n x nc prolongator, nc x n its transpose, A P
    std::vector<Index> p_slot_of_a;     // #blocks of A: the P slot (i, aggregate(col)), -1
    std::vector<Index> own_slot;        // #n: the P slot (i, aggregate(i)), -1
    std::vector<Index> r_slot_of_p;     // #blocks of P: its slot in R
    Real omega = 0;                     // P's smoothing weight
    Matrix3X power, power_y;            // 3 x n: the power iteration's last vector, A times it
    std::vector<Real> partial;          // #2 chunks: the power iteration's sums
    Matrix3Xf x, b, t;                  // 3 x n: the cycle's solution, right side, scratch
  };

  void lay_out(Level& level, const BlockCsr& a, Index chunks);
  void tentative(Level& level, Level& next);
  void finest_nullspace(const Matrix3X* position_m);
  void factor_smoother(Level& level, const BlockCsr& a);
  std::vector<Index> aggregate(const Level& level, const BlockCsr& a) const;
  void build_transfer(Level& level, const BlockCsr& a, Index coarse_rows);
  void compute_transfer(Level& level, const BlockCsr& a, const Matrix3X* held_normal);
  void galerkin(Level& level, const BlockCsr& a, BlockCsr& coarse);
  // rho(D^-1 A) by `iterations` power iterations from the last call's vector
  Real spectral_radius(Level& level, const BlockCsr& a, int iterations);
  void factor_coarsest(const BlockCsr& a);
  void cycle(std::size_t k, const BlockCsr& a);
  void cycle_double(std::size_t k, const BlockCsr& a);
  const BlockCsr& op(std::size_t k, const BlockCsr& finest) const {
    return k == 0 ? finest : levels_[k].own;
  }

  AmgOptions options_;
  bool single_ = true;
  Index rows_ = -1, blocks_ = -1;
  // a checkpoint's levels (archive_state()), for the next setup()
  int restore_levels_ = 0;
  std::vector<std::vector<Index>> restore_aggregate_;
  std::vector<Matrix3X> restore_power_;
  std::vector<Level> levels_;
  std::vector<std::vector<Index>> position_;  // #chunks x widest row count: SpGEMM scatter
  Eigen::MatrixXd coarse_dense_;               // 3 nc x 3 nc
  Eigen::LLT<Eigen::MatrixXd> coarse_llt_;
  Eigen::VectorXd coarse_rhs_;
};

}  // namespace drape
