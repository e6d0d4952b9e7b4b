#include "sim/linalg/block_kernels.h"

#include <immintrin.h>

#include <atomic>
#include <cstdlib>
#include <functional>

namespace drape {
namespace kernels {

namespace {

// s += sign B y for a 3 x 3 block B whose columns start at b, b + stride, b + 2 stride
template <class T>
inline void add_product(const T* b, int stride, const T* y, T sign, T* s) {
  const T* c1 = b + stride;
  const T* c2 = b + 2 * stride;
  s[0] += sign * (b[0] * y[0] + c1[0] * y[1] + c2[0] * y[2]);
  s[1] += sign * (b[1] * y[0] + c1[1] * y[1] + c2[1] * y[2]);
  s[2] += sign * (b[2] * y[0] + c1[2] * y[1] + c2[2] * y[2]);
}

// out = F s for a diagonal factor (DiagonalFactor layout: columns at 0, 4, 8)
template <class T>
inline void factor_times(const T* f, const T* s, T* out) {
  T o[3] = {0, 0, 0};
  add_product(f, 4, s, T(1), o);
  for (int c = 0; c < 3; ++c) out[c] = o[c];
}

template <class T>
void sparse_rows_portable(const Index* start, const Index* col, const T* val, const T* x, T* y, Index first,
                          Index last, bool add) {
  for (Index i = first; i < last; ++i) {
    T s[3] = {0, 0, 0};
    for (Index k = start[i]; k < start[i + 1]; ++k) add_product(val + 9 * k, 3, x + 3 * col[k], T(1), s);
    for (int c = 0; c < 3; ++c) y[3 * i + c] = add ? y[3 * i + c] + s[c] : s[c];
  }
}

void multiply_rows_portable(const BlockCsr& a, const Real* x, Real* y, Index first, Index last) {
  sparse_rows_portable(a.row_starts(), a.cols(), a.values(), x, y, first, last, false);
}

template <class T>
void ssor_forward_portable(const BlockCsr& a, const T* val, const Index* lower_begin, const T* f, const T* r, T* z,
                           Index first, Index last) {
  const Index* col = a.cols();
  const Index* diag = a.diags();
  for (Index i = first; i < last; ++i) {
    T s[3] = {r[3 * i], r[3 * i + 1], r[3 * i + 2]};
    for (Index k = lower_begin[i]; k < diag[i]; ++k) add_product(val + 9 * k, 3, z + 3 * col[k], T(-1), s);
    factor_times(f + 12 * i, s, z + 3 * i);
  }
}

template <class T>
void upper_solve_portable(const BlockCsr& a, const T* val, const Index* upper_end, const T* f, const T* in, T* out,
                          Index first, Index last) {
  const Index* col = a.cols();
  const Index* diag = a.diags();
  for (Index i = last - 1; i >= first; --i) {
    T s[3] = {in[3 * i], in[3 * i + 1], in[3 * i + 2]};
    for (Index k = upper_end[i] - 1; k > diag[i]; --k) add_product(val + 9 * k, 3, out + 3 * col[k], T(-1), s);
    factor_times(f + 12 * i, s, out + 3 * i);
  }
}

void eisenstat_forward_portable(const BlockCsr& a, const Index* lower_begin, const Index* upper_end, const Real* f,
                                const Real* g, Real kappa_omega, const Real* p, const Real* t, Real* u, Real* dq,
                                Index first, Index last) {
  const Index* start = a.row_starts();
  const Index* col = a.cols();
  const Real* val = a.values();
  const Index* diag = a.diags();
  for (Index i = first; i < last; ++i) {
    Real dt[3];
    factor_times(g + 12 * i, t + 3 * i, dt);
    Real s[3] = {p[3 * i] - kappa_omega * dt[0], p[3 * i + 1] - kappa_omega * dt[1],
                 p[3 * i + 2] - kappa_omega * dt[2]};
    for (Index k = start[i]; k < lower_begin[i]; ++k) add_product(val + 9 * k, 3, t + 3 * col[k], Real(1), s);
    for (Index k = upper_end[i]; k < start[i + 1]; ++k) add_product(val + 9 * k, 3, t + 3 * col[k], Real(1), s);
    for (Index k = lower_begin[i]; k < diag[i]; ++k) add_product(val + 9 * k, 3, u + 3 * col[k], Real(-1), s);
    factor_times(f + 12 * i, s, u + 3 * i);
    add_product(g + 12 * i, 4, u + 3 * i, Real(1), dt);
    for (int c = 0; c < 3; ++c) dq[3 * i + c] = dt[c];
  }
}

template <class T>
void sweep_residual_portable(const BlockCsr& a, const T* val, const Index* lower_begin, const T* l1, const T* x, T* t,
                             Index first, Index last) {
  const Index* start = a.row_starts();
  const Index* col = a.cols();
  const Index* diag = a.diags();
  for (Index i = first; i < last; ++i) {
    T s[3] = {l1[3 * i] * x[3 * i], l1[3 * i + 1] * x[3 * i + 1], l1[3 * i + 2] * x[3 * i + 2]};
    for (Index k = start[i]; k < lower_begin[i]; ++k) add_product(val + 9 * k, 3, x + 3 * col[k], T(-1), s);
    for (Index k = diag[i] + 1; k < start[i + 1]; ++k) add_product(val + 9 * k, 3, x + 3 * col[k], T(-1), s);
    for (int c = 0; c < 3; ++c) t[3 * i + c] = s[c];
  }
}

void diag_times_portable(const Real* g, const Real* in, Real* out, Index first, Index last) {
  for (Index i = first; i < last; ++i) factor_times(g + 12 * i, in + 3 * i, out + 3 * i);
}

// The vectorised forms. A block's column c is val[9k + 3c .. 3c + 2], read as four
// lanes (the fourth is the next column's first value, or the padding BlockCsr keeps
// after its last block; it only ever lands in the unused fourth lane). Three
// accumulators, one per column, each summed over the row's blocks in slot order, then
// added (0 + 1) + 2. Diagonal factors are aligned, their fourth lanes zero.
#define DRAPE_AVX2 __attribute__((target("avx2,fma")))

DRAPE_AVX2 inline __m256i lanes3() { return _mm256_setr_epi64x(-1, -1, -1, 0); }

DRAPE_AVX2 inline void store3(Real* p, __m256d v) {
  _mm_storeu_pd(p, _mm256_castpd256_pd128(v));
  _mm_store_sd(p + 2, _mm256_extractf128_pd(v, 1));
}

// acc_c += B's column c times y_c, for block B at b and the 3-vector at y
DRAPE_AVX2 inline void accumulate(const Real* b, const Real* y, __m256d& a0, __m256d& a1, __m256d& a2) {
  a0 = _mm256_fmadd_pd(_mm256_loadu_pd(b), _mm256_broadcast_sd(y), a0);
  a1 = _mm256_fmadd_pd(_mm256_loadu_pd(b + 3), _mm256_broadcast_sd(y + 1), a1);
  a2 = _mm256_fmadd_pd(_mm256_loadu_pd(b + 6), _mm256_broadcast_sd(y + 2), a2);
}

DRAPE_AVX2 inline __m256d sum3(__m256d a0, __m256d a1, __m256d a2) { return _mm256_add_pd(_mm256_add_pd(a0, a1), a2); }

// F s for a diagonal factor F (columns at 0, 4, 8, aligned)
DRAPE_AVX2 inline __m256d factor_times(const Real* f, __m256d s) {
  __m256d out = _mm256_mul_pd(_mm256_load_pd(f), _mm256_permute4x64_pd(s, 0x00));
  out = _mm256_fmadd_pd(_mm256_load_pd(f + 4), _mm256_permute4x64_pd(s, 0x55), out);
  return _mm256_fmadd_pd(_mm256_load_pd(f + 8), _mm256_permute4x64_pd(s, 0xAA), out);
}

DRAPE_AVX2 void sparse_rows_avx2(const Index* start, const Index* col, const Real* val, const Real* x, Real* y,
                                 Index first, Index last, bool add) {
  for (Index i = first; i < last; ++i) {
    __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd(), a2 = _mm256_setzero_pd();
    for (Index k = start[i]; k < start[i + 1]; ++k) accumulate(val + 9 * k, x + 3 * col[k], a0, a1, a2);
    const __m256d s = sum3(a0, a1, a2);
    store3(y + 3 * i, add ? _mm256_add_pd(_mm256_maskload_pd(y + 3 * i, lanes3()), s) : s);
  }
}

DRAPE_AVX2 void multiply_rows_avx2(const BlockCsr& a, const Real* x, Real* y, Index first, Index last) {
  sparse_rows_avx2(a.row_starts(), a.cols(), a.values(), x, y, first, last, false);
}

DRAPE_AVX2 void ssor_forward_avx2(const BlockCsr& a, const Real* val, const Index* lower_begin, const Real* f,
                                  const Real* r, Real* z,
                                  Index first, Index last) {
  const Index* col = a.cols();
  const Index* diag = a.diags();
  for (Index i = first; i < last; ++i) {
    __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd(), a2 = _mm256_setzero_pd();
    const Index d = diag[i];
    for (Index k = lower_begin[i]; k < d; ++k) accumulate(val + 9 * k, z + 3 * col[k], a0, a1, a2);
    const __m256d s = _mm256_sub_pd(_mm256_maskload_pd(r + 3 * i, lanes3()), sum3(a0, a1, a2));
    store3(z + 3 * i, factor_times(f + 12 * i, s));
  }
}

DRAPE_AVX2 void upper_solve_avx2(const BlockCsr& a, const Real* val, const Index* upper_end, const Real* f,
                                 const Real* in, Real* out,
                                 Index first, Index last) {
  const Index* col = a.cols();
  const Index* diag = a.diags();
  for (Index i = last - 1; i >= first; --i) {
    // the blocks in decreasing column order: row i + 1's value, written just before,
    // enters last
    __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd(), a2 = _mm256_setzero_pd();
    const Index d = diag[i];
    for (Index k = upper_end[i] - 1; k > d; --k) accumulate(val + 9 * k, out + 3 * col[k], a0, a1, a2);
    const __m256d s = _mm256_sub_pd(_mm256_maskload_pd(in + 3 * i, lanes3()), sum3(a0, a1, a2));
    store3(out + 3 * i, factor_times(f + 12 * i, s));
  }
}

DRAPE_AVX2 void eisenstat_forward_avx2(const BlockCsr& a, const Index* lower_begin, const Index* upper_end,
                                       const Real* f, const Real* g, Real kappa_omega, const Real* p, const Real* t,
                                       Real* u, Real* dq, Index first, Index last) {
  const Index* start = a.row_starts();
  const Index* col = a.cols();
  const Real* val = a.values();
  const Index* diag = a.diags();
  const __m256d minus_kw = _mm256_set1_pd(-kappa_omega);
  for (Index i = first; i < last; ++i) {
    // what does not depend on this sweep's u: the blocks to other chunks and -kappa w g_i t_i
    __m256d c0 = _mm256_setzero_pd(), c1 = _mm256_setzero_pd(), c2 = _mm256_setzero_pd();
    for (Index k = start[i]; k < lower_begin[i]; ++k) accumulate(val + 9 * k, t + 3 * col[k], c0, c1, c2);
    for (Index k = upper_end[i]; k < start[i + 1]; ++k) accumulate(val + 9 * k, t + 3 * col[k], c0, c1, c2);
    const Real* gi = g + 12 * i;
    const __m256d dt = factor_times(gi, _mm256_maskload_pd(t + 3 * i, lanes3()));
    const __m256d known =
        _mm256_fmadd_pd(minus_kw, dt, _mm256_add_pd(_mm256_maskload_pd(p + 3 * i, lanes3()), sum3(c0, c1, c2)));
    __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd(), a2 = _mm256_setzero_pd();
    const Index d = diag[i];
    for (Index k = lower_begin[i]; k < d; ++k) accumulate(val + 9 * k, u + 3 * col[k], a0, a1, a2);
    const __m256d ui = factor_times(f + 12 * i, _mm256_sub_pd(known, sum3(a0, a1, a2)));
    store3(u + 3 * i, ui);
    store3(dq + 3 * i, _mm256_add_pd(dt, factor_times(gi, ui)));
  }
}

DRAPE_AVX2 void sweep_residual_avx2(const BlockCsr& a, const Real* val, const Index* lower_begin, const Real* l1,
                                    const Real* x,
                                    Real* t, Index first, Index last) {
  const Index* start = a.row_starts();
  const Index* col = a.cols();
  const Index* diag = a.diags();
  for (Index i = first; i < last; ++i) {
    __m256d a0 = _mm256_setzero_pd(), a1 = _mm256_setzero_pd(), a2 = _mm256_setzero_pd();
    for (Index k = start[i]; k < lower_begin[i]; ++k) accumulate(val + 9 * k, x + 3 * col[k], a0, a1, a2);
    for (Index k = diag[i] + 1; k < start[i + 1]; ++k) accumulate(val + 9 * k, x + 3 * col[k], a0, a1, a2);
    const __m256d own = _mm256_mul_pd(_mm256_maskload_pd(l1 + 3 * i, lanes3()), _mm256_maskload_pd(x + 3 * i, lanes3()));
    store3(t + 3 * i, _mm256_sub_pd(own, sum3(a0, a1, a2)));
  }
}

DRAPE_AVX2 void diag_times_avx2(const Real* g, const Real* in, Real* out, Index first, Index last) {
  for (Index i = first; i < last; ++i)
    store3(out + 3 * i, factor_times(g + 12 * i, _mm256_maskload_pd(in + 3 * i, lanes3())));
}

// The single-precision forms (the multigrid's cycle, SmoothedAggregation): the same
// order of sums, a block's column as four float lanes (the fourth, as above, only ever
// lands in the unused lane).
DRAPE_AVX2 inline __m128i lanes3f() { return _mm_setr_epi32(-1, -1, -1, 0); }

DRAPE_AVX2 inline __m128 load3(const float* p) { return _mm_maskload_ps(p, lanes3f()); }

DRAPE_AVX2 inline void store3(float* p, __m128 v) {
  _mm_storel_pi(reinterpret_cast<__m64*>(p), v);
  _mm_store_ss(p + 2, _mm_movehl_ps(v, v));
}

DRAPE_AVX2 inline void accumulate(const float* b, const float* y, __m128& a0, __m128& a1, __m128& a2) {
  a0 = _mm_fmadd_ps(_mm_loadu_ps(b), _mm_broadcast_ss(y), a0);
  a1 = _mm_fmadd_ps(_mm_loadu_ps(b + 3), _mm_broadcast_ss(y + 1), a1);
  a2 = _mm_fmadd_ps(_mm_loadu_ps(b + 6), _mm_broadcast_ss(y + 2), a2);
}

DRAPE_AVX2 inline __m128 sum3(__m128 a0, __m128 a1, __m128 a2) { return _mm_add_ps(_mm_add_ps(a0, a1), a2); }

// sum over the slots [k0, k1) of block(k) x_col(k), in increasing (up) or decreasing slot
// order: two sets of accumulators, the slots taken alternately, so that each chain of
// fused multiply-adds is half the row long (the row's sum waits on the latency of its
// chain, not on the loads); the two sets added at the end
template <bool up>
DRAPE_AVX2 __attribute__((always_inline)) inline __m128 row_sum(const float* val, const Index* col, const float* x,
                                                                Index k0, Index k1) {
  __m128 a0 = _mm_setzero_ps(), a1 = _mm_setzero_ps(), a2 = _mm_setzero_ps();
  __m128 b0 = _mm_setzero_ps(), b1 = _mm_setzero_ps(), b2 = _mm_setzero_ps();
  if (up) {
    Index k = k0;
    for (; k + 1 < k1; k += 2) {
      accumulate(val + 9 * k, x + 3 * col[k], a0, a1, a2);
      accumulate(val + 9 * (k + 1), x + 3 * col[k + 1], b0, b1, b2);
    }
    if (k < k1) accumulate(val + 9 * k, x + 3 * col[k], a0, a1, a2);
  } else {
    Index k = k1 - 1;
    for (; k - 1 >= k0; k -= 2) {
      accumulate(val + 9 * k, x + 3 * col[k], a0, a1, a2);
      accumulate(val + 9 * (k - 1), x + 3 * col[k - 1], b0, b1, b2);
    }
    if (k >= k0) accumulate(val + 9 * k, x + 3 * col[k], a0, a1, a2);
  }
  return _mm_add_ps(sum3(a0, a1, a2), sum3(b0, b1, b2));
}

DRAPE_AVX2 inline __m128 factor_times(const float* f, __m128 s) {
  __m128 out = _mm_mul_ps(_mm_load_ps(f), _mm_permute_ps(s, 0x00));
  out = _mm_fmadd_ps(_mm_load_ps(f + 4), _mm_permute_ps(s, 0x55), out);
  return _mm_fmadd_ps(_mm_load_ps(f + 8), _mm_permute_ps(s, 0xAA), out);
}

DRAPE_AVX2 void sparse_rows_avx2_f(const Index* start, const Index* col, const float* val, const float* x, float* y,
                                   Index first, Index last, bool add) {
  for (Index i = first; i < last; ++i) {
    const __m128 s = row_sum<true>(val, col, x, start[i], start[i + 1]);
    store3(y + 3 * i, add ? _mm_add_ps(load3(y + 3 * i), s) : s);
  }
}

DRAPE_AVX2 void ssor_forward_avx2_f(const BlockCsr& a, const float* val, const Index* lower_begin, const float* f,
                                    const float* r, float* z, Index first, Index last) {
  const Index* col = a.cols();
  const Index* diag = a.diags();
  for (Index i = first; i < last; ++i) {
    const __m128 s = row_sum<true>(val, col, z, lower_begin[i], diag[i]);
    store3(z + 3 * i, factor_times(f + 12 * i, _mm_sub_ps(load3(r + 3 * i), s)));
  }
}

DRAPE_AVX2 void upper_solve_avx2_f(const BlockCsr& a, const float* val, const Index* upper_end, const float* f,
                                   const float* in, float* out, Index first, Index last) {
  const Index* col = a.cols();
  const Index* diag = a.diags();
  for (Index i = last - 1; i >= first; --i) {
    // decreasing slot order: row i + 1's value, written just before, enters last
    const __m128 s = row_sum<false>(val, col, out, diag[i] + 1, upper_end[i]);
    store3(out + 3 * i, factor_times(f + 12 * i, _mm_sub_ps(load3(in + 3 * i), s)));
  }
}

DRAPE_AVX2 void sweep_residual_avx2_f(const BlockCsr& a, const float* val, const Index* lower_begin, const float* l1,
                                      const float* x, float* t, Index first, Index last) {
  const Index* start = a.row_starts();
  const Index* col = a.cols();
  const Index* diag = a.diags();
  for (Index i = first; i < last; ++i) {
    const __m128 s = _mm_add_ps(row_sum<true>(val, col, x, start[i], lower_begin[i]),
                                row_sum<true>(val, col, x, diag[i] + 1, start[i + 1]));
    store3(t + 3 * i, _mm_sub_ps(_mm_mul_ps(load3(l1 + 3 * i), load3(x + 3 * i)), s));
  }
}

#undef DRAPE_AVX2

bool detect() {
  if (std::getenv("DRAPE_NO_AVX2") != nullptr) return false;
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

std::atomic<bool> g_allowed{true};

}  // namespace

bool vectorised() {
  static const bool on = detect();
  return on && g_allowed.load(std::memory_order_relaxed);
}

void allow_vectorised(bool allowed) { g_allowed.store(allowed, std::memory_order_relaxed); }

void DiagonalFactor::set(const Mat3& m) {
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) v[4 * c + r] = m(r, c);
    v[4 * c + 3] = 0;
  }
}

void DiagonalFactor32::set(const Mat3& m) {
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) v[4 * c + r] = static_cast<float>(m(r, c));
    v[4 * c + 3] = 0;
  }
}

