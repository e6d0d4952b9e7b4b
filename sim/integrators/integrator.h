// Integrator interface: advances a ClothState by one step of the equations of motion
// M x'' = F(x, x', t) (docs/model.md, section 3).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/core/cloth_state.h"
#include "sim/core/workspace.h"
#include "sim/forces/force.h"
#include "sim/linalg/pcg.h"

namespace drape {

/// Outcome of one step: fixed-step methods always accept and keep h; adaptive methods
/// may reject a step (state unchanged) and propose the next step size.
struct StepResult {
  bool accepted = true;
  Real h_next_s = 0;          ///< step size to use next, s
  Real error_estimate = 0;    ///< method's local error estimate (0 if it has none)
  int solver_iterations = 0;  ///< implicit methods: conjugate-gradient iterations taken
  bool solver_converged = true;  ///< implicit methods: the solve met its tolerance
  /// implicit methods: the solve needed more than cg_max_iterations (and at most
  /// kCgHardCapFactor times that)
  bool solver_over_cap = false;
  Real solver_residual = 0;  ///< implicit methods: the solve's relative residual at its end
  bool solver_broke_down = false;  ///< implicit methods: CG stopped on p . A p <= 0 or NaN
};

/// No capped solve passes silently: an implicit step's solve that has not met
/// cg_tolerance after cg_max_iterations goes on, up to this many times the cap (the step is
/// counted as over the cap: manifest cg_over_cap_steps, a warning in the summary); one
/// that still has not met it stops the run (Simulator: SolverError, exit status 3).
constexpr int kCgHardCapFactor = 4;

/// Contract: prepare() sizes what a method keeps for a model (the implicit methods'
/// matrix and solver; allocates; step() calls it itself if it was not called for this
/// model). step() advances `state` by h seconds under `forces`, using only buffers in
/// `ws` (sized by Workspace::resize), so it never allocates (except that the implicit
/// methods lay out their solve again in the first step after ws.welds changed). Pinned
/// particles (inv_mass 0) do not move; welded ones (ws.welds) move as one. A method may carry values from one step to the next in
/// `ws` (leapfrog's previous acceleration); clear ws.accel_prev_valid when the state is
/// replaced by one that does not follow from the previous step.
class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual std::string name() const = 0;
  /// Order of accuracy of the method on smooth problems.
  virtual int order() const = 0;
  /// Largest omega h for which the method is stable on the undamped oscillator
  /// x'' = -omega^2 x (0 when no step is: explicit Euler).
  virtual Real stability_limit() const = 0;
  /// True when the method chooses its own steps (StepResult::h_next, rejections).
  virtual bool adaptive() const { return false; }
  /// True when the method holds the particles resting on rigid surfaces inside its step,
  /// their friction with them (LinearlyImplicit::hold_contacts): the colliders' response
  /// after the step then keeps its friction on the velocity only
  /// (Collider::set_friction_travel).
  virtual bool holds_contacts() const { return false; }
  virtual void prepare(const ClothModel&) {}
  /// Writes or reads what the method carries from one step to the next (a multistep
  /// method's history, an adaptive one's mode, an implicit one's warm start, contact
  /// holds and solver), for a checkpoint. A reader is given a method prepared for the same
  /// model, with `ws` already read (its welds lay out the solve's rows); it throws
  /// std::runtime_error where the bytes do not fit.
  virtual void archive_state(StateArchive&, const ClothModel&, const Workspace&) {}
  virtual StepResult step(const ClothModel& model, const ForceSet& forces, ClothState& state,
                          Real h_s, Workspace& ws) = 0;
};

/// Computes accelerations a = M^-1 F(x, v) into ws.accel_m_s2 (0 for pinned particles),
/// each welded group's the sum of its forces over the sum of its masses (ws.welds).
void compute_accelerations(const ClothModel& model, const ForceSet& forces, const Matrix3X& x,
                           const Matrix3X& v, Workspace& ws);

/// Settings some methods take.
struct IntegratorOptions {
  Real tolerance_m = 1e-6;  ///< adaptive methods: largest local position error per step, m
  /// implicit methods: conjugate gradients stop at |r| <= cg_tolerance |b| (dimensionless)
  Real cg_tolerance = 1e-3;
  /// implicit methods: the conjugate-gradient iterations a solve should need at most (one
  /// that needs more goes on to kCgHardCapFactor times this, counted; past that, the run
  /// stops)
  int cg_max_iterations = 200;
  /// implicit methods: CG's preconditioner (PcgSolver: multigrid, SSOR or block Jacobi)
  Preconditioner cg_preconditioner = Preconditioner::automatic;
  /// implicit methods, AMG: the hierarchy's numbers refreshed every this many solves
  int cg_amg_refresh = 1;
  /// SSOR relaxation factor, 0 < omega < 2 (1: symmetric Gauss-Seidel, measured best on
  /// the draped garments; 1.3-1.6 on a free-swinging sheet: scenes/README.md, cg_ssor_omega)
  Real cg_ssor_omega = 1.0;
  /// implicit methods: row chunks of the solve, each on its own thread, SSOR sweeping each
  /// chunk alone (PcgSolver); the same results on any thread count
  int cg_chunks = 2;
  /// implicit methods: where the model couples its panels (seams in the matrix) and CG
  /// runs in chunks, solve with the rows ordered by height, so that the chunks are bands
  /// across the panels (false: the model's own order, panel by panel)
  bool cg_order_by_height = true;
  /// implicit methods: the hinges' bending in the matrix (true), or acting explicitly at
  /// the step's start (false: an implicit-explicit step, the bending as in symplectic
  /// Euler, stable for h below 2 / bending_rate_bound(); the matrix loses the bend
  /// neighbours' blocks: 9 blocks a row instead of 13)
  bool implicit_bending = true;
};

/// Makes an integrator by name; throws std::invalid_argument listing the known names.
std::unique_ptr<Integrator> make_integrator(const std::string& name,
                                            const IntegratorOptions& options = {});

/// Names make_integrator() accepts, for tests, benchmarks and error messages.
std::vector<std::string> integrator_names();

/// Whether the method of this name solves a linear system each step (a LinearlyImplicit:
/// implicit_euler, implicit_midpoint, bdf2); false for an unknown name.
bool implicit_method(const std::string& name);

}  // namespace drape
