// The integrator matrix: every method against free fall, its convergence order on the
// damped oscillator, and its energy behaviour on the undamped one.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <map>

#include "sim/forces/gravity.h"
#include "sim/forces/spring_force.h"
#include "sim/integrators/integrator.h"
#include "sim/integrators/merson.h"
#include "sim/simulator.h"
#include "tests/support/sim_models.h"

namespace drape {
namespace {

// which method must pass what: order, exact free fall, energy behaviour
struct Expectation {
  int order;
  // exact: to round-off; first_order: off by g h t / 2; bdf2: its implicit-Euler first
  // step's error g h^2 / 2, grown to 3 g h^2 / 4 by the recurrence and then kept
  enum { exact, first_order, bdf2_start } free_fall;
  // grows: unstable; bounded: oscillates without drift; decays: slowly, under 1 %;
  // damped: by implicit Euler's factor 1 / (1 + (omega h)^2) per step; conserved: exactly;
  // bdf2_root: by |zeta|^2 per step, zeta BDF2's principal root
  enum { grows, bounded, decays, damped, conserved, bdf2_root } energy;
};
const std::map<std::string, Expectation> kTable = {
    {"explicit_euler", {1, Expectation::first_order, Expectation::grows}},
    {"symplectic_euler", {1, Expectation::first_order, Expectation::bounded}},
    {"leapfrog", {2, Expectation::exact, Expectation::bounded}},
    {"rk4", {4, Expectation::exact, Expectation::decays}},
    // run here with an infinite tolerance (every step accepted) so that its formula is
    // what is measured
    {"merson", {4, Expectation::exact, Expectation::decays}},
    {"implicit_euler", {1, Expectation::first_order, Expectation::damped}},
    {"implicit_midpoint", {2, Expectation::exact, Expectation::conserved}},
    {"bdf2", {2, Expectation::bdf2_start, Expectation::bdf2_root}},
    // with every step accepted it never leaves Merson's formula
    {"merson_stiff", {4, Expectation::exact, Expectation::decays}},
};

// every step accepted (Merson), every linear solve to round-off (implicit methods), so
// that the formula is what is measured
IntegratorOptions exact_options() {
  IntegratorOptions o;
  o.tolerance_m = std::numeric_limits<Real>::infinity();
  o.cg_tolerance = 1e-13;
  return o;
}

ClothModel oscillator(Real m, Real k, Real c) { return test::spring_pair(m, k, c, 0.1); }

// x of the free particle after t_end, started 2 cm past rest at rest
Real run(Integrator& integ, const ClothModel& model, Real h, Real t_end, Real* energy = nullptr) {
  ForceSet forces;
  add_spring_forces(model, forces);
  integ.prepare(model);
  Workspace ws;
  ws.resize(2);
  ClothState s;
  s.x_m = Matrix3X::Zero(3, 2);
  s.x_m(0, 1) = 0.12;
  s.v_m_per_s = Matrix3X::Zero(3, 2);
  const auto steps = std::llround(t_end / h);
  for (long long n = 0; n < steps; ++n) integ.step(model, forces, s, h, ws);
  EXPECT_EQ(s.x_m.col(0), Vec3::Zero()) << integ.name() << ": the pinned particle moved";
  if (energy) {
    const Real stretch = s.x_m(0, 1) - 0.1, k = model.links[0].stiffness_N_per_m[0];
    *energy = 0.5 * model.mass_kg[1] * s.v_m_per_s.col(1).squaredNorm() + 0.5 * k * stretch * stretch;
  }
  return s.x_m(0, 1);
}

TEST(IntegratorMatrix, TheTableCoversEveryRegisteredMethod) {
  for (const std::string& name : integrator_names()) EXPECT_EQ(kTable.count(name), 1u) << name;
  EXPECT_EQ(kTable.size(), integrator_names().size());
}

TEST(IntegratorMatrix, FreeFall) {
  for (const std::string& name : integrator_names()) {
    const auto integ = make_integrator(name, exact_options());
    ClothModel m = oscillator(0.01, 0, 0);
    m.links.clear();
    m.pinned = {0, 0};
    m.inv_mass_per_kg = VectorX::Constant(2, 100);
    ForceSet forces;
    forces.add(std::make_unique<GravityForce>(Vec3(0, -9.81, 0)));
    Workspace ws;
    ws.resize(2);
    ClothState s;
    s.x_m = Matrix3X::Zero(3, 2);
    s.v_m_per_s = Matrix3X::Zero(3, 2);
    s.v_m_per_s(0, 1) = 1.5;
    integ->prepare(m);
    for (int n = 0; n < 1000; ++n) integ->step(m, forces, s, 1e-3, ws);
    const Real t = 1.0, y_exact = -0.5 * 9.81 * t * t;
    const Real err = std::abs(s.x_m(1, 1) - y_exact);
    switch (kTable.at(name).free_fall) {
      case Expectation::exact: EXPECT_LT(err, 1e-10) << name; break;
      case Expectation::first_order: EXPECT_NEAR(err, 0.5 * 9.81 * 1e-3 * t, 1e-6) << name; break;
      case Expectation::bdf2_start: EXPECT_NEAR(err, 0.75 * 9.81 * 1e-6, 1e-10) << name; break;
    }
    EXPECT_NEAR(s.x_m(0, 1), 1.5 * t, 1e-10) << name;
  }
}

TEST(IntegratorMatrix, ConvergenceOrderOnTheDampedOscillator) {
  // m x'' = -k (x - L) - c x', zeta = 0.1; exact solution at t = 1 s
  const Real m = 0.01, k = 4, omega = std::sqrt(k / m), c = 0.2 * std::sqrt(k * m);
  const Real zeta = c / (2 * std::sqrt(k * m)), wd = omega * std::sqrt(1 - zeta * zeta);
  const Real exact = 0.1 + 0.02 * std::exp(-zeta * omega) * (std::cos(wd) + zeta * omega / wd * std::sin(wd));
  const ClothModel model = oscillator(m, k, c);
  for (const std::string& name : integrator_names()) {
    const auto integ = make_integrator(name, exact_options());
    const int order = kTable.at(name).order;
    // steps small enough for the asymptotic regime, large enough to stay above round-off
    const Real h0 = order >= 4 ? 1e-2 : 2e-3;
    Real err[3];
    for (int r = 0; r < 3; ++r) err[r] = std::abs(run(*integ, model, h0 / std::pow(2.0, r), 1.0) - exact);
    EXPECT_NEAR(std::log2(err[1] / err[2]), order, 0.2) << name << ": errors " << err[0] << " " << err[1] << " " << err[2];
  }
}

TEST(IntegratorMatrix, EnergyOnTheUndampedOscillator) {
  const Real m = 0.01, k = 4, e0 = 0.5 * k * 0.02 * 0.02;
  const ClothModel model = oscillator(m, k, 0);
  for (const std::string& name : integrator_names()) {
    const auto integ = make_integrator(name, exact_options());
    Real e = 0;
    run(*integ, model, 5e-3, 100.0, &e);  // ~320 periods at omega h = 0.1
    switch (kTable.at(name).energy) {
      case Expectation::grows: EXPECT_GT(e, 2 * e0) << name; break;
      // a symplectic method's energy error oscillates without drift, with an amplitude
      // of order (omega h)^order: 0.1 for symplectic Euler, 0.01 for leapfrog
      case Expectation::bounded: EXPECT_NEAR(e / e0, 1.0, std::pow(0.1, kTable.at(name).order)) << name; break;
      case Expectation::decays: EXPECT_LT(e, e0) << name; EXPECT_GT(e, 0.99 * e0) << name; break;
      case Expectation::damped: {
        // after 20,000 steps nothing is left to measure; after 1,000 steps at
        // omega h = 0.1 the energy has fallen by a factor 1.01^1000
        run(*integ, model, 5e-3, 5.0, &e);
        const Real expected_log = -1000 * std::log1p(0.01);
        EXPECT_NEAR(std::log(e / e0), expected_log, 1e-6 * std::abs(expected_log)) << name;
        break;
      }
      case Expectation::conserved: EXPECT_NEAR(e / e0, 1.0, 1e-9) << name; break;
      case Expectation::bdf2_root: {
        // on x' = i omega x: (3/2 - z) zeta^2 - 2 zeta + 1/2 = 0, z = i omega h; the
        // principal root zeta = (2 + sqrt(1 + 2z)) / (3 - 2z)
        const std::complex<Real> z(0, 0.1);
        const Real zeta = std::abs((2.0 + std::sqrt(1.0 + 2.0 * z)) / (3.0 - 2.0 * z));
        const Real expected_log = 2 * 20000 * std::log(zeta);
        EXPECT_NEAR(std::log(e / e0), expected_log, 0.05 * std::abs(expected_log)) << name;
        // 320 periods at 63 steps each: BDF2 keeps 37 % of the energy, implicit Euler
        // exp(-199) of it
        EXPECT_GT(e, 0.3 * e0) << name;
        break;
      }
    }
  }
}

TEST(Merson, StepControlKeepsTheErrorUnderToleranceAndAdaptsTheStep) {
  // the same oscillator with 100x the stiffness: the step must shrink (within one run: below)
  const Real m = 0.01, tol = 1e-7;
  ClothModel model = oscillator(m, 4, 0);
  ForceSet forces;
  add_spring_forces(model, forces);
  Simulator soft(ClothModel(model), std::move(forces), {}, make_integrator("merson", {tol}), 1e-3,
                 DivergenceLimits{});
  soft.mutable_state().x_m(0, 1) = 0.12;
  soft.advance_to(1.0);
  const std::int64_t soft_steps = soft.step_count();
  model.links[0].stiffness_N_per_m[0] = 400;
  ForceSet stiff_forces;
  add_spring_forces(model, stiff_forces);
  Simulator stiff(std::move(model), std::move(stiff_forces), {}, make_integrator("merson", {tol}), 1e-3,
                  DivergenceLimits{});
  stiff.mutable_state().x_m(0, 1) = 0.12;
  stiff.advance_to(1.0);
  // omega is 10x larger: with a fourth-order error the step shrinks by about 10^(5/4)...
  EXPECT_GT(stiff.step_count(), 4 * soft_steps);
  EXPECT_NEAR(stiff.state().t_s, 1.0, 1e-12);
  // ...and the result stays accurate: after 1 s the error against the exact cosine is at
  // most the sum of the accepted steps' local errors (the oscillator does not amplify them)
  const Real exact = 0.1 + 0.02 * std::cos(std::sqrt(400 / m) * 1.0);
  EXPECT_NEAR(stiff.state().x_m(0, 1), exact, Real(stiff.step_count()) * tol);
  // each accepted step's estimate is under the tolerance: a direct step check
  Workspace ws;
  ws.resize(2);
  ClothState s = stiff.state();
  ForceSet f2;
  add_spring_forces(stiff.model(), f2);
  const auto merson = make_integrator("merson", {tol});
  const StepResult big = merson->step(stiff.model(), f2, s, 1e-2, ws);
  EXPECT_FALSE(big.accepted);
  EXPECT_EQ(s.x_m, stiff.state().x_m) << "a rejected step changed the state";
  EXPECT_NEAR(big.h_next_s, 5e-3, 1e-15);
  const StepResult tiny = merson->step(stiff.model(), f2, s, 1e-5, ws);
  EXPECT_TRUE(tiny.accepted);
  EXPECT_LT(tiny.error_estimate, tol / 64);
  EXPECT_NEAR(tiny.h_next_s, 2e-5, 1e-18);
}

TEST(IntegratorMatrix, StabilityLimitsAtTheEdge) {
  // omega = 20 rad/s: stable at 0.5x the method's limit, caught (growing) at 2x
  const Real m = 0.01, k = 4, omega = 20;
  const ClothModel model = oscillator(m, k, 0);
  for (const std::string& name : integrator_names()) {
    const auto integ = make_integrator(name, exact_options());
    const Real limit = integ->stability_limit();
    if (limit <= 0) continue;
    if (!std::isfinite(limit)) {
      // stable at any step: at omega h = 10 (five times past any explicit method's
      // limit) the energy never grows
      Real e = 0;
      run(*integ, model, 10.0 / omega, 20.0, &e);
      EXPECT_LE(e, (1 + 1e-9) * 0.5 * k * 0.02 * 0.02) << name;
      continue;
    }
    Real e_ok = 0, e_bad = 0;
    run(*integ, model, 0.5 * limit / omega, 20.0, &e_ok);
    run(*integ, model, 2.0 * limit / omega, 20.0, &e_bad);
    EXPECT_LT(e_ok, 2 * 0.5 * k * 0.02 * 0.02) << name;
    EXPECT_TRUE(!std::isfinite(e_bad) || e_bad > 1e6) << name << ": " << e_bad;
  }
}

}  // namespace
}  // namespace drape

