#include "sim/collision/collider.h"

namespace drape {

Index SphereCollider::resolve(const ClothModel& model, const Matrix3X& x_prev, Matrix3X& x, Matrix3X& v,
                              Contacts& contacts) const {
  const Real shell = r_ + offset_, near = shell + Contacts::kNearFraction * offset_;
  Index count = 0;
  for (Index p = 0; p < model.num_particles; ++p) {
    if (model.pinned[static_cast<size_t>(p)]) continue;
    const Vec3 d = x.col(p) - c_;
    const Real dist2 = d.squaredNorm();
    if (dist2 >= near * near) continue;
    // outward normal; a particle exactly at the centre leaves upwards (+y)
    const Real dist = std::sqrt(dist2);
    const Vec3 n = dist > 0 ? Vec3(d / dist) : Vec3::UnitY();
    if (dist2 >= shell * shell) {
      contacts.mark_near(p, n, Vec3::Zero(), scaled(mu_));
      continue;
    }
    respond_to_contact(n, shell - dist, scaled(mu_), x.col(p), v.col(p), travel(x.col(p) - x_prev.col(p)));
    contacts.mark(p, n, Vec3::Zero(), scaled(mu_));
    ++count;
  }
  return count;
}

Index PlaneCollider::resolve(const ClothModel& model, const Matrix3X& x_prev, Matrix3X& x, Matrix3X& v,
                             Contacts& contacts) const {
  Index count = 0;
  for (Index p = 0; p < model.num_particles; ++p) {
    if (model.pinned[static_cast<size_t>(p)]) continue;
    const Real s = (x.col(p) - p_).dot(n_);
    if (s >= offset_) {
      if (s < (1 + Contacts::kNearFraction) * offset_) contacts.mark_near(p, n_, Vec3::Zero(), scaled(mu_));
      continue;
    }
    respond_to_contact(n_, offset_ - s, scaled(mu_), x.col(p), v.col(p), travel(x.col(p) - x_prev.col(p)));
    contacts.mark(p, n_, Vec3::Zero(), scaled(mu_));
    ++count;
  }
  return count;
}

}  // namespace drape
