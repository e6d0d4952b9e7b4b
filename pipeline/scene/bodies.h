// A scene's bodies as triangle meshes: imported (and repaired) or generated, and a
// deforming body's frames. The one place the simulation (build_simulation) and the
// pictures (pipeline/draw) get their bodies from, so both see the same surfaces.
#pragma once

#include <vector>

#include "pipeline/scene/scene.h"
#include "sim/collision/moving_body.h"
#include "sim/collision/triangle_mesh.h"

namespace drape {

/// The triangle mesh of a "mesh" (imported, repaired: what the repair did in *repair) or
/// "dress_form" collider.
TriangleMesh collider_mesh(const ColliderDesc& c, MeshRepair* repair = nullptr);

/// The frames of a deforming "mesh" collider (its `sequence`), each imported, placed and
/// repaired like the first; `first` is collider_mesh(c). Throws std::runtime_error naming
/// a file whose mesh (after repair) does not have the first one's vertices and faces.
std::vector<BodyFrame> collider_mesh_sequence(const ColliderDesc& c, const TriangleMesh& first);

}  // namespace drape
