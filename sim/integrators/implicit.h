// Linearly implicit methods: implicit Euler in Baraff & Witkin's form and the linearly
// implicit midpoint rule, each one sparse solve per step (docs/model.md, section 3;
// docs/model.md, "Facts the code relies on").
#pragma once

#include <limits>

#include "sim/integrators/integrator.h"
#include "sim/linalg/pcg.h"
#include "sim/linalg/system_matrix.h"

namespace drape {

/// What both methods share: the matrix A = M - alpha df/dx - beta df/dv assembled into
/// the model's SystemMatrix (pattern built once by prepare(), values refilled each
/// step), pinned particles' rows and columns replaced by the identity, preconditioned
/// conjugate gradients (PcgSolver) holding resting particles on their surfaces. The force Jacobians are each force's positive semidefinite
/// form (Force::add_jacobian), so A is positive definite and CG converges. Welded
/// particles (Workspace::welds) are one unknown of the solve, and the hinges' bending may
/// stay out of A (IntegratorOptions::implicit_bending: it then acts explicitly, through
/// f(x0, 0)).
class LinearlyImplicit : public Integrator {
 public:
  explicit LinearlyImplicit(const IntegratorOptions& options) : options_(options) {}
  Real stability_limit() const override { return std::numeric_limits<Real>::infinity(); }
  bool holds_contacts() const override { return true; }
  void prepare(const ClothModel& model) override;
  /// Whether the hinges' bending is in the matrix (IntegratorOptions::implicit_bending).
  bool implicit_bending() const { return options_.implicit_bending; }
  /// Whether the solves run with the rows ordered by height (see build_rows()).
  bool ordered_by_height() const { return ordered_; }
  /// The linear solver (its preconditioner as resolved, the multigrid hierarchy).
  const PcgSolver& solver() const { return cg_; }
  void archive_state(StateArchive& a, const ClothModel& model, const Workspace& ws) override;

 protected:
  /// Fills A at (x, v); pinned rows and columns become the identity.
  void assemble(const ClothModel& model, const ForceSet& forces, const Matrix3X& x,
                const Matrix3X& v, Real alpha, Real beta);
  /// Solves A unknown_ = rhs_ from the unknown_ it holds, the particles resting on rigid
  /// surfaces held on them (hold_contacts() before, release_contacts() after; the new
  /// velocity is base + unknown_); fills the result's solver fields.
  void solve(StepResult& result, const Matrix3X& x_m);
  /// Holds each particle in ws.contacts on its surface (normal velocity equal to the
  /// surface's) in the coming solve, unless the last solve found its surface pulling it,
  /// and sets its Coulomb friction at the last solve's normal force N and the relative
  /// tangential velocity v_t of v, in the matrix like the forces (a friction applied to
  /// one particle after the solve tears it from its neighbours at these steps): sliding
  /// (|v_t| more than ten times the speed friction takes in one step, mu N coef / m), the
  /// force -mu N along v_t plus its linearisation across (a dashpot mu N / |v_t| on the
  /// other tangential direction); slower, a tangential dashpot mu N / max(|v_t|,
  /// kStickSpeed), which cannot reverse the motion and sticks with a creep under
  /// kStickSpeed. `coef` is the step's factor on the forces in the right-hand side.
  void hold_contacts(const ClothModel& model, const Workspace& ws, const Matrix3X& base, const Matrix3X& v,
                     Real coef);
  /// rhs += coef c (v_surface)_t: the friction dashpot's force at zero velocity.
  void add_friction_rhs(const Workspace& ws, Real coef);
  /// After the solve: each held particle's contact impulse J = n . (A unknown - rhs) (N s),
  /// over `duration_s`; where J < 0 the surface would have pulled it, so it is let go
  /// for the next step; else N = J / duration_s is kept for the next step's friction.
  void release_contacts(const ClothModel& model, Real duration_s);
  static constexpr Real kStickSpeed = 1e-3;  ///< m/s

  /// Before each step: the rows for the present welds (build_rows() when they changed).
  void update_rows(const ClothModel& model, const Welds& welds) {
    if (rows_for_ != welds.version()) build_rows(model, welds);
  }

