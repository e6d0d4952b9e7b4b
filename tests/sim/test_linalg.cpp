// The implicit methods' linear algebra: the block CSR matrix, conjugate gradients, and
// every force's Jacobian against finite differences of its force.
#include <gtest/gtest.h>

#include "sim/forces/seam_force.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <omp.h>
#include <cstring>
#include <limits>
#include <random>

#include "sim/builder/cloth_builder.h"
#include "sim/forces/air_drag.h"
#include "sim/forces/bend_force.h"
#include "sim/forces/gravity.h"
#include "sim/forces/repulsion.h"
#include "sim/forces/spring_force.h"
#include "sim/linalg/block_kernels.h"
#include "sim/linalg/pcg.h"
#include "sim/linalg/system_matrix.h"
#include "sim/simulator.h"

namespace drape {
namespace {

using Dense = Eigen::MatrixXd;

ClothModel sheet(Index nu, Index nv, Real size_m = 0.5, Real damping_N_s_per_m = 0) {
  SheetSpec s;
  s.fabric.damping_N_s_per_m = damping_N_s_per_m;
  s.count_u = nu;
  s.count_v = nv;
  s.width_m = s.height_m = size_m;
  ClothBuilder b;
  b.add_sheet(s);
  return b.finalize();
}

// -df/dx (or -df/dv) of `forces` at (x, v) by central differences, 3N x 3N
Dense fd_jacobian(const ClothModel& m, const ForceSet& forces, const Matrix3X& x, const Matrix3X& v,
                  bool wrt_v, Real eps) {
  const Index n = m.num_particles;
  Dense out(3 * n, 3 * n);
  Matrix3X f_plus(3, n), f_minus(3, n);
  for (Index c = 0; c < 3 * n; ++c) {
    Matrix3X xp = x, xm = x, vp = v, vm = v;
    (wrt_v ? vp : xp)(c % 3, c / 3) += eps;
    (wrt_v ? vm : xm)(c % 3, c / 3) -= eps;
    forces.compute(m, xp, vp, f_plus);
    forces.compute(m, xm, vm, f_minus);
    f_plus -= f_minus;
    out.col(c) = -Eigen::Map<const VectorX>(f_plus.data(), 3 * n) / (2 * eps);
  }
  return out;
}

Dense assembled(const ClothModel& m, const ForceSet& forces, const Matrix3X& x, const Matrix3X& v,
                Real alpha, Real beta) {
  SystemMatrix sys = SystemMatrix::for_model(m);
  forces.add_jacobians(m, x, v, alpha, beta, sys);
  return sys.matrix.to_dense();
}

Real min_eigenvalue(const Dense& a) {
  return Eigen::SelfAdjointEigenSolver<Dense>(0.5 * (a + a.transpose())).eigenvalues().minCoeff();
}

TEST(BlockCsr, PatternOfThe12NeighbourSheetAndProductAgainstDense) {
  const ClothModel m = sheet(5, 5);
  const SystemMatrix sys = SystemMatrix::for_model(m);
  // the middle particle (2, 2) meets its 8 ring neighbours, 4 bend neighbours and itself
  EXPECT_EQ(sys.matrix.row_start(13) - sys.matrix.row_start(12), 13);
  // the corner (0, 0): itself, 3 ring neighbours, 2 bend neighbours
  EXPECT_EQ(sys.matrix.row_start(1) - sys.matrix.row_start(0), 6);
  EXPECT_EQ(sys.matrix.find(0, 2), sys.matrix.row_start(0) + 2);  // columns 0, 1, 2, 5, 6, 10
  EXPECT_EQ(sys.matrix.find(0, 3), -1);
  BlockCsr a = sys.matrix;
  std::mt19937 rng(7);
  std::uniform_real_distribution<Real> u(-1, 1);
  for (Index s = 0; s < a.nonzero_blocks(); ++s)
    for (int e = 0; e < 9; ++e) a.block(s).data()[e] = u(rng);
  Matrix3X x(3, m.num_particles), y(3, m.num_particles);
  for (Index c = 0; c < x.size(); ++c) x.data()[c] = u(rng);
  a.multiply(x, y);
  const VectorX expect = a.to_dense() * Eigen::Map<const VectorX>(x.data(), x.size());
  EXPECT_LT((Eigen::Map<const VectorX>(y.data(), y.size()) - expect).norm(), 1e-12 * expect.norm());
}

TEST(BlockCsr, RejectsOutOfRangePairsByAbort) {
  EXPECT_DEATH(BlockCsr(3, {{0, 3}}), "DRAPE_CHECK");
}

TEST(Jacobians, SpringsAndHingesOfAStretchedFlatSheetMatchFiniteDifferences) {
  // stretched 1 % in its plane and turned: the springs' transverse terms are positive
  // (exact), the threads straight (the hinge form is exact there)
  const ClothModel m = sheet(5, 4, 0.5, 0.02);
  ForceSet forces;
  add_spring_forces(m, forces);
  const Eigen::Matrix3d r = rotation_from_degrees(Vec3(20, -35, 10));
  const Matrix3X x = r * (1.01 * m.rest_position_m);
  const Matrix3X v = Matrix3X::Zero(3, m.num_particles);
  const Dense exact = assembled(m, forces, x, v, 1, 0);
  const Dense fd = fd_jacobian(m, forces, x, v, false, 1e-7);
  EXPECT_LT((exact - fd).norm(), 1e-6 * fd.norm());
  // the dashpots: df/dv
  const Dense exact_v = assembled(m, forces, x, v, 0, 1);
  const Dense fd_v = fd_jacobian(m, forces, x, v, true, 1e-6);
  EXPECT_LT((exact_v - fd_v).norm(), 1e-6 * fd_v.norm());
  EXPECT_GT(fd_v.norm(), 0);
}

TEST(Jacobians, SeamStitchesAndTheirThreadsMatchFiniteDifferences) {
  // three rows of a seam: a meets the point a quarter of the way from b0 (1 mm off a)
  // to b1; the thread across runs straight from a's inward neighbour through a to b1
  ClothModel m = sheet(4, 3, 0.3);
  SeamPairs p;
  p.seam_names = {"s"};
  Matrix3X x = m.rest_position_m;
  for (Index j = 0; j < 3; ++j) {
    const Index a = 4 * j, a_in = 4 * j + 1, b0 = 4 * j + 2, b1 = 4 * j + 3;
    const Real y = 0.1 * Real(j);
    x.col(a_in) = Vec3(-0.1, y, 0);
    x.col(a) = Vec3(0, y, 0);
    x.col(b0) = Vec3(0.001, y, 0.0005);
    x.col(b1) = Vec3(0.1, y, 0);
    p.seam.push_back(0);
    p.a.push_back(a);
    p.b0.push_back(b0);
    p.b1.push_back(b1);
    p.w.push_back(0.25);
    p.pull_N.push_back(0.01);
    p.stiffness_N_per_m.push_back(40);
    p.damping_N_s_per_m.push_back(0.05);
    p.a_inward.push_back(a_in);
    p.b_inward.push_back(b1);
    p.bend_N_m.push_back(1e-3);
  }
  seam_couplings(p, m.coupled);
  ForceSet forces;
  auto seam = std::make_unique<SeamForce>(p);
  seam->close_pairs(x, 1.0);  // every pair stitched
  forces.add(std::move(seam));
  const Matrix3X v = Matrix3X::Zero(3, m.num_particles);
  const Dense exact = assembled(m, forces, x, v, 1, 0), fd = fd_jacobian(m, forces, x, v, false, 1e-7);
  EXPECT_LT((exact - fd).norm(), 1e-5 * fd.norm());
  const Dense exact_v = assembled(m, forces, x, v, 0, 1), fd_v = fd_jacobian(m, forces, x, v, true, 1e-6);
  EXPECT_LT((exact_v - fd_v).norm(), 1e-6 * fd_v.norm());
  EXPECT_GT(min_eigenvalue(exact), -1e-9);
}

TEST(Jacobians, ABentHingeIsApproximatedToOrderThetaAndNeverIndefinite) {
  ClothModel m = sheet(3, 2, 0.1);
  m.links.clear();  // hinges only: the thread along the weft of each row
  ForceSet forces;
  forces.add(std::make_unique<BendForce>(m));
  ASSERT_GT(m.hinges.size(), 0);
  Real previous_error = 1;
  for (Real theta_deg : {20.0, 10.0, 5.0}) {
    // fold the sheet about the middle column by theta
    Matrix3X x = m.rest_position_m;
    const Real t = theta_deg * M_PI / 180;
    for (Index p = 0; p < m.num_particles; ++p)
      if (x(0, p) > 1e-9) x.col(p) = Vec3(x(0, p) * std::cos(t), x(1, p), x(0, p) * std::sin(t));
    const Matrix3X v = Matrix3X::Zero(3, m.num_particles);
    const Dense approx = assembled(m, forces, x, v, 1, 0);
    const Dense fd = fd_jacobian(m, forces, x, v, false, 1e-7);
    const Real error = (approx - fd).norm() / fd.norm();
    EXPECT_LT(error, 1.5 * t) << theta_deg << " degrees";
    EXPECT_LT(error, previous_error);
    previous_error = error;
    EXPECT_GT(min_eigenvalue(approx), -1e-9 * approx.norm());
    EXPECT_LT(min_eigenvalue(fd), -1e-6 * fd.norm()) << "the exact Hessian is indefinite here";
  }
}

// a sheet of a fabric with compression_ratio 0.2, every link shortened 2 % or stretched 2 %
// in a turned plane: the Jacobian against finite differences of the forces, which take a
// fifth of the stiffness where a link is short (the stretch links carry the ratio, the
// shear links do not)
TEST(Jacobians, SpringsSoftInCompressionMatchFiniteDifferences) {
  SheetSpec spec;
  spec.fabric.compression_ratio = 0.2;
  spec.count_u = 5;
  spec.count_v = 4;
  spec.width_m = spec.height_m = 0.5;
  ClothBuilder b;
  b.add_sheet(spec);
  const ClothModel m = b.finalize();
  ASSERT_EQ(m.links[0].family, "stretch");
  for (Real c : m.links[0].compression) EXPECT_EQ(c, 0.2);
  for (Real c : m.links[1].compression) EXPECT_EQ(c, 1.0);
  ForceSet forces;
  add_spring_forces(m, forces);
  const Eigen::Matrix3d r = rotation_from_degrees(Vec3(20, -35, 10));
  const Matrix3X v = Matrix3X::Zero(3, m.num_particles);
  const VectorX dir = Eigen::Map<const VectorX>(Matrix3X(r * m.rest_position_m).data(), 3 * m.num_particles);
  for (Real scale : {0.98, 1.02}) {
    const Matrix3X x = r * (scale * m.rest_position_m);
    const Dense exact = assembled(m, forces, x, v, 1, 0);
    const Dense fd = fd_jacobian(m, forces, x, v, false, 1e-8);
    // shortened, the exact transverse terms are negative and clamped: compare along the
    // scaling, which every link sees along its own axis
    EXPECT_LT((exact * dir - fd * dir).norm(), 1e-6 * (fd * dir).norm()) << scale;
    if (scale > 1) {
      EXPECT_LT((exact - fd).norm(), 1e-6 * fd.norm());
    }
  }
  // the stretch links' forces shortened by 2 %: a fifth of theirs stretched by 2 %
  ForceSet stretch_only;
  stretch_only.add(std::make_unique<SpringForce>(m, 0, "stretch"));
  Matrix3X fs(3, m.num_particles), fl(3, m.num_particles);
  stretch_only.compute(m, 0.98 * m.rest_position_m, v, fs);
  stretch_only.compute(m, 1.02 * m.rest_position_m, v, fl);
  EXPECT_NEAR(fs.norm(), 0.2 * fl.norm(), 1e-9 * fl.norm());
}

TEST(Jacobians, CompressedSpringsAreClampedToPositiveSemidefinite) {
  const ClothModel m = sheet(4, 4);
  ForceSet forces;
  add_spring_forces(m, forces);
  const Matrix3X x = 0.9 * m.rest_position_m;  // every link 10 % short
  const Matrix3X v = Matrix3X::Zero(3, m.num_particles);
  const Dense fd = fd_jacobian(m, forces, x, v, false, 1e-7);
  const Dense clamped = assembled(m, forces, x, v, 1, 0);
  EXPECT_LT(min_eigenvalue(fd), -1e-3 * fd.norm()) << "compression makes the exact Jacobian indefinite";
  EXPECT_GT(min_eigenvalue(clamped), -1e-9 * clamped.norm());
  // along the links the clamped form keeps the axial stiffness: an in-plane uniform
  // scaling (every link's own direction) sees the same force change
  const VectorX dir = Eigen::Map<const VectorX>(m.rest_position_m.data(), 3 * m.num_particles);
  EXPECT_LT((clamped * dir - fd * dir).norm(), 1e-6 * (fd * dir).norm());
}

TEST(Jacobians, AirDragRepulsionAndGravity) {
  ClothModel m = sheet(4, 4, 0.03);  // 1 cm spacing
  const Matrix3X v = Matrix3X::Random(3, m.num_particles);
  {
    ForceSet forces;
    forces.add(std::make_unique<AirDragForce>(0.7));
    forces.add(std::make_unique<GravityForce>(Vec3(0, -9.81, 0)));
    const Dense exact = assembled(m, forces, m.rest_position_m, v, 0, 1);
    EXPECT_LT((exact - fd_jacobian(m, forces, m.rest_position_m, v, true, 1e-6)).norm(), 1e-9);
    EXPECT_EQ(assembled(m, forces, m.rest_position_m, v, 1, 0).norm(), 0);  // no df/dx
  }
  // repulsion: particles (0,0) and (3,3) brought within 5 mm; their diagonal blocks get
  // k n n^T, the (i, j) coupling is left out of the pattern
  Matrix3X x = m.rest_position_m;
  x.col(15) = x.col(0) + Vec3(0.003, 0.004, 0);
  ForceSet forces;
  forces.add(std::make_unique<RepulsionForce>(m, 0.006, 50.0));
  const Dense j = assembled(m, forces, x, v, 1, 0);
  const Vec3 n(0.6, 0.8, 0);
  EXPECT_LT((j.block<3, 3>(0, 0) - 50.0 * n * n.transpose()).norm(), 1e-12);
  EXPECT_LT((j.block<3, 3>(45, 45) - 50.0 * n * n.transpose()).norm(), 1e-12);
  EXPECT_NEAR(j.norm(), std::sqrt(2.0) * 50.0, 1e-9);  // nothing else: |n n^T| = 1
}

// the implicit-Euler matrix of a sheet in a random bent state, h = 1/240 s
SystemMatrix implicit_matrix(const ClothModel& m, Real h, unsigned seed) {
  ForceSet forces;
  add_spring_forces(m, forces);
  forces.add(std::make_unique<AirDragForce>(0.3));
  std::mt19937 rng(seed);
  std::normal_distribution<Real> noise(0, 0.002);
  Matrix3X x = m.rest_position_m;
  for (Index c = 0; c < x.size(); ++c) x.data()[c] += noise(rng);
  SystemMatrix sys = SystemMatrix::for_model(m);
  for (Index p = 0; p < m.num_particles; ++p) sys.matrix.block(sys.matrix.diag(p)).diagonal().setConstant(m.mass_kg[p]);
  forces.add_jacobians(m, x, Matrix3X::Zero(3, m.num_particles), h * h, h, sys);
  return sys;
}

TEST(Pcg, AgreesWithADenseSolveOnSmallSystems) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    const ClothModel m = sheet(6, 5);
    const SystemMatrix sys = implicit_matrix(m, 1.0 / 240, seed);
    const Dense a = sys.matrix.to_dense();
    const Matrix3X b = Matrix3X::Random(3, m.num_particles);
    const VectorX expect = a.llt().solve(Eigen::Map<const VectorX>(b.data(), b.size()));
    PcgSolver cg;
    cg.resize(m.num_particles);
    // block Jacobi, SSOR as Gauss-Seidel and over-relaxed
    const Real omega[] = {1.0, 1.0, 1.6, 1.9};
    cg.set_preconditioner(seed == 1 ? Preconditioner::block_jacobi : Preconditioner::ssor, omega[seed - 1]);
    Matrix3X x = Matrix3X::Zero(3, m.num_particles);
    const CgResult r = cg.solve(sys.matrix, b, x, 1e-12, 1000);
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.iterations, 3 * m.num_particles);  // CG's exact-arithmetic bound
    EXPECT_LT((Eigen::Map<const VectorX>(x.data(), x.size()) - expect).norm(), 1e-9 * expect.norm());
  }
}

