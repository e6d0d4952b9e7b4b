// The inner loops of the conjugate gradients on a BlockCsr: the product with A and the
// two SSOR sweeps, each in a portable form and, where the CPU has AVX2 and FMA (checked
// once at run time), a vectorised one that keeps a 3 x 3 block's column in one register;
// and the same in single precision for the multigrid's cycle.
// Each row's sum runs in a fixed order, so the bits depend on the CPU's kind (AVX2 or
// not), never on the thread count.
#pragma once

#include <vector>

#include "sim/linalg/block_csr.h"

namespace drape {
namespace kernels {

/// True where the vectorised kernels run (AVX2 and FMA present, and DRAPE_NO_AVX2 unset
/// in the environment: a switch for comparing the two).
bool vectorised();
/// For tests: false runs the portable kernels even where the vectorised ones could run;
/// true restores the default.
void allow_vectorised(bool allowed);

/// A 3 x 3 matrix laid out for the kernels: columns at v[0], v[4], v[8], each padded
/// with a zero, 32-byte aligned (an array of them is a flat array of 12 values each).
struct alignas(32) DiagonalFactor {
  Real v[12];
  void set(const Mat3& m);
};
static_assert(sizeof(DiagonalFactor) == 12 * sizeof(Real), "DiagonalFactor: 12 values, no padding");

/// The same in single precision (16-byte aligned), for the multigrid's cycle.
struct alignas(16) DiagonalFactor32 {
  float v[12];
  void set(const Mat3& m);
};
static_assert(sizeof(DiagonalFactor32) == 12 * sizeof(float), "DiagonalFactor32: 12 values, no padding");

/// y_i = sum_j A_ij x_j for the block rows [first, last); x, y are 3 x n, column-major.
void multiply_rows(const BlockCsr& a, const Real* x, Real* y, Index first, Index last);

/// The same for any block rows in CSR form (a rectangular matrix: start #rows+1, col and
/// the column-major blocks val, followed by BlockCsr::kPadding readable values); add: y_i
/// += instead of =.
void sparse_rows(const Index* start, const Index* col, const Real* val, const Real* x, Real* y, Index first,
                 Index last, bool add);

/// The SSOR forward solve over the rows [first, last) (M1^-1 of SSOR, M1 = D/w + L; r
/// and z may be the same array): z_i = f_i (r_i - sum_{lower_begin_i <= k < diag_i} A_k z_col(k)),
/// f_i the row's diagonal factor (PcgSolver: w D_ii^-1, times the filter S_i on a held row).
void ssor_forward(const BlockCsr& a, const Index* lower_begin, const DiagonalFactor* f, const Real* r, Real* z,
                  Index first, Index last);

/// The SSOR backward solve over the rows [first, last), last row first (M2^-1 of SSOR,
/// M2 = D/w + U): out_i = f_i (in_i - sum_{diag_i < k < upper_end_i} A_k out_col(k)).
void upper_solve(const BlockCsr& a, const Index* upper_end, const DiagonalFactor* f, const Real* in, Real* out,
                 Index first, Index last);

/// The forward sweep of Eisenstat's trick over the rows [first, last):
/// u_i = f_i (p_i - kappa_omega g_i t_i + sum_{k outside [lower_begin_i, upper_end_i)} A_k t_col(k)
///            - sum_{lower_begin_i <= k < diag_i} A_k u_col(k)),
/// and dq_i = g_i (t_i + u_i), g_i = D_ii / w (S_i D_ii S_i / w on a held row), so that
/// dq = (D/w) q for q = t + u (kappa_omega = (2/w - 1) w: K t = kappa_omega g t).
void eisenstat_forward(const BlockCsr& a, const Index* lower_begin, const Index* upper_end, const DiagonalFactor* f,
                       const DiagonalFactor* g, Real kappa_omega, const Real* p, const Real* t, Real* u, Real* dq,
                       Index first, Index last);

/// The residual b - A x left by a forward sweep x = (D + diag(l1) + L)^-1 b over the rows
/// [first, last) (ssor_forward, its lower part from lower_begin), without b:
/// t_i = l1_i * x_i - sum_{k < lower_begin_i or k > diag_i} A_k x_col(k), half a product.
void sweep_residual(const BlockCsr& a, const Index* lower_begin, const Real* l1, const Real* x, Real* t, Index first,
                    Index last);

/// The single-precision forms of sparse_rows, ssor_forward, upper_solve and
/// sweep_residual (the multigrid's cycle, SmoothedAggregation): the pattern from `a` (or
/// start, col), the values from `val` (#9 blocks + BlockCsr::kPadding floats,
/// column-major blocks in a's slot order). Each row's sum in a fixed order (the
/// vectorised forms in two interleaved chains), so the bits depend on the CPU's kind
/// only.
void sparse_rows(const Index* start, const Index* col, const float* val, const float* x, float* y, Index first,
                 Index last, bool add);
void ssor_forward(const BlockCsr& a, const float* val, const Index* lower_begin, const DiagonalFactor32* f,
                  const float* r, float* z, Index first, Index last);
void upper_solve(const BlockCsr& a, const float* val, const Index* upper_end, const DiagonalFactor32* f,
                 const float* in, float* out, Index first, Index last);
void sweep_residual(const BlockCsr& a, const float* val, const Index* lower_begin, const float* l1, const float* x,
                    float* t, Index first, Index last);

/// out_i = g_i in_i over the rows [first, last).
void diag_times(const DiagonalFactor* g, const Real* in, Real* out, Index first, Index last);

}  // namespace kernels
}  // namespace drape
