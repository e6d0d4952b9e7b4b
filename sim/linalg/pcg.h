// Preconditioned conjugate gradients on a symmetric positive definite BlockCsr, with a
// block-Jacobi preconditioner (the inverse of each 3 x 3 diagonal block).
#pragma once

#include "sim/linalg/block_csr.h"

namespace drape {

/// How a solve ended.
struct CgResult {
  int iterations = 0;
  Real relative_residual = 0;  ///< |b - A x| / |b| at the end (0 when b = 0)
  bool converged = false;      ///< relative_residual <= the tolerance
};

/// Preconditioners: block Jacobi, P = D (the 3 x 3 diagonal blocks); block SSOR,
/// P = (D/w + L) (D/w)^-1 (D/w + U) with L, U the strict lower and upper block triangles,
/// applied by one forward and one backward sweep (the cost of one more product with A
/// per iteration, sequential). A symmetric positive definite P for 0 < w < 2.
enum class Preconditioner { block_jacobi, ssor };

/// Solves A x = b for symmetric positive definite A (3n x 3n in 3 x 3 blocks), starting
/// from the x it is given, until |b - A x| <= tolerance |b| or max_iterations. The
/// buffers are sized by resize(n); solve() allocates nothing.
class PcgSolver {
 public:
  void resize(Index n);
  void set_preconditioner(Preconditioner p, Real omega = 1.0) {
    kind_ = p;
    omega_ = omega;
  }
  CgResult solve(const BlockCsr& a, const Matrix3X& b, Matrix3X& x, Real tolerance,
                 int max_iterations);

 private:
  Matrix3X r_, z_, p_, q_;      // 3 x n residual, preconditioned residual, direction, A p
  void precondition(const BlockCsr& a);  // z_ = P^-1 r_

  std::vector<Mat3> inv_diag_;  // #n inverses of the diagonal blocks
  Preconditioner kind_ = Preconditioner::block_jacobi;
  Real omega_ = 1.0;
};

}  // namespace drape