namespace drape {
namespace {

TEST(MersonStiff, FirstOrderChebyshevFormulaFromMersonsStages) {
  const MersonStiff m(1e-6);
  EXPECT_NEAR(m.chebyshev_weights().sum(), 1.0, 1e-12);  // first order: sum c_i = 1
  // undamped T5 reaches 2 s^2 = 50; the damping 0.05 costs a few percent
  EXPECT_GT(m.chebyshev_interval(), 45);
  EXPECT_LT(m.chebyshev_interval(), 50);
  EXPECT_NEAR(MersonStiff(1e-6, 0).chebyshev_interval(), 50, 0.02);
}

TEST(MersonStiff, EstimatesOmegaHFromTheStages) {
  // undamped oscillator, omega = 20 rad/s: v = omega h at any phase
  const ClothModel model = test::spring_pair(0.01, 4, 0, 0.1);
  ForceSet forces;
  add_spring_forces(model, forces);
  Workspace ws;
  ws.resize(2);
  MersonStiff m(std::numeric_limits<Real>::infinity());
  ClothState s;
  s.x_m = Matrix3X::Zero(3, 2);
  s.x_m(0, 1) = 0.12;
  s.v_m_per_s = Matrix3X::Zero(3, 2);
  for (int n = 0; n < 40; ++n) {
    m.step(model, forces, s, 0.01, ws);
    EXPECT_NEAR(m.last_stiffness_estimate(), 0.2, 0.01) << "step " << n;
  }
}

// overdamped particle on a stiff spring: rates 100 /s and 99,900 /s, exact solution
// x - L = A e^(l1 t) + B e^(l2 t)
TEST(MersonStiff, TakesFarFewerStepsOnADampedStiffProblemAtTheSameAccuracy) {
  const Real m = 0.01, k = 1e5, c = 1000, tol = 1e-5;
  const Real disc = std::sqrt(c * c - 4 * m * k);
  const Real l1 = (-c + disc) / (2 * m), l2 = (-c - disc) / (2 * m);
  const Real x0 = 0.02;  // displaced, at rest
  const Real a = x0 * l2 / (l2 - l1), b = -x0 * l1 / (l2 - l1);
  const Real t_end = 0.05;
  const Real exact = 0.1 + a * std::exp(l1 * t_end) + b * std::exp(l2 * t_end);
  std::int64_t evaluations[2];
  int run = 0;
  for (const char* name : {"merson", "merson_stiff"}) {
    ForceSet forces;
    const ClothModel model = test::spring_pair(m, k, c, 0.1);
    add_spring_forces(model, forces);
    Simulator sim(ClothModel(model), std::move(forces), {}, make_integrator(name, {tol}), 1e-4, DivergenceLimits{});
    sim.mutable_state().x_m(0, 1) = 0.1 + x0;
    sim.advance_to(t_end);
    EXPECT_NEAR(sim.state().x_m(0, 1), exact, 10 * tol) << name;
    evaluations[run++] = 5 * (sim.step_count() + sim.rejected_steps());
    if (auto* s = dynamic_cast<const MersonStiff*>(&sim.integrator())) {
      EXPECT_GT(s->chebyshev_steps(), 0);
    }
  }
  EXPECT_LT(3 * evaluations[1], evaluations[0]) << evaluations[0] << " vs " << evaluations[1];
  std::printf("force evaluations: merson %lld, merson_stiff %lld\n", static_cast<long long>(evaluations[0]),
              static_cast<long long>(evaluations[1]));
}

}  // namespace
}  // namespace drape

