// Stretch metrics, the stable step bound and divergence detection.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/builder/cloth_builder.h"
#include "sim/forces/spring_force.h"
#include "sim/simulator.h"
#include "tests/support/sim_models.h"

namespace drape {
namespace {

// particle 0 pinned, particle 1 on a spring of stiffness k along x
ClothModel pair(Real m, Real k) { return test::spring_pair(m, k, 0, 0.1); }

TEST(Diagnostics, StretchMetricsOfAUniformlyStretchedSheet) {
  SheetSpec s;
  s.count_u = 5;
  s.count_v = 4;
  ClothBuilder b;
  b.add_sheet(s);
  const ClothModel m = b.finalize();
  // stretch 3 % along x (weft) and 1 % along y (warp)
  Matrix3X x = m.rest_position_m;
  x.row(0) *= 1.03;
  x.row(1) *= 1.01;
  const StretchMetrics st = measure_stretch(m, x);
  EXPECT_NEAR(st.max_pct, 3.0, 1e-9);
  EXPECT_NEAR(st.max_weft_pct, 3.0, 1e-9);
  EXPECT_NEAR(st.max_warp_pct, 1.0, 1e-9);
  const Real n_weft = 4 * 4, n_warp = 5 * 3;
  EXPECT_NEAR(st.mean_pct, (3.0 * n_weft + 1.0 * n_warp) / (n_weft + n_warp), 1e-9);
  // compression counts as no stretch
  EXPECT_EQ(measure_stretch(m, 0.9 * m.rest_position_m).max_pct, 0.0);
}

TEST(Diagnostics, StableStepBoundIsGershgorinOfTheLinks) {
  // one free particle on one spring: omega^2 = k/m exactly; the bound uses 2 k / m
  const Real m = 0.01, k = 100;
  EXPECT_NEAR(stable_step_bound(pair(m, k)), 2 / std::sqrt(2 * k / m), 1e-15);
}

Simulator pair_simulator(Real h) {
  ClothModel model = pair(0.01, 100);
  ForceSet forces;
  forces.add(std::make_unique<SpringForce>(model, 0, "stretch"));
  Simulator sim(std::move(model), std::move(forces), {}, make_integrator("leapfrog"), h,
                DivergenceLimits{});
  sim.mutable_state().x_m(0, 1) = 0.101;
  return sim;
}

TEST(Diagnostics, LeapfrogAtTheBoundStaysStableAndPastTheLimitDiverges) {
  // omega = 100 rad/s: leapfrog is stable for h < 2 / omega = 0.02 s
  Simulator ok = pair_simulator(stable_step_bound(pair(0.01, 100)));
  ok.advance(20000);
  EXPECT_LT(std::abs(ok.state().x_m(0, 1) - 0.1), 0.0011);
  Simulator bad = pair_simulator(0.0205);
  try {
    bad.advance(100000);
    FAIL() << "no divergence detected";
  } catch (const DivergenceError& e) {
    const std::string msg = e.what();
    EXPECT_GT(e.step, 0);
    EXPECT_NEAR(e.t_s, e.step * 0.0205, 1e-9);
    EXPECT_NEAR(e.h_stable_s, 2 / std::sqrt(2 * 100 / 0.01), 1e-12);
    EXPECT_NE(msg.find("step " + std::to_string(e.step)), std::string::npos) << msg;
    EXPECT_NE(msg.find("would be stable"), std::string::npos) << msg;
  }
}

TEST(Diagnostics, StrainBeyondTheLimitStopsTheRun) {
  Simulator sim = pair_simulator(1e-3);
  sim.mutable_state().x_m(0, 1) = 0.25;  // 150 % strain, past the default 100 % limit
  EXPECT_THROW(sim.measure_and_check(), DivergenceError);
  sim.mutable_state().x_m(0, 1) = 0.15;  // 50 %
  EXPECT_NO_THROW(sim.measure_and_check());
}

}  // namespace
}  // namespace drape
