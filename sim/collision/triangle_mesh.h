// TriangleMesh: a rigid body's surface, and the repairs an imported mesh needs.
#pragma once

#include <string>
#include <vector>

#include "sim/core/types.h"

namespace drape {

using Faces = Eigen::Matrix<Index, 3, Eigen::Dynamic>;

/// Vertices (3 x V, m) and faces (3 x F vertex indices, counter-clockwise seen from
/// outside once repaired).
struct TriangleMesh {
  Matrix3X vertices_m;
  Faces faces;
  Index num_faces() const { return static_cast<Index>(faces.cols()); }
};

/// What repair_mesh() found and did.
struct MeshRepair {
  /// vertices at exactly an earlier one's point, joined to it: how STL stores every face,
  /// and how the OBJ importer hands faces over; not a defect
  Index shared_vertices = 0;
  Index merged_vertices = 0;     ///< other vertices within the merge distance of an earlier one
  Index dropped_degenerate = 0;  ///< faces of (near) zero area or with a repeated vertex
  Index open_edges = 0;          ///< edges with one face (0: the mesh is closed)
  Index nonmanifold_edges = 0;   ///< edges with more than two faces
  Index flipped_faces = 0;       ///< faces turned to agree with their neighbours
  bool closed = false;           ///< no open and no non-manifold edges
  bool turned_outward = false;   ///< the whole mesh was inside out (negative volume) and was turned
  /// One line for logs and manifests.
  std::string summary() const;
};

/// Merges vertices closer than merge_m, drops degenerate faces (area below
/// (merge_m)^2 or a repeated vertex), makes the winding consistent across each connected
/// patch (breadth-first over shared edges), and for a closed mesh turns every patch so
/// that its enclosed volume is positive (normals outward). Unused vertices are kept.
MeshRepair repair_mesh(TriangleMesh& mesh, Real merge_m);

/// Unit normal of face f (from its winding), zero for a degenerate face.
Vec3 face_normal(const TriangleMesh& mesh, Index f);

/// Area-weighted vertex normals of triangles over positions x (3 x N) into `normals`
/// (3 x N, unit length; zero for vertices on no triangle or only on degenerate ones);
/// with `areas`, each vertex's share of the area (a third of its triangles', m^2). Sized
/// the same as before, nothing is allocated.
void vertex_normals_into(const Matrix3X& x, const Faces& faces, Matrix3X& normals, std::vector<Real>* areas = nullptr);

/// An edge between exactly two faces: its ends, as `face0` runs it, and the two faces
/// (face0 < face1).
struct SharedEdge {
  Index a = 0, b = 0, face0 = 0, face1 = 0;
};

/// Every edge of exactly two faces, once, ordered by face0 and then by where face0 runs
/// it (open and non-manifold edges are left out).
std::vector<SharedEdge> shared_edges(const Faces& faces);

/// The mean length of the faces' edges (each shared edge counted once per face), m.
Real mean_edge_m(const TriangleMesh& mesh);

}  // namespace drape