TEST(Pcg, ReportsTheTrueResidualOnARandomRightHandSide) {
  const ClothModel m = sheet(30, 30, 0.3);
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 240, 11);
  PcgSolver cg;
  cg.resize(m.num_particles);
  const Matrix3X b = Matrix3X::Random(3, m.num_particles);
  Matrix3X x = Matrix3X::Zero(3, m.num_particles);
  const CgResult r = cg.solve(sys.matrix, b, x, 1e-6, 3000);
  EXPECT_TRUE(r.converged) << r.iterations << " iterations, residual " << r.relative_residual;
  Matrix3X ax(3, m.num_particles);
  sys.matrix.multiply(x, ax);
  EXPECT_NEAR((b - ax).norm() / b.norm(), r.relative_residual, 1e-9);
  EXPECT_LE(r.relative_residual, 1e-6);
}

TEST(Pcg, ConvergesOnA100By100ClothWithinTheCap) {
  // implicit Euler at 1/240 s on a 100 x 100 sheet (1 cm spacing) hanging from two
  // corners, the first 0.1 s of its fall (the hardest solves: a wave crosses the sheet):
  // every step's solve meets the default tolerance within the default cap
  SheetSpec s;
  s.count_u = s.count_v = 100;
  s.width_m = s.height_m = 0.99;
  s.fabric.damping_N_s_per_m = 0.01;
  s.pins = {{0, 99}, {99, 99}};
  ClothBuilder b;
  b.add_sheet(s);
  ClothModel m = b.finalize();
  ForceSet forces;
  add_spring_forces(m, forces);
  forces.add(std::make_unique<GravityForce>(Vec3(0, -9.81, 0)));
  const IntegratorOptions o;  // the defaults: SSOR, 1e-3, at most 200 iterations
  Simulator sim(std::move(m), std::move(forces), {}, make_integrator("implicit_euler", o), 1.0 / 240,
                DivergenceLimits{});
  sim.advance(24);
  const FrameMetrics f = sim.measure_and_check();
  EXPECT_EQ(f.solver_over_cap, 0);
  EXPECT_LE(f.solver_iterations_max, o.cg_max_iterations);
  EXPECT_GT(f.solver_iterations, 0);
  std::printf("100 x 100 sheet, h = 1/240 s: %.1f CG iterations per step (most %d)\n",
              double(f.solver_iterations) / 24, f.solver_iterations_max);
}