// the vectorised form where it runs, the portable one otherwise, with the same arguments
template <class Kernel, class... Args>
void run(Kernel vectorised_form, Kernel portable_form, Args... args) {
  (vectorised() ? vectorised_form : portable_form)(args...);
}

void multiply_rows(const BlockCsr& a, const Real* x, Real* y, Index first, Index last) {
  run(multiply_rows_avx2, multiply_rows_portable, std::cref(a), x, y, first, last);
}

void sparse_rows(const Index* start, const Index* col, const Real* val, const Real* x, Real* y, Index first,
                 Index last, bool add) {
  run(sparse_rows_avx2, sparse_rows_portable<Real>, start, col, val, x, y, first, last, add);
}

void sparse_rows(const Index* start, const Index* col, const float* val, const float* x, float* y, Index first,
                 Index last, bool add) {
  run(sparse_rows_avx2_f, sparse_rows_portable<float>, start, col, val, x, y, first, last, add);
}

void ssor_forward(const BlockCsr& a, const Index* lower_begin, const DiagonalFactor* f, const Real* r, Real* z,
                  Index first, Index last) {
  run(ssor_forward_avx2, ssor_forward_portable<Real>, std::cref(a), a.values(), lower_begin, f->v, r, z, first, last);
}

void ssor_forward(const BlockCsr& a, const float* val, const Index* lower_begin, const DiagonalFactor32* f,
                  const float* r, float* z, Index first, Index last) {
  run(ssor_forward_avx2_f, ssor_forward_portable<float>, std::cref(a), val, lower_begin, f->v, r, z, first, last);
}

