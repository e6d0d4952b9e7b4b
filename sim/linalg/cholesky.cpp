#include "sim/linalg/cholesky.h"

#include <cholmod.h>

#include <cstring>
#include <stdexcept>
#include <string>

namespace drape {

// CHOLMOD's state: its workspace (cholmod_common), the upper triangle of A in compressed
// columns with, for each of its entries, where its value sits in the BlockCsr's values
// (so a refill is one gather), the factor, and the dense right-hand side, solution and
// solve workspaces, allocated once and reused by cholmod_solve2.
struct SparseCholesky::Impl {
  cholmod_common common;
  cholmod_sparse* upper = nullptr;
  cholmod_factor* factor = nullptr;
  cholmod_dense *rhs = nullptr, *solution = nullptr, *work_y = nullptr, *work_e = nullptr;
  std::vector<Index> source;  // #entries of upper: the index into BlockCsr::values()
  Index rows = 0, blocks = 0;

  Impl() {
    cholmod_start(&common);
    common.supernodal = CHOLMOD_SUPERNODAL;
    common.print = 0;
    common.error_handler = nullptr;
  }
  ~Impl() {
    release();
    cholmod_finish(&common);
  }
  void release() {
    if (upper != nullptr) cholmod_free_sparse(&upper, &common);
    if (factor != nullptr) cholmod_free_factor(&factor, &common);
    for (cholmod_dense** d : {&rhs, &solution, &work_y, &work_e})
      if (*d != nullptr) cholmod_free_dense(d, &common);
    source.clear();
    rows = blocks = 0;
  }
  void check(const char* what) const {
    if (common.status == CHOLMOD_OUT_OF_MEMORY)
      throw std::bad_alloc();
    if (common.status < CHOLMOD_OK)
      throw std::runtime_error(std::string("CHOLMOD: ") + what + " failed (status " + std::to_string(common.status) + ")");
  }
};

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {}
SparseCholesky::~SparseCholesky() = default;

void SparseCholesky::reset() {
  impl_->release();
  factored_ = false;
}

bool SparseCholesky::analyzed_for(const BlockCsr& a) const {
  return impl_->factor != nullptr && impl_->rows == a.rows() && impl_->blocks == a.nonzero_blocks();
}

void SparseCholesky::analyze(const BlockCsr& a) {
  reset();
  Impl& m = *impl_;
  const Index n = a.rows();
  const std::size_t dim = 3 * static_cast<std::size_t>(n);
  // the upper triangle, column by column: column 3j + cj of A is row 3j + cj (A is
  // symmetric), whose entries at or above the diagonal come from block row j's blocks
  // (j, i) with i <= j: A(3i + ri, 3j + cj) = block(j, i)(cj, ri)
  std::size_t entries = 0;
  for (Index j = 0; j < n; ++j)
    for (Index s = a.row_start(j); s < a.row_start(j + 1); ++s)
      entries += a.col(s) < j ? 9 : a.col(s) == j ? 6 : 0;
  m.upper = cholmod_allocate_sparse(dim, dim, entries, /*sorted=*/1, /*packed=*/1, /*stype=*/1, CHOLMOD_REAL, &m.common);
  m.check("allocating the matrix");
  m.source.resize(entries);
  auto* col_start = static_cast<int*>(m.upper->p);
  auto* row = static_cast<int*>(m.upper->i);
  std::size_t k = 0;
  for (Index j = 0; j < n; ++j)
    for (int cj = 0; cj < 3; ++cj) {
      col_start[3 * j + cj] = static_cast<int>(k);
      for (Index s = a.row_start(j); s < a.row_start(j + 1) && a.col(s) <= j; ++s) {
        const Index i = a.col(s);
        for (int ri = 0; ri < 3; ++ri) {
          if (i == j && ri > cj) continue;
          row[k] = static_cast<int>(3 * i + ri);
          m.source[k] = 9 * s + cj + 3 * ri;  // block (j, i), column-major: (cj, ri)
          ++k;
        }
      }
    }
  col_start[dim] = static_cast<int>(k);
  m.factor = cholmod_analyze(m.upper, &m.common);
  m.check("the analysis");
  m.rhs = cholmod_allocate_dense(dim, 1, dim, CHOLMOD_REAL, &m.common);
  m.check("allocating the right-hand side");
  m.rows = n;
  m.blocks = a.nonzero_blocks();
}

bool SparseCholesky::factorize(const BlockCsr& a) {
  Impl& m = *impl_;
  if (!analyzed_for(a)) analyze(a);
  auto* value = static_cast<double*>(m.upper->x);
  const Real* from = a.values();
  for (std::size_t k = 0; k < m.source.size(); ++k) value[k] = from[m.source[k]];
  cholmod_factorize(m.upper, m.factor, &m.common);
  if (m.common.status == CHOLMOD_NOT_POSDEF) {
    factored_ = false;
    return false;
  }
  m.check("the factorisation");
  factored_ = true;
  return true;
}

void SparseCholesky::solve(const Matrix3X& r, Matrix3X& z) {
  Impl& m = *impl_;
  if (!factored_) throw std::logic_error("SparseCholesky::solve before a successful factorize()");
  const std::size_t dim = 3 * static_cast<std::size_t>(m.rows);
  std::memcpy(m.rhs->x, r.data(), dim * sizeof(double));
  cholmod_solve2(CHOLMOD_A, m.factor, m.rhs, nullptr, &m.solution, nullptr, &m.work_y, &m.work_e, &m.common);
  m.check("the solve");
  std::memcpy(z.data(), m.solution->x, dim * sizeof(double));
}

std::size_t SparseCholesky::memory_bytes() const {
  const cholmod_factor* f = impl_->factor;
  if (f == nullptr) return 0;
  // supernodal: the values (xsize), the row indices (ssize) and the supernodes' arrays
  return f->is_super ? f->xsize * sizeof(double) + f->ssize * sizeof(int) + 4 * (f->nsuper + 1) * sizeof(int)
                     : f->nzmax * (sizeof(double) + sizeof(int));
}

double SparseCholesky::factor_nonzeros() const { return impl_->common.lnz; }
double SparseCholesky::factor_flops() const { return impl_->common.fl; }

const char* SparseCholesky::ordering() const {
  if (impl_->factor == nullptr) return "none";
  switch (impl_->factor->ordering) {
    case CHOLMOD_NATURAL: return "natural";
    case CHOLMOD_AMD: return "amd";
    case CHOLMOD_METIS: return "metis";
    case CHOLMOD_NESDIS: return "nesdis";
    default: return "other";
  }
}

}  // namespace drape
