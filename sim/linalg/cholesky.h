// Sparse Cholesky factorisation of the 3 x 3-block systems of the implicit methods, by
// SuiteSparse's CHOLMOD (supernodal, its fill-reducing ordering: AMD, or METIS where AMD
// fills too much), used by PcgSolver as a direct solve and as a factor reused for several
// steps as a preconditioner (Preconditioner::cholesky). docs/solvers.md says what was
// measured. CHOLMOD's headers stay in cholesky.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "sim/linalg/block_csr.h"

namespace drape {

/// L L^T = A for one symmetric positive definite BlockCsr pattern. analyze() orders the
/// pattern and lays out the factor (allocates); factorize() computes the numbers for a
/// matrix of that pattern (in place in the factor laid out); solve() applies A^-1 with
/// buffers sized once. The results are the same bits on every run of the same build and
/// BLAS (the ordering is deterministic; docs/solvers.md on the BLAS's threads).
class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /// Drops the factor and the analysis.
  void reset();
  /// Whether the analysis is for a's pattern (its rows and blocks).
  bool analyzed_for(const BlockCsr& a) const;
  /// The fill-reducing ordering and the symbolic factor for a's pattern (values unused).
  void analyze(const BlockCsr& a);
  /// The numeric factor of a (the pattern analyze() saw). False when a is not positive
  /// definite: the factor is then unusable until the next factorize() succeeds.
  bool factorize(const BlockCsr& a);
  bool factored() const { return factored_; }
  /// z = A^-1 r for the A last factorized (3 x n each; they may not alias).
  void solve(const Matrix3X& r, Matrix3X& z);
  /// Bytes of the factor's values and indices.
  std::size_t memory_bytes() const;
  /// Nonzeros of L and the floating-point operations of one factorisation (CHOLMOD's
  /// counts for the ordering chosen).
  double factor_nonzeros() const;
  double factor_flops() const;
  /// "amd", "metis", "nesdis" or "natural": the ordering CHOLMOD chose.
  const char* ordering() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool factored_ = false;
};

}  // namespace drape
