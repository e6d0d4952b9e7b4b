// SpringForce: the links of one family (stretch, shear or bend) as springs with dashpots.
#pragma once

#include "sim/core/gather.h"
#include "sim/forces/force.h"

namespace drape {

/// Applies spring_force_on_i() to every link of model.links[link_set_index], each with its
/// LinkSet::compression. Force and
/// Jacobian run threaded (sim/core/gather.h) with the serial loop's bits.
class SpringForce final : public Force {
 public:
  /// link_set_index: which model.links entry of `model` (the model it is then applied
  /// to); family: its name, for reports.
  SpringForce(const ClothModel& model, Index link_set_index, std::string family);
  std::string name() const override;
  void add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X& v,
                 Matrix3X& f) const override;
  Real potential_energy(const ClothModel& model, const Matrix3X& x) const override;
  /// spring_jacobian() of every link.
  void add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X& v, Real alpha,
                    Real beta, SystemMatrix& a) const override;

 private:
  Index set_;
  std::string family_;
  std::vector<Real> compression_;   ///< per link, LinkSet::compression (1s where it has none)
  Gather by_particle_;              ///< contribution 2k: link k's end i (+f), 2k + 1: its end j (-f)
  mutable Matrix3X link_force_;     ///< per link, the force on its end i (scratch)
};

/// Adds the internal forces of the cloth: one SpringForce for every link family the
/// model has, in the model's order, then a BendForce when it has hinges and a
/// MembraneForce when it has membrane elements.
void add_spring_forces(const ClothModel& model, ForceSet& forces);

}  // namespace drape
