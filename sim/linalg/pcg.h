// Preconditioned conjugate gradients on a symmetric positive definite BlockCsr, with a
// block-Jacobi or a block-SSOR preconditioner, run across OpenMP threads with results
// that do not depend on the thread count.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sim/linalg/block_csr.h"
#include "sim/linalg/amg.h"
#include "sim/linalg/block_kernels.h"

namespace drape {

/// How a solve ended.
struct CgResult {
  int iterations = 0;
  Real relative_residual = 0;  ///< |b - A x| / |b| at the end (0 when b = 0)
  bool converged = false;      ///< relative_residual <= the tolerance
  /// stopped before the cap because p . A p was not positive (or not a number): the
  /// matrix or the preconditioner is not positive definite along p
  bool broke_down = false;
};

/// Preconditioners: block Jacobi, P = D (the 3 x 3 diagonal blocks); block SSOR,
/// P = (D/w + L) (D/w)^-1 (D/w + U) with L, U the strict lower and upper block triangles,
/// a symmetric positive definite P for 0 < w < 2. SSOR runs by Eisenstat's trick: CG on
/// the split system (D/w + L)^-1 A (D/w + U)^-1, whose product is one backward and one
/// forward sweep, so an iteration costs one pass over the matrix instead of two (a
/// product with A and the two sweeps), with the same iterates as SSOR-CG; the tolerance
/// is still checked on the true residual.
///
/// Chunks: the rows are cut into a fixed number of equal ranges (asked for by the caller,
/// at most one per kMinChunkRows rows: never chosen by the thread count), and SSOR sweeps
/// each chunk on its own, leaving out the blocks that couple one chunk to another (block
/// Jacobi over chunks of SSOR: still symmetric positive definite, but weaker than one
/// sweep over everything where a cut crosses the cloth's load paths: a 100 x 100 sheet in
/// 10 chunks took 105 iterations a step, in 2 chunks 64, against 46 in one; the skirt's two panels in two
/// chunks, 55 against 54). Threads take whole chunks; every sum is taken chunk by chunk
/// and the chunks' sums added in order, so 1 thread or 16 give the same bits.
///
/// AMG: one V-cycle of smoothed-aggregation multigrid (SmoothedAggregation) on the
/// filtered matrix S A S + (I - S), formed explicitly each solve, then filtered; its
/// iteration count does not grow with the resolution. The hierarchy is built when the
/// pattern is new (the first solve, after resize()) and its numbers refreshed every
/// `amg_refresh` solves (the finest level's smoother every solve), and at once when a
/// solve took more than twice the iterations of the one after the last refresh.
///
/// Automatic: AMG for systems of at least kAmgRows rows, SSOR below (where SSOR's
/// cheaper iterations still win: docs/solvers.md); and AMG from the next solve on once
/// kSwitchSolves SSOR solves, and at least 1 in kSwitchShare of them, needed more than
/// the soft cap (set_soft_cap(); a long step or a stiff fabric, where SSOR's iterations
/// grow and the multigrid's do not).
enum class Preconditioner { block_jacobi, ssor, amg, automatic };

/// The scene's name of a preconditioner (cg_preconditioner): "block_jacobi", "ssor",
/// "amg" or "auto".
inline const char* preconditioner_name(Preconditioner p) {
  return p == Preconditioner::ssor ? "ssor" : p == Preconditioner::amg ? "amg" : p == Preconditioner::automatic ? "auto" : "block_jacobi";
}

/// Solves A x = b for symmetric positive definite A (3n x 3n in 3 x 3 blocks), starting
/// from the x it is given, until |b - A x| <= tolerance |b| or max_iterations. The
/// buffers are sized by resize(n); solve() allocates nothing.
class PcgSolver {
 public:
  static constexpr Index kMinChunkRows = 512;
  /// Preconditioner::automatic takes AMG from this many rows on
  static constexpr Index kAmgRows = 20000;
  static constexpr int kSwitchSolves = 8, kSwitchShare = 20;

