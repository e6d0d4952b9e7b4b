#include "sim/collision/moving_body.h"

#include <algorithm>
#include <stdexcept>

#include "sim/build/cloth_builder.h"

namespace drape {

MovingMeshCollider::MovingMeshCollider(TriangleMesh mesh, std::array<Index, 3> cells, Real thickness_m, Real friction,
                                       std::vector<BodyKeyframe> keyframes)
    : body_(std::move(mesh), cells, thickness_m, friction), keys_(std::move(keyframes)) {
  if (keys_.empty()) throw std::invalid_argument("keyframes: expected at least one pose");
  for (std::size_t k = 1; k < keys_.size(); ++k)
    if (!(keys_[k].t_s > keys_[k - 1].t_s)) throw std::invalid_argument("keyframes: expected increasing times t_s");
}

Eigen::Transform<Real, 3, Eigen::Isometry> body_pose(const std::vector<BodyKeyframe>& keys_, Real t) {
  auto at = [](const BodyKeyframe& k) { return Eigen::Quaternion<Real>(rotation_from_degrees(k.rotation_deg)); };
  Eigen::Transform<Real, 3, Eigen::Isometry> out = Eigen::Transform<Real, 3, Eigen::Isometry>::Identity();
  if (t <= keys_.front().t_s || keys_.size() == 1) {
    out.linear() = at(keys_.front()).toRotationMatrix();
    out.translation() = keys_.front().translation_m;
    return out;
  }
  if (t >= keys_.back().t_s) {
    out.linear() = at(keys_.back()).toRotationMatrix();
    out.translation() = keys_.back().translation_m;
    return out;
  }
  std::size_t k = 1;
  while (keys_[k].t_s < t) ++k;
  const BodyKeyframe &a = keys_[k - 1], &b = keys_[k];
  const Real s = (t - a.t_s) / (b.t_s - a.t_s);
  out.linear() = at(a).slerp(s, at(b)).toRotationMatrix();
  out.translation() = (1 - s) * a.translation_m + s * b.translation_m;
  return out;
}

Index MovingMeshCollider::resolve(const ClothModel& model, const Matrix3X& x_prev, Matrix3X& x, Matrix3X& v,
                                  std::vector<std::uint8_t>& in_contact) const {
  const Index n = model.num_particles;
  if (touched_.size() != static_cast<std::size_t>(n)) {  // sized on the first call
    xb_prev_.setZero(3, n);
    xb_.setZero(3, n);
    vb_.setZero(3, n);
    touched_.assign(static_cast<std::size_t>(n), 0);
  }
  const auto p0 = pose(t0_), p1 = pose(t1_);
  const auto i0 = p0.inverse(), i1 = p1.inverse();
  const Real h = t1_ - t0_;
  // the body's velocity at a point y of its frame
  auto body_velocity = [&](const Vec3& y) { return h > 0 ? Vec3((p1 * y - p0 * y) / h) : Vec3::Zero(); };
  for (Index p = 0; p < n; ++p) {
    xb_prev_.col(p) = i0 * Vec3(x_prev.col(p));
    xb_.col(p) = i1 * Vec3(x.col(p));
    vb_.col(p) = p1.linear().transpose() * (Vec3(v.col(p)) - body_velocity(xb_.col(p)));
  }
  std::fill(touched_.begin(), touched_.end(), std::uint8_t(0));
  const Index count = body_.resolve(model, xb_prev_, xb_, vb_, touched_);
  for (Index p = 0; p < n; ++p) {
    if (!touched_[static_cast<std::size_t>(p)]) continue;
    x.col(p) = p1 * Vec3(xb_.col(p));
    v.col(p) = p1.linear() * Vec3(vb_.col(p)) + body_velocity(xb_.col(p));
    in_contact[static_cast<std::size_t>(p)] = 1;
  }
  return count;
}

Index MovingMeshCollider::count_inside(const Matrix3X& x) const {
  // into the body's frame at the last step's end, in resolve()'s buffer
  const auto i1 = pose(t1_).inverse();
  if (xb_.cols() != x.cols()) xb_.resize(3, x.cols());
  for (Index p = 0; p < x.cols(); ++p) xb_.col(p) = i1 * Vec3(x.col(p));
  return body_.count_inside(xb_);
}

}  // namespace drape
