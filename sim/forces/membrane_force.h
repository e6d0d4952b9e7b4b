// MembraneForce: the membrane elements of cells whose in-plane stiffness the links cannot
// carry (ClothModel::membranes), as St Venant-Kirchhoff triangles.
#pragma once

#include "sim/forces/force.h"

namespace drape {

/// One membrane triangle evaluated at a position: with F the deformation gradient of the
/// triangle (3 x 2, from the rest layout's axes), the Green strain E = (F^T F - I) / 2 in
/// Voigt form e = [E11, E22, 2 E12], the stress s = C e with the triangle's stiffness C
/// (MembraneSet::stiffness_N_per_m) and the energy W = A e.s / 2 (A the rest area). For
/// small strains this is the linear orthotropic sheet the links of a regular cell stand
/// for; unlike the links it holds for a triangle of any shape and any angle to the grain.
struct MembraneElement {
  Real energy_J = 0;
  Vec3 force_N[3];  ///< -dW/dx at the corners a, b, c
  /// d^2W / dx_n dx_m (n, m over a, b, c) with the geometric term's compressive stress
  /// dropped (the stress's negative eigenvalue set to 0), so the sum is positive
  /// semidefinite; only when asked for
  Mat3 stiffness[3][3];
};

/// Evaluates triangle k of `set` at positions x (3 x N); the stiffness blocks too when
/// `with_stiffness`.
void membrane_element(const MembraneSet& set, Index k, const Matrix3X& x, bool with_stiffness,
                      MembraneElement& out);

/// The sum of every membrane element's force; its Jacobian is the elements' projected
/// stiffness (no damping: the dashpots of the cells' links stay). The loops are serial,
/// in triangle order: membrane cells are mostly a panel's boundary cells (a few percent
/// of its cells; up to 17 % for a knit or leather on a 4-boundary skirt, where a threaded
/// gather like SpringForce's would pay).
class MembraneForce final : public Force {
 public:
  std::string name() const override { return "membrane"; }
  void add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X& v,
                 Matrix3X& f) const override;
  Real potential_energy(const ClothModel& model, const Matrix3X& x) const override;
  void add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X& v, Real alpha,
                    Real beta, SystemMatrix& a) const override;
};

}  // namespace drape