  /// Buffers for n block rows, cut into `chunks` chunks (fewer where n is small).
  void resize(Index n, Index chunks = 1);
  void set_preconditioner(Preconditioner p, Real omega = 1.0, int amg_refresh = 1) {
    requested_ = p;
    kind_ = resolve(p, static_cast<Index>(r_.cols()));
    solves_ = over_cap_ = switched_after_ = 0;
    omega_ = omega;
    amg_refresh_ = std::max(1, amg_refresh);
  }
  /// The preconditioner the solves use (automatic resolved for the rows of resize()).
  Preconditioner preconditioner() const { return kind_; }
  static Preconditioner resolve(Preconditioner p, Index rows) {
    return p != Preconditioner::automatic ? p : rows >= kAmgRows ? Preconditioner::amg : Preconditioner::ssor;
  }
  /// The iterations a solve should need (cg_max_iterations): Preconditioner::automatic
  /// counts the SSOR solves past it.
  void set_soft_cap(int iterations) { soft_cap_ = iterations; }
  /// The solve (counted from 1 since set_preconditioner()) after which automatic went
  /// over to the multigrid, 0 when it did not.
  std::int64_t switched_after() const { return switched_after_; }
  /// The multigrid's settings (takes effect at the next build: resize()).
  void set_amg_options(const AmgOptions& options) { amg_options_ = options; }
  /// The multigrid hierarchy (Preconditioner::amg; not ready() before the first solve).
  const SmoothedAggregation& amg() const { return amg_; }
  /// Times the hierarchy was built and refreshed since resize().
  std::int64_t amg_builds() const { return amg_builds_; }
  std::int64_t amg_refreshes() const { return amg_refreshes_; }
  /// Multigrid solves that passed the soft cap and went on with the cycle in double.
  std::int64_t amg_double_solves() const { return amg_double_solves_; }
  CgResult solve(const BlockCsr& a, const Matrix3X& b, Matrix3X& x, Real tolerance,
                 int max_iterations);
  /// Writes or reads what carries from one solve to the next (the preconditioner as
  /// switched, the counts, the multigrid's SmoothedAggregation::archive_state()); a
  /// reader is given a solver resize()d for the same rows. Throws std::runtime_error when
  /// writing a multigrid refreshed less often than every solve (its lagged levels are not
  /// carried).
  void archive_state(StateArchive& a);
  /// Constraints for the next solves (Baraff & Witkin 1998, section 5.3: the "modified"
  /// conjugate gradients): where normal.col(i) is a unit vector (not zero), the component
  /// n . x_i is held at value[i] and the solve finds the rest, minimising over the others
  /// with the residual S (b - A x) (S_i = I - n n^T at a held row, I elsewhere). The
  /// tolerance is then on |S (b - A x)| against |S b|. nullptr: none. The arrays must
  /// outlive the solves.
  void set_constraints(const Matrix3X* normal, const std::vector<Real>* value) {
    normal_ = normal;
    value_ = value;
  }
  /// The rows' positions (3 x n, m) for the multigrid's rotations in the next solves;
  /// nullptr: translations only. The array must outlive the solves.
  void set_positions(const Matrix3X* position_m) { position_ = position_m; }
  Index chunks() const { return static_cast<Index>(chunk_start_.size()) - 1; }

 private:
  // z_ = P^-1 r_ over the rows [first, last) of one chunk
  void precondition(Index first, Index last);
  // the diagonal factors, lower_begin_ and upper_end_ for the rows [first, last) of one
  // chunk; whether a block couples it to another chunk
  bool factor(const BlockCsr& a, Index first, Index last);
  // the sum over chunks, in chunk order, of column k of partial_
  Real total(int k) const;
  // block Jacobi's and the multigrid's solve from the residual r_ of x
  CgResult solve_preconditioned(const BlockCsr& a, Matrix3X& x, Real b_norm, Real tolerance, int max_iterations);
  // filtered_ = S a S + (I - S), the hierarchy built or refreshed for it
  void prepare_amg(const BlockCsr& a);
  // the SSOR solve by Eisenstat's trick, from the residual r_ of x (|r_| = r0)
  CgResult solve_eisenstat(const BlockCsr& a, Matrix3X& x, Real r0, Real b_norm, Real tolerance,
                           int max_iterations);

  Matrix3X r_, z_, p_, q_;        // 3 x n residual, preconditioned residual, direction, A p
  Matrix3X t_, d_, w_;            // 3 x n: Eisenstat's M2^-1 p, the summed steps, (D/w) q
  std::vector<Mat3> inv_diag_;    // #n inverses of the diagonal blocks (block Jacobi)
  // #n SSOR's diagonal factors: w D_ii^-1 (times S_i on a held row) and D_ii / w
  std::vector<kernels::DiagonalFactor> factor_, gdiag_;
  // #n: per row, the first slot of its strict lower part inside its chunk, and one past
  // the last slot of its strict upper part inside its chunk
  std::vector<Index> lower_begin_, upper_end_;
  std::vector<Index> chunk_start_;  // #chunks + 1 row ranges
  std::vector<Real> partial_;     // #chunks x 4 partial sums of the running loop
  std::vector<std::uint8_t> chunk_coupled_;  // #chunks: a block couples it to another
  // v = S v over the rows [first, last)
  void filter(Matrix3X& v, Index first, Index last) const;
  // x's held components set to their values over the rows [first, last); how many rows
  Index hold(Matrix3X& x, Index first, Index last) const;
  bool held(Index i) const { return normal_ != nullptr && normal_->col(i).squaredNorm() > 0; }

  const Matrix3X* normal_ = nullptr;
  const std::vector<Real>* value_ = nullptr;
  const Matrix3X* position_ = nullptr;
  Preconditioner kind_ = Preconditioner::block_jacobi, requested_ = Preconditioner::block_jacobi;
  int soft_cap_ = 1 << 30;
  std::int64_t solves_ = 0, over_cap_ = 0, switched_after_ = 0;
  Real omega_ = 1.0;
  AmgOptions amg_options_;
  SmoothedAggregation amg_;
  BlockCsr filtered_;
  int amg_refresh_ = 1, solves_since_refresh_ = 0, iterations_after_refresh_ = 0, last_iterations_ = 0;
  std::int64_t amg_builds_ = 0, amg_refreshes_ = 0, amg_double_solves_ = 0;
};

}  // namespace drape