  IntegratorOptions options_;
  bool ordered_ = false;
  // the model prepare() saw (address and sizes): step() prepares again for another one
  bool prepared_for(const ClothModel& model) const;
  const ClothModel* prepared_model_ = nullptr;
  Index prepared_particles_ = -1, prepared_links_ = -1, prepared_hinges_ = -1;
  SystemMatrix system_;
  PcgSolver cg_;
  Matrix3X rhs_, unknown_, zero_v_, v_last_;   // 3 x N
  Matrix3X change_, a_change_, a_v_;            // 3 x N: the warm start's scratch
  // unknown_ = v + c (v - last), c in [0, 1] the A-norm-optimal step along the last
  // step's change (c = d . (rhs - A v) / d . A d, d = v - last); v where last is null
  void warm_start(const Matrix3X& v, const Matrix3X* last);
  std::vector<Index> pinned_blocks_;  // off-diagonal slots in a pinned row or column
  // The solve's rows, where they are not the model's particles one to one (built by
  // build_rows() when the welds change; empty: the model's own rows):
  // - welded particles (Workspace::welds) are one row, their blocks, right-hand sides
  //   and held normals summed into it (the reduced system P^T A P, P the n x rows map),
  //   so no stiff stitch spring is in the matrix (its blocks cancel in the sum);
  // - where the model couples its panels (seams in the matrix) and CG runs in chunks, the
  //   rows are ordered by height, so that each chunk is a band across every panel with
  //   the seams inside it rather than a panel with every seam cut.
  // Row r holds the particles row_particle_[row_start_[r] .. row_start_[r + 1]); reduced
  // slot t sums system_.matrix's slots slot_source_[slot_start_[t] .. slot_start_[t + 1]).
  void build_rows(const ClothModel& model, const Welds& welds);
  std::uint64_t rows_for_ = ~std::uint64_t(0);  // the welds' version the rows are for
  std::vector<Index> row_start_, row_particle_, row_of_;
  std::vector<Index> slot_start_, slot_source_;
  BlockCsr reduced_a_;
  Matrix3X reduced_rhs_, reduced_x_, reduced_normal_, reduced_position_;
  std::vector<Real> reduced_value_;
  // contact holding: per particle the held normal (zero: free), the held value of
  // n . unknown, and whether the last solve let it go
  Matrix3X hold_normal_;
  std::vector<Real> hold_value_;
  std::vector<std::uint8_t> let_go_;
  std::vector<Real> normal_force_N_;   // #N: the last solve's contact force, N
  std::vector<Real> friction_N_s_m_;   // #N: this step's friction dashpot, N.s/m
  Matrix3X slide_dir_;                 // 3 x N: unit slip direction where sliding (else 0)
  std::vector<Real> slide_speed_m_s_;  // #N: the slip speed where sliding
  Mat3 friction_directions(Index p) const;  // the dashpot's: tangential, less the slip direction
};

/// Implicit Euler, linearised once per step at the start of the step (Baraff & Witkin
/// 1998). With f affine in v, f(x + h v1, v1) ~ f(x, 0) + (df/dv) v1 + h (df/dx) v1, so
/// the new velocity solves
///   (M - h df/dv - h^2 df/dx) v1 = M v0 + h f(x0, 0),   x1 = x0 + h v1
/// (the seed's dv form rearranged: the same equations, one force evaluation; CG starts
/// from v0 extrapolated by the last step's change, 2 v0 - v_-1). First order; stable at any step on the linear oscillator, with amplitude
/// shrinking by 1/sqrt(1 + (omega h)^2) per step: the numerical damping the seed found
/// unacceptable.
class ImplicitEuler final : public LinearlyImplicit {
 public:
  using LinearlyImplicit::LinearlyImplicit;
  std::string name() const override { return "implicit_euler"; }
  int order() const override { return 1; }
  StepResult step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h_s,
                  Workspace& ws) override;
};

/// The implicit midpoint rule, linearised once per step at the start of the step like
/// implicit Euler. With dv = v1 - v0 the midpoint is (x0 + h v0 / 2 + h dv / 4,
/// v0 + dv / 2); with K = df/dx and D = df/dv at x0 and f affine in v,
///   (M - (h/2) D - (h^2/4) K) dv = h f(x0, v0) + (h^2/2) K v0 = h f(x0, 0) + 2 (M - A) v0,
///   v1 = v0 + dv,  x1 = x0 + h (v0 + v1) / 2,
/// where A is the matrix on the left (so K v0 comes from one product with A, not a second
/// matrix). On linear forces it is the trapezoidal rule exactly: second order, stable at
/// any step, and without numerical damping (|amplification| = 1 on the undamped
/// oscillator), which is what implicit Euler lacks. The same matrix and one solve per
/// step, as cheap as implicit Euler. Its weakness: stiff modes it cannot resolve keep
/// ringing instead of dying out, so the fabric's own damping must take them (docs/integrators.md). (Linearising at the predicted midpoint x0 + h v0 / 2 instead fails at
/// large steps: the prediction can cross a pinned neighbour and flip a spring.)
class ImplicitMidpoint final : public LinearlyImplicit {
 public:
  using LinearlyImplicit::LinearlyImplicit;
  std::string name() const override { return "implicit_midpoint"; }
  int order() const override { return 2; }
  StepResult step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h_s,
                  Workspace& ws) override;
};

/// The second-order backward differentiation formula (BDF2), linearised once per step at
/// the extrapolated state x^ = (4 x_n - x_{n-1}) / 3, v^ = (4 v_n - v_{n-1}) / 3:
///   x_{n+1} = x^ + b v_{n+1},  M v_{n+1} = M v^ + b f(x_{n+1}, v_{n+1}),  b = 2h/3,
///   (M - b df/dv - b^2 df/dx) v_{n+1} = M v^ + b f(x^, 0)
/// (the implicit-Euler system with b for h). The first step, a step after a change of h,
/// and a step after the state was replaced (ws.accel_prev_valid cleared) are implicit
/// Euler. Second order, stable at any step on the linear oscillator, and L-stable: modes
/// far beyond the step's resolution are damped as by implicit Euler, while resolved
/// motion loses only O((omega h)^4) of its amplitude per step instead of implicit Euler's
/// O((omega h)^2) (Choi & Ko 2002 used it for that reason). The same matrix and one
/// solve per step; two more 3 x N arrays of history.
class Bdf2 final : public LinearlyImplicit {
 public:
  using LinearlyImplicit::LinearlyImplicit;
  std::string name() const override { return "bdf2"; }
  int order() const override { return 2; }
  void prepare(const ClothModel& model) override;
  StepResult step(const ClothModel& model, const ForceSet& forces, ClothState& state, Real h_s,
                  Workspace& ws) override;
  void archive_state(StateArchive& a, const ClothModel& model, const Workspace& ws) override;

 private:
  Matrix3X x_prev_, v_prev_;  // 3 x N, the state one step back
  Real h_prev_ = 0;           // the step that led from it (0: no history)
};

}  // namespace drape
