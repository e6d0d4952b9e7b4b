// Membrane elements (cells the links cannot carry): the St Venant-Kirchhoff triangle's
// forces and stiffness against finite differences of its energy, its stiffness against the
// fabric's uniaxial stiffness at every angle, the patch test on a sheet built of nothing
// but membrane cells, the implicit matrix's blocks, and what the builder does with
// each off_grain_cells choice.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "sim/builder/cloth_builder.h"
#include "sim/core/diagnostics.h"
#include "sim/fabric/fabric.h"
#include "sim/forces/membrane_force.h"
#include "sim/forces/spring_force.h"
#include "sim/linalg/system_matrix.h"

namespace drape {
namespace {

using Dense = Eigen::MatrixXd;

// A fabric whose links cannot carry even a square cell: shear far above what the weft's
// tensile stiffness leaves for the diagonals (test_fabric's FabricMapping example)
Fabric unrepresentable() {
  Fabric f;
  f.density_kg_m2 = 0.2;
  f.tensile_weft_N_per_m = 100;
  f.tensile_warp_N_per_m = 10000;
  f.shear_N_per_m = 1000;
  f.bending_weft_N_m = f.bending_warp_N_m = 1e-6;
  return f;
}

// a full nu x nv grid of spacing h from (0, 0), flat in the x-y plane: a panel, so that
// the test chooses what its cells get
PanelSpec grid_panel(const Fabric& f, Index nu, Index nv, Real h, Real grain_deg, PanelSpec::OffGrainCells cells) {
  PanelSpec p;
  p.fabric = f;
  p.grain_angle_deg = grain_deg;
  p.off_grain_cells = cells;
  p.grid.count_u = nu;
  p.grid.count_v = nv;
  p.grid.uv_m.resize(2, nu * nv);
  for (Index v = 0; v < nv; ++v)
    for (Index u = 0; u < nu; ++u) p.grid.uv_m.col(p.grid.lattice(u, v)) << Real(u) * h, Real(v) * h;
  p.grid.present.assign(static_cast<std::size_t>(nu * nv), 1);
  return p;
}

ClothModel sheet_of(const Fabric& f, Index nu, Index nv, Real h, Real grain_deg,
                    PanelSpec::OffGrainCells cells = PanelSpec::OffGrainCells::membrane) {
  ClothBuilder b;
  b.add_panel(grid_panel(f, nu, nv, h, grain_deg, cells));
  return b.finalize();
}

// one triangle of random shape with the stiffness of a fabric at 30 degrees to its axes
MembraneSet one_triangle(std::mt19937& rng) {
  std::uniform_real_distribution<Real> u(-1, 1);
  const Vec2 a(0, 0), b(0.01 + 0.002 * u(rng), 0.003 * u(rng)), c(0.004 * u(rng), 0.012 + 0.002 * u(rng));
  MembraneSet s;
  s.a = {0};
  s.b = {1};
  s.c = {2};
  const Vec2 eb = b - a, ec = c - a;
  const Real det = eb.x() * ec.y() - eb.y() * ec.x();
  s.area_m2 = {det / 2};
  s.rest_inverse = {{ec.y() / det, -eb.y() / det, -ec.x() / det, eb.x() / det}};
  Fabric f;
  f.tensile_weft_N_per_m = 2000;
  f.tensile_warp_N_per_m = 800;
  f.shear_N_per_m = 60;
  s.stiffness_N_per_m = {membrane_stiffness(f, 30 * M_PI / 180)};
  return s;
}

Matrix3X placed(const MembraneSet& s, Real stretch, Real squeeze) {
  // the rest triangle, stretched along x and squeezed along y, then turned in space
  Matrix3X x(3, 3);
  x.col(0).setZero();
  const auto& r = s.rest_inverse[0];
  const Real det = 1 / (r[0] * r[3] - r[1] * r[2]);
  const Vec2 eb(r[3] * det, -r[1] * det), ec(-r[2] * det, r[0] * det);  // [eb ec] = (D^-1)^-1
  x.col(1) = Vec3((1 + stretch) * eb.x(), (1 - squeeze) * eb.y(), 0);
  x.col(2) = Vec3((1 + stretch) * ec.x(), (1 - squeeze) * ec.y(), 0);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  return turn * x;
}

TEST(Membrane, ForcesAreMinusTheEnergysGradientAndTheStiffnessItsHessian) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const MembraneSet s = one_triangle(rng);
    // stretched both ways (the stress is tensile: the projected stiffness is exact)
    const Matrix3X x = placed(s, 0.03, -0.01);
    MembraneElement e;
    membrane_element(s, 0, x, true, e);
    const Real eps = 1e-7;
    for (int p = 0; p < 3; ++p)
      for (int d = 0; d < 3; ++d) {
        Matrix3X xp = x, xm = x;
        xp(d, p) += eps;
        xm(d, p) -= eps;
        MembraneElement ep, em;
        membrane_element(s, 0, xp, false, ep);
        membrane_element(s, 0, xm, false, em);
        const Real scale = e.force_N[0].norm() + e.force_N[1].norm() + e.force_N[2].norm();
        EXPECT_NEAR(e.force_N[p][d], -(ep.energy_J - em.energy_J) / (2 * eps), 1e-6 * scale) << p << d;
        for (int q = 0; q < 3; ++q) {
          // column (p, d) of the stiffness: -d force_q / d x_(p, d)
          const Vec3 column = -(ep.force_N[q] - em.force_N[q]) / (2 * eps);
          EXPECT_LT((e.stiffness[q][p].col(d) - column).norm(), 1e-6 * e.stiffness[q][q].norm()) << q << p << d;
        }
      }
    // the energy of the homogeneous strain: A e.C e / 2 with e from the stretch alone
    EXPECT_GT(e.energy_J, 0);
    // a rigid motion stores nothing and pushes nothing
    membrane_element(s, 0, placed(s, 0, 0), false, e);
    EXPECT_NEAR(e.energy_J, 0, 1e-20);
    for (int p = 0; p < 3; ++p) EXPECT_LT(e.force_N[p].norm(), 1e-12);
  }
}

