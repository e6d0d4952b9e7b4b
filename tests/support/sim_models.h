// Tiny models for the integrator and diagnostics tests.
#pragma once

#include "sim/core/cloth_model.h"

namespace drape::test {

/// n free particles of mass m (kg) at the origin, no links.
ClothModel free_particles(Index n, Real m);

/// Particle 0 pinned at the origin, particle 1 of mass m at (rest, 0, 0) on one stretch
/// link: stiffness k (N/m), dashpot c (N.s/m), rest length rest (m).
ClothModel spring_pair(Real m, Real k, Real c, Real rest);

}  // namespace drape::test