// A 60 x 60 sheet (3,600 rows) in 4 chunks, SSOR sweeping each on its own: the solve
// agrees with a sparse Cholesky factorisation, and one thread and two give the same bits
TEST(Pcg, ChunkedSsorAgreesWithADirectSolveAndDoesNotDependOnTheThreads) {
  const ClothModel m = sheet(60, 60, 0.6);
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 240, 21);
  const Index n = m.num_particles;
  std::vector<Eigen::Triplet<Real>> entries;
  for (Index i = 0; i < n; ++i)
    for (Index s = sys.matrix.row_start(i); s < sys.matrix.row_start(i + 1); ++s)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) entries.emplace_back(3 * i + r, 3 * sys.matrix.col(s) + c, sys.matrix.block(s)(r, c));
  Eigen::SparseMatrix<Real> sparse(3 * n, 3 * n);
  sparse.setFromTriplets(entries.begin(), entries.end());
  const Matrix3X b = Matrix3X::Random(3, n);
  const VectorX expect = Eigen::SimplicialLDLT<Eigen::SparseMatrix<Real>>(sparse).solve(
      Eigen::Map<const VectorX>(b.data(), b.size()));
  Matrix3X x[2];
  CgResult r[2];
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    PcgSolver cg;
    cg.resize(n, 4);
    EXPECT_EQ(cg.chunks(), 4);
    cg.set_preconditioner(Preconditioner::ssor, 1.6);
    x[t] = Matrix3X::Zero(3, n);
    r[t] = cg.solve(sys.matrix, b, x[t], 1e-10, 2000);
    EXPECT_TRUE(r[t].converged) << r[t].iterations << " iterations, residual " << r[t].relative_residual;
  }
  omp_set_num_threads(1);
  EXPECT_LT((Eigen::Map<const VectorX>(x[0].data(), x[0].size()) - expect).norm(), 1e-8 * expect.norm());
  EXPECT_EQ(r[0].iterations, r[1].iterations);
  EXPECT_EQ(std::memcmp(x[0].data(), x[1].data(), sizeof(Real) * 3 * n), 0);
  std::printf("60 x 60 sheet, 4 SSOR chunks: %d iterations to 1e-10\n", r[0].iterations);
}