TEST(Membrane, UnderCompressionTheProjectedStiffnessStaysPositiveSemidefinite) {
  std::mt19937 rng(5);
  const MembraneSet s = one_triangle(rng);
  for (const auto& [stretch, squeeze] : {std::pair{-0.05, 0.0}, std::pair{0.04, 0.06}, std::pair{-0.02, 0.03}}) {
    MembraneElement e;
    membrane_element(s, 0, placed(s, stretch, squeeze), true, e);
    Dense k(9, 9);
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) k.block<3, 3>(3 * p, 3 * q) = e.stiffness[p][q];
    EXPECT_LT((k - k.transpose()).norm(), 1e-9 * k.norm());
    const Real lowest = Eigen::SelfAdjointEigenSolver<Dense>(k).eigenvalues().minCoeff();
    EXPECT_GE(lowest, -1e-9 * k.norm()) << stretch << " " << squeeze;
  }
}

TEST(Membrane, TheStiffnessIsTheFabricsUniaxialStiffnessAtEveryAngle) {
  // pulled along the first axis with free contraction the sheet carries 1 / S11 (S = C^-1):
  // on the grain the measured tensile stiffness, at any angle the same as the links'
  // prediction (grid_tensile_at), so cells of either kind are one material
  const Fabric f = unrepresentable();
  for (Real deg : {0.0, 15.0, 30.0, 45.0, 60.0, 90.0}) {
    const std::array<Real, 6> c = membrane_stiffness(f, deg * M_PI / 180);
    Eigen::Matrix3d C;
    C << c[0], c[2], c[4], c[2], c[1], c[5], c[4], c[5], c[3];
    const Real along = 1 / C.inverse()(0, 0);
    EXPECT_NEAR(along / grid_tensile_at(f, deg * M_PI / 180), 1, 1e-12) << deg;
    if (deg == 0) {
      EXPECT_NEAR(along, f.tensile_weft_N_per_m, 1e-9);
      EXPECT_NEAR(1 / C.inverse()(1, 1), f.tensile_warp_N_per_m, 1e-7);
      EXPECT_EQ(c[2], f.shear_N_per_m);
      EXPECT_EQ(c[3], f.shear_N_per_m);
    }
  }
}

