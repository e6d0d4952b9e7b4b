// Contact with the analytic sphere and plane: no penetration, Coulomb friction.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "sim/builder/cloth_builder.h"
#include "sim/core/diagnostics.h"
#include "sim/forces/gravity.h"
#include "sim/forces/spring_force.h"
#include "sim/simulator.h"
#include "tests/support/sim_models.h"

namespace drape {
namespace {

const Vec3 kG(0, -9.81, 0);

// a flat 0.6 m square sheet of count x count particles centred at `center`
std::unique_ptr<Simulator> flat_sheet(const Vec3& center, std::vector<std::unique_ptr<Collider>> colliders,
                                      const std::string& integrator = "leapfrog", Real step_s = 1e-4,
                                      Index count = 16, const Fabric& fabric = Fabric{0.15, 800, 800, 80, 1e-5, 1e-5, 0.005}) {
  SheetSpec s;
  s.width_m = 0.6;
  s.height_m = 0.6;
  s.count_u = count;
  s.count_v = count;
  s.center_m = center;
  s.rotation = rotation_from_degrees(Vec3(-90, 0, 0));
  s.fabric = fabric;
  ClothBuilder b;
  b.add_sheet(s);
  ClothModel m = b.finalize();
  ForceSet forces;
  add_spring_forces(m, forces);
  forces.add(std::make_unique<GravityForce>(kG));
  return std::make_unique<Simulator>(std::move(m), std::move(forces), std::move(colliders),
                                     make_integrator(integrator), step_s, DivergenceLimits{});
}

TEST(Contact, SheetOnPlaneNeverGoesBelowIt) {
  const Real offset = 0.002;
  std::vector<std::unique_ptr<Collider>> c;
  c.push_back(std::make_unique<PlaneCollider>(Vec3::Zero(), Vec3(0, 2, 0), offset, 0.5));
  auto sim = flat_sheet(Vec3(0, 0.05, 0), std::move(c));
  Real lowest = 1;
  // 1 s: falls 5 cm (0.1 s), lands, settles; check after every step
  for (int n = 0; n < 10000; ++n) {
    sim->advance(1);
    lowest = std::min(lowest, sim->state().x_m.row(1).minCoeff());
  }
  EXPECT_GE(lowest, offset - 1e-12);
  // it rests on the plane: every particle at the offset, nearly still, all in contact
  EXPECT_NEAR(sim->state().x_m.row(1).maxCoeff(), offset, 1e-4);
  EXPECT_EQ(sim->contacts_last_step(), sim->model().num_particles);
  EXPECT_LT(max_speed(sim->state().v_m_per_s), 1e-2);
}

TEST(Contact, SheetDroppedOnSphereEndsOutsideIt) {
  const Vec3 center(0, 0.5, 0);
  const Real r = 0.2, offset = 0.003;
  std::vector<std::unique_ptr<Collider>> c;
  c.push_back(std::make_unique<SphereCollider>(center, r, offset, 0.4));
  auto sim = flat_sheet(center + Vec3(0, r + 0.03, 0), std::move(c));
  Real closest = 1;
  for (int n = 0; n < 15000; ++n) {
    sim->advance(1);
    if (n % 100 == 0)
      closest = std::min(closest, (sim->state().x_m.colwise() - center).colwise().norm().minCoeff());
  }
  const Matrix3X& x = sim->state().x_m;
  const Real end_closest = (x.colwise() - center).colwise().norm().minCoeff();
  EXPECT_GE(end_closest, r);
  EXPECT_GE(closest, r);
  // the sheet lies on the sphere: particles rest on the shell at the offset, on its top
  EXPECT_GT(sim->contacts_last_step(), 10);
  EXPECT_NEAR(end_closest, r + offset, 1e-4);
  EXPECT_GT(x.row(1).maxCoeff(), center.y() + r);
  // and hangs over it: the corners have dropped below the sphere's top
  EXPECT_LT(x.row(1).minCoeff(), center.y() + r - 0.1);
}

// A frame-sized implicit step (1/24 s) onto the sphere: the impact steps strain the links
// far past 10 % when taken whole (the once-linearised step turns each link through a large
// angle, and particles that went deep into the sphere are pushed out after the step);
// retried as halves (Simulator::set_step_retry), no accepted step strains a link past the
// threshold unless it is the shortest allowed, and the sheet ends resting on the sphere.
TEST(Contact, FrameSizedImplicitStepsRetryTheImpactAsHalves) {
  const Vec3 center(0, 0.5, 0);
  const Real r = 0.2, offset = 0.003, h = 1.0 / 24;
  auto make = [&](Real retry) {
    std::vector<std::unique_ptr<Collider>> c;
    c.push_back(std::make_unique<SphereCollider>(center, r, offset, 0.4));
    // cotton-like: 5,500 N/m
    auto sim = flat_sheet(center + Vec3(0, r + 0.25, 0), std::move(c), "implicit_euler", h, 25,
                          Fabric{0.125, 5500, 5500, 20, 1e-5, 1e-5, 0.005});
    if (retry > 0) sim->set_step_retry(retry, 4);
    return sim;
  };
  // taken whole
  Real worst_whole = 0;
  auto whole = make(0);
  for (int n = 0; n < 48; ++n) {
    whole->advance(1);
    worst_whole = std::max(worst_whole, measure_stretch(whole->model(), whole->state().x_m).max_pct);
  }
  EXPECT_GT(worst_whole, 20.0);  // measured: 200 %
  // retried
  auto sim = make(0.1);
  Real worst = 0;
  for (int n = 0; n < 48; ++n) {
    sim->advance(1);
    worst = std::max(worst, measure_stretch(sim->model(), sim->state().x_m).max_pct);
  }
  // measured: 10 of the 48 steps retried, the worst stretch 8.4 %
  EXPECT_GT(sim->rejected_steps(), 0);
  EXPECT_LT(sim->rejected_steps(), 30);  // the impact only, not every step
  EXPECT_LT(worst, 10.0 + 1e-9);
  EXPECT_NEAR(sim->state().t_s, 2.0, 1e-9);
  const Matrix3X& x = sim->state().x_m;
  const Real closest = (x.colwise() - center).colwise().norm().minCoeff();
  EXPECT_GE(closest, r);
  EXPECT_NEAR(closest, r + offset, 1e-3);
  EXPECT_LT(x.row(1).minCoeff(), center.y() + r - 0.1);  // hanging over it
}

// one free particle of 1 g at x
ClothModel one_particle(const Vec3& x) {
  ClothModel m = test::free_particles(1, 0.001);
  m.rest_position_m.col(0) = x;
  return m;
}

// A collider that moves particle 0 by push_m x (h / h0)^power along +y after every step
// of length h: power 0, a push that does not shrink with the step (a particle pressed
// into a body by its neighbours every step); power 1, one that does (a particle carried
// into it by the step's motion)
class PushingCollider final : public Collider {
 public:
  PushingCollider(Real push_m, Real h0_s, Real power) : push_m_(push_m), h0_s_(h0_s), power_(power) {}
  std::string name() const override { return "pushing"; }
  void set_step(Real t_start_s, Real t_end_s) override { h_s_ = t_end_s - t_start_s; }
  Index resolve(const ClothModel&, const Matrix3X&, Matrix3X& x, Matrix3X&, Contacts&) const override {
    x(1, 0) += push_m_ * std::pow(h_s_ / h0_s_, power_);
    return 0;
  }

