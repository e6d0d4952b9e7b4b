// MeshCollider: a rigid triangle-mesh body (a mannequin), with continuous contact along
// each particle's path and resting contact within the cloth's thickness.
#pragma once

#include <memory>

#include "sim/collision/collider.h"
#include "sim/collision/mesh_grid.h"
#include "sim/collision/surface_contact.h"

namespace drape {

/// For each free particle: the path from its previous to its new position is tested
/// against the body (MeshGrid::first_hit, through every cell it passes); a path that
/// enters through a face (moving against its outward normal) puts the particle back at
/// the crossing point plus `thickness_m` along the face normal, removes the inward
/// normal velocity and applies Coulomb friction (respond_to_contact). A particle that
/// did not cross but lies within the thickness of the surface (resting on it, or just
/// under it) is pushed out to the thickness along the direction from its closest point
/// on the surface (the face normal when it is under the face). The mesh should be
/// closed with outward normals (repair_mesh()).
///
/// Clearance: a particle found with no face within the near band gets a lower bound on
/// its distance to the surface (the nearest face within kClearanceReach near bands, or
/// that radius), kept with the position it was measured at; while its previous and new
/// positions both stay within (that bound - the near band) of that position, its path
/// cannot come within the near band of the body, and it is skipped: the same contacts
/// as a full query, without the search. Moving the body's vertices forgets every bound.
class MeshCollider final : public Collider {
 public:
  /// cells: per axis (automatic_cells() for the automatic choice).
  MeshCollider(TriangleMesh mesh, std::array<Index, 3> cells, Real thickness_m, Real friction);
  /// The contact grid's cells for this mesh and thickness: about a mean edge each, and at
  /// least as wide as half a clearance query's box (kClearanceReach near bands of
  /// (1 + Contacts::kNearFraction) thickness), so that a query walks at most about 3 cells
  /// an axis. On the 100,000-triangle dress form (mean edge 6 mm) with a 3 mm thickness,
  /// 40,000 particles near it: 76 ms a pass against 118-134 ms for cells of one edge and
  /// 78 ms for the best fixed count tried, 40 an axis (BM_LargeContact, docs/benchmarks.md);
  /// on 15,000 triangles the edge rule already gives wider cells and nothing changes.
  static std::array<Index, 3> automatic_cells(const TriangleMesh& mesh, Real thickness_m) {
    return MeshGrid::automatic_cells(mesh, kClearanceReach * (1 + Contacts::kNearFraction) * thickness_m);
  }
  std::string name() const override { return "mesh"; }
  /// Particles are independent: the loop runs on OpenMP's threads (OMP_NUM_THREADS), each
  /// with its own query marks, and gives the same result for any thread count.
  Index resolve(const ClothModel& model, const Matrix3X& x_prev, Matrix3X& x, Matrix3X& v,
                Contacts& contacts) const override;

  /// Searches every face for every particle instead of the grid (the reference the tests
  /// and the seed's Table 2 benchmark compare against).
  void set_brute_force(bool on) { brute_ = on; }

  /// True when x is inside the closed body (parity of the crossings of a ray).
  bool inside(const Vec3& x) const;
  /// Particles inside the body deeper than the thickness (0 in a healthy run).
  Index count_inside(const Matrix3X& x) const override;
  /// Cloth triangles (model.triangles at positions x) that intersect a body face: one of
  /// the three edges of either crosses the other (triangles_cross, touching included).
  /// Found through the grid; a frame's metric, not run in the step loop.
  Index count_crossed_triangles(const ClothModel& model, const Matrix3X& x) const override;
  const MeshGrid& grid() const { return *grid_; }

