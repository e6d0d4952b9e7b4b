// MovingMeshCollider: a rigid mesh body moving along keyframed poses (a posed mannequin
// settling, a stand turning), with contact against each particle's path relative to it.
#pragma once

#include <vector>

#include "sim/collision/mesh_collider.h"

namespace drape {

/// A pose of the body at time t_s: rotation (degrees about x, then y, then z, as
/// R = Rz Ry Rx) then translation, applied to the mesh as given.
struct BodyKeyframe {
  Real t_s = 0;
  Vec3 translation_m = Vec3::Zero();
  Vec3 rotation_deg = Vec3::Zero();
};

/// The body-to-world pose at time t (s) of a keyframe list (non-empty, increasing
/// times): translation linear, rotation by quaternion slerp, held outside the list.
Eigen::Transform<Real, 3, Eigen::Isometry> body_pose(const std::vector<BodyKeyframe>& keys, Real t_s);

/// Poses between keyframes are interpolated (translation linearly, rotation by
/// quaternion slerp) and held before the first and after the last. Contact is solved in
/// the body's frame: each particle's position before the step is taken into the frame of
/// the body's pose at the step's start, its new position into the frame at the step's
/// end, and that relative path is tested as for a static MeshCollider (the body's motion
/// within a step is taken as linear relative to the particle: exact for translation,
/// conservative for small rotations). A touched particle is put back in world space with
/// the body's velocity at its point plus what is left of its velocity relative to the
/// body, so cloth resting on a moving body moves with it.
class MovingMeshCollider final : public Collider {
 public:
  MovingMeshCollider(TriangleMesh mesh, std::array<Index, 3> cells, Real thickness_m, Real friction,
                     std::vector<BodyKeyframe> keyframes);
  std::string name() const override { return "moving_mesh"; }
  void set_step(Real t_start_s, Real t_end_s) override {
    t0_ = t_start_s;
    t1_ = t_end_s;
  }
  Index resolve(const ClothModel& model, const Matrix3X& x_prev, Matrix3X& x, Matrix3X& v,
                std::vector<std::uint8_t>& in_contact) const override;
  Index count_inside(const Matrix3X& x) const override;

  /// The body-to-world pose at time t (s).
  Eigen::Transform<Real, 3, Eigen::Isometry> pose(Real t_s) const { return body_pose(keys_, t_s); }

 private:
  MeshCollider body_;
  std::vector<BodyKeyframe> keys_;
  Real t0_ = 0, t1_ = 0;
  mutable Matrix3X xb_prev_, xb_, vb_;       // 3 x N, the body's frame
  mutable std::vector<std::uint8_t> touched_;  // #N
};

}  // namespace drape
