#include "sim/fabric/fabric.h"

#include <cmath>
#include <stdexcept>

namespace drape {

namespace {
constexpr Real kGravity = 9.80665;  // standard gravity, m/s^2 (defines the gram-force)
}

GridConstants map_to_grid(const Fabric& f, Real du, Real dv) {
  GridConstants g;
  const Real L2 = du * du + dv * dv;
  // shear: two diagonals per cell give C66 = 2 k_d du dv / L^2 = G
  g.shear_N_per_m = f.shear_N_per_m * L2 / (2 * du * dv);
  // the diagonals also stiffen the axes and couple them: C12 = 2 k_d du dv / L^2 = G,
  // C11 gets 2 k_d du^3 / (L^2 dv), C22 gets 2 k_d dv^3 / (L^2 du)
  const Real c12 = f.shear_N_per_m;
  const Real yu = f.tensile_weft_N_per_m, yv = f.tensile_warp_N_per_m;
  // uniaxial stiffness with free contraction is C11 - C12^2 / C22: choose C11, C22 so
  // that it equals the measured values along both axes
  const Real root = std::sqrt(1 + 4 * c12 * c12 / (yu * yv));
  const Real c11 = 0.5 * yu * (1 + root), c22 = 0.5 * yv * (1 + root);
  const Real diag_u = 2 * g.shear_N_per_m * du * du * du / (L2 * dv);
  const Real diag_v = 2 * g.shear_N_per_m * dv * dv * dv / (L2 * du);
  if (c11 <= diag_u || c22 <= diag_v)
    throw std::invalid_argument("the shear rigidity is too large next to the tensile stiffness for "
                                "a particle grid to represent (an axial spring would be negative)");
  // axial links: a link along u carries a strip dv wide, so C11 = k_u du / dv + diagonals
  g.stretch_u_N_per_m = (c11 - diag_u) * dv / du;
  g.stretch_v_N_per_m = (c22 - diag_v) * du / dv;
  // hinges: energy B kappa^2 / 2 over du x dv with kappa = theta / du gives k = B dv / du
  g.bend_u_N_m = f.bending_weft_N_m * dv / du;
  g.bend_v_N_m = f.bending_warp_N_m * du / dv;
  return g;
}

Real grid_tensile_at(const Fabric& f, Real angle) {
  // the mapped grid's stiffness (Voigt 11, 22, 66 with C12 = C66 = G) is the same for
  // any spacing; invert it and project the compliance on the pulling direction
  const Real g = f.shear_N_per_m, yu = f.tensile_weft_N_per_m, yv = f.tensile_warp_N_per_m;
  const Real root = std::sqrt(1 + 4 * g * g / (yu * yv));
  const Real c11 = 0.5 * yu * (1 + root), c22 = 0.5 * yv * (1 + root), c12 = g;
  const Real det = c11 * c22 - c12 * c12;
  const Real s11 = c22 / det, s22 = c11 / det, s12 = -c12 / det, s66 = 1 / g;
  const Real c = std::cos(angle), s = std::sin(angle);
  const Real compliance = s11 * c * c * c * c + s22 * s * s * s * s + (2 * s12 + s66) * c * c * s * s;
  return 1 / compliance;
}

namespace units {
Real density_from_g_m2(Real g) { return g * 1e-3; }
Real tensile_from_kes_emt(Real emt) { return 500 * kGravity * 1e-3 / 1e-2 / (emt / 100); }
Real shear_from_kes_g(Real g) { return g * kGravity * 1e-3 / 1e-2 * 180 / M_PI; }
Real bending_from_kes_b(Real b) { return b * kGravity * 1e-3 * 1e-4 / 1e-2; }
Real bending_from_bending_length(Real c_cm, Real w) { return w * kGravity * std::pow(c_cm * 1e-2, 3); }
}  // namespace units

}  // namespace drape
