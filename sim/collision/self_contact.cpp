#include "sim/collision/self_contact.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "sim/collision/geometry.h"
#include "sim/core/check.h"

namespace drape {

namespace {

// cubes as large as the longest rest link (and twice the thickness): a triangle's
// widened box spans a few of them
Real cube_edge(const ClothModel& model, Real thickness_m) {
  Real longest = 2 * thickness_m;
  for (const LinkSet& s : model.links)
    for (Real l : s.rest_length_m) longest = std::max(longest, l);
  return longest;
}

}  // namespace

SelfContact::SelfContact(const ClothModel& model, Real thickness_m, int iterations,
                         const std::vector<std::pair<Index, Index>>& joined)
    : thickness_(thickness_m), iterations_(iterations), grid_(model),
      cells_(model.num_particles, cube_edge(model, thickness_m)) {
  DRAPE_CHECK(thickness_m > 0 && iterations >= 1);
  const auto n = static_cast<std::size_t>(model.num_particles);
  stamp_.assign(n, 0);
  // each joined particle q of p goes to every particle of p's grid neighbourhood (p's
  // panel within two rows and columns), and the other way round
  std::vector<std::vector<Index>> lists(n);
  auto spread = [&](Index p, Index q) {
    lists[static_cast<std::size_t>(p)].push_back(q);
    grid_.for_each_neighbour(model, p, [&](Index i) { lists[static_cast<std::size_t>(i)].push_back(q); });
  };
  for (const auto& [p, q] : joined) {
    DRAPE_CHECK(p >= 0 && q >= 0 && p < model.num_particles && q < model.num_particles);
    spread(p, q);
    spread(q, p);
  }
  across_begin_.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    std::sort(lists[i].begin(), lists[i].end());
    lists[i].erase(std::unique(lists[i].begin(), lists[i].end()), lists[i].end());
    across_begin_[i + 1] = across_begin_[i] + static_cast<Index>(lists[i].size());
    across_.insert(across_.end(), lists[i].begin(), lists[i].end());
  }
}

template <typename Visit>
void SelfContact::for_each_particle_near(const Matrix3X& x, const Vec3& lo, const Vec3& hi, Visit&& visit) const {
  if (++query_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    query_ = 1;
  }
  for (long cz = cells_.coord(lo.z()); cz <= cells_.coord(hi.z()); ++cz)
    for (long cy = cells_.coord(lo.y()); cy <= cells_.coord(hi.y()); ++cy)
      for (long cx = cells_.coord(lo.x()); cx <= cells_.coord(hi.x()); ++cx)
        cells_.for_each_in(cells_.table_cell(cx, cy, cz), [&](Index p) {
          if (stamp_[static_cast<std::size_t>(p)] == query_) return;  // a hash collision listed it twice
          stamp_[static_cast<std::size_t>(p)] = query_;
          const Vec3 xp = x.col(p);
          if ((xp.array() >= lo.array()).all() && (xp.array() <= hi.array()).all()) visit(p);
        });
}

Index SelfContact::resolve(const ClothModel& model, const Matrix3X& x_prev, Matrix3X& x, Matrix3X& v,
                           Contacts& contacts) const {
  Index corrections = 0;
  const auto& tris = model.triangles;
  const VectorX& im = model.inv_mass_per_kg;
  for (int sweep = 0; sweep < iterations_; ++sweep) {
    cells_.build(x);
    for (Index t = 0; t < tris.cols(); ++t) {
      const Index ia = tris(0, t), ib = tris(1, t), ic = tris(2, t);
      const Vec3 a = x.col(ia), b = x.col(ib), c = x.col(ic);
      const Vec3 lo = a.cwiseMin(b).cwiseMin(c).array() - thickness_, hi = a.cwiseMax(b).cwiseMax(c).array() + thickness_;
      for_each_particle_near(x, lo, hi, [&](Index p) {
        if (p == ia || p == ib || p == ic || excluded(p, ia) || excluded(p, ib) || excluded(p, ic)) return;
        const Vec3 xp = x.col(p);
        const Vec3 q = closest_point_on_triangle(xp, a, b, c);
        if ((xp - q).squaredNorm() >= thickness_ * thickness_) return;
        Vec3 n = (b - a).cross(c - a);
        const Real area2 = n.norm();
        if (!(area2 > 0)) return;
        n /= area2;
        // barycentric weights of q, and the side the particle was on before the step
        const Real total = area2;
        const Real wa = (b - q).cross(c - q).norm() / total, wb = (c - q).cross(a - q).norm() / total;
        const Real wc = std::max<Real>(0, 1 - wa - wb);
        const Vec3 pa = x_prev.col(ia), pb = x_prev.col(ib), pc = x_prev.col(ic);
        const Real before = (x_prev.col(p) - (wa * pa + wb * pb + wc * pc)).dot((pb - pa).cross(pc - pa));
        const Real side = before != 0 ? std::copysign(Real(1), before) : ((xp - q).dot(n) >= 0 ? 1 : -1);
        const Real gap = (xp - q).dot(n) * side;  // signed distance on the right side
        const Real need = thickness_ - gap;
        if (need <= 0) return;
        // share the correction by inverse mass: the particle against the triangle point
        const Real w_tri = wa * wa * im[ia] + wb * wb * im[ib] + wc * wc * im[ic];
        const Real w_sum = im[p] + w_tri;
        if (!(w_sum > 0)) return;
        const Vec3 dn = side * n;
        const Real lambda = need / w_sum;
        x.col(p) += im[p] * lambda * dn;
        x.col(ia) -= im[ia] * wa * lambda * dn;
        x.col(ib) -= im[ib] * wb * lambda * dn;
        x.col(ic) -= im[ic] * wc * lambda * dn;
        // approaching normal velocity removed the same way
        const Real vrel = (v.col(p) - (wa * v.col(ia) + wb * v.col(ib) + wc * v.col(ic))).dot(dn);
        if (vrel < 0) {
          const Real mu = -vrel / w_sum;
          v.col(p) += im[p] * mu * dn;
          v.col(ia) -= im[ia] * wa * mu * dn;
          v.col(ib) -= im[ib] * wb * mu * dn;
          v.col(ic) -= im[ic] * wc * mu * dn;
        }
        contacts.mark(p);
        ++corrections;
      });
    }
  }
  return corrections;
}

Index SelfContact::count_violations(const ClothModel& model, const Matrix3X& x) const {
  cells_.build(x);
  Index n = 0;
  const auto& tris = model.triangles;
  for (Index t = 0; t < tris.cols(); ++t) {
    const Index ia = tris(0, t), ib = tris(1, t), ic = tris(2, t);
    const Vec3 a = x.col(ia), b = x.col(ib), c = x.col(ic);
    const Real margin = 0.99 * thickness_;
    const Vec3 lo = a.cwiseMin(b).cwiseMin(c).array() - margin, hi = a.cwiseMax(b).cwiseMax(c).array() + margin;
    for_each_particle_near(x, lo, hi, [&](Index p) {
      if (p == ia || p == ib || p == ic || excluded(p, ia) || excluded(p, ib) || excluded(p, ic)) return;
      if ((x.col(p) - closest_point_on_triangle(x.col(p), a, b, c)).norm() < margin) ++n;
    });
  }
  return n;
}

}  // namespace drape
