#include "pipeline/scene/bodies.h"

#include <stdexcept>
#include <string>

#include "pipeline/io/mesh_import.h"
#include "sim/mesh/dress_form.h"

namespace drape {

TriangleMesh collider_mesh(const ColliderDesc& c, MeshRepair* repair) {
  if (c.type == ColliderType::dress_form) {
    if (repair) *repair = MeshRepair{};
    return make_dress_form(c.dress_form);
  }
  ImportedBody body = import_body(c.file, c.placement);
  if (repair) *repair = body.repair;
  return std::move(body.mesh);
}

std::vector<BodyFrame> collider_mesh_sequence(const ColliderDesc& c, const TriangleMesh& first) {
  std::vector<BodyFrame> frames;
  for (const auto& [t, file] : c.sequence) {
    ImportedBody b = import_body(file, c.placement);
    if (b.mesh.vertices_m.cols() != first.vertices_m.cols() || b.mesh.faces != first.faces)
      throw std::runtime_error(file + ": the frame at t_s = " + std::to_string(t) + " has " +
                               std::to_string(b.mesh.vertices_m.cols()) + " vertices and " +
                               std::to_string(b.mesh.num_faces()) + " faces (after repair), the first frame " +
                               std::to_string(first.vertices_m.cols()) + " and " + std::to_string(first.num_faces()) +
                               ": a mesh sequence needs one topology");
    frames.push_back({t, std::move(b.mesh.vertices_m)});
  }
  return frames;
}

}  // namespace drape
