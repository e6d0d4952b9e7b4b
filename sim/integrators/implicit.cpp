#include "sim/integrators/implicit.h"

#include <algorithm>

namespace drape {

namespace {

Index total_links(const ClothModel& model) {
  Index n = 0;
  for (const LinkSet& s : model.links) n += s.size();
  return n;
}

}  // namespace

void LinearlyImplicit::prepare(const ClothModel& model) {
  const Index n = model.num_particles;
  system_ = SystemMatrix::for_model(model);
  cg_.resize(n, options_.cg_chunks);
  cg_.set_preconditioner(options_.cg_ssor ? Preconditioner::ssor : Preconditioner::block_jacobi,
                         options_.cg_ssor_omega);
  rhs_.setZero(3, n);
  unknown_.setZero(3, n);
  zero_v_.setZero(3, n);
  v_last_.setZero(3, n);
  change_.setZero(3, n);
  a_change_.setZero(3, n);
  a_v_.setZero(3, n);
  hold_normal_.setZero(3, n);
  hold_value_.assign(static_cast<std::size_t>(n), 0);
  normal_force_N_.assign(static_cast<std::size_t>(n), 0);
  friction_N_s_m_.assign(static_cast<std::size_t>(n), 0);
  slide_dir_.setZero(3, n);
  slide_speed_m_s_.assign(static_cast<std::size_t>(n), 0);
  let_go_.assign(static_cast<std::size_t>(n), 0);
  cg_.set_constraints(&hold_normal_, &hold_value_);
  order_.clear();
  if (options_.cg_order_by_height && !model.coupled.empty() && cg_.chunks() > 1) order_rows_by_height(model);
  // the blocks that couple a pinned particle to another
  pinned_blocks_.clear();
  const BlockCsr& a = system_.a;
  for (Index i = 0; i < n; ++i)
    for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s)
      if (a.col(s) != i && (model.pinned[static_cast<std::size_t>(i)] || model.pinned[static_cast<std::size_t>(a.col(s))]))
        pinned_blocks_.push_back(s);
  prepared_model_ = &model;
  prepared_particles_ = n;
  prepared_links_ = total_links(model);
  prepared_hinges_ = model.hinges.size();
}

void LinearlyImplicit::order_rows_by_height(const ClothModel& model) {
  const Index n = model.num_particles;
  order_.resize(static_cast<std::size_t>(n));
  for (Index k = 0; k < n; ++k) order_[static_cast<std::size_t>(k)] = k;
  std::stable_sort(order_.begin(), order_.end(), [&](Index p, Index q) {
    return model.rest_position_m(1, p) > model.rest_position_m(1, q);
  });
  std::vector<Index> rank(static_cast<std::size_t>(n));
  for (Index k = 0; k < n; ++k) rank[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])] = k;
  const BlockCsr& a = system_.a;
  std::vector<std::pair<Index, Index>> pairs;
  for (Index i = 0; i < n; ++i)
    for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s)
      if (a.col(s) > i) pairs.emplace_back(rank[static_cast<std::size_t>(i)], rank[static_cast<std::size_t>(a.col(s))]);
  ordered_a_ = BlockCsr(n, pairs);
  ordered_slot_.resize(static_cast<std::size_t>(ordered_a_.nonzero_blocks()));
  for (Index r = 0; r < n; ++r)
    for (Index s = ordered_a_.row_start(r); s < ordered_a_.row_start(r + 1); ++s)
      ordered_slot_[static_cast<std::size_t>(s)] =
          a.find(order_[static_cast<std::size_t>(r)], order_[static_cast<std::size_t>(ordered_a_.col(s))]);
  ordered_rhs_.setZero(3, n);
  ordered_x_.setZero(3, n);
  ordered_normal_.setZero(3, n);
  ordered_value_.assign(static_cast<std::size_t>(n), 0);
  cg_.set_constraints(&ordered_normal_, &ordered_value_);
}

bool LinearlyImplicit::prepared_for(const ClothModel& model) const {
  return prepared_model_ == &model && prepared_particles_ == model.num_particles &&
         prepared_links_ == total_links(model) && prepared_hinges_ == model.hinges.size();
}

void LinearlyImplicit::assemble(const ClothModel& model, const ForceSet& forces, const Matrix3X& x,
                                const Matrix3X& v, Real alpha, Real beta) {
  BlockCsr& a = system_.a;
  a.set_zero();
  for (Index p = 0; p < model.num_particles; ++p) a.block(a.diag(p)).diagonal().setConstant(model.mass_kg[p]);
  forces.add_jacobians(model, x, v, alpha, beta, system_);
  // a pinned particle's unknown equals its right-hand side
  for (Index s : pinned_blocks_) a.block(s).setZero();
  for (Index p = 0; p < model.num_particles; ++p)
    if (model.pinned[static_cast<std::size_t>(p)]) a.block(a.diag(p)).setIdentity();
  // held particles' friction: the dashpot -c (v - v_surface)_t, like the forces' damping
  for (Index p = 0; p < model.num_particles; ++p) {
    const Real cf = friction_N_s_m_[static_cast<std::size_t>(p)];
    if (cf == 0) continue;
    a.block(a.diag(p)) += beta * cf * friction_directions(p);
  }
}