  // For a deforming body (DeformingMeshCollider): the vertices move, the faces stay.
  /// New vertex positions (3 x V), within the sweep the grid was last built for; the
  /// face normals follow.
  void move_vertices(const Matrix3X& vertices_m);
  /// Rebuilds the grid to cover the current vertices and each of `sweep` (3 x V each).
  void rebuild_grid(const std::vector<Matrix3X>& sweep);
  /// The surface's velocity at each vertex (3 x V, m/s; nullptr: at rest). Responses are
  /// then taken relative to the surface's velocity at the contact point, and a touched
  /// particle leaves with it. The matrix must outlive the calls to resolve().
  void set_vertex_velocity(const Matrix3X* velocity_m_s) { vertex_velocity_ = velocity_m_s; }
  const TriangleMesh& mesh() const { return *mesh_; }
  /// Particles the last resolve() skipped by their clearance (see above).
  Index clearance_skips() const { return skips_; }
  /// Body vertices and creases against the cloth's triangles (off unless set): after the
  /// particles, each cloth triangle lists the body vertices under it (the line from a
  /// vertex along its outward normal meets the triangle inside it; a vertex whose share of
  /// the body's area is larger than the triangle, a corner of large faces, is left to the
  /// creases and the particles) and, for each crease under it (a convex edge whose faces'
  /// normals part by more than kCreaseDeg), the two ends of its part under the triangle
  /// along the crease's normal (the bisector of its faces'), each standing for half that
  /// part's length times a third of its faces' area per length (together at most the
  /// triangle's area; a crease whose faces are both wider across it than the triangle's
  /// legs, a box's edge under a coarser cloth, is left to the particles); each within
  /// kSurfaceBand offsets of it
  /// and through it by at most kSurfaceDepth offsets (and half its longest edge), up to
  /// kSurfacePairsPerTriangle of them (the lowest); the pairs (surface_pairs()) are what
  /// a SurfaceContactForce holds off, so that a convex body feature narrower than the
  /// cloth's spacing (a shoulder's or hip's curve between two particles, a sharp edge)
  /// does not show through the cloth. The search runs on the contact loop's threads and
  /// lists the pairs in triangle order: the same for any thread count. The list is kept
  /// until a particle has moved kSurfaceResearch offsets since it was made.
  void set_surface_contact(bool on);
  /// The pairs of the last resolve() (nullptr while surface contact is off).
  std::shared_ptr<const SurfacePairs> surface_pairs() const override { return surface_pairs_; }
  /// The friction scale and, with surface contact, the last pass's pairs.
  void archive_state(StateArchive& a) override {
    Collider::archive_state(a);
    archive_surface_pairs(a);
  }
  /// The last pass's pairs alone (nothing while surface contact is off).
  void archive_surface_pairs(StateArchive& a) {
    if (!surface_pairs_) return;
    archive_pairs(a, *surface_pairs_);
    std::uint8_t searched = searched_ ? 1 : 0;
    a.io("surface_searched", searched);
    std::vector<Real> at(searched_at_m_.data(), searched_at_m_.data() + searched_at_m_.size());
    a.io("surface_searched_at_m", at);
    if (a.loading()) {
      searched_ = searched != 0;
      searched_at_m_ = Eigen::Map<const Matrix3X>(at.data(), 3, static_cast<Index>(at.size() / 3));
    }
  }

