#include "pipeline/io/mesh_export.h"

#include <assimp/Exporter.hpp>
#include <assimp/material.h>
#include <assimp/scene.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "pipeline/io/atomic_file.h"

namespace drape {

namespace {

// the groups as (name, first, end) triangle ranges; one unnamed group when there are none
struct Range {
  std::string name;
  Index first, end;
};

std::vector<Range> ranges(const MeshFrame& f) {
  std::vector<Range> out;
  const Index t = static_cast<Index>(f.triangles.cols());
  if (f.groups.empty()) return {{"cloth", 0, t}};
  for (std::size_t g = 0; g < f.groups.size(); ++g)
    out.push_back({f.groups[g].first, f.groups[g].second, g + 1 < f.groups.size() ? f.groups[g + 1].second : t});
  return out;
}

std::string dxf(const MeshFrame& f) {
  std::string s = "0\nSECTION\n2\nHEADER\n9\n$INSUNITS\n70\n4\n0\nENDSEC\n0\nSECTION\n2\nENTITIES\n";
  char buf[64];
  auto num = [&](int code, Real v) {
    std::snprintf(buf, sizeof buf, "%d\n%.6f\n", code, v);
    s += buf;
  };
  for (const Range& r : ranges(f))
    for (Index t = r.first; t < r.end; ++t) {
      s += "0\n3DFACE\n8\n" + r.name + "\n";
      for (int c = 0; c < 4; ++c) {
        const Vec3 p = f.positions_m.col(f.triangles(c < 3 ? c : 2, t));
        num(10 + c, 1000 * p.x());   // mm, z up
        num(20 + c, -1000 * p.z());
        num(30 + c, 1000 * p.y());
      }
    }
  // the named polylines (a garment's seams) as LINE entities, a layer per name
  for (const MeshFrame::Lines& g : f.lines)
    for (const std::vector<Index>& line : g.polylines)
      for (std::size_t k = 0; k + 1 < line.size(); ++k) {
        s += "0\nLINE\n8\n" + g.name + "\n";
        for (int c = 0; c < 2; ++c) {
          const Vec3 p = f.positions_m.col(line[k + static_cast<std::size_t>(c)]);
          num(10 + c, 1000 * p.x());
          num(20 + c, -1000 * p.z());
          num(30 + c, 1000 * p.y());
        }
      }
  return s + "0\nENDSEC\n0\nEOF\n";
}

// an aiScene of one mesh per group (assimp frees what it owns in ~aiScene)
std::unique_ptr<aiScene> ai_scene(const MeshFrame& f, Real unit_per_m = 1) {
  auto scene = std::make_unique<aiScene>();
  const std::vector<Range> rs = ranges(f);
  scene->mMaterials = new aiMaterial*[1];
  scene->mMaterials[0] = new aiMaterial();
  scene->mNumMaterials = 1;
  scene->mMeshes = new aiMesh*[rs.size()];
  scene->mNumMeshes = static_cast<unsigned>(rs.size());
  scene->mRootNode = new aiNode("garment");
  scene->mRootNode->mChildren = new aiNode*[rs.size()];
  scene->mRootNode->mNumChildren = static_cast<unsigned>(rs.size());
  const bool uv = f.uv_m.cols() == f.positions_m.cols();
  for (std::size_t g = 0; g < rs.size(); ++g) {
    // each mesh its own vertices (those its triangles use), in first-use order
    std::vector<Index> local(static_cast<std::size_t>(f.positions_m.cols()), -1);
    std::vector<Index> used;
    for (Index t = rs[g].first; t < rs[g].end; ++t)
      for (int c = 0; c < 3; ++c)
        if (local[static_cast<std::size_t>(f.triangles(c, t))] < 0) {
          local[static_cast<std::size_t>(f.triangles(c, t))] = static_cast<Index>(used.size());
          used.push_back(f.triangles(c, t));
        }
    aiMesh* m = new aiMesh();
    scene->mMeshes[g] = m;
    m->mName = rs[g].name;
    m->mMaterialIndex = 0;
    m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    m->mNumVertices = static_cast<unsigned>(used.size());
    m->mVertices = new aiVector3D[used.size()];
    if (uv) {
      m->mTextureCoords[0] = new aiVector3D[used.size()];
      m->mNumUVComponents[0] = 2;
    }
    for (std::size_t v = 0; v < used.size(); ++v) {
      const Vec3 p = f.positions_m.col(used[v]);
      m->mVertices[v] = aiVector3D(float(unit_per_m * p.x()), float(unit_per_m * p.y()), float(unit_per_m * p.z()));
      if (uv) m->mTextureCoords[0][v] = aiVector3D(float(f.uv_m(0, used[v])), float(f.uv_m(1, used[v])), 0);
    }
    m->mNumFaces = static_cast<unsigned>(rs[g].end - rs[g].first);
    m->mFaces = new aiFace[m->mNumFaces];
    for (Index t = rs[g].first; t < rs[g].end; ++t) {
      aiFace& face = m->mFaces[t - rs[g].first];
      face.mNumIndices = 3;
      face.mIndices = new unsigned[3];
      for (int c = 0; c < 3; ++c) face.mIndices[c] = static_cast<unsigned>(local[static_cast<std::size_t>(f.triangles(c, t))]);
    }
    aiNode* node = new aiNode(rs[g].name);
    node->mParent = scene->mRootNode;
    node->mMeshes = new unsigned[1]{static_cast<unsigned>(g)};
    node->mNumMeshes = 1;
    scene->mRootNode->mChildren[g] = node;
  }
  return scene;
}

}  // namespace

std::vector<std::string> export_formats() { return {"obj", "dxf", "glb", "fbx"}; }

void export_mesh(const MeshFrame& frame, const std::string& format, const std::filesystem::path& out) {
  if (format == "obj") {
    write_obj_frame(out, frame, "drape export");
    return;
  }
  if (format == "dxf") {
    write_file_atomic(out, dxf(frame));
    return;
  }
  // glTF: metres (its unit); FBX: ASCII (assimp 5.2's binary FBX does not read back: "block
  // offset is out of range"), in centimetres, FBX's own unit, which the file's
  // UnitScaleFactor of 1 declares
  const char* id = format == "glb" ? "glb2" : format == "fbx" ? "fbxa" : nullptr;
  if (id == nullptr) throw std::invalid_argument("unknown export format '" + format + "' (expected obj, dxf, glb or fbx)");
  const std::unique_ptr<aiScene> scene = ai_scene(frame, format == "fbx" ? 100 : 1);
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), id);
  if (blob == nullptr) throw std::runtime_error(out.string() + ": cannot export " + format + ": " + exporter.GetErrorString());
  if (blob->next != nullptr)
    throw std::runtime_error(out.string() + ": the " + format + " exporter wrote more than one file");
  write_file_atomic(out, std::string_view(static_cast<const char*>(blob->data), blob->size));
}

}  // namespace drape
