#include "sim/integrators/implicit.h"

#include <algorithm>
#include <stdexcept>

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
  system_ = SystemMatrix::for_model(model, options_.implicit_bending);
  cg_.resize(n, options_.cg_chunks);
  cg_.set_preconditioner(options_.cg_preconditioner, options_.cg_ssor_omega, options_.cg_amg_refresh);
  cg_.set_soft_cap(options_.cg_max_iterations);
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
  ordered_ = options_.cg_order_by_height && !model.coupled.empty() && cg_.chunks() > 1;
  row_start_.clear();
  rows_for_ = ~std::uint64_t(0);  // the first step builds the rows
  // the blocks that couple a pinned particle to another
  pinned_blocks_.clear();
  const BlockCsr& a = system_.matrix;
  for (Index i = 0; i < n; ++i)
    for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s)
      if (a.col(s) != i && (model.pinned[static_cast<std::size_t>(i)] || model.pinned[static_cast<std::size_t>(a.col(s))]))
        pinned_blocks_.push_back(s);
  prepared_model_ = &model;
  prepared_particles_ = n;
  prepared_links_ = total_links(model);
  prepared_hinges_ = model.hinges.size();
}

void LinearlyImplicit::build_rows(const ClothModel& model, const Welds& welds) {
  rows_for_ = welds.version();
  const Index n = model.num_particles;
  const bool welded = !welds.empty() && welds.size() == n;
  row_start_.clear();
  row_particle_.clear();
  if (!ordered_ && !welded) {  // the model's own rows
    cg_.resize(n, options_.cg_chunks);
    cg_.set_constraints(&hold_normal_, &hold_value_);
    return;
  }
  // one row per group (a particle alone is a group of one), by the representative's
  // starting height where ordered_ (the stable sort keeps the model's order among equal
  // heights), else in the model's order
  std::vector<Index> group_of(static_cast<std::size_t>(n), -1);
  if (welded)
    for (Index g = 0; g < welds.groups(); ++g) group_of[static_cast<std::size_t>(welds.members()[static_cast<std::size_t>(welds.first(g))])] = g;
  std::vector<Index> roots;
  for (Index p = 0; p < n; ++p)
    if (!welded || welds.root(p) == p) roots.push_back(p);
  if (ordered_)
    std::stable_sort(roots.begin(), roots.end(), [&](Index p, Index q) {
      return model.rest_position_m(1, p) > model.rest_position_m(1, q);
    });
  const Index rows = static_cast<Index>(roots.size());
  row_of_.assign(static_cast<std::size_t>(n), -1);
  row_start_.assign(1, 0);
  for (Index r = 0; r < rows; ++r) {
    const Index p = roots[static_cast<std::size_t>(r)], g = group_of[static_cast<std::size_t>(p)];
    if (g < 0) {
      row_particle_.push_back(p);
    } else {
      for (Index k = welds.first(g); k < welds.first(g + 1); ++k) row_particle_.push_back(welds.members()[static_cast<std::size_t>(k)]);
    }
    row_start_.push_back(static_cast<Index>(row_particle_.size()));
  }
  for (Index r = 0; r < rows; ++r)
    for (Index k = row_start_[static_cast<std::size_t>(r)]; k < row_start_[static_cast<std::size_t>(r) + 1]; ++k)
      row_of_[static_cast<std::size_t>(row_particle_[static_cast<std::size_t>(k)])] = r;
  // the reduced pattern, and each reduced slot's sources in system_.matrix (in slot order)
  const BlockCsr& a = system_.matrix;
  std::vector<std::pair<Index, Index>> pairs;
  for (Index i = 0; i < n; ++i)
    for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s) {
      const Index ri = row_of_[static_cast<std::size_t>(i)], rj = row_of_[static_cast<std::size_t>(a.col(s))];
      if (ri < rj) pairs.emplace_back(ri, rj);
    }
  reduced_a_ = BlockCsr(rows, pairs);
  const Index blocks = a.nonzero_blocks();
  std::vector<Index> target(static_cast<std::size_t>(blocks));
  slot_start_.assign(static_cast<std::size_t>(reduced_a_.nonzero_blocks()) + 1, 0);
  for (Index i = 0; i < n; ++i)
    for (Index s = a.row_start(i); s < a.row_start(i + 1); ++s) {
      const Index t = reduced_a_.find(row_of_[static_cast<std::size_t>(i)], row_of_[static_cast<std::size_t>(a.col(s))]);
      target[static_cast<std::size_t>(s)] = t;
      ++slot_start_[static_cast<std::size_t>(t) + 1];
    }
  for (std::size_t t = 1; t < slot_start_.size(); ++t) slot_start_[t] += slot_start_[t - 1];
  slot_source_.assign(static_cast<std::size_t>(blocks), -1);
  std::vector<Index> fill(slot_start_.begin(), slot_start_.end() - 1);
  for (Index s = 0; s < blocks; ++s) slot_source_[static_cast<std::size_t>(fill[static_cast<std::size_t>(target[static_cast<std::size_t>(s)])]++)] = s;
  reduced_rhs_.setZero(3, rows);
  reduced_x_.setZero(3, rows);
  reduced_normal_.setZero(3, rows);
  reduced_value_.assign(static_cast<std::size_t>(rows), 0);
  reduced_position_.setZero(3, rows);
  cg_.resize(rows, options_.cg_chunks);
  cg_.set_constraints(&reduced_normal_, &reduced_value_);
}

