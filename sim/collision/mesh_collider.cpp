#include "sim/collision/mesh_collider.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/core/check.h"
#include "sim/core/det_math.h"

namespace drape {

MeshCollider::MeshCollider(TriangleMesh mesh, std::array<Index, 3> cells, Real thickness_m, Real friction)
    : mesh_(std::make_unique<TriangleMesh>(std::move(mesh))), thickness_(thickness_m), mu_(friction), cells_(cells) {
  grid_ = std::make_unique<MeshGrid>(*mesh_, cells, thickness_m);
  normals_.resize(3, mesh_->num_faces());
  for (Index f = 0; f < mesh_->num_faces(); ++f) normals_.col(f) = face_normal(*mesh_, f);
  scratch_.resize(static_cast<std::size_t>(std::max(1, omp_get_max_threads())), grid_->scratch());
}

void MeshCollider::set_surface_contact(bool on) {
  if (!on) {
    surface_pairs_.reset();
    return;
  }
  if (surface_pairs_) return;
  surface_pairs_ = std::make_shared<SurfacePairs>();
  // half the particles' offset: where the particles rest on the surface (a flat or
  // hollow patch) the triangles between them stay above it and the force leaves them to
  // the particles' contact and its friction; over a convex feature narrower than the
  // spacing, where the cloth between two particles would sag through, it holds them
  surface_pairs_->offset_m = thickness_ / 2;
  // cells of about two mean edges: a grid triangle's box at common spacings spans a few
  vertex_cell_m_ = 2 * mean_edge_m(*mesh_);
  edges_ = shared_edges(mesh_->faces);
  crease_mid_m_.resize(3, static_cast<Index>(edges_.size()));
  creases_.reserve(edges_.size());  // room for every edge: a moving body's creases allocate nothing
  vertex_used_.assign(static_cast<std::size_t>(mesh_->vertices_m.cols()), 0);
  vertex_grid_.reserve(vertex_used_.size());  // however many a moving body's faces use
  crease_grid_.reserve(edges_.size());
  update_surface_features();
}

void MeshCollider::update_surface_features() {
  if (!surface_pairs_) return;
  const TriangleMesh& m = *mesh_;
  vertex_normals_into(m.vertices_m, m.faces, vertex_normals_, &vertex_area_m2_);
  // a vertex no face uses (a repaired mesh keeps the duplicates it merged) stands for no
  // area and has no normal: the grid lists the others alone
  for (std::size_t v = 0; v < vertex_used_.size(); ++v) vertex_used_[v] = vertex_area_m2_[v] > 0 ? 1 : 0;
  vertex_grid_.build(m.vertices_m, vertex_cell_m_, &vertex_used_);
  const Real cos_crease = det::cos(kCreaseDeg * det::kPi / 180);
  auto face_area = [&](Index f) {
    const Vec3 a = m.vertices_m.col(m.faces(0, f));
    return (m.vertices_m.col(m.faces(1, f)) - a).cross(m.vertices_m.col(m.faces(2, f)) - a).norm() / 2;
  };
  creases_.clear();
  crease_reach_m_ = 0;
  for (std::size_t i = 0; i < edges_.size(); ++i) {
    const SharedEdge& e = edges_[i];
    const Vec3 n0 = normals_.col(e.face0), n1 = normals_.col(e.face1);
    const Vec3 pa = m.vertices_m.col(e.a), d = m.vertices_m.col(e.b) - pa;
    // face1's third vertex under face0's plane: convex there
    Index third = m.faces(0, e.face1);
    for (int k = 1; k < 3; ++k)
      if (third == e.a || third == e.b) third = m.faces(k, e.face1);
    const bool convex = n0.dot(m.vertices_m.col(third) - pa) < 0;
    const Vec3 bisector = n0 + n1;
    const Real length = d.norm();
    if (!(convex && n0.dot(n1) < cos_crease && bisector.norm() > 1e-6 && length > 0)) continue;
    const Real a0 = face_area(e.face0), a1 = face_area(e.face1);
    crease_mid_m_.col(static_cast<Index>(creases_.size())) = pa + d / 2;
    creases_.push_back({pa, Vec3(pa + d), bisector.normalized(), (a0 + a1) / (3 * length), 2 * std::min(a0, a1) / length});
    crease_reach_m_ = std::max(crease_reach_m_, length / 2);
  }
  crease_grid_.build(crease_mid_m_.leftCols(static_cast<Index>(creases_.size())), vertex_cell_m_);
}

void MeshCollider::find_surface_pairs(const ClothModel& model, const Matrix3X& x) const {
  // the last search's pairs hold while no particle has moved kSurfaceResearch offsets
  // since it: a vertex not listed is at least kSurfaceBand offsets under the cloth, and
  // the force starts half an offset above it
  if (searched_ && searched_at_m_.cols() == x.cols() &&
      (x - searched_at_m_).colwise().squaredNorm().maxCoeff() <
          (kSurfaceResearch * thickness_) * (kSurfaceResearch * thickness_))
    return;
  searched_at_m_ = x;  // the same size after the first: no allocation
  searched_ = true;
  const TriangleMesh& m = *mesh_;
  const Eigen::AlignedBox<Real, 3>& box = grid_->bounds();
  const Real band = kSurfaceBand * thickness_;
  const Index count_tris = static_cast<Index>(model.triangles.cols());
  constexpr std::size_t slots = kSurfacePairsPerTriangle;
  if (static_cast<Index>(triangle_found_.size()) != count_tris) {
    triangle_pair_.resize(static_cast<std::size_t>(count_tris) * slots);
    triangle_found_.resize(static_cast<std::size_t>(count_tris));
    // each vertex is under one triangle but where the cloth folds over itself: twice the
    // vertices is room to spare (past it the list grows, a few times in a run at most)
    surface_pairs_->pairs.reserve(std::min(static_cast<std::size_t>(count_tris) * slots,
                                           2 * static_cast<std::size_t>(m.vertices_m.cols())));
  }
  // each triangle writes only its own slots: any thread count, the same records
  const int threads = std::min(static_cast<int>(scratch_.size()), omp_get_max_threads());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 64)
  for (Index t = 0; t < count_tris; ++t) {
    std::uint8_t& found = triangle_found_[static_cast<std::size_t>(t)];
    found = 0;
    const Index ia = model.triangles(0, t), ib = model.triangles(1, t), ic = model.triangles(2, t);
    const Vec3 a = x.col(ia), b = x.col(ib), c = x.col(ic);
    const Real longest = std::sqrt(std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()}));
    const Real depth = std::min(longest / 2, kSurfaceDepth * thickness_);
    const Real margin = std::max(band, depth);
    const Vec3 lo = a.cwiseMin(b).cwiseMin(c).array() - margin, hi = a.cwiseMax(b).cwiseMax(c).array() + margin;
    const Eigen::AlignedBox<Real, 3> query(lo, hi);
    if (!box.intersects(query)) continue;
    Vec3 n_tri = (b - a).cross(c - a);
    const Real twice_area = n_tri.norm();
    if (!(twice_area > 0)) continue;
    n_tri /= twice_area;
    const Barycentric weights_of(a, b, c);
    SurfacePair* slot = &triangle_pair_[static_cast<std::size_t>(t) * slots];
    // a free slot, or the highest pair's when this one is lower
    auto offer = [&](const SurfacePair& pair) {
      std::size_t into = found;
      if (found == slots) {
        into = 0;
        for (std::size_t k = 1; k < slots; ++k)
          if (slot[k].gap_m > slot[into].gap_m) into = k;
        if (slot[into].gap_m <= pair.gap_m) return;
      } else {
        ++found;
      }
      slot[into] = pair;
    };
    vertex_grid_.for_each_in(lo, hi, [&](Index vi) {
      const Vec3 p = m.vertices_m.col(vi);
      if (!query.contains(p)) return;
      // a vertex that stands for more of the body than the triangle covers is a corner of
      // large faces (a box's, a coarse pedestal's rim), which the particles' contact
      // with those faces holds: its pressure would act on one point of the cloth
      if (vertex_area_m2_[static_cast<std::size_t>(vi)] > twice_area / 2) return;
      const Vec3 nv = vertex_normals_.col(vi);
      // the cloth roughly parallel to the surface there (not passing it edge on)
      const Real cos_tilt = nv.dot(n_tri);
      if (std::abs(cos_tilt) < 0.5) return;
      // the cloth's height over the vertex along its normal (to the triangle's plane), and
      // where that line meets the plane: inside the triangle
      const Real gap = (a - p).dot(n_tri) / cos_tilt;
      if (gap >= band || gap < -depth) return;
      const Vec3 w = weights_of.weights(Vec3(p + gap * nv));
      if (w.minCoeff() < 0) return;
      offer({{ia, ib, ic}, w, nv, p, vertex_area_m2_[static_cast<std::size_t>(vi)], gap});
    });
    // the creases under the triangle: along a crease p + s d (s in 0..1) the height over
    // it along its normal and that line's point on the triangle (its weights) are affine
    // in s; the part whose point is inside the triangle, within the band and the depth,
    // gives a pair at each end
    const Real size = std::sqrt(twice_area);  // the triangle's legs on a square grid
    // a crease whose midpoint is within half the longest crease of the box reaches it
    const Vec3 clo = lo.array() - crease_reach_m_, chi = hi.array() + crease_reach_m_;
    crease_grid_.for_each_in(clo, chi, [&](Index ci) {
      const Crease& cr = creases_[static_cast<std::size_t>(ci)];
      const Vec3& p = cr.from_m;
      const Vec3& q = cr.to_m;
      if (!query.intersects(Eigen::AlignedBox<Real, 3>(p.cwiseMin(q), p.cwiseMax(q)))) return;
      // a crease between faces both wider than the triangle (a box's edge under a
      // coarser cloth) is left to the particles, as a corner of large faces is: the
      // cloth cannot bend at it between its particles, and holding the chord over it
      // would hold the cloth out straight past it
      if (cr.width_m > size) return;
      const Vec3& ne = cr.normal;
      const Real cos_tilt = ne.dot(n_tri);
      if (std::abs(cos_tilt) < 0.5) return;
      const Vec3 d = q - p;
      const Real g0 = (a - p).dot(n_tri) / cos_tilt, g1 = -d.dot(n_tri) / cos_tilt;
      // keep the s in [from, to] with alpha + beta s >= 0
      auto keep = [](Real alpha, Real beta, Real& from, Real& to) {
        if (beta > 0) from = std::max(from, -alpha / beta);
        else if (beta < 0) to = std::min(to, -alpha / beta);
        else if (alpha < 0) to = -1;
      };
      // the gap under the band (closed: the band's edge adds nothing) and at most the
      // depth through: cheap, and most creases near the triangle fail it or the next
      Real g_lo = 0, g_hi = 1;
      keep(band - g0, -g1, g_lo, g_hi);
      keep(depth + g0, g1, g_lo, g_hi);
      if (!(g_lo <= g_hi)) return;
      const Vec3 w0 = weights_of.weights(Vec3(p + g0 * ne));
      const Vec3 dw = weights_of.weights(Vec3(p + d + (g0 + g1) * ne)) - w0;
      Real s_lo = 0, s_hi = 1;
      for (int k = 0; k < 3; ++k) keep(w0[k], dw[k], s_lo, s_hi);
      if (!(s_lo < s_hi)) return;
      s_lo = std::max(s_lo, g_lo);
      s_hi = std::min(s_hi, g_hi);
      if (!(s_lo <= s_hi)) return;
      // the pressure along that part by the trapezoid rule: a pair at each end, each
      // with half its share of area (ends that move with the cloth, never jumping
      // from one end to the other as the crease turns level under the triangle)
      const Real area =
          std::min((s_hi - s_lo) * d.norm() * cr.strip_m, twice_area / 2) / 2;
      if (!(area > 0)) return;
      for (const Real s : {s_lo, s_hi}) {
        const Real gap = g0 + s * g1;
        if (gap < band) offer({{ia, ib, ic}, Vec3(w0 + s * dw), ne, Vec3(p + s * d), area, gap});
      }
    });
  }
  std::vector<SurfacePair>& pairs = surface_pairs_->pairs;
  pairs.clear();
  for (Index t = 0; t < count_tris; ++t)
    for (std::size_t k = 0; k < triangle_found_[static_cast<std::size_t>(t)]; ++k)
      pairs.push_back(triangle_pair_[static_cast<std::size_t>(t) * slots + k]);
}


