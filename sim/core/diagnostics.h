// Diagnostics: per-frame metrics, the stable step bound and divergence errors.
#pragma once

#include <stdexcept>
#include <string>

#include "sim/core/cloth_model.h"
#include "sim/core/cloth_state.h"

namespace drape {

/// Stretch of the stretch links (docs/model.md, section 6: growth of particle distances over
/// the rest state), in percent. Compressed links count as 0 stretch.
struct StretchMetrics {
  Real max_pct = 0;       ///< largest strain of any stretch link, %
  Real mean_pct = 0;      ///< mean of max(strain, 0) over stretch links, %
  Real max_weft_pct = 0;  ///< largest strain of links along the weft (horizontal), %
  Real max_warp_pct = 0;  ///< largest strain of links along the warp (vertical), %
  Real mean_weft_pct = 0; ///< mean of max(strain, 0) over links along the weft, %
  Real mean_warp_pct = 0; ///< mean of max(strain, 0) over links along the warp, %
};

/// Largest |90 degrees - angle between the weft and warp edges| at any grid node of any
/// panel, in degrees (the shear angle of the picture-frame test).
Real max_shear_angle_deg(const ClothModel& model, const Matrix3X& x);

/// Stretch metrics of state x (3 x N, m). All zero if the model has no stretch links.
StretchMetrics measure_stretch(const ClothModel& model, const Matrix3X& x);

/// Largest particle speed, m/s.
Real max_speed(const Matrix3X& v);

/// Kinetic energy sum m |v|^2 / 2 of the free particles, J.
Real kinetic_energy(const ClothModel& model, const Matrix3X& v);

/// True if every position and velocity is finite.
bool all_finite(const ClothState& s);

/// omega_max + gamma_max of stable_step_bound(), 1/s: a method stable for omega h < c
/// is stable for h < c / rate. 0 when no free particle has links.
Real stiffness_rate_bound(const ClothModel& model);

/// The hinges' part of that bound alone: omega_max of the bending (rad/s, Gershgorin on
/// the hinges' linearised stiffness over the masses, as in stiffness_rate_bound); 0
/// without hinges. Where the implicit methods leave the bending out of their matrix
/// (IntegratorOptions::implicit_bending), it acts as in symplectic Euler, stable for
/// omega h < 2.
Real bending_rate_bound(const ClothModel& model);

/// Whether the bending may act explicitly in an implicit method at step h_s: h omega <=
/// kExplicitBendingLimit for omega the bending_rate_bound(): 0.9 of symplectic Euler's
/// limit 2, the margin step_s = "auto" leaves on the links. The bound is Gershgorin's at
/// rest, tight on a free flat grid; folds stiffen a hinge beyond it, particles held on a
/// body cannot move across it (the 1 cm skirt, at 1.74 of the bound at 2 ms, ran stable
/// explicit at 3 ms and 6 ms too: docs/garments.md).
constexpr Real kExplicitBendingLimit = 1.8;
bool explicit_bending_stable(const ClothModel& model, Real h_s);

/// Upper bound on the highest angular frequency of the linearised link network
/// (Gershgorin, docs/model.md, "Facts the code relies on"): omega_max^2 <= max_i (2/m_i) sum_j k_ij,
/// with the dashpots' rate gamma_max = max_i (2/m_i) sum_j c_ij. The returned step,
/// 2 / (omega_max + gamma_max) in s, keeps leapfrog (stable for omega h < 2) stable.
/// Infinite when no free particle has links.
Real stable_step_bound(const ClothModel& model);

/// Throws std::invalid_argument naming the first defect that makes a model unusable:
/// a link or hinge whose rest length is not positive (coincident particles in the rest
/// layout), a negative or non-finite stiffness, damping or mass, a free particle without
/// mass, or an index out of range.
void validate_model(const ClothModel& model);

/// Thrown when a run diverges: carries the step, the time and a step that would be stable.
class DivergenceError : public std::runtime_error {
 public:
  DivergenceError(const std::string& what, std::int64_t step, Real t_s, Real h_s,
                  Real h_stable_s);
  std::int64_t step;
  Real t_s, h_s, h_stable_s;

 protected:
  struct Message {};  // the message given whole
  DivergenceError(Message, const std::string& message, std::int64_t step, Real t_s, Real h_s);
};

/// Thrown when an implicit step's linear solve does not meet its tolerance even at its
/// hard cap (kCgHardCapFactor x cg_max_iterations): a wrong answer is never passed on.
/// A DivergenceError, so the run stops the same way (exit status 3, frames kept); the
/// message names the step, the time and what would converge.
class SolverError : public DivergenceError {
 public:
  SolverError(const std::string& what, std::int64_t step, Real t_s, Real h_s);
};

}  // namespace drape
