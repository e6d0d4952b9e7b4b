// Forces against finite differences of their energies.
#include <gtest/gtest.h>

#include <omp.h>

#include <random>

#include "sim/builder/cloth_builder.h"
#include "sim/forces/bend_force.h"
#include "sim/forces/gravity.h"
#include "sim/forces/spring_force.h"
#include "sim/forces/spring_kernel.h"
#include "sim/linalg/system_matrix.h"

namespace drape {
namespace {

Vec3 random_vec(std::mt19937& rng, Real scale) {
  std::uniform_real_distribution<Real> u(-scale, scale);
  return Vec3(u(rng), u(rng), u(rng));
}

// central difference of the energy with respect to xi: -dE/dxi, O(eps^2) accurate
Vec3 fd_force_on_i(const Vec3& xi, const Vec3& xj, Real rest, Real k, Real eps) {
  Vec3 f;
  for (int c = 0; c < 3; ++c) {
    Vec3 p = xi, m = xi;
    p[c] += eps;
    m[c] -= eps;
    f[c] = -(spring_energy(p, xj, rest, k) - spring_energy(m, xj, rest, k)) / (2 * eps);
  }
  return f;
}

TEST(SpringKernel, ForceIsMinusGradientOfEnergy) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 xi = random_vec(rng, 0.1), xj = random_vec(rng, 0.1);
    const Real rest = 0.02 + 0.1 * std::uniform_real_distribution<Real>(0, 1)(rng);
    const Real k = 1500;
    const Vec3 f = spring_force_on_i(xi, xj, Vec3::Zero(), Vec3::Zero(), rest, k, 0);
    const Vec3 fd = fd_force_on_i(xi, xj, rest, k, 1e-6);
    EXPECT_LT((f - fd).norm(), 1e-6 * (1 + f.norm())) << "trial " << trial;
  }
}

TEST(SpringKernel, HookeMagnitudeAndDirection) {
  // stretched 1 cm past a 10 cm rest length along x: tension k * 0.01 pulls i towards j
  const Vec3 f = spring_force_on_i(Vec3::Zero(), Vec3(0.11, 0, 0), Vec3::Zero(), Vec3::Zero(),
                                   0.10, 200, 0);
  EXPECT_NEAR(f.x(), 2.0, 1e-12);
  EXPECT_NEAR(f.y(), 0.0, 1e-15);
  EXPECT_NEAR(f.z(), 0.0, 1e-15);
}

// compression_ratio r: a link shortened by 1 cm pushes with r k 0.01; stretched, with k 0.01
// whatever r; its energy r k d^2 / 2 (its force the energy's gradient on both sides)
TEST(SpringKernel, ALinkShorterThanRestPushesWithTheCompressionRatioOfItsStiffness) {
  const Vec3 zero = Vec3::Zero();
  for (Real r : {1.0, 0.25, 0.01}) {
    const Vec3 pushed = spring_force_on_i(zero, Vec3(0.09, 0, 0), zero, zero, 0.10, 200, 0, r);
    EXPECT_NEAR(pushed.x(), -2.0 * r, 1e-12 * r) << r;
    const Vec3 pulled = spring_force_on_i(zero, Vec3(0.11, 0, 0), zero, zero, 0.10, 200, 0, r);
    EXPECT_NEAR(pulled.x(), 2.0, 1e-12) << r;
    EXPECT_NEAR(spring_energy(zero, Vec3(0.09, 0, 0), 0.10, 200, r), 0.5 * 200 * 1e-4 * r, 1e-15) << r;
    EXPECT_NEAR(spring_energy(zero, Vec3(0.11, 0, 0), 0.10, 200, r), 0.5 * 200 * 1e-4, 1e-15) << r;
    Mat3 kb, cb;
    spring_jacobian(zero, Vec3(0.09, 0, 0), 0.10, 200, 0, kb, cb, r);
    EXPECT_NEAR(kb(0, 0), 200 * r, 1e-12);  // the axial stiffness, the transverse clamped at 0
    EXPECT_EQ(kb(1, 1), 0);
  }
  // r = 1 is the linear spring to the bit
  const Vec3 xi(0.01, 0.02, -0.03), xj(0.05, -0.04, 0.02);
  EXPECT_EQ(spring_force_on_i(xi, xj, zero, zero, 0.2, 300, 0.1, 1.0), spring_force_on_i(xi, xj, zero, zero, 0.2, 300, 0.1));
}

TEST(SpringKernel, DashpotActsAlongTheLinkAndDissipates) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 xi = random_vec(rng, 0.1), xj = random_vec(rng, 0.1);
    const Vec3 vi = random_vec(rng, 1), vj = random_vec(rng, 1);
    const Real c = 0.3;
    // with zero stiffness only the dashpot remains: c ((vj - vi) . n) n
    const Vec3 f = spring_force_on_i(xi, xj, vi, vj, 0.05, 0, c);
    const Vec3 n = (xj - xi).normalized();
    const Vec3 expected = c * n.dot(vj - vi) * n;
    EXPECT_LT((f - expected).norm(), 1e-14);
    // power of the pair f_i . vi + f_j . vj = -c (n . vrel)^2 <= 0
    EXPECT_LE(f.dot(vi) - f.dot(vj), 1e-15);
  }
}

