// Contacts: what the colliders found in one step, per particle, for the step's metrics
// and for the implicit methods, which hold the particles on the surfaces inside their
// solve (LinearlyImplicit).
#pragma once

#include <algorithm>
#include <vector>

#include "sim/core/types.h"

namespace drape {

struct Contacts {
  std::vector<std::uint8_t> in_contact;  ///< #N: 1 where a particle touched a collider
  /// 3 x N: the unit outward normal of the rigid surface a particle touched (the last one
  /// where several did; zero where none did, or for cloth-on-cloth contact)
  Matrix3X normal;
  Matrix3X surface_velocity_m_s;  ///< 3 x N: that surface's velocity at the contact point, m/s
  std::vector<Real> friction;     ///< #N: that surface's Coulomb friction coefficient

  void resize(Index n) {
    in_contact.assign(static_cast<std::size_t>(n), 0);
    normal.setZero(3, n);
    surface_velocity_m_s.setZero(3, n);
    friction.assign(static_cast<std::size_t>(n), 0);
  }
  void clear() {
    std::fill(in_contact.begin(), in_contact.end(), std::uint8_t(0));
    normal.setZero();
  }
  /// Particles touching a collider or resting on a rigid surface (within its near band).
  Index count() const {
    Index k = 0;
    for (Index p = 0; p < static_cast<Index>(in_contact.size()); ++p)
      k += (in_contact[static_cast<std::size_t>(p)] || normal.col(p).squaredNorm() > 0) ? 1 : 0;
    return k;
  }
  /// Particle p touched a rigid surface with outward normal n moving at vs.
  void mark(Index p, const Vec3& n, const Vec3& vs, Real mu) {
    in_contact[static_cast<std::size_t>(p)] = 1;
    normal.col(p) = n;
    surface_velocity_m_s.col(p) = vs;
    friction[static_cast<std::size_t>(p)] = mu;
  }
  /// Particle p lies just outside a rigid surface's offset, within kNearFraction of it
  /// beyond: not a contact (nothing was done to it), but where an implicit method holds
  /// particles on surfaces it keeps holding this one (held at the offset, it would
  /// otherwise be found only every other step).
  void mark_near(Index p, const Vec3& n, const Vec3& vs, Real mu) {
    normal.col(p) = n;
    surface_velocity_m_s.col(p) = vs;
    friction[static_cast<std::size_t>(p)] = mu;
  }
  static constexpr Real kNearFraction = 0.1;
  /// Particle p touched something that is not a rigid surface (the cloth itself).
  void mark(Index p) { in_contact[static_cast<std::size_t>(p)] = 1; }
};

}  // namespace drape