TEST(Membrane, ASheetOfMembraneCellsPassesThePatchTest) {
  // every cell fails the links' mapping, so every cell is two membrane elements: a
  // homogeneous deformation x = F X leaves every interior particle without force and
  // stores the continuum's energy A W(E) exactly, on the grain and at 30 degrees
  const Fabric f = unrepresentable();
  EXPECT_THROW(map_to_grid(f, 0.01, 0.01), std::invalid_argument);
  for (Real grain : {0.0, 30.0}) {
    const Index nu = 6, nv = 5;
    const Real h = 0.01;
    const ClothModel m = sheet_of(f, nu, nv, h, grain);
    ASSERT_EQ(m.panels.size(), 1u);
    EXPECT_EQ(m.panels[0].cells_membrane, (nu - 1) * (nv - 1));
    EXPECT_EQ(m.membranes.size(), 2 * (nu - 1) * (nv - 1));
    ASSERT_EQ(m.links.size(), 1u);  // stretch links (hinges and dashpots) only, of no stiffness
    for (Real k : m.links[0].stiffness_N_per_m) EXPECT_EQ(k, 0);
    EXPECT_GT(m.hinges.size(), 0);
    validate_model(m);
    Eigen::Matrix<Real, 3, 2> F;
    F << 1.02, 0.01, -0.005, 0.97, 0.003, 0.002;
    Matrix3X x(3, m.num_particles);
    for (Index p = 0; p < m.num_particles; ++p) x.col(p) = F * m.rest_uv_m.col(p);
    const Eigen::Matrix2d E = 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity());
    const std::array<Real, 6> c = membrane_stiffness(f, grain * M_PI / 180);
    const Eigen::Vector3d e(E(0, 0), E(1, 1), 2 * E(0, 1));
    Eigen::Matrix3d C;
    C << c[0], c[2], c[4], c[2], c[1], c[5], c[4], c[5], c[3];
    const Real area = h * (nu - 1) * h * (nv - 1);
    MembraneForce membrane;
    EXPECT_NEAR(membrane.potential_energy(m, x) / (area * 0.5 * e.dot(C * e)), 1, 1e-12) << grain;
    Matrix3X force = Matrix3X::Zero(3, m.num_particles);
    membrane.add_force(m, x, x, force);
    Real edge = 0, interior = 0;
    for (Index j = 0; j < nv; ++j)
      for (Index i = 0; i < nu; ++i) {
        const Real n = force.col(i + nu * j).norm();
        (i == 0 || j == 0 || i == nu - 1 || j == nv - 1 ? edge : interior) = std::max(
            i == 0 || j == 0 || i == nu - 1 || j == nv - 1 ? edge : interior, n);
      }
    EXPECT_GT(edge, 0);
    EXPECT_LT(interior, 1e-12 * edge) << grain;
  }
}

