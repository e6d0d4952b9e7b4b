// Pure kernels of the mesh contact: segment against triangle, closest point on a triangle.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "sim/core/types.h"

namespace drape {

/// Where a segment meets a triangle: the segment parameter t in [0, 1] and the
/// barycentric coordinates (u, v) of the point a + u (b - a) + v (c - a).
struct SegmentHit {
  Real t = 0, u = 0, v = 0;
};

/// Segment p -> q against triangle (a, b, c) (Moeller-Trumbore). Edges, vertices and the
/// segment's ends count as hits, each side widened by a relative 1e-9, so a segment
/// through an edge or vertex shared by two triangles hits both and never falls between
/// them. A segment parallel to the triangle's plane (in it or beside it) does not
/// cross it: no hit. Returns false on no hit.
inline bool segment_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c,
                             SegmentHit& hit) {
  constexpr Real eps = 1e-9;
  const Vec3 d = q - p, e1 = b - a, e2 = c - a;
  const Vec3 pv = d.cross(e2);
  const Real det = e1.dot(pv);
  // parallel: |det| = |d| |n| |cos| with |n| = |e1 x e2|
  if (std::abs(det) <= 1e-12 * d.norm() * e1.cross(e2).norm()) return false;
  const Real inv = 1 / det;
  const Vec3 tv = p - a;
  const Real u = tv.dot(pv) * inv;
  if (u < -eps || u > 1 + eps) return false;
  const Vec3 qv = tv.cross(e1);
  const Real v = d.dot(qv) * inv;
  if (v < -eps || u + v > 1 + eps) return false;
  const Real t = e2.dot(qv) * inv;
  if (t < -eps || t > 1 + eps) return false;
  hit = {std::clamp<Real>(t, 0, 1), u, v};
  return true;
}

/// Whether triangles (a, b, c) and (p, q, r) meet: an edge of either through the other
/// (segment_triangle, touching included). Each triangle's plane first (Moeller 1997): where
/// the other's three vertices lie on one side of it, farther than 1e-6 of the two
/// triangles' edges (a thousand times segment_triangle's widening, in L1 norms, which
/// only widen it), no edge of either can meet the other within that widening, and the
/// six segment tests are skipped. The answer is theirs in every case.
inline bool triangles_cross(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p, const Vec3& q,
                            const Vec3& r) {
  const Real size = (b - a).lpNorm<1>() + (c - a).lpNorm<1>() + (c - b).lpNorm<1>() + (q - p).lpNorm<1>() +
                    (r - p).lpNorm<1>() + (r - q).lpNorm<1>();
  // all three of x, y, z strictly on one side of the plane of (o, s, t), past the margin
  const auto apart = [size](const Vec3& o, const Vec3& s, const Vec3& t, const Vec3& x, const Vec3& y,
                            const Vec3& z) {
    const Vec3 n = (s - o).cross(t - o);
    const Real margin = 1e-6 * n.lpNorm<1>() * size;
    const Real dx = n.dot(x - o), dy = n.dot(y - o), dz = n.dot(z - o);
    return (dx > margin && dy > margin && dz > margin) || (dx < -margin && dy < -margin && dz < -margin);
  };
  if (apart(p, q, r, a, b, c) || apart(a, b, c, p, q, r)) return false;
  SegmentHit unused;
  return segment_triangle(a, b, p, q, r, unused) || segment_triangle(b, c, p, q, r, unused) ||
         segment_triangle(c, a, p, q, r, unused) || segment_triangle(p, q, a, b, c, unused) ||
         segment_triangle(q, r, a, b, c, unused) || segment_triangle(r, p, a, b, c, unused);
}

/// The point of triangle (a, b, c) closest to x (Ericson, "Real-Time Collision
/// Detection", 5.1.5: by Voronoi regions of vertices, edges and face).
inline Vec3 closest_point_on_triangle(const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ax = x - a;
  const Real d1 = ab.dot(ax), d2 = ac.dot(ax);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bx = x - b;
  const Real d3 = ab.dot(bx), d4 = ac.dot(bx);
  if (d3 >= 0 && d4 <= d3) return b;
  const Real vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cx = x - c;
  const Real d5 = ab.dot(cx), d6 = ac.dot(cx);
  if (d6 >= 0 && d5 <= d6) return c;
  const Real vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const Real va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const Real denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

/// The cell of point p in a uniform grid from `min` with cells of `cell` (per axis) and
/// n cells an axis: floor((p - min) / cell), clamped into the grid.
inline std::array<Index, 3> grid_cell(const Vec3& p, const Vec3& min, const Vec3& cell, const std::array<Index, 3>& n) {
  std::array<Index, 3> c{};
  for (int a = 0; a < 3; ++a) {
    const Real f = std::floor((p[a] - min[a]) / cell[a]);
    c[static_cast<std::size_t>(a)] = static_cast<Index>(std::clamp<Real>(f, 0, Real(n[static_cast<std::size_t>(a)] - 1)));
  }
  return c;
}

/// Barycentric weights (wa, wb, wc), summing to 1, of a point y in the plane of triangle
/// (a, b, c) (least squares for a point off it); (1, 0, 0) for a degenerate triangle.
/// Made once for a triangle, weights() takes many points (the triangle's products once).
class Barycentric {
 public:
  Barycentric(const Vec3& a, const Vec3& b, const Vec3& c)
      : a_(a), e0_(b - a), e1_(c - a), d00_(e0_.dot(e0_)), d01_(e0_.dot(e1_)), d11_(e1_.dot(e1_)),
        den_(d00_ * d11_ - d01_ * d01_) {}
  Vec3 weights(const Vec3& y) const {
    if (!(den_ > 1e-30)) return Vec3(1, 0, 0);
    const Vec3 d = y - a_;
    const Real d20 = d.dot(e0_), d21 = d.dot(e1_);
    const Real wb = (d11_ * d20 - d01_ * d21) / den_, wc = (d00_ * d21 - d01_ * d20) / den_;
    return Vec3(1 - wb - wc, wb, wc);
  }

 private:
  Vec3 a_, e0_, e1_;
  Real d00_, d01_, d11_, den_;
};

inline Vec3 barycentric(const Vec3& y, const Vec3& a, const Vec3& b, const Vec3& c) {
  return Barycentric(a, b, c).weights(y);
}

}  // namespace drape
