#include "sim/core/diagnostics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace drape {

StretchMetrics measure_stretch(const ClothModel& model, const Matrix3X& x) {
  StretchMetrics out;
  const LinkSet* s = model.find_links("stretch");
  if (s == nullptr || s->size() == 0) return out;
  Real sum = 0, max_all = 0, max_u = 0, max_v = 0;
  for (Index k = 0; k < s->size(); ++k) {
    const Real rest = s->rest_length_m[k];
    const Real e = std::max(Real(0), ((x.col(s->j[k]) - x.col(s->i[k])).norm() - rest) / rest);
    sum += e;
    max_all = std::max(max_all, e);
    if (s->axis[k] == 0) max_u = std::max(max_u, e);
    if (s->axis[k] == 1) max_v = std::max(max_v, e);
  }
  out.max_pct = 100 * max_all;
  out.mean_pct = 100 * sum / Real(s->size());
  out.max_weft_pct = 100 * max_u;
  out.max_warp_pct = 100 * max_v;
  return out;
}

Real max_speed(const Matrix3X& v) {
  return v.cols() == 0 ? Real(0) : v.colwise().norm().maxCoeff();
}

Real kinetic_energy(const ClothModel& model, const Matrix3X& v) {
  Real e = 0;
  for (Index p = 0; p < model.num_particles; ++p)
    if (!model.pinned[static_cast<size_t>(p)]) e += 0.5 * model.mass_kg[p] * v.col(p).squaredNorm();
  return e;
}

bool all_finite(const ClothState& s) {
  // a NaN or Inf anywhere makes the sum non-finite
  return std::isfinite(s.x_m.sum()) && std::isfinite(s.v_m_per_s.sum());
}

Real stable_step_bound(const ClothModel& model) {
  VectorX k_sum = VectorX::Zero(model.num_particles);
  VectorX c_sum = VectorX::Zero(model.num_particles);
  for (const LinkSet& s : model.links) {
    for (Index e = 0; e < s.size(); ++e) {
      k_sum[s.i[e]] += s.stiffness_N_per_m[e];
      k_sum[s.j[e]] += s.stiffness_N_per_m[e];
      c_sum[s.i[e]] += s.damping_N_s_per_m[e];
      c_sum[s.j[e]] += s.damping_N_s_per_m[e];
    }
  }
  Real omega2 = 0, gamma = 0;
  for (Index p = 0; p < model.num_particles; ++p) {
    if (model.pinned[static_cast<size_t>(p)]) continue;
    omega2 = std::max(omega2, 2 * k_sum[p] / model.mass_kg[p]);
    gamma = std::max(gamma, 2 * c_sum[p] / model.mass_kg[p]);
  }
  const Real rate = std::sqrt(omega2) + gamma;
  return rate > 0 ? 2 / rate : std::numeric_limits<Real>::infinity();
}

namespace {
std::string divergence_message(const std::string& what, std::int64_t step, Real t, Real h,
                               Real h_stable) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "simulation diverged at step %lld (t = %.6g s, step %.3g s): %s; a step of "
                "at most %.3g s would be stable for these links",
                static_cast<long long>(step), t, h, what.c_str(), h_stable);
  return buf;
}
}  // namespace

DivergenceError::DivergenceError(const std::string& what, std::int64_t step_, Real t, Real h,
                                 Real h_stable)
    : std::runtime_error(divergence_message(what, step_, t, h, h_stable)),
      step(step_),
      t_s(t),
      h_s(h),
      h_stable_s(h_stable) {}

}  // namespace drape