// held rows for a constrained solve: every seventh row, a random unit normal, a value
struct Held {
  Matrix3X normal;
  std::vector<Real> value;
};
Held held_rows(Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<Real> g(0, 1);
  Held h{Matrix3X::Zero(3, n), std::vector<Real>(static_cast<std::size_t>(n), 0)};
  for (Index i = 3; i < n; i += 7) {
    h.normal.col(i) = Vec3(g(rng), g(rng), g(rng)).normalized();
    h.value[static_cast<std::size_t>(i)] = 0.1 * g(rng);
  }
  return h;
}

// SSOR runs by Eisenstat's trick: its iterates must be plain SSOR-CG's, here done densely
// on the filtered system (S A S + (I - S), P = (D/w + L) (D/w)^-1 (D/w + U) from its
// blocks), after 1 to 8 iterations, with held rows, for w = 1 and 1.5, with the
// vectorised kernels and the portable ones
TEST(Pcg, EisenstatSsorMakesThePlainSsorIteratesWithHeldRows) {
  const ClothModel m = sheet(9, 8);
  const Index n = m.num_particles;
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 240, 7);
  const Held h = held_rows(n, 3);
  const Matrix3X b = Matrix3X::Random(3, n);
  // the filtered system, densely
  Dense s = Dense::Identity(3 * n, 3 * n), held_part = Dense::Zero(3 * n, 3 * n);
  for (Index i = 0; i < n; ++i)
    if (h.normal.col(i).squaredNorm() > 0) {
      const Mat3 nn = h.normal.col(i) * h.normal.col(i).transpose();
      s.block<3, 3>(3 * i, 3 * i) -= nn;
      held_part.block<3, 3>(3 * i, 3 * i) = nn;
    }
  const Dense a = sys.matrix.to_dense();
  const Dense at = s * a * s + held_part;
  VectorX x0 = VectorX::Zero(3 * n);
  for (Index i = 0; i < n; ++i) x0.segment<3>(3 * i) = h.value[static_cast<std::size_t>(i)] * h.normal.col(i);
  const VectorX bv = Eigen::Map<const VectorX>(b.data(), b.size());
  for (const Real w : {1.0, 1.5}) {
    Dense d = Dense::Zero(3 * n, 3 * n), l = Dense::Zero(3 * n, 3 * n);
    for (Index i = 0; i < n; ++i) {
      d.block<3, 3>(3 * i, 3 * i) = at.block<3, 3>(3 * i, 3 * i) / w;
      for (Index j = 0; j < i; ++j) l.block<3, 3>(3 * i, 3 * j) = at.block<3, 3>(3 * i, 3 * j);
    }
    const Dense p_inv = ((d + l) * d.inverse() * (d + l.transpose())).inverse();
    // plain PCG, keeping x after each iteration
    std::vector<VectorX> expect;
    VectorX x = x0, r = s * (bv - a * x0), z = p_inv * r, p = z;
    Real rz = r.dot(z);
    for (int k = 0; k < 8; ++k) {
      const VectorX q = at * p;
      const Real alpha = rz / p.dot(q);
      x += alpha * p;
      r -= alpha * q;
      z = p_inv * r;
      const Real rz_next = r.dot(z);
      p = z + (rz_next / rz) * p;
      rz = rz_next;
      expect.push_back(x);
    }
    for (const bool vectorised : {true, false}) {
      kernels::allow_vectorised(vectorised);
      PcgSolver cg;
      cg.resize(n);
      cg.set_preconditioner(Preconditioner::ssor, w);
      cg.set_constraints(&h.normal, &h.value);
      for (int k = 1; k <= 8; ++k) {
        Matrix3X got = Matrix3X::Zero(3, n);
        const CgResult res = cg.solve(sys.matrix, b, got, 0.0, k);
        EXPECT_EQ(res.iterations, k);
        const VectorX gv = Eigen::Map<const VectorX>(got.data(), got.size());
        EXPECT_LT((gv - expect[static_cast<std::size_t>(k - 1)]).norm(), 1e-10 * expect[0].norm())
            << "w " << w << ", " << k << " iterations, vectorised " << vectorised;
        // the reported residual is the true one of the x returned
        EXPECT_NEAR(res.relative_residual, (s * (bv - a * gv)).norm() / (s * bv).norm(), 1e-12);
      }
    }
    kernels::allow_vectorised(true);
  }
}