 private:
  Real push_m_, h0_s_, power_, h_s_ = 0;
};

// The retry for a deep push (more than half the shortest stretch link, 2 cm on this 4 cm
// sheet): a push that halves with the step is retried until it is under the limit (3 cm:
// the step, 1 retry; 12 cm -> 6 -> 3 -> 1.5 cm: the step, its halves and quarters, 7
// retries a step), one that does not is retried once and its halves kept (halving four
// times deep would cost 15 retries and 16 solves a step and push as far)
TEST(Contact, ADeepPushIsRetriedOnlyWhileHalvingTheStepShrinksIt) {
  const Real h = 1.0 / 240;
  for (const auto& [power, push_m, retries] : {std::tuple{1.0, 0.03, 1}, std::tuple{1.0, 0.12, 7}, std::tuple{0.0, 0.03, 1}}) {
    std::vector<std::unique_ptr<Collider>> c;
    c.push_back(std::make_unique<PushingCollider>(push_m, h, power));
    auto sim = flat_sheet(Vec3(0, 1, 0), std::move(c), "implicit_euler", h, 16,
                          Fabric{0.125, 5500, 5500, 20, 1e-5, 1e-5, 0.005});
    sim->set_step_retry(0.1, 4);
    sim->advance(10);
    EXPECT_EQ(sim->rejected_steps(), 10 * retries) << "power " << power << ", push " << push_m << " m";
    EXPECT_NEAR(sim->state().t_s, 10 * h, 1e-12);
  }
}

TEST(Contact, CoulombFrictionStopsASlidingParticleAtTheAnalyticDistance) {
  // a particle sliding at v0 on a plane decelerates at mu g: it stops after v0^2 / (2 mu g)
  ClothModel m = one_particle(Vec3::Zero());
  ForceSet forces;
  forces.add(std::make_unique<GravityForce>(kG));
  const Real mu = 0.5, v0 = 1.0, h = 1e-4;
  std::vector<std::unique_ptr<Collider>> c;
  c.push_back(std::make_unique<PlaneCollider>(Vec3::Zero(), Vec3::UnitY(), 0.0, mu));
  Simulator sim(std::move(m), std::move(forces), std::move(c), make_integrator("leapfrog"), h,
                DivergenceLimits{});
  sim.mutable_state().v_m_per_s.col(0) = Vec3(v0, 0, 0);
  sim.advance(4000);  // 0.4 s; it stops after v0 / (mu g) = 0.204 s
  const Real expected = v0 * v0 / (2 * mu * 9.81);
  EXPECT_NEAR(sim.state().x_m(0, 0), expected, 2 * v0 * h + 1e-3 * expected);
  EXPECT_EQ(sim.state().v_m_per_s(0, 0), 0.0);
  EXPECT_NEAR(sim.state().x_m(1, 0), 0.0, 1e-12);
}

// Implicit Euler holds a resting particle on the surface inside its solve, with friction
// as an implicit dashpot: on a 20 degree slope with mu = 0.2 a particle slides down at
// a = g (sin 20 - mu cos 20) = 1.511 m/s^2 at the plane's offset; with mu = 0.5
// (> tan 20 = 0.364) it stays, creeping at under the stick speed
TEST(Contact, ImplicitEulerSlidesAndSticksOnASlopeAsCoulombSays) {
  for (const Real mu : {0.2, 0.5}) {
    const Real theta = 20 * M_PI / 180, offset = 0.003, h = 0.002;
    const Vec3 n(-std::sin(theta), std::cos(theta), 0), down_slope(-std::cos(theta), -std::sin(theta), 0);
    ClothModel m = one_particle(offset * n);
    ForceSet forces;
    forces.add(std::make_unique<GravityForce>(kG));
    std::vector<std::unique_ptr<Collider>> c;
    c.push_back(std::make_unique<PlaneCollider>(Vec3::Zero(), n, offset, mu));
    Simulator sim(std::move(m), std::move(forces), std::move(c), make_integrator("implicit_euler"), h,
                  DivergenceLimits{});
    sim.advance(250);  // 0.5 s
    const Vec3 x = sim.state().x_m.col(0);
    const Real along = (x - offset * n).dot(down_slope), t = 0.5;
    EXPECT_NEAR(x.dot(n), offset, 1e-6 * offset) << "mu " << mu;  // on the offset, never inside
    if (mu < std::tan(theta)) {
      const Real a = 9.81 * (std::sin(theta) - mu * std::cos(theta));
      EXPECT_NEAR(along, 0.5 * a * t * t, 0.02 * 0.5 * a * t * t) << "mu " << mu;
      EXPECT_NEAR(sim.state().v_m_per_s.col(0).dot(down_slope), a * t, 0.02 * a * t);
    } else {
      EXPECT_GE(along, 0);
      EXPECT_LT(along, 1e-3 * t);  // LinearlyImplicit::kStickSpeed
    }
  }
}

// The explicit methods' friction is the contact response after the step, and it shortens
// the step's travel as it does the speed: on a 20 degree slope with mu = 0.5 (> tan 20)
// a particle put on the plane's offset stays exactly where it was (without the travel it
// crept by g sin 20 h^2 a step under symplectic Euler, half that under leapfrog, explicit
// Euler and RK4: 0.17 and 0.084 mm in 0.5 s at h = 0.1 ms, checked); with mu = 0.2 it
// slides at a = g (sin 20 - mu cos 20) = 1.511 m/s^2, its speed exactly a t (each
// step adds g h and friction takes mu g cos 20 h), its travel a t^2 / 2 within two
// steps' worth (2 a h t: explicit Euler's position lags its speed by a step)
TEST(Contact, ExplicitFrictionHoldsAParticleOnASlopeWithoutCreepAndSlidesItAsCoulombSays) {
  const Real theta = 20 * M_PI / 180, offset = 0.003, h = 1e-4, t = 0.5;
  const Vec3 n(-std::sin(theta), std::cos(theta), 0), down_slope(-std::cos(theta), -std::sin(theta), 0);
  for (const std::string method : {"leapfrog", "symplectic_euler", "explicit_euler", "rk4"})
    for (const Real mu : {0.2, 0.5}) {
      ForceSet forces;
      forces.add(std::make_unique<GravityForce>(kG));
      std::vector<std::unique_ptr<Collider>> c;
      c.push_back(std::make_unique<PlaneCollider>(Vec3::Zero(), n, offset, mu));
      Simulator sim(one_particle(offset * n), std::move(forces), std::move(c), make_integrator(method), h,
                    DivergenceLimits{});
      EXPECT_TRUE(sim.colliders()[0]->friction_travel()) << method;
      sim.advance(std::llround(t / h));
      const Vec3 x = sim.state().x_m.col(0), v = sim.state().v_m_per_s.col(0);
      const Real along = (x - offset * n).dot(down_slope);
      EXPECT_NEAR(x.dot(n), offset, 1e-12) << method << " mu " << mu;
      if (mu > std::tan(theta)) {
        EXPECT_LT((x - offset * n).norm(), 1e-15) << method;
        EXPECT_EQ(v.norm(), 0.0) << method;
      } else {
        const Real a = 9.81 * (std::sin(theta) - mu * std::cos(theta));
        EXPECT_NEAR(v.dot(down_slope), a * t, 1e-9 * a * t) << method;
        EXPECT_NEAR(along, 0.5 * a * t * t, 2 * a * h * t) << method;
      }
    }
}

// A collider's friction scale (a garment's assembly stage: 0 by default) multiplies its
// coefficient: at 0 the particle slides down the 20 degree slope at g sin 20, at 2 x 0.2
// it sticks as mu = 0.4 (> tan 20) does; the implicit methods' held contacts see it too
TEST(Contact, TheFrictionScaleMultipliesTheCoefficient) {
  const Real theta = 20 * M_PI / 180, offset = 0.003, h = 1e-4, t = 0.5;
  const Vec3 n(-std::sin(theta), std::cos(theta), 0), down_slope(-std::cos(theta), -std::sin(theta), 0);
  for (const std::string method : {"leapfrog", "implicit_euler"})
    for (const Real scale : {0.0, 2.0}) {
      ForceSet forces;
      forces.add(std::make_unique<GravityForce>(kG));
      std::vector<std::unique_ptr<Collider>> c;
      c.push_back(std::make_unique<PlaneCollider>(Vec3::Zero(), n, offset, 0.2));
      Simulator sim(one_particle(offset * n), std::move(forces), std::move(c), make_integrator(method), h,
                    DivergenceLimits{});
      sim.colliders()[0]->set_friction_scale(scale);
      EXPECT_EQ(sim.colliders()[0]->friction_scale(), scale);
      sim.advance(std::llround(t / h));
      const Real speed = sim.state().v_m_per_s.col(0).dot(down_slope);
      if (scale == 0)
        EXPECT_NEAR(speed, 9.81 * std::sin(theta) * t, 1e-6 * t) << method;
      else
        EXPECT_LT(std::abs(speed), 1e-3) << method;  // implicit: under LinearlyImplicit::kStickSpeed
    }
}

// The implicit methods hold resting particles inside their solve, the friction with them
// (above): the colliders' response after their steps keeps its friction on the velocity
TEST(Contact, TheImplicitMethodsLeaveTheFrictionTravelToTheirSolve) {
  for (const std::string& method : integrator_names()) {
    std::vector<std::unique_ptr<Collider>> c;
    c.push_back(std::make_unique<PlaneCollider>(Vec3::Zero(), Vec3::UnitY(), 0.003, 0.5));
    const Simulator sim(one_particle(Vec3(0, 0.01, 0)), ForceSet{}, std::move(c), make_integrator(method), 1e-4,
                        DivergenceLimits{});
    EXPECT_EQ(sim.colliders()[0]->friction_travel(), !implicit_method(method)) << method;
  }
}

// the plane's offset is 3 mm: a particle at 2 mm is pushed out and touches; at 3.2 mm it
// is near (within Contacts::kNearFraction = 10 % beyond the offset: normal reported,
// left where it is); at 3.4 mm it is neither
TEST(Contact, ParticlesJustOutsideTheOffsetAreReportedNearAndLeftAlone) {
  ClothModel m = one_particle(Vec3::Zero());
  m.num_particles = 3;
  m.mass_kg = VectorX::Constant(3, 0.001);
  m.inv_mass_per_kg = VectorX::Constant(3, 1000);
  m.area_m2 = VectorX::Constant(3, 0.01);
  m.pinned = {0, 0, 0};
  Matrix3X x(3, 3);
  x << 0, 0.1, 0.2, 0.002, 0.0032, 0.0034, 0, 0, 0;
  const Matrix3X before = x;
  Matrix3X v = Matrix3X::Zero(3, 3);
  Contacts c;
  c.resize(3);
  const PlaneCollider plane(Vec3::Zero(), Vec3::UnitY(), 0.003, 0.4);
  EXPECT_EQ(plane.resolve(m, x, x, v, c), 1);
  EXPECT_EQ(c.in_contact, (std::vector<std::uint8_t>{1, 0, 0}));
  EXPECT_DOUBLE_EQ(x(1, 0), 0.003);
  EXPECT_EQ(c.normal.col(0), Vec3::UnitY());
  EXPECT_EQ(c.normal.col(1), Vec3::UnitY());
  EXPECT_EQ(c.friction[1], 0.4);
  EXPECT_EQ(x.col(1), before.col(1));
  EXPECT_EQ(c.normal.col(2), Vec3::Zero());
  EXPECT_EQ(c.count(), 2);
}

TEST(Contact, RespondRemovesOnlyInwardNormalVelocity) {
  // leaving the surface is untouched; arriving loses its normal part and mu |vn| of slip
  Vec3 x(0, -0.01, 0), v(0.3, 0.2, 0);
  respond_to_contact(Vec3::UnitY(), 0.01, 0.5, x, v, Vec3::Zero());
  EXPECT_NEAR(x.y(), 0, 1e-15);
  EXPECT_EQ(v, Vec3(0.3, 0.2, 0));
  v = Vec3(0.3, -0.2, 0);
  respond_to_contact(Vec3::UnitY(), 0, 0.5, x, v, Vec3::Zero());
  EXPECT_NEAR(v.x(), 0.2, 1e-15);
  EXPECT_EQ(v.y(), 0);
  // the step's travel shrinks by the fraction the tangential speed lost (a third here),
  // its normal part untouched; stopped (mu |vn| over the speed), none is left
  x = Vec3(0, 0, 0);
  v = Vec3(0.3, -0.2, 0);
  respond_to_contact(Vec3::UnitY(), 0, 0.5, x, v, Vec3(0.03, -0.02, 0.0));
  EXPECT_NEAR(x.x(), -0.01, 1e-15);
  EXPECT_EQ(x.y(), 0);
  x = Vec3(0, 0, 0);
  v = Vec3(0.1, -0.2, 0.1);
  respond_to_contact(Vec3::UnitY(), 0, 0.8, x, v, Vec3(0.01, -0.02, 0.01));
  EXPECT_EQ(v, Vec3::Zero());
  EXPECT_NEAR(x.x(), -0.01, 1e-15);
  EXPECT_NEAR(x.z(), -0.01, 1e-15);
}

}  // namespace
}  // namespace drape