namespace drape {
namespace {

// a particle on a soft spring (k) that meets a stiff wall spring (100 k) for x < 0: the
// stiffness changes twice per period, so the step must shrink and grow again
class SoftAndStiff final : public Force {
 public:
  std::string name() const override { return "soft_and_stiff"; }
  void add_force(const ClothModel&, const Matrix3X& x, const Matrix3X&, Matrix3X& f) const override {
    const Real y = x(0, 0);
    f(0, 0) += -4 * (y - 0.01) - (y < 0 ? 400 * y : 0);
  }
  Real potential_energy(const ClothModel&, const Matrix3X& x) const override {
    const Real y = x(0, 0);
    return 2 * (y - 0.01) * (y - 0.01) + (y < 0 ? 200 * y * y : 0);
  }
  void add_jacobian(const ClothModel&, const Matrix3X&, const Matrix3X&, Real, Real, SystemMatrix&) const override {}
};

TEST(Merson, AdaptsTheStepUpAndDownAsTheStiffnessChangesWithinOneRun) {
  for (const std::string name : {"merson", "merson_stiff"}) {
    const ClothModel model = test::free_particles(1, 0.01);
    ForceSet forces;
    forces.add(std::make_unique<SoftAndStiff>());
    const Real tol = 1e-8;
    const auto integ = make_integrator(name, {tol});
    Workspace ws;
    ws.resize(1);
    ClothState s;
    s.x_m = Matrix3X::Zero(3, 1);
    s.x_m(0, 0) = 0.03;  // 2 cm past the soft rest point: swings 1 cm into the wall
    s.v_m_per_s = Matrix3X::Zero(3, 1);
    Real h = 1e-3, h_in_wall = 1, h_outside = 0;
    int rejected = 0;
    while (s.t_s < 1.0) {
      const bool in_wall = s.x_m(0, 0) < 0;
      const StepResult r = integ->step(model, forces, s, h, ws);
      if (!r.accepted) {
        ++rejected;
      } else {
        EXPECT_LE(r.error_estimate, tol) << name;
        (in_wall ? h_in_wall : h_outside) = in_wall ? std::min(h_in_wall, h) : std::max(h_outside, h);
      }
      h = r.h_next_s;
    }
    // omega is 10x higher in the wall: the steps there are several times shorter
    EXPECT_GT(h_outside, 3 * h_in_wall) << name << ": " << h_outside << " vs " << h_in_wall;
    EXPECT_GT(rejected, 0) << name;
    // energy is conserved by the exact motion: the accepted local errors keep it close
    const Real e = 0.5 * 0.01 * s.v_m_per_s(0, 0) * s.v_m_per_s(0, 0) + forces.potential_energy(model, s.x_m);
    EXPECT_NEAR(e, 2 * 0.02 * 0.02, 0.02 * 2 * 0.02 * 0.02) << name;
  }
}

}  // namespace
}  // namespace drape

