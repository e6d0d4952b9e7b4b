// MeshGrid: the seed's contact search (docs/model.md, section 4): the body's bounding box,
// each triangle's bounding box, and a uniform grid over the body whose cells list the
// triangles overlapping them, as flat CSR arrays; and the brute-force search it is
// tested against.
#pragma once

#include <array>
#include <vector>

#include "sim/collision/geometry.h"
#include "sim/collision/triangle_mesh.h"

namespace drape {

/// The first crossing of a segment with the mesh: the face and where on the segment.
struct MeshHit {
  Index face = -1;
  SegmentHit at;
};

class MeshGrid {
 public:
  /// cells: per axis, each >= 1; margin_m widens every triangle's box (and so the grid)
  /// so that contacts within the margin of a triangle are found through its cells too.
  /// sweep: other positions of the same vertices (3 x V each, a deforming body's frames);
  /// each triangle's box then covers the triangle at every one of them and at every
  /// blend between them, so the grid stays valid while the mesh's vertices move among
  /// them (the owner updates the mesh in place).
  MeshGrid(const TriangleMesh& mesh, std::array<Index, 3> cells, Real margin_m,
           const std::vector<Matrix3X>& sweep = {});

  /// Cells per axis for this mesh: about one mean edge length per cell, but no cell
  /// narrower than min_cell_m, 1 to 128 per axis (two edges per cell was measured 1.1-1.7x
  /// slower in running drapes, where every particle near the body is queried each step;
  /// cells much narrower than a query's box make each query walk many cells:
  /// MeshCollider::automatic_cells).
  static std::array<Index, 3> automatic_cells(const TriangleMesh& mesh, Real min_cell_m = 0);

  /// What a query marks: the query that last tested each face. A query run without one
  /// uses the grid's own (so it is not thread-safe); threads querying at once pass their
  /// own, made by scratch(). Each on its own cache line: threads bumping neighbouring
  /// counters would otherwise pass the line back and forth on every query.
  struct alignas(64) Scratch {
    std::vector<std::uint32_t> stamp;
    std::uint32_t query = 0;
  };
  Scratch scratch() const { return Scratch{std::vector<std::uint32_t>(face_box_.size(), 0u), 0}; }

  /// The earliest crossing of p -> q with any face (face -1: none). Rejects the segment
  /// on the body's box, then walks every cell the segment passes through (3D DDA) and
  /// tests each listed triangle once, after its own box.
  MeshHit first_hit(const Vec3& p, const Vec3& q, Scratch* scratch = nullptr) const;

  /// Faces the segment p -> q crosses, each counted once (for inside tests by parity).
  Index count_crossings(const Vec3& p, const Vec3& q) const;

  /// Calls visit(face) once for each face listed in a cell that the box [lo, hi]
  /// overlaps and whose own (widened) box overlaps it: the candidates for a proximity
  /// query.
  template <typename Visit>
  void for_each_near(const Vec3& lo, const Vec3& hi, Visit&& visit, Scratch* scratch = nullptr) const;

  const Eigen::AlignedBox<Real, 3>& bounds() const { return box_; }
  std::array<Index, 3> cells() const { return n_; }
  /// Face count listed per cell in all (triangles spanning cells count once per cell).
  Index listed() const { return static_cast<Index>(cell_faces_.size()); }
  const TriangleMesh& mesh() const { return mesh_; }

 private:
  Index cell_index(Index i, Index j, Index k) const { return i + n_[0] * (j + n_[1] * k); }
  std::array<Index, 3> cell_of(const Vec3& p) const;
  template <typename VisitCell>
  void walk(const Vec3& p, const Vec3& q, VisitCell&& visit) const;  // every cell p -> q passes
  Scratch& begin_query(Scratch* scratch) const;  // a fresh query mark in scratch (or the grid's own)
  bool test_face(Index f, const Vec3& p, const Vec3& q, const Eigen::AlignedBox<Real, 3>& seg, MeshHit& best,
                 Scratch& s) const;

  const TriangleMesh& mesh_;
  std::array<Index, 3> n_;
  Eigen::AlignedBox<Real, 3> box_;          // the body's box, widened by the margin
  Vec3 cell_size_;
  std::vector<Eigen::AlignedBox<Real, 3>> face_box_;  // #F, widened by the margin
  std::vector<Index> cell_start_;           // #cells+1 offsets into cell_faces_
  std::vector<Index> cell_faces_;           // the faces of each cell
  mutable Scratch own_;                     // single-threaded queries' marks
};

/// The reference: every face against the segment, the earliest crossing.
MeshHit first_hit_brute_force(const TriangleMesh& mesh, const Vec3& p, const Vec3& q);

template <typename Visit>
void MeshGrid::for_each_near(const Vec3& lo, const Vec3& hi, Visit&& visit, Scratch* scratch) const {
  const Eigen::AlignedBox<Real, 3> query(lo, hi);
  if (!box_.intersects(query)) return;
  const std::array<Index, 3> a = cell_of(lo), b = cell_of(hi);
  Scratch& m = begin_query(scratch);
  for (Index k = a[2]; k <= b[2]; ++k)
    for (Index j = a[1]; j <= b[1]; ++j)
      for (Index i = a[0]; i <= b[0]; ++i) {
        const Index c = cell_index(i, j, k);
        for (Index s = cell_start_[static_cast<std::size_t>(c)]; s < cell_start_[static_cast<std::size_t>(c) + 1]; ++s) {
          const Index f = cell_faces_[static_cast<std::size_t>(s)];
          if (m.stamp[static_cast<std::size_t>(f)] == m.query) continue;
          m.stamp[static_cast<std::size_t>(f)] = m.query;
          // the triangle's own box rejects it before any exact test
          if (face_box_[static_cast<std::size_t>(f)].intersects(query)) visit(f);
        }
      }
}

}  // namespace drape
