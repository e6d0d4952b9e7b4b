// Strain limiting (Provot 1995, "Deformation constraints in a mass-spring model").
#pragma once

#include "sim/core/cloth_model.h"

namespace drape {

/// After a step: every stretch link longer than (1 + max_strain) times its rest length
/// is shortened to that length by moving its two ends towards each other in proportion
/// to their inverse masses (all on the free end when the other is pinned), and the
/// velocities take the same correction divided by the step h_s. Gauss-Seidel over the
/// links, `iterations` sweeps. Returns how many link corrections were made.
std::int64_t limit_strain(const ClothModel& model, Real max_strain, int iterations, Real h_s,
                          Matrix3X& x, Matrix3X& v);

}  // namespace drape
