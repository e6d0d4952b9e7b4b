// Turns a SceneDesc into a Simulator with exactly the components the scene names.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pipeline/scene/scene.h"
#include "sim/simulator.h"

namespace drape {

/// Builds the model, the forces (springs of each existing link family; gravity and air
/// drag only when the scene has them), the colliders and the integrator. The energy
/// divergence limit is the scene's whole energy budget: M |g| times the diagonal of the
/// box holding the cloth and colliders, plus 1 J.
std::unique_ptr<Simulator> build_simulation(const SceneDesc& scene);

/// The triangle mesh of a "mesh" (imported, repaired: what the repair did in *repair) or
/// "dress_form" collider.
TriangleMesh collider_mesh(const ColliderDesc& c, MeshRepair* repair = nullptr);

/// The integrator settings a scene gives (Merson's tolerance, the CG stop).
IntegratorOptions integrator_options(const SceneDesc& scene);

}  // namespace drape
