// Body vertices against the cloth's triangles: the pairs a mesh body's contact pass finds
// (MeshCollider::set_surface_contact), the grid it finds them with, and the penalty force
// that holds each triangle off its vertex (docs/model.md, section 4, "surface contact").
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "sim/forces/force.h"

namespace drape {

/// A cloth triangle over a body vertex: the line from the vertex along its outward normal
/// meets the triangle at the point with barycentric weights `weight` on its particles.
struct SurfacePair {
  std::array<Index, 3> particle{};
  Vec3 weight = Vec3::Zero();
  Vec3 normal = Vec3::Zero();    ///< the vertex's unit outward normal
  Vec3 vertex_m = Vec3::Zero();  ///< the vertex's position when the pair was found, m
  Real area_m2 = 0;              ///< the body's area the vertex stands for (a third of its faces'), m^2
  Real gap_m = 0;                ///< the cloth's height over the vertex when found, m
};

/// The pairs of the last contact pass, shared by the body that finds them and the force
/// that acts on them (capacity reserved once: a pass allocates nothing).
struct SurfacePairs {
  std::vector<SurfacePair> pairs;
  Real offset_m = 0;  ///< the body's contact offset: the height the force holds the cloth at
};

/// Writes or reads the pairs (a run resumed from a checkpoint starts its next step with
/// the pairs the interrupted one had).
void archive_pairs(StateArchive& a, SurfacePairs& pairs);

/// Penalty on each pair: with gap = n . (sum_i w_i x_i - p), the cloth's height over the
/// vertex along its normal, and k = stiffness_N_per_m3 times the vertex's area, the force
/// k (offset - gap) w_i n on particle i while gap < offset (energy k (offset - gap)^2 / 2):
/// a pressure on the cloth that grows with its depth inside the offset, the same over a
/// finely or coarsely tessellated body. Past kDepthCap offsets inside the force stays at
/// its value there (energy linear): a vertex found deep through a triangle (a body
/// corner the cloth wraps, passing from under one coarse triangle to under the next)
/// presses no harder, and the particles' own contact handles what is that deep. Its
/// Jacobian is k w_i w_j n n^T (zero past the cap) over the
/// triangle's three particles (the off-diagonal blocks where the matrix has them: every
/// grid triangle's three pairs are links; a pair without them gets the diagonal blocks
/// alone, still positive semidefinite). Pairs are those of the last contact pass (a
/// body vertex's or a point on a crease: MeshCollider::set_surface_contact).
class SurfaceContactForce final : public Force {
 public:
  SurfaceContactForce(std::shared_ptr<const SurfacePairs> pairs, Real stiffness_N_per_m3)
      : pairs_(std::move(pairs)), k_(stiffness_N_per_m3) {}
  std::string name() const override { return "surface_contact"; }
  void add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X& v, Matrix3X& f) const override;
  Real potential_energy(const ClothModel& model, const Matrix3X& x) const override;
  void add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X& v, Real alpha, Real beta,
                    SystemMatrix& a) const override;
  Real stiffness_N_per_m3() const { return k_; }
  static constexpr Real kDepthCap = 1;

 private:
  // how far inside the offset the triangle's point over the vertex is (0: not pressed)
  Real depth(const SurfacePair& p, const Matrix3X& x) const;
  std::shared_ptr<const SurfacePairs> pairs_;
  Real k_;
};

/// A uniform grid over a body's vertices (CSR arrays, counting sort), rebuilt in place
/// when the vertices move: a rebuild of the same mesh allocates nothing.
class VertexGrid {
 public:
  /// cell_m: the cells' edge (clamped to 1..128 cells an axis over the vertices' box);
  /// with `keep` (one entry a vertex), only the vertices it marks are listed.
  void build(const Eigen::Ref<const Matrix3X>& vertices_m, Real cell_m, const std::vector<char>* keep = nullptr);
  /// Room for this many vertices: builds of up to as many allocate nothing.
  void reserve(std::size_t vertices) { vertex_.reserve(vertices); }
  /// visit(v) for every vertex in a cell the box [lo, hi] overlaps (a superset of those
  /// inside the box).
  template <typename Visit>
  void for_each_in(const Vec3& lo, const Vec3& hi, Visit&& visit) const {
    if (!box_.intersects(Eigen::AlignedBox<Real, 3>(lo, hi))) return;
    const std::array<Index, 3> a = cell_of(lo), b = cell_of(hi);
    for (Index k = a[2]; k <= b[2]; ++k)
      for (Index j = a[1]; j <= b[1]; ++j)
        for (Index i = a[0]; i <= b[0]; ++i) {
          const std::size_t c = static_cast<std::size_t>(i + n_[0] * (j + n_[1] * k));
          for (Index s = start_[c]; s < start_[c + 1]; ++s) visit(vertex_[static_cast<std::size_t>(s)]);
        }
  }

 private:
  std::array<Index, 3> cell_of(const Vec3& p) const;
  Eigen::AlignedBox<Real, 3> box_;
  Vec3 cell_ = Vec3::Ones();
  std::array<Index, 3> n_{1, 1, 1};
  std::vector<Index> start_, vertex_, fill_;
};

}  // namespace drape