 private:
  std::unique_ptr<TriangleMesh> mesh_;  // owned, at a fixed address for the grid
  std::unique_ptr<MeshGrid> grid_;
  Matrix3X normals_;                    // 3 x F unit face normals
  Real thickness_, mu_;
  std::array<Index, 3> cells_;
  bool brute_ = false;
  const Matrix3X* vertex_velocity_ = nullptr;
  mutable std::vector<MeshGrid::Scratch> scratch_;  // one per thread of the contact loop
  // per particle (by index, sized on first use): a lower bound on the distance to the
  // surface from clearance_at_ (0: none), each written only by its particle's thread
  static constexpr Real kClearanceReach = 3;
  mutable std::vector<Real> clearance_m_;
  mutable Matrix3X clearance_at_m_;
  mutable Index skips_ = 0;
  std::shared_ptr<SurfacePairs> surface_pairs_;
  Matrix3X vertex_normals_;  // 3 x V unit outward normals (area-weighted), with surface contact
  VertexGrid vertex_grid_;
  Real vertex_cell_m_ = 0;
  std::vector<Real> vertex_area_m2_;  // #V: a third of the area of each vertex's faces
  std::vector<char> vertex_used_;     // #V: 1 where a face uses the vertex (the vertex grid's)
  // per cloth triangle, this pass: kSurfacePairsPerTriangle slots, the count used
  mutable std::vector<SurfacePair> triangle_pair_;
  mutable std::vector<std::uint8_t> triangle_found_;
  static constexpr int kSurfacePairsPerTriangle = 16;
  // a vertex up to kSurfaceBand offsets under a triangle makes a pair (the force acts
  // only inside the offset; the band keeps it ready for the step's approach); one
  // through the triangle deeper than kSurfaceDepth offsets came through faster than
  // contact follows, or belongs to a body part on the cloth's other side
  static constexpr Real kSurfaceBand = 2;
  // the pairs are searched again once a particle has moved this many offsets since the
  // last search (or the body's vertices moved): an explicit method's short steps reuse them
  static constexpr Real kSurfaceResearch = 0.25;
  mutable Matrix3X searched_at_m_;  // the positions of the last search
  mutable bool searched_ = false;
  static constexpr Real kSurfaceDepth = 4;
  // the body's creases (with surface contact): every edge of two faces once; each crease
  // as the search reads it, in one record (its ends, the unit bisector of its faces'
  // normals, its share of the body's area per metre, its narrower face's width across it,
  // 2 area / length); their midpoints (the first creases_.size() columns) in a grid, and
  // half the longest crease (how far a crease reaches from its midpoint)
  std::vector<SharedEdge> edges_;
  struct Crease {
    Vec3 from_m, to_m, normal;
    Real strip_m, width_m;
  };
  Matrix3X crease_mid_m_;
  std::vector<Crease> creases_;
  VertexGrid crease_grid_;
  Real crease_reach_m_ = 0;
  // an edge is a crease where the body is convex and its faces' normals part by more
  // than this: over gentler edges the chord between two particles at the offset sags by
  // under a twentieth of their spacing, and the vertices' pairs hold it
  static constexpr Real kCreaseDeg = 10;
  // vertex normals and areas, the creases and the vertex grid, for the current vertices
  // (nothing allocated after the first)
  void update_surface_features();
  // the pairs of this pass, at the positions after the particles' response
  void find_surface_pairs(const ClothModel& model, const Matrix3X& x) const;
  // respond_to_contact() at face f, relative to the surface's velocity there when it
  // moves (weights() gives the contact point's barycentric weights on f, asked only then);
  // moved_m: the step's displacement relative to the surface (x_prev is carried with a
  // moving surface); returns that velocity
  template <typename Weights>
  Vec3 respond(const Vec3& n, Index f, Weights&& weights, Eigen::Ref<Vec3> x, Eigen::Ref<Vec3> v,
               const Vec3& moved_m) const {
    if (vertex_velocity_ == nullptr) {
      respond_to_contact(n, 0, scaled(mu_), x, v, travel(moved_m));
      return Vec3::Zero();
    }
    const Vec3 vs = surface_velocity(f, weights);
    Vec3 rel = v - vs;
    respond_to_contact(n, 0, scaled(mu_), x, rel, travel(moved_m));
    v = rel + vs;
    return vs;
  }
  template <typename Weights>
  Vec3 surface_velocity(Index f, Weights&& weights) const {
    if (vertex_velocity_ == nullptr) return Vec3::Zero();
    const Vec3 w = weights();
    const Matrix3X& u = *vertex_velocity_;
    return w[0] * u.col(mesh_->faces(0, f)) + w[1] * u.col(mesh_->faces(1, f)) + w[2] * u.col(mesh_->faces(2, f));
  }
};

}  // namespace drape