TEST(Membrane, TheImplicitMatrixHoldsTheElementsBlocksWithTheLinksAndHinges) {
  // a sheet of membrane cells in the system matrix: its blocks against central
  // differences of the summed forces (stretched, so the stress is tensile and exact)
  const ClothModel m = sheet_of(unrepresentable(), 4, 3, 0.01, 20);
  ForceSet forces;
  add_spring_forces(m, forces);
  ASSERT_NE(forces.find<MembraneForce>(), nullptr);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.4, Vec3(0, 1, 1).normalized()).toRotationMatrix();
  Matrix3X x = m.rest_position_m;
  for (Index p = 0; p < m.num_particles; ++p) x.col(p) = r * Vec3(1.02 * x(0, p), 1.01 * x(1, p), 0);
  const Matrix3X v = Matrix3X::Zero(3, m.num_particles);
  SystemMatrix sys = SystemMatrix::for_model(m);
  EXPECT_EQ(static_cast<Index>(sys.membrane_slots.size()), 9 * m.membranes.size());
  forces.add_jacobians(m, x, v, 1, 0, sys);
  const Dense exact = sys.matrix.to_dense();
  const Index n = m.num_particles;
  Dense fd(3 * n, 3 * n);
  Matrix3X fp(3, n), fm(3, n);
  for (Index col = 0; col < 3 * n; ++col) {
    Matrix3X xp = x, xm = x;
    xp(col % 3, col / 3) += 1e-7;
    xm(col % 3, col / 3) -= 1e-7;
    forces.compute(m, xp, v, fp);
    forces.compute(m, xm, v, fm);
    fp -= fm;
    fd.col(col) = -Eigen::Map<const VectorX>(fp.data(), 3 * n) / 2e-7;
  }
  EXPECT_LT((exact - fd).norm(), 1e-6 * fd.norm());
  // the stable step bound sees the membranes (the links have no stiffness)
  EXPECT_LT(stable_step_bound(m), 1);
}

TEST(Membrane, EachOffGrainChoiceDoesWhatItSays) {
  // membrane (the default): built, counted; error: refused naming the cell; nearest: no
  // angle fits a square of this fabric either, so refused too
  const Fabric f = unrepresentable();
  EXPECT_EQ(sheet_of(f, 3, 3, 0.01, 0).panels[0].cells_membrane, 4);
  try {
    sheet_of(f, 3, 3, 0.01, 0, PanelSpec::OffGrainCells::error);
    ADD_FAILURE() << "built";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cell (0, 0)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("membrane"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sheet_of(f, 3, 3, 0.01, 0, PanelSpec::OffGrainCells::nearest), std::invalid_argument);
  // a folded cell (its middle node pulled past a corner) fits no material: an error
  // naming the cell, not a membrane turned inside out
  {
    PanelSpec p = grid_panel(f, 3, 3, 0.01, 0, PanelSpec::OffGrainCells::membrane);
    p.name = "folded";
    p.grid.uv_m.col(4) = Vec2(-0.005, -0.005);  // the centre node beyond corner (0, 0)
    ClothBuilder b;
    b.add_panel(std::move(p));
    try {
      b.finalize();
      ADD_FAILURE() << "a folded cell was built";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("panel 'folded', cell (0, 0): the cell is folded"), std::string::npos)
          << e.what();
    }
  }
  // a fabric the links can carry gets no membranes under any choice
  Fabric plain;
  for (auto cells : {PanelSpec::OffGrainCells::membrane, PanelSpec::OffGrainCells::error}) {
    const ClothModel m = sheet_of(plain, 4, 4, 0.01, 0, cells);
    EXPECT_EQ(m.membranes.size(), 0);
    EXPECT_EQ(m.panels[0].cells_membrane, 0);
  }
}

// A fabric the links carry on a square cell (shirting-like: Y 5,500 N/m, G 112 N/m)
Fabric shirting() {
  Fabric f;
  f.density_kg_m2 = 0.125;
  f.tensile_weft_N_per_m = f.tensile_warp_N_per_m = 5500;
  f.shear_N_per_m = 112;
  f.bending_weft_N_m = f.bending_warp_N_m = 9.8e-6;
  return f;
}

