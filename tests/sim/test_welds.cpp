// Welded particles: the groups' bookkeeping, and a welded pair moving exactly as the one
// particle it stands for, under every integrator.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/core/welds.h"
#include "sim/forces/gravity.h"
#include "sim/forces/spring_force.h"
#include "sim/simulator.h"
#include "tests/support/sim_models.h"

namespace drape {
namespace {

TEST(Welds, GroupsJoinUnderTheirLowestParticle) {
  Welds w;
  w.resize(6);
  EXPECT_TRUE(w.empty());
  const std::uint64_t v0 = w.version();
  EXPECT_TRUE(w.join(4, 1));
  EXPECT_TRUE(w.join(5, 4));
  EXPECT_FALSE(w.join(1, 5));  // one group already
  EXPECT_TRUE(w.join(3, 2));
  w.finish();
  EXPECT_NE(w.version(), v0);
  EXPECT_EQ(w.groups(), 2);
  EXPECT_EQ(w.merged(), 3);  // 5 welded particles in 2 groups
  for (Index p : {1, 4, 5}) EXPECT_EQ(w.root(p), 1);
  for (Index p : {2, 3}) EXPECT_EQ(w.root(p), 2);
  EXPECT_EQ(w.root(0), 0);
  const std::vector<Index> members(w.members().begin() + w.first(0), w.members().begin() + w.first(1));
  EXPECT_EQ(members, (std::vector<Index>{1, 4, 5}));
  // nothing new: the version stays
  const std::uint64_t v1 = w.version();
  w.finish();
  EXPECT_EQ(w.version(), v1);
}

TEST(Welds, SnapKeepsMomentumAndShareSumsTheForces) {
  Welds w;
  w.resize(3);
  w.join(0, 2);
  w.finish();
  VectorX m(3);
  m << 1.0, 5.0, 3.0;
  Matrix3X x(3, 3), v(3, 3);
  x << 0, 9, 4, 1, 9, 5, 2, 9, 6;
  v << 1, 7, -3, 0, 7, 2, 0, 7, 1;
  const Vec3 p = m[0] * v.col(0) + m[2] * v.col(2), c = m[0] * x.col(0) + m[2] * x.col(2);
  w.snap(m, x, v);
  EXPECT_EQ(x.col(0), x.col(2));
  EXPECT_EQ(v.col(0), v.col(2));
  EXPECT_TRUE(((m[0] + m[2]) * v.col(0) - p).norm() < 1e-14);  // momentum
  EXPECT_TRUE(((m[0] + m[2]) * x.col(0) - c).norm() < 1e-14);  // centre of mass
  EXPECT_EQ(x.col(1), Vec3(9, 9, 9));                          // not welded: untouched
  Matrix3X f(3, 3), a(3, 3);
  f << 4, 1, 0, 0, 1, 8, 0, 1, 0;
  a = f * m.cwiseInverse().asDiagonal();
  w.share(m, f, a);
  EXPECT_TRUE((a.col(0) - Vec3(1, 2, 0)).norm() < 1e-15);  // (4 + 0, 0 + 8) / (1 + 3)
  EXPECT_EQ(a.col(0), a.col(2));
  EXPECT_EQ(a.col(1), f.col(1) / 5.0);
}

// W: particles 1 (m1) and 3 (m3) each on a spring to a pin (0 and 2), welded; B: one
// particle of mass m1 + m3 on both springs. Gravity and the springs' dashpots on, the
// motion off the springs' line (nonlinear): the welded pair must follow B's particle.
constexpr Real kM1 = 0.01, kM3 = 0.02, kK1 = 30, kK2 = 50, kC = 0.01;

ClothModel two_springs(bool welded) {
  ClothModel m = test::free_particles(welded ? 4 : 3, 1);
  const Index far_pin = 2, second = welded ? 3 : 1;
  m.mass_kg[1] = welded ? kM1 : kM1 + kM3;
  if (welded) m.mass_kg[3] = kM3;
  for (Index p : {Index(0), far_pin}) {
    m.pinned[static_cast<std::size_t>(p)] = 1;
    m.mass_kg[p] = 1;
  }
  for (Index p = 0; p < m.num_particles; ++p) m.inv_mass_per_kg[p] = m.pinned[static_cast<std::size_t>(p)] ? 0 : 1 / m.mass_kg[p];
  m.rest_position_m.col(1) = Vec3(0.1, 0, 0);
  m.rest_position_m.col(far_pin) = Vec3(0.2, 0, 0);
  m.rest_position_m.col(second) = Vec3(0.1, 0, 0);
  m.links.push_back(LinkSet{"stretch", {0, far_pin}, {1, second}, {0.1, 0.1}, {kK1, kK2}, {kC, kC}, {0, 0}, {}});
  return m;
}

std::unique_ptr<Simulator> two_spring_sim(bool welded, const std::string& method, bool gravity, Real h) {
  ClothModel model = two_springs(welded);
  ForceSet forces;
  add_spring_forces(model, forces);
  if (gravity) forces.add(std::make_unique<GravityForce>(Vec3(0, -9.81, 0)));
  IntegratorOptions o;
  o.tolerance_m = std::numeric_limits<Real>::infinity();  // Merson: every step accepted
  o.cg_tolerance = 1e-13;
  return std::make_unique<Simulator>(std::move(model), std::move(forces), std::vector<std::unique_ptr<Collider>>{},
                                     make_integrator(method, o), h, DivergenceLimits{});
}

TEST(Welds, AWeldedPairMovesAsTheOneParticleItStandsFor) {
  const Vec3 x1(0.12, 0.01, 0), v1(0.1, 0, 0.05), x3(0.11, 0, 0), v3(-0.3, 0.2, 0);
  const Vec3 x0 = (kM1 * x1 + kM3 * x3) / (kM1 + kM3), v0 = (kM1 * v1 + kM3 * v3) / (kM1 + kM3);
  for (const std::string& method : integrator_names()) {
    auto w = two_spring_sim(true, method, true, 1e-3), b = two_spring_sim(false, method, true, 1e-3);
    w->mutable_state().x_m.col(1) = x1;
    w->mutable_state().v_m_per_s.col(1) = v1;
    w->mutable_state().x_m.col(3) = x3;
    w->mutable_state().v_m_per_s.col(3) = v3;
    EXPECT_EQ(w->weld({{3, 1}}), 1) << method;
    EXPECT_EQ(w->weld({{1, 3}}), 0) << method;  // welded already
    // joined at the centre of mass with the pair's momentum
    EXPECT_LT((w->state().x_m.col(1) - x0).norm(), 1e-15) << method;
    EXPECT_LT((w->state().v_m_per_s.col(3) - v0).norm(), 1e-15) << method;
    b->mutable_state().x_m.col(1) = x0;
    b->mutable_state().v_m_per_s.col(1) = v0;
    w->advance(300);
    b->advance(300);
    const Vec3 xb = b->state().x_m.col(1), vb = b->state().v_m_per_s.col(1);
    EXPECT_GT((xb - x0).norm(), 0.01) << method;  // it went somewhere
    // to round-off: the welded pair's forces are summed in another order (measured at
    // most 3e-16 m and 1.1e-14 m/s, BDF2, whose CG stops at 1e-13)
    for (Index p : {1, 3}) {
      EXPECT_LT((w->state().x_m.col(p) - xb).norm(), 1e-13) << method << " particle " << p;
      EXPECT_LT((w->state().v_m_per_s.col(p) - vb).norm(), 1e-11) << method << " particle " << p;
    }
    EXPECT_EQ(w->state().x_m.col(1), w->state().x_m.col(3)) << method;  // one particle, bit for bit
  }
}

// along the springs' line, without gravity: the analytic damped oscillator of mass
// m1 + m3, stiffness k1 + k2 and the two dashpots 2 c, started 1 cm out at rest (RK4 at
// omega h = 0.01 measured within 1.8e-11 m of it over the 0.5 s)
TEST(Welds, AWeldedPairOscillatesWithTheSummedMassAndStiffness) {
  auto w = two_spring_sim(true, "rk4", false, 2e-4);
  w->mutable_state().x_m.col(1) = Vec3(0.11, 0, 0);
  w->mutable_state().x_m.col(3) = Vec3(0.11, 0, 0);
  w->weld({{1, 3}});
  const Real m = kM1 + kM3, k = kK1 + kK2, c = 2 * kC;
  const Real zeta = c / (2 * std::sqrt(k * m)), wn = std::sqrt(k / m), wd = wn * std::sqrt(1 - zeta * zeta);
  for (int frame = 1; frame <= 10; ++frame) {
    w->advance(250);
    const Real t = w->state().t_s;
    const Real expected = 0.01 * std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta * wn / wd * std::sin(wd * t));
    EXPECT_NEAR(w->state().x_m(0, 1) - 0.1, expected, 1e-9) << "t = " << t;
  }
}

TEST(Welds, APinnedOrMissingParticleCannotBeWelded) {
  auto w = two_spring_sim(true, "leapfrog", false, 1e-3);
  try {
    w->weld({{1, 2}});
    ADD_FAILURE() << "a pinned particle was welded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("particle 2 is pinned"), std::string::npos) << e.what();
  }
  try {
    w->weld({{1, 4}});
    ADD_FAILURE() << "a particle out of range was welded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("particle 4 is not one of the 4 particles"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(w->welds().empty());
}

}  // namespace
}  // namespace drape
