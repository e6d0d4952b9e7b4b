#include "sim/forces/spring_force.h"

#include "sim/forces/bend_force.h"
#include "sim/forces/spring_kernel.h"

namespace drape {

std::string SpringForce::name() const { return family_ + "_springs"; }

void SpringForce::add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X& v,
                            Matrix3X& f) const {
  const LinkSet& s = model.links[static_cast<size_t>(set_)];
  const Index n = s.size();
  // gather both ends, apply the kernel, scatter equal and opposite forces
  for (Index k = 0; k < n; ++k) {
    const Index a = s.i[k], b = s.j[k];
    const Vec3 fa = spring_force_on_i(x.col(a), x.col(b), v.col(a), v.col(b),
                                      s.rest_length_m[k], s.stiffness_N_per_m[k],
                                      s.damping_N_s_per_m[k]);
    f.col(a) += fa;
    f.col(b) -= fa;
  }
}

Real SpringForce::potential_energy(const ClothModel& model, const Matrix3X& x) const {
  const LinkSet& s = model.links[static_cast<size_t>(set_)];
  Real e = 0;
  for (Index k = 0; k < s.size(); ++k)
    e += spring_energy(x.col(s.i[k]), x.col(s.j[k]), s.rest_length_m[k],
                       s.stiffness_N_per_m[k]);
  return e;
}

void SpringForce::add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X&,
                               Real alpha, Real beta, SystemMatrix& a) const {
  const LinkSet& s = model.links[static_cast<size_t>(set_)];
  const Index* slots = a.link_slots[static_cast<size_t>(set_)].data();
  Mat3 kb, cb;
  for (Index k = 0; k < s.size(); ++k) {
    spring_jacobian(x.col(s.i[k]), x.col(s.j[k]), s.rest_length_m[k], s.stiffness_N_per_m[k],
                    s.damping_N_s_per_m[k], kb, cb);
    a.add_pair(slots + 4 * k, alpha * kb + beta * cb);
  }
}

void add_spring_forces(const ClothModel& model, ForceSet& forces) {
  for (size_t k = 0; k < model.links.size(); ++k)
    forces.add(std::make_unique<SpringForce>(static_cast<Index>(k), model.links[k].family));
  if (model.hinges.size() > 0) forces.add(std::make_unique<BendForce>());
}

}  // namespace drape
