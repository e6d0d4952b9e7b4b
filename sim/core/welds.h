// Welds: particles joined into one, such as the two sides of a closed seam (the issue's
// alternative to a stiff stitch): each group moves as a single particle of the group's
// mass, so no stiff spring holds it together.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/core/state_archive.h"
#include "sim/core/types.h"

namespace drape {

/// Groups of welded particles over a model's N particles (union-find). A group's
/// members share one position and one velocity: the methods move the group as one
/// particle that carries the sum of its members' forces and masses (share() for the
/// explicit methods; the implicit ones solve for one unknown per group), and
/// Simulator::weld() makes them coincide when they join (snap()). Pinned particles are
/// not welded (the caller checks).
class Welds {
 public:
  /// N particles, none welded.
  void resize(Index n);
  Index size() const { return static_cast<Index>(parent_.size()); }
  /// Joins the groups of p and q; returns false when they were one group already.
  /// Call finish() after a batch of joins.
  bool join(Index p, Index q);
  /// Rebuilds the group lists after joins and advances version().
  void finish();
  /// The group's representative: its lowest particle index.
  Index root(Index p) const;
  /// Groups of two or more particles.
  Index groups() const { return static_cast<Index>(start_.empty() ? 0 : start_.size() - 1); }
  /// The members of group g (ascending): members()[first(g)] .. members()[first(g + 1) - 1].
  Index first(Index g) const { return start_[static_cast<std::size_t>(g)]; }
  const std::vector<Index>& members() const { return members_; }
  /// Particles beyond one per group: how many unknowns welding removed.
  Index merged() const { return static_cast<Index>(members_.size()) - groups(); }
  bool empty() const { return members_.empty(); }
  /// Changes with every finish() that changed a group (0: never welded).
  std::uint64_t version() const { return version_; }
  /// Writes or reads the groups (a checkpoint).
  void archive_state(StateArchive& a) {
    a.io("weld_parent", parent_);
    a.io("weld_start", start_);
    a.io("weld_members", members_);
    a.io("weld_changed", changed_);
    a.io("weld_version", version_);
  }

  /// Each group's members to its mass-weighted mean position and velocity (momentum
  /// kept; the kinetic energy of their relative motion is lost, as in a perfectly
  /// inelastic collision). A group whose members agree already is left as it is.
  void snap(const VectorX& mass_kg, Matrix3X& x, Matrix3X& v) const;
  /// Each group's members to the group's acceleration: the sum of their forces over the
  /// sum of their masses.
  void share(const VectorX& mass_kg, const Matrix3X& force_N, Matrix3X& accel) const;

 private:
  Index find(Index p);
  std::vector<Index> parent_;
  std::vector<Index> start_;    // #groups + 1
  std::vector<Index> members_;  // group by group, ascending
  bool changed_ = false;
  std::uint64_t version_ = 0;
};

}  // namespace drape
