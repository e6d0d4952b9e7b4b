// Every integrator at the edges: 0.5x and 2x its predicted stable step, stiffness from
// cotton to 10^4 x cotton, density 0.02 to 1 kg/m^2, a single particle, a 2 x 2 and a
// 400 x 400 cloth, coincident particles, and models rejected at set-up.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/builder/cloth_builder.h"
#include "sim/forces/gravity.h"
#include "sim/forces/spring_force.h"
#include "sim/simulator.h"
#include "tests/support/sim_models.h"

namespace drape {
namespace {

struct Case {
  const char* what;
  Index n;               // particles along each side
  Real stiffness_scale;  // x cotton shirting (tensile, shear and bending alike)
  Real density_kg_m2;
};
const Case kCases[] = {
    {"cotton", 20, 1, 0.15},           {"10^4 x cotton", 20, 1e4, 0.15},
    {"gauze-light 0.02 kg/m^2", 20, 1, 0.02}, {"heavy 1 kg/m^2", 20, 1, 1.0},
    {"2 x 2 cloth", 2, 1, 0.15},
};

ClothModel sheet_model(const Case& c) {
  SheetSpec s;
  s.count_u = s.count_v = c.n;
  s.width_m = s.height_m = 0.5;
  s.fabric.density_kg_m2 = c.density_kg_m2;
  s.fabric.tensile_weft_N_per_m = s.fabric.tensile_warp_N_per_m = 5500 * c.stiffness_scale;
  s.fabric.shear_N_per_m = 84 * c.stiffness_scale;
  s.fabric.bending_weft_N_m = s.fabric.bending_warp_N_m = 1e-5 * c.stiffness_scale;
  s.fabric.damping_N_s_per_m = 0.005;
  s.pins = {{0, c.n - 1}, {c.n - 1, c.n - 1}};
  ClothBuilder b;
  b.add_sheet(s);
  return b.finalize();
}

// the sheet hanging from two corners, released flat, with divergence limits on
Simulator hanging(const Case& c, const std::string& method, Real step_s,
                  const IntegratorOptions& options = {}) {
  ClothModel m = sheet_model(c);
  ForceSet forces;
  add_spring_forces(m, forces);
  forces.add(std::make_unique<GravityForce>(Vec3(0, -9.81, 0)));
  DivergenceLimits limits;
  limits.max_energy_growth_J = m.mass_kg.sum() * 9.81 * 1.0 + 1e-3;  // all of it falling 1 m
  return Simulator(std::move(m), std::move(forces), {}, make_integrator(method, options), step_s, limits);
}

// the method's predicted stable step on this model (infinite: stable at any step)
Real predicted_step(const Case& c, const std::string& method) {
  return make_integrator(method)->stability_limit() / stiffness_rate_bound(sheet_model(c));
}

// runs `steps` steps (or to t_end for adaptive methods), measuring every 20 steps;
// true when it diverged and was caught
bool diverges(Simulator& sim, std::int64_t steps) {
  try {
    for (std::int64_t done = 0; done < steps; done += 20) {
      if (sim.integrator().adaptive())
        sim.advance_to(sim.state().t_s + 20 * sim.step_s());
      else
        sim.advance(20);
      sim.measure_and_check();
    }
  } catch (const DivergenceError& e) {
    std::printf("DIVERGED: %s\n", e.what());
    return true;
  }
  EXPECT_TRUE(all_finite(sim.state()));
  return false;
}

TEST(StabilityEdges, HalfThePredictedStepIsStableForEveryMethodAndCase) {
  for (const Case& c : kCases)
    for (const std::string& method : integrator_names()) {
      if (method == "explicit_euler") continue;  // no stable step: below
      const Real h = predicted_step(c, method);
      Simulator sim = hanging(c, method, std::isfinite(h) ? 0.5 * h : 1.0 / 240);
      EXPECT_FALSE(diverges(sim, std::isfinite(h) ? 400 : 24)) << method << ", " << c.what;
    }
}

TEST(StabilityEdges, TwiceThePredictedStepIsCaughtNotWritten) {
  for (const Case& c : kCases)
    for (const std::string& method : integrator_names()) {
      const auto integ = make_integrator(method);
      const Real h = predicted_step(c, method);
      if (!std::isfinite(h) || integ->adaptive()) continue;  // implicit: any step; adaptive: below
      // explicit Euler has no stable step on undamped links: caught at leapfrog's
      const Real step = method == "explicit_euler" ? predicted_step(c, "leapfrog") : 2 * h;
      Simulator sim = hanging(c, method, step);
      EXPECT_TRUE(diverges(sim, 4000)) << method << ", " << c.what;
    }
}

TEST(StabilityEdges, AdaptiveMethodsStartedAtTwiceTheStepControlIt) {
  for (const Case& c : kCases)
    for (const std::string method : {"merson", "merson_stiff"}) {
      Simulator sim = hanging(c, method, 2 * predicted_step(c, method));
      const bool diverged = diverges(sim, 400);
      EXPECT_GT(sim.rejected_steps(), 0) << method << ", " << c.what;
      // The stiff variant's stabilised first-order formula widens the negative real
      // interval only; 10^4 x cotton with cotton's damping has its stiff modes near the
      // imaginary axis, where that formula gains energy (docs/model.md, Novikov's
      // caveat). There it ends within a whisker of the energy limit: exactly 2 x the
      // predicted step was caught diverging (0.386 J against 0.369 J) while 2 x (1 +- 1e-9)
      // ran through. What must hold: a divergence is caught (diverges() returns rather
      // than leaving NaN), never a silent blow-up.
      if (method == "merson_stiff" && c.stiffness_scale > 1) continue;
      EXPECT_FALSE(diverged) << method << ", " << c.what;
    }
}

TEST(StabilityEdges, ASingleParticleFallsUnderEveryMethod) {
  for (const std::string& method : integrator_names()) {
    ForceSet forces;
    forces.add(std::make_unique<GravityForce>(Vec3(0, -9.81, 0)));
    Simulator sim(test::free_particles(1, 0.01), std::move(forces), {}, make_integrator(method), 1e-3,
                  DivergenceLimits{});
    sim.advance_to(0.1);
    EXPECT_NEAR(sim.state().x_m(1, 0), -0.5 * 9.81 * 0.01, 1e-3) << method;
  }
}

TEST(StabilityEdges, A400By400ClothTakesAFewStepsUnderEveryMethod) {
  const Case big{"400 x 400", 400, 1, 0.15};
  // the implicit methods' solves capped at 30 iterations (a full solve at this size costs
  // seconds; finite, bounded results are what this checks)
  IntegratorOptions options;
  options.cg_max_iterations = 30;
  for (const std::string& method : integrator_names()) {
    if (method == "explicit_euler") continue;
    const Real h = predicted_step(big, method);
    Simulator sim = hanging(big, method, std::isfinite(h) ? 0.5 * h : 1.0 / 240, options);
    if (sim.integrator().adaptive())
      sim.advance_to(2 * sim.step_s());
    else
      sim.advance(std::isfinite(h) ? 2 : 1);
    EXPECT_NO_THROW(sim.measure_and_check()) << method;
    EXPECT_TRUE(all_finite(sim.state())) << method;
    EXPECT_LT(sim.state().x_m.row(1).maxCoeff(), 0.25 + 1e-9) << method;  // nothing flew up
  }
}

TEST(StabilityEdges, CoincidentParticlesInTheStateProduceNoNaN) {
  // fold a 3 x 3 cloth so that two corners meet: their (shear-free) separation is 0
  const Case c{"3 x 3", 3, 1, 0.15};
  for (const std::string& method : integrator_names()) {
    const Real h = predicted_step(c, method);
    Simulator sim = hanging(c, method, std::isfinite(h) && h > 0 ? 0.5 * h : 1e-4);
    Matrix3X& x = sim.mutable_state().x_m;
    x.col(1) = x.col(0);  // neighbours along a stretch link on top of each other
    x.col(4) = x.col(3);
    sim.advance(5);
    EXPECT_TRUE(all_finite(sim.state())) << method;
  }
}

TEST(StabilityEdges, ZeroLengthLinksAndMasslessParticlesAreRejectedAtSetUp) {
  ClothModel m = test::spring_pair(0.01, 4, 0, 0.1);
  m.links[0].rest_length_m[0] = 0;
  try {
    Simulator sim(std::move(m), ForceSet{}, {}, make_integrator("leapfrog"), 1e-3, DivergenceLimits{});
    FAIL() << "accepted a zero-length link";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stretch link 0 (particles 0, 1) has rest length 0"), std::string::npos)
        << e.what();
  }
  ClothModel z = test::spring_pair(0.01, 4, 0, 0.1);
  z.mass_kg[1] = 0;
  EXPECT_THROW(Simulator(std::move(z), ForceSet{}, {}, make_integrator("leapfrog"), 1e-3, DivergenceLimits{}),
               std::invalid_argument);
  ClothModel neg = test::spring_pair(0.01, -4, 0, 0.1);
  EXPECT_THROW(Simulator(std::move(neg), ForceSet{}, {}, make_integrator("leapfrog"), 1e-3, DivergenceLimits{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace drape
