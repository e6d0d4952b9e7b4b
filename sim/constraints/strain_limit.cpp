#include "sim/constraints/strain_limit.h"

namespace drape {

std::int64_t limit_strain(const ClothModel& model, Real max_strain, int iterations, Real h,
                          Matrix3X& x, Matrix3X& v) {
  const LinkSet* s = model.find_links("stretch");
  if (s == nullptr) return 0;
  std::int64_t corrections = 0;
  const VectorX& w = model.inv_mass_per_kg;
  for (int it = 0; it < iterations; ++it) {
    std::int64_t this_sweep = 0;
    for (Index k = 0; k < s->size(); ++k) {
      const Index i = s->i[k], j = s->j[k];
      const Real wsum = w[i] + w[j];
      if (wsum <= 0) continue;
      const Vec3 d = x.col(j) - x.col(i);
      const Real l = d.norm(), lmax = (1 + max_strain) * s->rest_length_m[k];
      if (l <= lmax) continue;
      // move both ends towards each other, each by its share of the excess
      const Vec3 excess = (l - lmax) / l * d;
      const Vec3 di = (w[i] / wsum) * excess, dj = -(w[j] / wsum) * excess;
      x.col(i) += di;
      x.col(j) += dj;
      v.col(i) += di / h;
      v.col(j) += dj / h;
      ++this_sweep;
    }
    corrections += this_sweep;
    if (this_sweep == 0) break;
  }
  return corrections;
}

}  // namespace drape