// Eisenstat's SSOR with held rows in two chunks (a 40 x 40 sheet): meets a tight tolerance
// with the held components exact and the reported residual the true one; one thread and
// two give the same bits; the portable kernels reach the same solution
TEST(Pcg, ChunkedEisenstatSsorWithHeldRowsConvergesAndDoesNotDependOnTheThreads) {
  const ClothModel m = sheet(40, 40, 0.4);
  const Index n = m.num_particles;
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 240, 9);
  const Held h = held_rows(n, 5);
  const Matrix3X b = Matrix3X::Random(3, n);
  Matrix3X x[3];
  CgResult r[3];
  for (int t = 0; t < 3; ++t) {
    omp_set_num_threads(t == 1 ? 2 : 1);
    kernels::allow_vectorised(t != 2);
    PcgSolver cg;
    cg.resize(n, 2);
    EXPECT_EQ(cg.chunks(), 2);
    cg.set_preconditioner(Preconditioner::ssor);
    cg.set_constraints(&h.normal, &h.value);
    x[t] = Matrix3X::Zero(3, n);
    r[t] = cg.solve(sys.matrix, b, x[t], 1e-10, 2000);
    EXPECT_TRUE(r[t].converged) << r[t].iterations << " iterations, residual " << r[t].relative_residual;
  }
  omp_set_num_threads(1);
  kernels::allow_vectorised(true);
  EXPECT_EQ(r[0].iterations, r[1].iterations);
  EXPECT_EQ(std::memcmp(x[0].data(), x[1].data(), sizeof(Real) * 3 * n), 0);
  // the portable loops round differently: the same iterates to round-off, so the 1e-10
  // residual is crossed at most one iteration apart, and both solutions lie within
  // 1e-10 |b| of the exact one in the residual (1e-8 in x leaves a cond(A) of 100)
  EXPECT_LE(std::abs(r[0].iterations - r[2].iterations), 1);
  EXPECT_LT((x[0] - x[2]).norm(), 1e-8 * x[0].norm());
  // the held components, and the true filtered residual
  Matrix3X ax(3, n);
  sys.matrix.multiply(x[0], ax);
  Matrix3X res = b - ax, sb = b;
  for (Index i = 0; i < n; ++i)
    if (h.normal.col(i).squaredNorm() > 0) {
      const Vec3 nn = h.normal.col(i);
      // to round-off of the particle's whole value (x is large here: A is a mass matrix)
      EXPECT_NEAR(nn.dot(x[0].col(i)), h.value[static_cast<std::size_t>(i)], 4e-16 * x[0].col(i).norm());
      res.col(i) -= nn.dot(res.col(i)) * nn;
      sb.col(i) -= nn.dot(sb.col(i)) * nn;
    }
  EXPECT_NEAR(res.norm() / sb.norm(), r[0].relative_residual, 1e-12);
  EXPECT_LE(r[0].relative_residual, 1e-10);
  std::printf("40 x 40 sheet, 2 chunks, held rows: %d iterations to 1e-10\n", r[0].iterations);
}

// the vectorised product with A equals the portable one to round-off
TEST(BlockCsr, VectorisedProductMatchesThePortableOne) {
  const ClothModel m = sheet(20, 20);
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 240, 4);
  const Matrix3X x = Matrix3X::Random(3, m.num_particles);
  Matrix3X y[2] = {Matrix3X::Zero(3, m.num_particles), Matrix3X::Zero(3, m.num_particles)};
  for (int k = 0; k < 2; ++k) {
    kernels::allow_vectorised(k == 0);
    sys.matrix.multiply(x, y[k]);
  }
  kernels::allow_vectorised(true);
  const Dense a = sys.matrix.to_dense();
  const VectorX expect = a * Eigen::Map<const VectorX>(x.data(), x.size());
  for (int k = 0; k < 2; ++k)
    EXPECT_LT((Eigen::Map<const VectorX>(y[k].data(), y[k].size()) - expect).norm(), 1e-13 * expect.norm());
}