namespace drape {
namespace {

// N free particles in a line between two pinned ones, joined by undamped springs along
// x: mode j moves particle i by A sin(i j pi / (N + 1)) cos(omega_j t), with
// omega_j = 2 sqrt(k / m) sin(j pi / (2 (N + 1))), as long as no link inverts
struct Chain {
  static constexpr int n = 8;
  static constexpr Real m = 0.01, k = 4, rest = 0.1, amplitude = 0.003;
  static constexpr int mode = 3;
  ClothModel model;
  Chain() {
    model = test::free_particles(n + 2, m);
    for (int i : {0, n + 1}) {
      model.pinned[i] = 1;
      model.inv_mass_per_kg[i] = 0;
    }
    LinkSet s{"stretch", {}, {}, {}, {}, {}, {}, {}};
    for (int i = 0; i <= n; ++i) {
      model.rest_position_m(0, i + 1) = rest * (i + 1);
      s.i.push_back(i);
      s.j.push_back(i + 1);
      s.rest_length_m.push_back(rest);
      s.stiffness_N_per_m.push_back(k);
      s.damping_N_s_per_m.push_back(0);
      s.axis.push_back(0);
    }
    model.links.push_back(s);
  }
  Real omega() const { return 2 * std::sqrt(k / m) * std::sin(mode * M_PI / (2 * (n + 1))); }
  Real shape(int i) const { return amplitude * std::sin(i * mode * M_PI / (n + 1)); }
  ClothState start() const {
    ClothState s;
    s.x_m = model.rest_position_m;
    for (int i = 1; i <= n; ++i) s.x_m(0, i) += shape(i);
    s.v_m_per_s = Matrix3X::Zero(3, n + 2);
    return s;
  }
  Real energy(const ClothState& s) const {
    Real e = 0;
    for (int i = 0; i < n + 2; ++i) e += 0.5 * m * s.v_m_per_s.col(i).squaredNorm();
    for (int i = 0; i <= n; ++i) {
      const Real d = s.x_m(0, i + 1) - s.x_m(0, i) - rest;
      e += 0.5 * k * d * d;
    }
    return e;
  }
};

// largest deviation from the analytic mode after t_end
Real chain_error(Integrator& integ, const Chain& c, Real h, Real t_end) {
  ForceSet forces;
  add_spring_forces(c.model, forces);
  integ.prepare(c.model);
  Workspace ws;
  ws.resize(c.n + 2);
  ClothState s = c.start();
  const auto steps = std::llround(t_end / h);
  for (long long q = 0; q < steps; ++q) integ.step(c.model, forces, s, h, ws);
  Real err = 0;
  for (int i = 1; i <= c.n; ++i) {
    const Real exact = c.model.rest_position_m(0, i) + c.shape(i) * std::cos(c.omega() * Real(steps) * h);
    err = std::max(err, std::abs(s.x_m(0, i) - exact));
  }
  return err;
}

TEST(IntegratorMatrix, UndampedSpringChainAgainstItsNormalMode) {
  const Chain c;
  for (const std::string& name : integrator_names()) {
    if (name == "explicit_euler") continue;  // grows without bound: see the energy test
    const auto integ = make_integrator(name, exact_options());
    const int order = kTable.at(name).order;
    // omega_3 = 26 rad/s, the highest mode 39 rad/s: steps from omega_max h = 0.08 down
    const Real h0 = order >= 4 ? 8e-3 : 2e-3;
    Real err[2];
    for (int r = 0; r < 2; ++r) err[r] = chain_error(*integ, c, h0 / std::pow(2.0, r), 1.0);
    EXPECT_NEAR(std::log2(err[0] / err[1]), order, 0.25) << name << ": " << err[0] << " " << err[1];
    EXPECT_LT(err[1], (order == 1 ? 0.1 : 0.01) * c.amplitude) << name;
  }
}

TEST(IntegratorMatrix, LeapfrogEnergyOnTheChainStaysBoundedOver1e5Steps) {
  const Chain c;
  ForceSet forces;
  add_spring_forces(c.model, forces);
  Workspace ws;
  ws.resize(c.n + 2);
  const Real e0 = c.energy(c.start());
  for (const std::string name : {"leapfrog", "explicit_euler"}) {
    const auto integ = make_integrator(name);
    ClothState s = c.start();
    Real worst = 0;
    for (int q = 0; q < 100000; ++q) {
      integ->step(c.model, forces, s, 2e-3, ws);  // omega_max h = 0.08
      if (q % 100 == 0) worst = std::max(worst, std::abs(c.energy(s) / e0 - 1));
    }
    if (name == std::string("leapfrog"))
      EXPECT_LT(worst, 0.01) << "drift over 1e5 steps";  // (omega h)^2 / 4 order, no growth
    else
      EXPECT_GT(c.energy(s), 10 * e0) << name;
  }
}

}  // namespace
}  // namespace drape
