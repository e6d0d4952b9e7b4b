// BlockCsr: a sparse matrix of 3 x 3 blocks in compressed sparse row form, with its
// pattern fixed once and its values refilled without allocation (the matrix of the
// implicit integrators, docs/model.md, section 3).
#pragma once

#include <utility>
#include <vector>

#include "sim/core/types.h"

namespace drape {

/// An n x n matrix of 3 x 3 blocks. Block row i holds blocks row_start[i] ..
/// row_start[i+1]-1 with block columns col[...] in increasing order; block s's values
/// are val[9s .. 9s+8], column-major. Every diagonal block exists (diag[i] is its slot).
class BlockCsr {
 public:
  /// Builds the pattern of an n x n block matrix with the diagonal and both (i, j) and
  /// (j, i) for every pair; repeats are merged. Values start at zero.
  BlockCsr(Index n, const std::vector<std::pair<Index, Index>>& pairs);
  BlockCsr() = default;

  Index rows() const { return n_; }
  Index nonzero_blocks() const { return static_cast<Index>(col_.size()); }
  /// Slot of block (i, j), or -1 when the pattern lacks it (binary search in row i).
  Index find(Index i, Index j) const;
  Index diag(Index i) const { return diag_[static_cast<std::size_t>(i)]; }
  Index row_start(Index i) const { return row_start_[static_cast<std::size_t>(i)]; }
  Index col(Index slot) const { return col_[static_cast<std::size_t>(slot)]; }

  Eigen::Map<Mat3> block(Index slot) { return Eigen::Map<Mat3>(val_.data() + 9 * slot); }
  Eigen::Map<const Mat3> block(Index slot) const {
    return Eigen::Map<const Mat3>(val_.data() + 9 * slot);
  }
  void set_zero();
  /// The 9 values of block `slot`, column-major, for hand-written kernels.
  const Real* block_data(Index slot) const { return val_.data() + 9 * static_cast<std::size_t>(slot); }
  /// The raw arrays, for the kernels (block_kernels.h): #n+1 row starts, #blocks block
  /// columns, #9 blocks values followed by kPadding zeros (a kernel may read a block's
  /// last column as four values).
  const Index* row_starts() const { return row_start_.data(); }
  const Index* cols() const { return col_.data(); }
  const Index* diags() const { return diag_.data(); }
  const Real* values() const { return val_.data(); }
  static constexpr Index kPadding = 4;

  /// y = A x; x and y are 3 x n and must not alias. Rows run across OpenMP threads for
  /// large n (each row's sum in the same order: the bits do not depend on the threads).
  void multiply(const Matrix3X& x, Matrix3X& y) const;
  /// The block rows [first, last) of y = A x only.
  void multiply_rows(const Matrix3X& x, Matrix3X& y, Index first, Index last) const;
  /// Block row i of A x.
  Vec3 multiply_row(const Matrix3X& x, Index i) const {
    const Real* xd = x.data();
    Real s0 = 0, s1 = 0, s2 = 0;
    for (Index s = row_start_[static_cast<std::size_t>(i)]; s < row_start_[static_cast<std::size_t>(i) + 1]; ++s) {
      const Real* b = block_data(s);  // column-major 3 x 3
      const Real* xc = xd + 3 * col_[static_cast<std::size_t>(s)];
      s0 += b[0] * xc[0] + b[3] * xc[1] + b[6] * xc[2];
      s1 += b[1] * xc[0] + b[4] * xc[1] + b[7] * xc[2];
      s2 += b[2] * xc[0] + b[5] * xc[1] + b[8] * xc[2];
    }
    return Vec3(s0, s1, s2);
  }

  /// The same matrix as a dense 3n x 3n one, for tests.
  Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic> to_dense() const;

 private:
  Index n_ = 0;
  std::vector<Index> row_start_;  // #n+1
  std::vector<Index> col_;        // #blocks
  std::vector<Index> diag_;       // #n
  std::vector<Real> val_;         // #9 blocks + kPadding
};

}  // namespace drape