// the single-precision kernels of the multigrid's cycle (vectorised and portable) give
// the double ones' products and sweeps to float round-off: a 20 x 20 sheet's matrix in one
// chunk, the diagonal factors its blocks' inverses
TEST(BlockCsr, SinglePrecisionKernelsMatchTheDoubleOnesToFloatRoundOff) {
  const ClothModel m = sheet(20, 20);
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 240, 4);
  const BlockCsr& a = sys.matrix;
  const Index n = a.rows();
  std::vector<float> val(9 * static_cast<std::size_t>(a.nonzero_blocks()) + BlockCsr::kPadding, 0.f);
  for (std::size_t k = 0; k < 9 * static_cast<std::size_t>(a.nonzero_blocks()); ++k)
    val[k] = static_cast<float>(a.values()[k]);
  std::vector<Index> lower(static_cast<std::size_t>(n)), upper(static_cast<std::size_t>(n));
  std::vector<kernels::DiagonalFactor> f64(static_cast<std::size_t>(n));
  std::vector<kernels::DiagonalFactor32> f32(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) {
    lower[static_cast<std::size_t>(i)] = a.row_start(i);
    upper[static_cast<std::size_t>(i)] = a.row_start(i + 1);
    const Mat3 inv = Mat3(a.block(a.diag(i))).inverse();
    f64[static_cast<std::size_t>(i)].set(inv);
    f32[static_cast<std::size_t>(i)].set(inv);
  }
  const Matrix3X x = Matrix3X::Random(3, n);
  const Matrix3X l1 = Matrix3X::Random(3, n).cwiseAbs();
  using Matrix3Xf = Eigen::Matrix<float, 3, Eigen::Dynamic>;
  const Matrix3Xf xf = x.cast<float>(), l1f = l1.cast<float>();
  // the double results (vectorised where it runs), then each float form against them
  Matrix3X product(3, n), forward(3, n), backward(3, n), residual(3, n);
  a.multiply(x, product);
  kernels::ssor_forward(a, lower.data(), f64.data(), x.data(), forward.data(), 0, n);
  kernels::upper_solve(a, upper.data(), f64.data(), x.data(), backward.data(), 0, n);
  kernels::sweep_residual(a, lower.data(), l1.data(), x.data(), residual.data(), 0, n);
  for (const bool vectorised : {true, false}) {
    kernels::allow_vectorised(vectorised);
    Matrix3Xf got[4] = {Matrix3Xf::Zero(3, n), Matrix3Xf::Zero(3, n), Matrix3Xf::Zero(3, n), Matrix3Xf::Zero(3, n)};
    kernels::sparse_rows(a.row_starts(), a.cols(), val.data(), xf.data(), got[0].data(), 0, n, false);
    kernels::ssor_forward(a, val.data(), lower.data(), f32.data(), xf.data(), got[1].data(), 0, n);
    kernels::upper_solve(a, val.data(), upper.data(), f32.data(), xf.data(), got[2].data(), 0, n);
    kernels::sweep_residual(a, val.data(), lower.data(), l1f.data(), xf.data(), got[3].data(), 0, n);
    const Matrix3X* expect[4] = {&product, &forward, &backward, &residual};
    for (int k = 0; k < 4; ++k) {
      const Real err = (got[k].cast<Real>() - *expect[k]).norm() / expect[k]->norm();
      EXPECT_LT(err, 1e-5) << "kernel " << k << ", vectorised " << vectorised;
      EXPECT_GT(err, 0) << "kernel " << k << ": the float form rounds as floats do";
    }
    // add = true accumulates
    Matrix3Xf twice = got[0];
    kernels::sparse_rows(a.row_starts(), a.cols(), val.data(), xf.data(), twice.data(), 0, n, true);
    EXPECT_LT((twice.cast<Real>() - 2 * product).norm(), 2e-5 * product.norm());
  }
  kernels::allow_vectorised(true);
}

TEST(Pcg, ZeroRightHandSideAndTheIterationCap) {
  const ClothModel m = sheet(10, 10);
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 24, 5);
  PcgSolver cg;
  cg.resize(m.num_particles);
  Matrix3X x = Matrix3X::Ones(3, m.num_particles);
  CgResult r = cg.solve(sys.matrix, Matrix3X::Zero(3, m.num_particles), x, 1e-8, 100);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(x.norm(), 0);
  x.setZero();
  r = cg.solve(sys.matrix, Matrix3X::Ones(3, m.num_particles), x, 1e-14, 2);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_GT(r.relative_residual, 1e-14);
  EXPECT_FALSE(r.broke_down);
}

// a matrix that is not positive definite (here negative definite, then with a NaN block):
// CG stops at once and says it broke down, for every preconditioner
TEST(Pcg, ANonPositiveOrNanMatrixIsABreakdownNotAConvergedSolve) {
  const ClothModel m = sheet(10, 10);
  for (bool nan : {false, true})
    for (Preconditioner p : {Preconditioner::block_jacobi, Preconditioner::ssor, Preconditioner::amg}) {
      SystemMatrix sys = implicit_matrix(m, 1.0 / 24, 5);
      for (Index s = 0; s < sys.matrix.nonzero_blocks(); ++s) sys.matrix.block(s) = -sys.matrix.block(s);
      if (nan) sys.matrix.block(sys.matrix.diag(7))(1, 1) = std::numeric_limits<Real>::quiet_NaN();
      PcgSolver cg;
      cg.resize(m.num_particles);
      cg.set_preconditioner(p);
      cg.set_positions(&m.rest_position_m);
      Matrix3X x = Matrix3X::Zero(3, m.num_particles);
      const CgResult r = cg.solve(sys.matrix, Matrix3X::Ones(3, m.num_particles), x, 1e-8, 100);
      EXPECT_FALSE(r.converged) << nan << " " << static_cast<int>(p);
      EXPECT_TRUE(r.broke_down) << nan << " " << static_cast<int>(p);
      EXPECT_EQ(r.iterations, 0) << nan << " " << static_cast<int>(p);
    }
}

}  // namespace
}  // namespace drape

