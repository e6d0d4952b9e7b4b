// Repulsion between non-neighbouring particles: the hash search against brute force,
// forces against the energy, and two sheets pushed apart to the minimum distance.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "sim/builder/cloth_builder.h"
#include "sim/forces/repulsion.h"
#include "sim/forces/spring_force.h"
#include "sim/simulator.h"

namespace drape {
namespace {

ClothModel two_sheets(Real gap_m) {
  ClothBuilder b;
  for (int k = 0; k < 2; ++k) {
    SheetSpec s;
    s.count_u = 9;
    s.count_v = 7;
    s.width_m = 0.16;
    s.height_m = 0.12;
    s.center_m = Vec3(0, 0, k * gap_m);
    b.add_sheet(s);
  }
  return b.finalize();
}

TEST(Repulsion, ExcludesOnlyNearGridNeighboursOfTheSamePanel) {
  const ClothModel m = two_sheets(0.01);
  const RepulsionForce r(m, 0.005, 100);
  EXPECT_TRUE(r.excluded(0, 1));
  EXPECT_TRUE(r.excluded(0, 2 + 9 * 2));   // (2, 2): within two rows and columns
  EXPECT_FALSE(r.excluded(0, 3));          // (3, 0)
  EXPECT_FALSE(r.excluded(0, 9 * 3));      // (0, 3)
  EXPECT_FALSE(r.excluded(0, 63));         // the other sheet's (0, 0)
}

TEST(Repulsion, HashSearchFindsExactlyTheBruteForcePairs) {
  // a sheet crumpled at random into a small ball, plus the second sheet
  ClothModel m = two_sheets(0.004);
  std::mt19937 rng(3);
  std::uniform_real_distribution<Real> u(-0.02, 0.02);
  Matrix3X x = m.rest_position_m;
  for (Index p = 0; p < m.num_particles; ++p) x.col(p) = Vec3(u(rng), u(rng), u(rng));
  const Real d = 0.006;
  const RepulsionForce r(m, d, 100);
  std::set<std::pair<Index, Index>> found, brute;
  r.for_each_pair(m, x, [&](Index i, Index j, Real) { EXPECT_TRUE(found.insert({i, j}).second); });
  for (Index i = 0; i < m.num_particles; ++i)
    for (Index j = i + 1; j < m.num_particles; ++j)
      if (!r.excluded(i, j) && (x.col(j) - x.col(i)).norm() < d) brute.insert({i, j});
  EXPECT_EQ(found, brute);
  EXPECT_GT(brute.size(), 50u);
}

TEST(Repulsion, ForceIsMinusTheGradientOfTheEnergy) {
  const ClothModel m = two_sheets(0.003);
  std::mt19937 rng(9);
  std::uniform_real_distribution<Real> u(-0.001, 0.001);
  Matrix3X x = m.rest_position_m;
  for (Index p = 0; p < m.num_particles; ++p) x.col(p) += Vec3(u(rng), u(rng), u(rng));
  const RepulsionForce r(m, 0.005, 200);
  Matrix3X f = Matrix3X::Zero(3, m.num_particles);
  r.add_force(m, x, x, f);
  EXPECT_GT(f.norm(), 0);
  for (Index p = 0; p < m.num_particles; p += 7)
    for (int c = 0; c < 3; ++c) {
      Matrix3X xp = x, xm = x;
      xp(c, p) += 1e-7;
      xm(c, p) -= 1e-7;
      const Real fd = -(r.potential_energy(m, xp) - r.potential_energy(m, xm)) / 2e-7;
      EXPECT_NEAR(f(c, p), fd, 1e-6 + 1e-5 * std::abs(fd)) << p << " " << c;
    }
}

TEST(Repulsion, TwoSheetsCloserThanTheDistanceArePushedApartToIt) {
  ClothModel m = two_sheets(0.002);
  const Real d = 0.005;
  ForceSet forces;
  add_spring_forces(m, forces);
  forces.add(std::make_unique<RepulsionForce>(m, d, 50.0));
  const Real step = 0.5 * stable_step_bound(m);
  Simulator sim(std::move(m), std::move(forces), {}, make_integrator("leapfrog"), step, DivergenceLimits{});
  for (int k = 0; k < 200 && sim.state().x_m.row(2).maxCoeff() - sim.state().x_m.row(2).minCoeff() < d; ++k)
    sim.advance(100);
  const Matrix3X& x = sim.state().x_m;
  // every particle of the top sheet is now at least d above the bottom one
  Real closest = 1;
  for (Index i = 0; i < 63; ++i)
    for (Index j = 63; j < 126; ++j) closest = std::min(closest, (x.col(j) - x.col(i)).norm());
  EXPECT_GE(closest, d * 0.999);
}

}  // namespace
}  // namespace drape