void LinearlyImplicit::hold_contacts(const ClothModel& model, const Workspace& ws, const Matrix3X& base,
                                     const Matrix3X& v, Real coef) {
  const Contacts& c = ws.contacts;
  for (Index p = 0; p < model.num_particles; ++p) {
    const std::size_t u = static_cast<std::size_t>(p);
    // touching a rigid surface, or near one (Contacts::mark_near)
    const bool hold = !let_go_[u] && !model.pinned[u] && c.normal.col(p).squaredNorm() > 0;
    let_go_[u] = 0;
    friction_N_s_m_[u] = 0;
    slide_dir_.col(p).setZero();
    if (!hold) {
      hold_normal_.col(p).setZero();
      normal_force_N_[u] = 0;
      continue;
    }
    const Vec3 n = c.normal.col(p).normalized();
    hold_normal_.col(p) = n;
    // n . (base + unknown) = n . v_surface
    const Vec3 vs = c.surface_velocity_m_s.col(p);
    hold_value_[u] = n.dot(vs - Vec3(base.col(p)));
    const Vec3 rel = Vec3(v.col(p)) - vs, rel_t = rel - n.dot(rel) * n;
    const Real slip = rel_t.norm(), force = c.friction[u] * normal_force_N_[u];
    friction_N_s_m_[u] = force / std::max(slip, kStickSpeed);
    if (slip > std::max(kStickSpeed, 10 * force * coef / model.mass_kg[p])) {
      slide_dir_.col(p) = rel_t / slip;
      slide_speed_m_s_[u] = slip;
    }
  }
}

Mat3 LinearlyImplicit::friction_directions(Index p) const {
  const Vec3 n = hold_normal_.col(p), t = slide_dir_.col(p);
  return Mat3::Identity() - n * n.transpose() - t * t.transpose();
}

void LinearlyImplicit::add_friction_rhs(const Workspace& ws, Real coef) {
  for (Index p = 0; p < hold_normal_.cols(); ++p) {
    const Real cf = friction_N_s_m_[static_cast<std::size_t>(p)];
    if (cf == 0) continue;
    // the dashpot's force at zero velocity, and a sliding particle's constant mu N
    const Vec3 vs = ws.contacts.surface_velocity_m_s.col(p), t = slide_dir_.col(p);
    rhs_.col(p) += coef * cf * (friction_directions(p) * vs - (slide_speed_m_s_[static_cast<std::size_t>(p)]) * t);
  }
}

void LinearlyImplicit::release_contacts(const ClothModel& model, Real duration_s) {
  for (Index p = 0; p < model.num_particles; ++p) {
    const std::size_t u = static_cast<std::size_t>(p);
    const Vec3 n = hold_normal_.col(p);
    if (n.squaredNorm() == 0) continue;
    const Real impulse = n.dot(system_.a.multiply_row(unknown_, p) - Vec3(rhs_.col(p)));
    if (impulse < 0) let_go_[u] = 1;
    normal_force_N_[u] = std::max(Real(0), impulse) / duration_s;
  }
}

void LinearlyImplicit::warm_start(const Matrix3X& v, const Matrix3X* last) {
  // the full extrapolation 2 v - v_last overshoots when the cloth decelerates (a damped
  // system), v alone lags when it moves steadily: the best point between, in the norm
  // CG minimises, costs two products with A (measured on the 1 cm skirt, 4 s: 34.5 CG
  // iterations a step with 2 v - v_last, 29.7 with v, 27.3 with this)
  unknown_ = v;
  if (last == nullptr) return;
  change_ = v - *last;
  system_.a.multiply(v, a_v_);
  system_.a.multiply(change_, a_change_);
  const Real num = change_.cwiseProduct(rhs_ - a_v_).sum(), den = change_.cwiseProduct(a_change_).sum();
  if (!(den > 0)) return;
  unknown_ += std::clamp(num / den, Real(0), Real(1)) * change_;
}

void LinearlyImplicit::solve(StepResult& result) {
  CgResult r;
  if (order_.empty()) {
    r = cg_.solve(system_.a, rhs_, unknown_, options_.cg_tolerance, options_.cg_max_iterations);
  } else {
    const Index n = static_cast<Index>(order_.size()), blocks = ordered_a_.nonzero_blocks();
#pragma omp parallel for schedule(static)
    for (Index s = 0; s < blocks; ++s) ordered_a_.block(s) = system_.a.block(ordered_slot_[static_cast<std::size_t>(s)]);
    for (Index k = 0; k < n; ++k) {
      const Index p = order_[static_cast<std::size_t>(k)];
      ordered_rhs_.col(k) = rhs_.col(p);
      ordered_x_.col(k) = unknown_.col(p);
      ordered_normal_.col(k) = hold_normal_.col(p);
      ordered_value_[static_cast<std::size_t>(k)] = hold_value_[static_cast<std::size_t>(p)];
    }
    r = cg_.solve(ordered_a_, ordered_rhs_, ordered_x_, options_.cg_tolerance, options_.cg_max_iterations);
    for (Index k = 0; k < n; ++k) unknown_.col(order_[static_cast<std::size_t>(k)]) = ordered_x_.col(k);
  }
  result.solver_iterations = r.iterations;
  result.solver_converged = r.converged;
}