Index MeshCollider::resolve(const ClothModel& model, const Matrix3X& x_prev, Matrix3X& x, Matrix3X& v,
                            Contacts& contacts) const {
  const TriangleMesh& m = *mesh_;
  const Eigen::AlignedBox<Real, 3>& box = grid_->bounds();
  const Real reach = (1 + Contacts::kNearFraction) * thickness_;  // the near band's outer edge
  const Real far = kClearanceReach * reach;  // how far a clearance query looks
  if (static_cast<Index>(clearance_m_.size()) != model.num_particles) {
    clearance_m_.assign(static_cast<std::size_t>(model.num_particles), 0);
    clearance_at_m_.setZero(3, model.num_particles);
  }
  Index count = 0, skips = 0;
  // each particle reads only its own positions and writes only its own: any thread count
  // gives the same result; dynamic chunks because particles near the body cost the most
  // as many threads as the caller allows now (omp_set_num_threads), at most the scratch's
  const int threads = std::min(static_cast<int>(scratch_.size()), omp_get_max_threads());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 64) reduction(+ : count, skips)
  for (Index p = 0; p < model.num_particles; ++p) {
    if (model.pinned[static_cast<std::size_t>(p)]) continue;
    MeshGrid::Scratch* scratch = &scratch_[static_cast<std::size_t>(omp_get_thread_num())];
    const Vec3 a = x_prev.col(p), b = x.col(p);
    // the body's box, widened by the thickness, rejects most particles at once
    if (!box.intersects(Eigen::AlignedBox<Real, 3>(a.cwiseMin(b), a.cwiseMax(b)))) continue;
    // far from the body when last measured, and not moved far enough to reach it since
    Real& clearance = clearance_m_[static_cast<std::size_t>(p)];
    if (clearance > 0) {
      const Vec3 o = clearance_at_m_.col(p);
      if (clearance > reach &&
          std::max((a - o).squaredNorm(), (b - o).squaredNorm()) < (clearance - reach) * (clearance - reach)) {
        ++skips;
        continue;
      }
      clearance = 0;
    }
    // continuous: the path entered through a face
    const MeshHit hit = brute_ ? first_hit_brute_force(m, a, b) : grid_->first_hit(a, b, scratch);
    if (hit.face >= 0) {
      const Vec3 n = normals_.col(hit.face);
      if ((b - a).dot(n) < 0) {
        x.col(p) = a + hit.at.t * (b - a) + thickness_ * n;
        const Vec3 vs =
            respond(n, hit.face, [&] { return Vec3(1 - hit.at.u - hit.at.v, hit.at.u, hit.at.v); }, x.col(p), v.col(p),
                    Vec3(x.col(p) - a));
        contacts.mark(p, n, vs, scaled(mu_));
        ++count;
        continue;
      }
    }
    // resting: within the thickness of the surface
    const Vec3 xp = x.col(p);
    Real best = std::numeric_limits<Real>::infinity();
    Vec3 best_point = Vec3::Zero();
    Index best_face = -1;
    auto nearest = [&](Index f) {
      const Vec3 cp = closest_point_on_triangle(xp, m.vertices_m.col(m.faces(0, f)), m.vertices_m.col(m.faces(1, f)),
                                                m.vertices_m.col(m.faces(2, f)));
      const Real d = (xp - cp).squaredNorm();
      if (d < best) {
        best = d;
        best_point = cp;
        best_face = f;
      }
    };
    if (brute_)
      for (Index f = 0; f < m.num_faces(); ++f) nearest(f);
    else
      grid_->for_each_near(xp.array() - reach, xp.array() + reach, nearest, scratch);
    if (best_face < 0 || best >= reach * reach) {
      // nothing within the near band: how far the surface is (the nearest face within
      // `far`, every face within the band's box having been farther), for the next steps
      if (!brute_) {
        grid_->for_each_near(xp.array() - far, xp.array() + far, nearest, scratch);
        clearance = std::sqrt(std::min(best, far * far));
        clearance_at_m_.col(p) = xp;
      }
      continue;
    }
    const Real dist = std::sqrt(best);
    const Vec3 nf = normals_.col(best_face);
    // outside: away from the closest point; under the face (or on it): along its normal
    const Vec3 n = (dist > 1e-12 && (xp - best_point).dot(nf) > 0) ? Vec3((xp - best_point) / dist) : nf;
    const auto weights = [&] {
      return barycentric(best_point, m.vertices_m.col(m.faces(0, best_face)), m.vertices_m.col(m.faces(1, best_face)),
                         m.vertices_m.col(m.faces(2, best_face)));
    };
    if (best >= thickness_ * thickness_) {  // just outside the offset: near, left alone
      contacts.mark_near(p, n, surface_velocity(best_face, weights), scaled(mu_));
      continue;
    }
    x.col(p) = best_point + thickness_ * n;
    const Vec3 vs = respond(n, best_face, weights, x.col(p), v.col(p), b - a);
    contacts.mark(p, n, vs, scaled(mu_));
    ++count;
  }
  skips_ = skips;
  if (surface_pairs_) find_surface_pairs(model, x);
  return count;
}