void upper_solve(const BlockCsr& a, const Index* upper_end, const DiagonalFactor* f, const Real* in, Real* out,
                 Index first, Index last) {
  run(upper_solve_avx2, upper_solve_portable<Real>, std::cref(a), a.values(), upper_end, f->v, in, out, first, last);
}

void upper_solve(const BlockCsr& a, const float* val, const Index* upper_end, const DiagonalFactor32* f,
                 const float* in, float* out, Index first, Index last) {
  run(upper_solve_avx2_f, upper_solve_portable<float>, std::cref(a), val, upper_end, f->v, in, out, first, last);
}

void eisenstat_forward(const BlockCsr& a, const Index* lower_begin, const Index* upper_end, const DiagonalFactor* f,
                       const DiagonalFactor* g, Real kappa_omega, const Real* p, const Real* t, Real* u, Real* dq,
                       Index first, Index last) {
  run(eisenstat_forward_avx2, eisenstat_forward_portable, std::cref(a), lower_begin, upper_end, f->v, g->v,
      kappa_omega, p, t, u, dq, first, last);
}

void sweep_residual(const BlockCsr& a, const Index* lower_begin, const Real* l1, const Real* x, Real* t, Index first,
                    Index last) {
  run(sweep_residual_avx2, sweep_residual_portable<Real>, std::cref(a), a.values(), lower_begin, l1, x, t, first,
      last);
}

void sweep_residual(const BlockCsr& a, const float* val, const Index* lower_begin, const float* l1, const float* x,
                    float* t, Index first, Index last) {
  run(sweep_residual_avx2_f, sweep_residual_portable<float>, std::cref(a), val, lower_begin, l1, x, t, first, last);
}

void diag_times(const DiagonalFactor* g, const Real* in, Real* out, Index first, Index last) {
  run(diag_times_avx2, diag_times_portable, g->v, in, out, first, last);
}

}  // namespace kernels
}  // namespace drape
