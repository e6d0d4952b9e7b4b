// Loop subdivision of a triangle mesh for drawing: smooth silhouettes from a coarse cloth.
#pragma once

#include <cstdint>
#include <vector>

namespace drape::render {

/// The refined mesh of `levels` steps of Loop's subdivision (Charles Loop, "Smooth
/// Subdivision Surfaces Based on Triangles", 1987) of one triangle topology, as stencils:
/// every refined vertex is a fixed weighted sum of the coarse vertices, so each frame of a
/// cache refines its positions (and uvs, colours) by one sparse product. Interior edge
/// points 3/8 (a + b) + 1/8 (c + d), interior vertices (1 - n beta) v + beta sum of their n
/// neighbours with Loop's beta = (5/8 - (3/8 + cos(2 pi / n) / 4)^2) / n; boundary (and
/// non-manifold) edges are creases: their points (a + b) / 2, their vertices 3/4 v + 1/8
/// (b1 + b2) of their two crease neighbours (a cubic B-spline along the boundary); a vertex
/// on more or fewer than two crease edges stays where it is, and so does a corner of the
/// outline: a boundary vertex where the rest layout `uvs` turns by more than corner_deg
/// (without uvs: a boundary vertex of one triangle). The uvs are the pattern, the same in
/// every frame, so the stencils are too.
class LoopSubdivision {
 public:
  /// indices: 3 per triangle into vertex_count vertices; levels 0..3 (0: the mesh as it is);
  /// uvs: 2 per vertex or empty. Throws std::invalid_argument for an index out of range,
  /// levels outside 0..3 or uvs of another count.
  LoopSubdivision(const std::vector<std::uint32_t>& indices, std::size_t vertex_count, int levels,
                  const std::vector<float>& uvs = {}, float corner_deg = 40);

  /// Each refined vertex's `dims` floats from the coarse vertices' (dims per vertex).
  /// Throws std::invalid_argument when coarse does not hold dims per coarse vertex.
  std::vector<float> refine(const std::vector<float>& coarse, int dims) const;

  /// Whether refined vertex r is made of coarse vertices v with mask[v] set alone (mask: one
  /// per coarse vertex). Throws std::invalid_argument for r or a mask out of range.
  bool draws_only_on(std::size_t r, const std::vector<char>& mask) const;

  const std::vector<std::uint32_t>& indices() const { return indices_; }
  std::size_t vertex_count() const { return row_start_.size() - 1; }

 private:
  std::size_t coarse_count_ = 0;
  std::vector<std::uint32_t> indices_;
  // the stencils, compressed rows: refined vertex r is sum over k in
  // [row_start_[r], row_start_[r + 1]) of weight_[k] times coarse vertex column_[k]
  std::vector<std::size_t> row_start_;
  std::vector<std::uint32_t> column_;
  std::vector<float> weight_;
};

}  // namespace drape::render