Index MeshCollider::count_crossed_triangles(const ClothModel& model, const Matrix3X& x) const {
  const TriangleMesh& m = *mesh_;
  const Eigen::AlignedBox<Real, 3>& box = grid_->bounds();
  const Index count_tris = static_cast<Index>(model.triangles.cols());
  Index crossed = 0;
  const int threads = std::min(static_cast<int>(scratch_.size()), omp_get_max_threads());
#pragma omp parallel for num_threads(threads) schedule(dynamic, 64) reduction(+ : crossed)
  for (Index t = 0; t < count_tris; ++t) {
    MeshGrid::Scratch* scratch = &scratch_[static_cast<std::size_t>(omp_get_thread_num())];
    const Vec3 a = x.col(model.triangles(0, t)), b = x.col(model.triangles(1, t)), c = x.col(model.triangles(2, t));
    const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    if (!box.intersects(Eigen::AlignedBox<Real, 3>(lo, hi))) continue;
    bool hit = false;
    grid_->for_each_near(lo, hi, [&](Index f) {
      if (hit) return;
      hit = triangles_cross(a, b, c, m.vertices_m.col(m.faces(0, f)), m.vertices_m.col(m.faces(1, f)),
                            m.vertices_m.col(m.faces(2, f)));
    }, scratch);
    crossed += hit ? 1 : 0;
  }
  return crossed;
}