void LinearlyImplicit::archive_state(StateArchive& a, const ClothModel& model, const Workspace& ws) {
  // a method that has not stepped yet has nothing to carry
  std::uint8_t prepared = a.loading() ? 0 : (prepared_for(model) ? 1 : 0);
  a.io("implicit_prepared", prepared);
  if (prepared == 0) return;
  if (a.loading() && !prepared_for(model)) prepare(model);
  a.io("implicit_unknown", unknown_);
  a.io("implicit_v_last", v_last_);
  a.io("implicit_hold_normal", hold_normal_);
  a.io("implicit_hold_value", hold_value_);
  a.io("implicit_let_go", let_go_);
  a.io("implicit_normal_force_N", normal_force_N_);
  a.io("implicit_friction_N_s_m", friction_N_s_m_);
  a.io("implicit_slide_dir", slide_dir_);
  a.io("implicit_slide_speed_m_s", slide_speed_m_s_);
  // the solve's rows follow from the model and the welds: laid out again for a reader
  // where they were for the present welds (else the next step lays them out, as it would
  // have in the writer, resetting the solver)
  std::uint64_t rows_for = rows_for_;
  a.io("implicit_rows_for", rows_for);
  if (a.loading()) {
    rows_for_ = ~std::uint64_t(0);
    if (rows_for != ~std::uint64_t(0) && rows_for == ws.welds.version()) build_rows(model, ws.welds);
  }
  cg_.archive_state(a);
}

void Bdf2::archive_state(StateArchive& a, const ClothModel& model, const Workspace& ws) {
  LinearlyImplicit::archive_state(a, model, ws);
  a.io("bdf2_x_prev", x_prev_);
  a.io("bdf2_v_prev", v_prev_);
  a.io("bdf2_h_prev", h_prev_);
}

bool LinearlyImplicit::prepared_for(const ClothModel& model) const {
  return prepared_model_ == &model && prepared_particles_ == model.num_particles &&
         prepared_links_ == total_links(model) && prepared_hinges_ == model.hinges.size();
}

void LinearlyImplicit::assemble(const ClothModel& model, const ForceSet& forces, const Matrix3X& x,
                                const Matrix3X& v, Real alpha, Real beta) {
  BlockCsr& a = system_.matrix;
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
    Real impulse = 0;
    const Index q = row_start_.empty() ? -1 : row_of_[u];
    if (q < 0 || row_start_[static_cast<std::size_t>(q) + 1] - row_start_[static_cast<std::size_t>(q)] == 1) {
      impulse = n.dot(system_.matrix.multiply_row(unknown_, p) - Vec3(rhs_.col(p)));
    } else {
      // a welded group: the members' forces on one another cancel in the sum of their
      // rows, which leaves the surfaces' push, shared among the members held
      Vec3 sum = Vec3::Zero();
      int held = 0;
      for (Index k = row_start_[static_cast<std::size_t>(q)]; k < row_start_[static_cast<std::size_t>(q) + 1]; ++k) {
        const Index m = row_particle_[static_cast<std::size_t>(k)];
        sum += system_.matrix.multiply_row(unknown_, m) - Vec3(rhs_.col(m));
        held += hold_normal_.col(m).squaredNorm() > 0 ? 1 : 0;
      }
      impulse = n.dot(sum) / held;
    }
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
  system_.matrix.multiply(v, a_v_);
  system_.matrix.multiply(change_, a_change_);
  const Real num = change_.cwiseProduct(rhs_ - a_v_).sum(), den = change_.cwiseProduct(a_change_).sum();
  if (!(den > 0)) return;
  unknown_ += std::clamp(num / den, Real(0), Real(1)) * change_;
}