TEST(Membrane, InPlaneMembraneGivesEveryCellTrianglesThatFoldFreelyAlongTheirEdges) {
  // in_plane = membrane: every cell of a fabric the links could carry becomes two
  // membrane elements (off_grain_cells does not apply); the links keep no stiffness
  const Fabric f = shirting();
  const Real h = 0.005;
  {
    PanelSpec p = grid_panel(f, 4, 3, h, 0, PanelSpec::OffGrainCells::error);
    p.in_plane = PanelSpec::InPlane::membrane;
    ClothBuilder b;
    b.add_panel(std::move(p));
    const ClothModel m = b.finalize();
    EXPECT_EQ(m.panels[0].cells_membrane, 6);
    EXPECT_EQ(m.membranes.size(), 12);
    ASSERT_EQ(m.links.size(), 1u);  // stretch links (hinges, dashpots) only
    for (Real k : m.links[0].stiffness_N_per_m) EXPECT_EQ(k, 0);
    EXPECT_GT(m.hinges.size(), 0);
    validate_model(m);
  }
  {
    // a [cloth] sheet the same way
    SheetSpec sheet;
    sheet.fabric = f;
    sheet.width_m = 3 * h;
    sheet.height_m = 2 * h;
    sheet.count_u = 4;
    sheet.count_v = 3;
    sheet.in_plane = InPlane::membrane;
    ClothBuilder b;
    b.add_sheet(sheet);
    const ClothModel m = b.finalize();
    EXPECT_EQ(m.membranes.size(), 12);
    EXPECT_EQ(m.panels[0].cells_membrane, 6);
  }
  // one cell folded by an angle along the diagonal its triangles share (nodes 0 and 3):
  // both triangles move rigidly, so the membrane stores nothing, while the links' other
  // diagonal (nodes 1 and 2) shortens from h sqrt(2) to h sqrt(2) cos(angle / 2) and,
  // with k_d = G on a square cell (sim/fabric/README.md), stores G (h sqrt(2) (1 - cos(angle / 2)))^2 / 2:
  // a resistance to folding that the fabric does not have, of the fourth order in the
  // angle and so, for a given curvature (angle = h kappa), fading as h^4 per area
  for (Real angle : {0.3, 1.0}) {
    Matrix3X x(3, 4);
    x.setZero();
    x.col(0) << 0, 0, 0;
    x.col(1) << h, 0, 0;
    x.col(2) << 0, h, 0;
    x.col(3) << h, h, 0;
    // node 2 turned about the diagonal's axis through node 0 by `angle` (Rodrigues)
    const Vec3 axis = Vec3(1, 1, 0).normalized();
    const Vec3 r = x.col(2);
    x.col(2) = r * std::cos(angle) + axis.cross(r) * std::sin(angle) + axis * axis.dot(r) * (1 - std::cos(angle));
    PanelSpec membrane_panel = grid_panel(f, 2, 2, h, 0, PanelSpec::OffGrainCells::membrane);
    membrane_panel.in_plane = PanelSpec::InPlane::membrane;
    ClothBuilder bm;
    bm.add_panel(std::move(membrane_panel));
    const ClothModel mm = bm.finalize();
    ASSERT_EQ(mm.membranes.size(), 2);
    const Real flat_scale = 0.5 * f.tensile_weft_N_per_m * h * h * 1e-6;  // a strain of 1e-3 over the cell
    EXPECT_LT(std::abs(MembraneForce().potential_energy(mm, x)), 1e-9 * flat_scale) << angle;
    ClothBuilder bl;
    bl.add_panel(grid_panel(f, 2, 2, h, 0, PanelSpec::OffGrainCells::membrane));
    const ClothModel ml = bl.finalize();
    ASSERT_EQ(ml.membranes.size(), 0);
    Real links = 0;
    for (Index s = 0; s < static_cast<Index>(ml.links.size()); ++s)
      links += SpringForce(ml, s, ml.links[static_cast<std::size_t>(s)].family).potential_energy(ml, x);
    const Real shortening = h * std::sqrt(2.0) * (1 - std::cos(angle / 2));
    EXPECT_NEAR(links / (0.5 * f.shear_N_per_m * shortening * shortening), 1, 1e-9) << angle;
  }
}

}  // namespace
}  // namespace drape