TEST(SpringKernel, CoincidentParticlesGiveZeroForce) {
  const Vec3 x(0.3, 0.2, 0.1);
  EXPECT_EQ(spring_force_on_i(x, x, Vec3::Zero(), Vec3::UnitX(), 0.1, 100, 1), Vec3::Zero());
}

// a small deformed grid: every particle's summed force against the total energy
TEST(SpringForce, SummedForcesMatchFiniteDifferencesOfFamilyEnergy) {
  SheetSpec s;
  s.count_u = 5;
  s.count_v = 4;
  s.width_m = 0.4;
  s.height_m = 0.3;
  ClothBuilder b;
  b.add_sheet(s);
  const ClothModel m = b.finalize();
  std::mt19937 rng(11);
  Matrix3X x = m.rest_position_m;
  for (Index p = 0; p < m.num_particles; ++p) x.col(p) += random_vec(rng, 0.02);
  const Matrix3X v = Matrix3X::Zero(3, m.num_particles);
  for (Index set = 0; set < static_cast<Index>(m.links.size()); ++set) {
    const SpringForce force(m, set, m.links[static_cast<size_t>(set)].family);
    Matrix3X f = Matrix3X::Zero(3, m.num_particles);
    force.add_force(m, x, v, f);
    const Real eps = 1e-6;
    for (Index p = 0; p < m.num_particles; ++p) {
      for (int c = 0; c < 3; ++c) {
        Matrix3X xp = x, xm = x;
        xp(c, p) += eps;
        xm(c, p) -= eps;
        const Real fd = -(force.potential_energy(m, xp) - force.potential_energy(m, xm)) / (2 * eps);
        EXPECT_NEAR(f(c, p), fd, 1e-5 * (1 + std::abs(fd))) << force.name() << " particle " << p;
      }
    }
  }
}

TEST(GravityForce, ForceIsMassTimesGAndMinusGradientOfEnergy) {
  SheetSpec s;
  s.count_u = 3;
  s.count_v = 3;
  s.fabric.density_kg_m2 = 0.2;
  ClothBuilder b;
  b.add_sheet(s);
  const ClothModel m = b.finalize();
  const Vec3 g(0, -9.81, 0);
  const GravityForce grav(g);
  Matrix3X f = Matrix3X::Zero(3, m.num_particles);
  grav.add_force(m, m.rest_position_m, m.rest_position_m, f);
  for (Index p = 0; p < m.num_particles; ++p) {
    EXPECT_NEAR((f.col(p) - m.mass_kg[p] * g).norm(), 0, 1e-15);
    Matrix3X xp = m.rest_position_m;
    xp(1, p) += 1e-3;
    const Real fd = -(grav.potential_energy(m, xp) - grav.potential_energy(m, m.rest_position_m)) / 1e-3;
    EXPECT_NEAR(f(1, p), fd, 1e-12);
  }
}

// springs and hinges of a grid large enough to run threaded (sim/core/gather.h): the
// forces and the Jacobian are the same bits on one thread (the serial scatter) and two
// (each target summing its contributions in the serial order)
TEST(SpringForce, ThreadedForcesAndJacobiansAreTheSerialBits) {
  SheetSpec s;
  s.count_u = s.count_v = 60;
  s.width_m = s.height_m = 0.59;
  ClothBuilder b;
  b.add_sheet(s);
  const ClothModel m = b.finalize();
  ASSERT_GE(2 * m.links[0].size(), kGatherParallelMin);
  std::mt19937 rng(3);
  Matrix3X x = m.rest_position_m, v(3, m.num_particles);
  for (Index p = 0; p < m.num_particles; ++p) {
    x.col(p) += random_vec(rng, 0.003);
    v.col(p) = random_vec(rng, 0.1);
  }
  ForceSet forces;
  add_spring_forces(m, forces);
  std::vector<Matrix3X> f;
  std::vector<std::vector<Real>> jac;
  const int saved = omp_get_max_threads();
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Matrix3X out = Matrix3X::Zero(3, m.num_particles);
    forces.compute(m, x, v, out);
    f.push_back(out);
    SystemMatrix a = SystemMatrix::for_model(m);
    forces.add_jacobians(m, x, v, 1e-4, 1e-2, a);
    std::vector<Real> values;
    for (Index k = 0; k < a.matrix.nonzero_blocks(); ++k)
      for (int e = 0; e < 9; ++e) values.push_back(a.matrix.block_data(k)[e]);
    jac.push_back(values);
  }
  omp_set_num_threads(saved);
  EXPECT_TRUE((f[0].array() == f[1].array()).all());
  EXPECT_GT(f[0].norm(), 0);
  EXPECT_TRUE(jac[0] == jac[1]);
}

}  // namespace
}  // namespace drape