namespace drape {
namespace {

// CG preconditioned by the multigrid (Preconditioner::amg) on one system
struct AmgRun {
  CgResult result;
  Matrix3X x;
  int levels = 0;
  Real complexity = 0;
};
AmgRun amg_solve(const BlockCsr& a, const Matrix3X& b, const Matrix3X& position_m, Real tolerance,
                 const Held* held = nullptr, AmgOptions options = {}, Index chunks = 2) {
  PcgSolver cg;
  cg.set_amg_options(options);
  cg.resize(a.rows(), chunks);
  cg.set_preconditioner(Preconditioner::amg);
  cg.set_positions(&position_m);
  if (held != nullptr) cg.set_constraints(&held->normal, &held->value);
  AmgRun run;
  run.x = Matrix3X::Zero(3, a.rows());
  run.result = cg.solve(a, b, run.x, tolerance, 2000);
  run.levels = cg.amg().levels();
  run.complexity = cg.amg().operator_complexity(a);
  return run;
}

// the SSOR-CG solve of the filtered system (checked against dense SSOR-CG above)
Matrix3X held_ssor_solution(const BlockCsr& a, const Matrix3X& b, const Held& held, Real tolerance) {
  PcgSolver ssor;
  ssor.resize(a.rows());
  ssor.set_preconditioner(Preconditioner::ssor);
  ssor.set_constraints(&held.normal, &held.value);
  Matrix3X y = Matrix3X::Zero(3, a.rows());
  EXPECT_TRUE(ssor.solve(a, b, y, tolerance, 5000).converged);
  return y;
}

// against a dense Cholesky solve: one level (the whole system factored) and several
// (30 x 30: 900 rows, coarsened to the dense level of at most 96 rows), with and without
// the rotations in the near-null space
TEST(Amg, AgreesWithADenseSolve) {
  for (Index n : {6, 30})
    for (bool rotations : {false, true}) {
      const ClothModel m = sheet(n, n, 0.01 * n);
      const SystemMatrix sys = implicit_matrix(m, 1.0 / 240, 7);
      const Matrix3X b = Matrix3X::Random(3, m.num_particles);
      const VectorX expect = sys.matrix.to_dense().llt().solve(Eigen::Map<const VectorX>(b.data(), b.size()));
      AmgOptions o;
      o.rotations = rotations;
      const AmgRun run = amg_solve(sys.matrix, b, m.rest_position_m, 1e-12, nullptr, o);
      EXPECT_TRUE(run.result.converged) << n << " " << run.result.iterations;
      EXPECT_EQ(run.levels, n == 6 ? 1 : 3) << n;
      EXPECT_LT((Eigen::Map<const VectorX>(run.x.data(), run.x.size()) - expect).norm(), 1e-9 * expect.norm()) << n;
      if (n == 6) {
        // an exact preconditioner (the dense factor) but for the cycle's single
        // precision: each iteration gains about seven digits
        EXPECT_LE(run.result.iterations, 3);
      }
    }
}

// the cycle in double gives the float cycle's solution (both to 1e-10 of a dense solve),
// and a solve that passes the soft cap finishes on the double cycle, counted
TEST(Amg, ASolvePastTheSoftCapFinishesWithTheCycleInDouble) {
  const ClothModel m = sheet(30, 30, 0.3);
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 24, 3);
  const Matrix3X b = Matrix3X::Random(3, m.num_particles);
  const VectorX expect = sys.matrix.to_dense().llt().solve(Eigen::Map<const VectorX>(b.data(), b.size()));
  Matrix3X x[2];
  int iterations[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    PcgSolver cg;
    cg.resize(m.num_particles, 2);
    cg.set_preconditioner(Preconditioner::amg);
    cg.set_positions(&m.rest_position_m);
    if (k == 1) cg.set_soft_cap(3);  // past 3 iterations: the double cycle
    x[k] = Matrix3X::Zero(3, m.num_particles);
    const CgResult r = cg.solve(sys.matrix, b, x[k], 1e-11, 2000);
    EXPECT_TRUE(r.converged) << k;
    iterations[k] = r.iterations;
    EXPECT_EQ(cg.amg_double_solves(), k) << "solves finished in double";
    EXPECT_LT((Eigen::Map<const VectorX>(x[k].data(), x[k].size()) - expect).norm(), 1e-9 * expect.norm()) << k;
    // the next solve starts on the float cycle again
    if (k == 1) {
      Matrix3X y = Matrix3X::Zero(3, m.num_particles);
      cg.set_soft_cap(1000);
      EXPECT_TRUE(cg.solve(sys.matrix, b, y, 1e-11, 2000).converged);
      EXPECT_EQ(cg.amg_double_solves(), 1);
    }
  }
  EXPECT_GT(iterations[1], 3);
  EXPECT_LE(std::abs(iterations[0] - iterations[1]), 3) << iterations[0] << " against " << iterations[1];
}

// held rows: the same solution as the SSOR solve of the filtered system (itself checked
// against dense SSOR-CG above), the held components exact
TEST(Amg, HeldRowsGiveTheConstrainedSolution) {
  const ClothModel m = sheet(40, 40, 0.4);
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 240, 9);
  const Index n = m.num_particles;
  const Held held = held_rows(n, 5);
  const Matrix3X b = Matrix3X::Random(3, n);
  const AmgRun run = amg_solve(sys.matrix, b, m.rest_position_m, 1e-11, &held);
  ASSERT_TRUE(run.result.converged);
  const Matrix3X y = held_ssor_solution(sys.matrix, b, held, 1e-11);
  EXPECT_LT((run.x - y).norm(), 1e-8 * y.norm());
  for (Index i = 0; i < n; ++i)
    if (held.normal.col(i).squaredNorm() > 0) {
      EXPECT_NEAR(held.normal.col(i).dot(run.x.col(i)), held.value[static_cast<std::size_t>(i)], 1e-12 * run.x.norm());
    }
}

// a sheet lying on a surface: every particle of its lower half held along the normal z.
// The filter then empties the prolongator's columns for the z translation and the two
// tilting rotations of each aggregate there, so those coarse rows' diagonal blocks are
// singular (inverting them gave NaN and a solve that stopped at its first iteration);
// the cycle must leave them alone and the solve converge to the SSOR solve's answer
TEST(Amg, AggregatesHeldAlongOneNormalGiveSingularCoarseRowsThatTheCycleSkips) {
  const ClothModel m = sheet(40, 40, 0.4);
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 240, 9);
  const Index n = m.num_particles;
  Held held{Matrix3X::Zero(3, n), std::vector<Real>(static_cast<std::size_t>(n), 0)};
  for (Index i = 0; i < n / 2; ++i) held.normal.col(i) = Vec3::UnitZ();
  const Matrix3X b = Matrix3X::Random(3, n);
  const AmgRun run = amg_solve(sys.matrix, b, m.rest_position_m, 1e-10, &held);
  ASSERT_TRUE(run.result.converged) << run.result.iterations << " " << run.result.relative_residual;
  EXPECT_GT(run.levels, 1);
  EXPECT_LE(run.result.iterations, 80);  // measured 63 to 1e-10
  const Matrix3X y = held_ssor_solution(sys.matrix, b, held, 1e-10);
  EXPECT_LT((run.x - y).norm(), 1e-7 * y.norm());
  for (Index i = 0; i < n / 2; ++i) EXPECT_EQ(run.x(2, i), 0);
}