void LinearlyImplicit::solve(StepResult& result, const Matrix3X& x_m) {
  CgResult r;
  if (row_start_.empty()) {
    cg_.set_positions(&x_m);
    r = cg_.solve(system_.matrix, rhs_, unknown_, options_.cg_tolerance, kCgHardCapFactor * options_.cg_max_iterations);
  } else {
    const Index rows = static_cast<Index>(row_start_.size()) - 1, blocks = reduced_a_.nonzero_blocks();
#pragma omp parallel for schedule(static)
    for (Index t = 0; t < blocks; ++t) {
      const std::size_t k0 = static_cast<std::size_t>(slot_start_[static_cast<std::size_t>(t)]);
      const std::size_t k1 = static_cast<std::size_t>(slot_start_[static_cast<std::size_t>(t) + 1]);
      reduced_a_.block(t) = system_.matrix.block(slot_source_[k0]);
      for (std::size_t k = k0 + 1; k < k1; ++k) reduced_a_.block(t) += system_.matrix.block(slot_source_[k]);
    }
    for (Index q = 0; q < rows; ++q) {
      const Index k0 = row_start_[static_cast<std::size_t>(q)], k1 = row_start_[static_cast<std::size_t>(q) + 1];
      const Index p0 = row_particle_[static_cast<std::size_t>(k0)];
      // welded members share their velocity, so the first one's start is the row's; the
      // row is held where a member is (the first held one's normal)
      reduced_rhs_.col(q) = rhs_.col(p0);
      reduced_position_.col(q) = x_m.col(p0);
      reduced_x_.col(q) = unknown_.col(p0);
      reduced_normal_.col(q) = hold_normal_.col(p0);
      reduced_value_[static_cast<std::size_t>(q)] = hold_value_[static_cast<std::size_t>(p0)];
      for (Index k = k0 + 1; k < k1; ++k) {
        const Index p = row_particle_[static_cast<std::size_t>(k)];
        reduced_rhs_.col(q) += rhs_.col(p);
        if (reduced_normal_.col(q).squaredNorm() == 0 && hold_normal_.col(p).squaredNorm() > 0) {
          reduced_normal_.col(q) = hold_normal_.col(p);
          reduced_value_[static_cast<std::size_t>(q)] = hold_value_[static_cast<std::size_t>(p)];
        }
      }
    }
    cg_.set_positions(&reduced_position_);
    r = cg_.solve(reduced_a_, reduced_rhs_, reduced_x_, options_.cg_tolerance, kCgHardCapFactor * options_.cg_max_iterations);
    for (Index q = 0; q < rows; ++q)
      for (Index k = row_start_[static_cast<std::size_t>(q)]; k < row_start_[static_cast<std::size_t>(q) + 1]; ++k)
        unknown_.col(row_particle_[static_cast<std::size_t>(k)]) = reduced_x_.col(q);
  }
  result.solver_iterations = r.iterations;
  result.solver_converged = r.converged;
  result.solver_over_cap = r.iterations > options_.cg_max_iterations;
  result.solver_residual = r.relative_residual;
  result.solver_broke_down = r.broke_down;
}

StepResult ImplicitEuler::step(const ClothModel& model, const ForceSet& forces, ClothState& state,
                               Real h, Workspace& ws) {
  if (!prepared_for(model)) prepare(model);
  update_rows(model, ws.welds);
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
  solve(result, x);
  release_contacts(model, h);
  v = unknown_;
  x.noalias() += h * v;
  state.t_s += h;
  return result;
}

StepResult ImplicitMidpoint::step(const ClothModel& model, const ForceSet& forces, ClothState& state,
                                  Real h, Workspace& ws) {
  if (!prepared_for(model)) prepare(model);
  update_rows(model, ws.welds);
  Matrix3X& x = state.x_m;
  Matrix3X& v = state.v_m_per_s;
  // A at the start of the step, f(x0, 0), and (M - A) v0 = (h/2) D v0 + (h^2/4) K v0
  forces.compute(model, x, zero_v_, ws.force_N);
  hold_contacts(model, ws, v, v, h);
  assemble(model, forces, x, v, h * h / 4, h / 2);
  system_.matrix.multiply(v, ws.v_pred_m_s);
  for (Index p = 0; p < model.num_particles; ++p)
    rhs_.col(p) = model.pinned[static_cast<std::size_t>(p)]
                      ? Vec3::Zero()
                      : Vec3(h * ws.force_N.col(p) + 2 * (model.mass_kg[p] * v.col(p) - ws.v_pred_m_s.col(p)));
  add_friction_rhs(ws, h);
  // warm start: the previous step's dv, kept in unknown_
  StepResult result{true, h, 0};
  solve(result, x);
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
  update_rows(model, ws.welds);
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
  solve(result, ws.x_stage_m);
  release_contacts(model, b);
  v = unknown_;
  x = ws.x_stage_m + b * v;
  state.t_s += h;
  return result;
}

}  // namespace drape
