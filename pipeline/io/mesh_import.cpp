#include "pipeline/io/mesh_import.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>

#include <cctype>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "sim/builder/cloth_builder.h"

namespace drape {

namespace {

// the meshes under `node`, with the transforms from (not including) the root down
void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& above, bool is_root,
             std::vector<Vec3>& vertices, std::vector<Eigen::Matrix<Index, 3, 1>>& faces) {
  const aiMatrix4x4 t = is_root ? above : above * node->mTransformation;
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* m = scene->mMeshes[node->mMeshes[k]];
    const auto base = static_cast<Index>(vertices.size());
    for (unsigned v = 0; v < m->mNumVertices; ++v) {
      const aiVector3D p = t * m->mVertices[v];
      vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      faces.push_back({base + Index(face.mIndices[0]), base + Index(face.mIndices[1]), base + Index(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], t, false, vertices, faces);
}

}  // namespace

namespace {
// assimp's PLY reader loops for ever on a header without end_header or with a line it
// does not know: check the header first (ASCII keywords, at most 64 kB)
void check_ply_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // assimp says why
  std::string line;
  std::size_t read = 0;
  int n = 0;
  while (std::getline(in, line)) {
    read += line.size() + 1;
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string word = line.substr(0, line.find(' '));
    if (n == 1) {
      if (line != "ply") throw std::runtime_error(path + ": not a PLY file (its first line is not 'ply')");
      continue;
    }
    if (word == "end_header") return;
    if (word != "format" && word != "comment" && word != "obj_info" && word != "element" && word != "property")
      throw std::runtime_error(path + ": PLY header line " + std::to_string(n) + " is not a header line: '" +
                               line.substr(0, 60) + "'");
    if (read > (64u << 10)) break;
  }
  throw std::runtime_error(path + ": the PLY header has no end_header line (within its first 64 kB)");
}

bool has_extension(const std::string& path, const std::string& ext) {
  if (path.size() < ext.size()) return false;
  for (std::size_t i = 0; i < ext.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(path[path.size() - ext.size() + i])) != ext[i]) return false;
  return true;
}
}  // namespace

ImportedBody import_body(const std::string& path, const BodyPlacement& place) {
  if (has_extension(path, ".ply")) check_ply_header(path);
  Assimp::Importer importer;
  // polygons as triangles; no normals or UVs needed
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr)
    throw std::runtime_error(path + ": cannot read the mesh: " + importer.GetErrorString());
  // the file's own axes: the root node's transform, where importers put their up-axis
  // conversion (DXF, COLLADA, FBX), is left out, so every format reads the same
  std::vector<Vec3> vertices;
  std::vector<Eigen::Matrix<Index, 3, 1>> faces;
  collect(scene, scene->mRootNode, aiMatrix4x4(), true, vertices, faces);
  const Eigen::Matrix<Real, 3, 3> r = rotation_from_degrees(place.rotation_deg);
  const Real s = place.unit_m * place.scale;
  for (std::size_t k = 0; k < vertices.size(); ++k) {
    if (!vertices[k].allFinite())
      throw std::runtime_error(path + ": vertex " + std::to_string(k + 1) + " is not a finite point (NaN or infinity)");
    vertices[k] = r * (s * vertices[k]) + place.translation_m;
    if (!vertices[k].allFinite())
      throw std::runtime_error(path + ": vertex " + std::to_string(k + 1) +
                               " is not finite once placed (the scene's scale, rotation or translation is too large)");
  }
  if (faces.empty()) throw std::runtime_error(path + ": the file holds no triangles");
  ImportedBody out;
  out.mesh.vertices_m.resize(3, static_cast<Index>(vertices.size()));
  for (std::size_t v = 0; v < vertices.size(); ++v) out.mesh.vertices_m.col(static_cast<Index>(v)) = vertices[v];
  out.mesh.faces.resize(3, static_cast<Index>(faces.size()));
  for (std::size_t f = 0; f < faces.size(); ++f) out.mesh.faces.col(static_cast<Index>(f)) = faces[f];
  out.repair = repair_mesh(out.mesh, 1e-6);
  if (out.mesh.num_faces() == 0) throw std::runtime_error(path + ": every triangle of the file is degenerate");
  return out;
}

}  // namespace drape