// the point of the multigrid: sheets of 20 x 20 to 160 x 160 particles (1 cm spacing,
// 400 to 25,600 rows), implicit Euler's matrix at 1/240 s and at 1/24 s, solved to 1e-6
// from zero: the iterations stay within 1.5x of each other (measured 29-38), while SSOR's
// grow with the side (164 -> 438 from 20 to 80 at 1/240 s, 219 -> 870 at 1/24 s)
TEST(Amg, IterationsDoNotGrowWithTheResolution) {
  for (Real h : {1.0 / 240, 1.0 / 24}) {
    int fewest = 1 << 30, most = 0, ssor_first = 0, ssor_last = 0;
    for (Index n : {20, 40, 80, 160}) {
      const ClothModel m = sheet(n, n, 0.01 * n);
      const SystemMatrix sys = implicit_matrix(m, h, 3);
      const Matrix3X b = Matrix3X::Random(3, m.num_particles);
      const AmgRun run = amg_solve(sys.matrix, b, m.rest_position_m, 1e-6);
      const bool compare = n == 20 || n == 80;
      EXPECT_TRUE(run.result.converged);
      EXPECT_LT(run.complexity, 1.5);  // measured 1.27-1.38: each level about a sixth of the last
      fewest = std::min(fewest, run.result.iterations);
      most = std::max(most, run.result.iterations);
      PcgSolver ssor;
      ssor.resize(m.num_particles, 2);
      ssor.set_preconditioner(Preconditioner::ssor);
      Matrix3X y = Matrix3X::Zero(3, m.num_particles);
      const CgResult q = compare ? ssor.solve(sys.matrix, b, y, 1e-6, 5000) : CgResult{};
      if (compare) (n == 20 ? ssor_first : ssor_last) = q.iterations;
      std::printf("h = %.4g s, %d x %d: AMG %d iterations (%d levels, operator complexity %.2f), SSOR %d\n", h, n, n,
                  run.result.iterations, run.levels, run.complexity, q.iterations);
    }
    EXPECT_LE(most, 40) << h;
    EXPECT_LE(most, 1.5 * fewest) << h;
    EXPECT_GT(ssor_last, 2.5 * ssor_first) << h;  // what the multigrid is for (20 -> 80)
  }
}

// every sum in a fixed order over fixed chunks: 1 and 2 threads give the same bits
TEST(Amg, SameBitsOnOneAndTwoThreads) {
  const ClothModel m = sheet(80, 80, 0.8);
  const SystemMatrix sys = implicit_matrix(m, 1.0 / 100, 13);
  const Held held = held_rows(m.num_particles, 3);
  const Matrix3X b = Matrix3X::Random(3, m.num_particles);
  AmgRun run[2];
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    run[t] = amg_solve(sys.matrix, b, m.rest_position_m, 1e-8, &held, AmgOptions{}, 4);
  }
  omp_set_num_threads(1);
  ASSERT_TRUE(run[0].result.converged);
  EXPECT_EQ(run[0].result.iterations, run[1].result.iterations);
  EXPECT_EQ(std::memcmp(run[0].x.data(), run[1].x.data(), sizeof(Real) * 3 * m.num_particles), 0);
}

// the hierarchy: levels that shrink by aggregation, a pinned particle's identity row in
// no aggregate; a refresh for the matrix a build saw reproduces the build (to the power
// iterations' estimate of rho, 3 from the last vector instead of 10 from a fixed one),
// and one for another matrix (the aggregates kept) is still an SPD preconditioner that
// CG converges with
TEST(Amg, RefreshKeepsTheAggregatesAndTheCycleSymmetric) {
  SheetSpec s;
  s.count_u = s.count_v = 50;
  s.width_m = s.height_m = 0.49;
  s.pins = {{0, 49}, {49, 49}};
  ClothBuilder builder;
  builder.add_sheet(s);
  const ClothModel m = builder.finalize();
  SystemMatrix one = implicit_matrix(m, 1.0 / 240, 1), two = implicit_matrix(m, 1.0 / 60, 2);
  for (SystemMatrix* sys : {&one, &two})
    for (Index p = 0; p < m.num_particles; ++p)
      if (m.pinned[static_cast<std::size_t>(p)]) {
        for (Index k = sys->matrix.row_start(p); k < sys->matrix.row_start(p + 1); ++k) {
          sys->matrix.block(k).setZero();
          sys->matrix.block(sys->matrix.find(sys->matrix.col(k), p)).setZero();
        }
        sys->matrix.block(sys->matrix.diag(p)).setIdentity();
      }
  SmoothedAggregation fresh, again, refreshed;
  fresh.setup(two.matrix, 2, nullptr, nullptr);
  again.setup(two.matrix, 2, nullptr, nullptr);
  again.refresh(two.matrix, nullptr, nullptr);
  refreshed.setup(one.matrix, 2, nullptr, nullptr);
  refreshed.refresh(two.matrix, nullptr, nullptr);
  EXPECT_GE(fresh.levels(), 3);
  for (int k = 1; k < fresh.levels(); ++k) EXPECT_LT(fresh.rows(k), fresh.rows(k - 1) / 4) << k;  // 6-9 particles
  // P, R = P^T and A P alone hold more blocks than half the finest matrix (P: about 5 a
  // row against A's 9): the count includes them
  EXPECT_GT(fresh.memory_bytes(), static_cast<std::size_t>(two.matrix.nonzero_blocks()) * 9 * sizeof(Real) / 2);
  const Index n = m.num_particles;
  const Matrix3X r1 = Matrix3X::Random(3, n), r2 = Matrix3X::Random(3, n);
  Matrix3X z[2], w;
  fresh.apply(two.matrix, r1, z[0]);
  again.apply(two.matrix, r1, z[1]);
  EXPECT_LT((z[0] - z[1]).norm(), 1e-2 * z[0].norm());
  // the V-cycle is symmetric positive definite: r1 . B r2 = r2 . B r1, r . B r > 0; it
  // runs in single precision, so to float round-off (measured 2e-7 of r1 . B r1 here; a
  // cycle without its backward sweep misses by the order of the sums themselves)
  for (SmoothedAggregation* h : {&fresh, &refreshed}) {
    h->apply(two.matrix, r1, z[0]);
    h->apply(two.matrix, r2, w);
    EXPECT_NEAR(r1.cwiseProduct(w).sum(), r2.cwiseProduct(z[0]).sum(), 2e-6 * r1.cwiseProduct(z[0]).sum());
    EXPECT_GT(r1.cwiseProduct(z[0]).sum(), 0);
  }
}

}  // namespace
}  // namespace drape