StepResult ImplicitEuler::step(const ClothModel& model, const ForceSet& forces, ClothState& state,
                               Real h, Workspace& ws) {
  if (!prepared_for(model)) prepare(model);
  Matrix3X& x = state.x_m;
  Matrix3X& v = state.v_m_per_s;
  // f(x0, 0): the force without its velocity-proportional part
  forces.compute(model, x, zero_v_, ws.force_N);
  hold_contacts(model, ws, zero_v_, v, h);
  assemble(model, forces, x, v, h * h, h);
  // right-hand side M v0 + h f(x0, 0); a pinned particle keeps its velocity
  for (Index p = 0; p < model.num_particles; ++p)
    rhs_.col(p) = model.pinned[static_cast<std::size_t>(p)] ? Vec3(v.col(p))
                                                            : Vec3(model.mass_kg[p] * v.col(p) + h * ws.force_N.col(p));
  add_friction_rhs(ws, h);
  warm_start(v, ws.accel_prev_valid ? &v_last_ : nullptr);
  v_last_ = v;
  ws.accel_prev_valid = true;
  StepResult result{true, h, 0};
  solve(result);
  release_contacts(model, h);
  v = unknown_;
  x.noalias() += h * v;
  state.t_s += h;
  return result;
}

StepResult ImplicitMidpoint::step(const ClothModel& model, const ForceSet& forces, ClothState& state,
                                  Real h, Workspace& ws) {
  if (!prepared_for(model)) prepare(model);
  Matrix3X& x = state.x_m;
  Matrix3X& v = state.v_m_per_s;
  // A at the start of the step, f(x0, 0), and (M - A) v0 = (h/2) D v0 + (h^2/4) K v0
  forces.compute(model, x, zero_v_, ws.force_N);
  hold_contacts(model, ws, v, v, h);
  assemble(model, forces, x, v, h * h / 4, h / 2);
  system_.a.multiply(v, ws.v_pred_m_s);
  for (Index p = 0; p < model.num_particles; ++p)
    rhs_.col(p) = model.pinned[static_cast<std::size_t>(p)]
                      ? Vec3::Zero()
                      : Vec3(h * ws.force_N.col(p) + 2 * (model.mass_kg[p] * v.col(p) - ws.v_pred_m_s.col(p)));
  add_friction_rhs(ws, h);
  // warm start: the previous step's dv, kept in unknown_
  StepResult result{true, h, 0};
  solve(result);
  release_contacts(model, h);
  x.noalias() += h * v + (h / 2) * unknown_;
  v.noalias() += unknown_;
  state.t_s += h;
  return result;
}

void Bdf2::prepare(const ClothModel& model) {
  LinearlyImplicit::prepare(model);
  x_prev_.setZero(3, model.num_particles);
  v_prev_.setZero(3, model.num_particles);
  h_prev_ = 0;
}

StepResult Bdf2::step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h,
                      Workspace& ws) {
  if (!prepared_for(model)) prepare(model);
  Matrix3X& x = state.x_m;
  Matrix3X& v = state.v_m_per_s;
  // x^, v^ and b: BDF2 with a history at this step, else implicit Euler
  const bool history = ws.accel_prev_valid && h_prev_ == h;
  const Real b = history ? 2 * h / 3 : h;
  if (history) {
    ws.x_stage_m = (4 * x - x_prev_) / 3;
    ws.v_stage_m_s = (4 * v - v_prev_) / 3;
  } else {
    ws.x_stage_m = x;
    ws.v_stage_m_s = v;
  }
  ws.accel_prev_valid = true;
  forces.compute(model, ws.x_stage_m, zero_v_, ws.force_N);
  hold_contacts(model, ws, zero_v_, v, b);
  assemble(model, forces, ws.x_stage_m, v, b * b, b);
  for (Index p = 0; p < model.num_particles; ++p)
    rhs_.col(p) = model.pinned[static_cast<std::size_t>(p)]
                      ? Vec3(v.col(p))
                      : Vec3(model.mass_kg[p] * ws.v_stage_m_s.col(p) + b * ws.force_N.col(p));
  add_friction_rhs(ws, b);
  // warm start for v_{n+1}: between v_n and its extrapolation by the last step's change
  // (as implicit Euler's); then this step becomes the history
  warm_start(v, history ? &v_prev_ : nullptr);
  x_prev_ = x;
  v_prev_ = v;
  h_prev_ = h;
  StepResult result{true, h, 0};
  solve(result);
  release_contacts(model, b);
  v = unknown_;
  x = ws.x_stage_m + b * v;
  state.t_s += h;
  return result;
}

}  // namespace drape