void MeshCollider::move_vertices(const Matrix3X& vertices_m) {
  searched_ = false;  // the body moved under the pairs
  DRAPE_CHECK(vertices_m.cols() == mesh_->vertices_m.cols());
  mesh_->vertices_m = vertices_m;  // same size: no allocation
  for (Index f = 0; f < mesh_->num_faces(); ++f) normals_.col(f) = face_normal(*mesh_, f);
  update_surface_features();
  std::fill(clearance_m_.begin(), clearance_m_.end(), Real(0));  // the surface moved
}

void MeshCollider::rebuild_grid(const std::vector<Matrix3X>& sweep) {
  searched_ = false;
  grid_ = std::make_unique<MeshGrid>(*mesh_, cells_, thickness_, sweep);
  std::fill(clearance_m_.begin(), clearance_m_.end(), Real(0));
}

bool MeshCollider::inside(const Vec3& x) const {
  const Eigen::AlignedBox<Real, 3>& box = grid_->bounds();
  if (!box.contains(x)) return false;
  // a ray in a direction no mesh edge is likely to meet exactly, to beyond the box
  const Vec3 dir = Vec3(1, 0.0137, 0.0071).normalized();
  const Vec3 end = x + (box.diagonal().norm() + 1) * dir;
  const Index crossings = grid_->count_crossings(x, end);
  return crossings % 2 == 1;
}

Index MeshCollider::count_inside(const Matrix3X& x) const {
  Index n = 0;
  for (Index p = 0; p < x.cols(); ++p) {
    const Vec3 xp = x.col(p);
    if (!inside(xp)) continue;
    // deeper than the thickness: no face within it
    bool near = false;
    grid_->for_each_near(xp.array() - thickness_, xp.array() + thickness_, [&](Index f) {
      const Vec3 cp = closest_point_on_triangle(xp, mesh_->vertices_m.col(mesh_->faces(0, f)),
                                                mesh_->vertices_m.col(mesh_->faces(1, f)),
                                                mesh_->vertices_m.col(mesh_->faces(2, f)));
      near |= (xp - cp).norm() <= thickness_;
    });
    n += near ? 0 : 1;
  }
  return n;
}

}  // namespace drape
