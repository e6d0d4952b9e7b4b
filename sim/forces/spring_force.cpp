#include "sim/forces/spring_force.h"

#include "sim/forces/bend_force.h"
#include "sim/forces/membrane_force.h"
#include "sim/forces/spring_kernel.h"
#include "sim/linalg/system_matrix.h"

namespace drape {

SpringForce::SpringForce(const ClothModel& model, Index link_set_index, std::string family)
    : set_(link_set_index), family_(std::move(family)) {
  DRAPE_CHECK(set_ >= 0 && set_ < static_cast<Index>(model.links.size()));
  const LinkSet& s = model.links[static_cast<size_t>(set_)];
  std::vector<Index> target(2 * static_cast<std::size_t>(s.size()));
  for (Index k = 0; k < s.size(); ++k) {
    target[2 * size_t(k)] = s.i[k];
    target[2 * size_t(k) + 1] = s.j[k];
  }
  by_particle_ = Gather::build(target, model.num_particles);
  compression_ = s.compression;
  if (compression_.empty()) compression_.assign(static_cast<std::size_t>(s.size()), 1);
  DRAPE_CHECK(static_cast<Index>(compression_.size()) == s.size());
  link_force_.setZero(3, s.size());
}

std::string SpringForce::name() const { return family_ + "_springs"; }

void SpringForce::add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X& v,
                            Matrix3X& f) const {
  const LinkSet& s = model.links[static_cast<size_t>(set_)];
  const Index n = s.size();
  DRAPE_CHECK(by_particle_.targets() == model.num_particles && link_force_.cols() == n);
  if (!gather_in_parallel(2 * n)) {  // the serial scatter: the same bits
    for (Index k = 0; k < n; ++k) {
      const Index a = s.i[k], b = s.j[k];
      const Vec3 fa = spring_force_on_i(x.col(a), x.col(b), v.col(a), v.col(b), s.rest_length_m[k],
                                        s.stiffness_N_per_m[k], s.damping_N_s_per_m[k], compression_[static_cast<std::size_t>(k)]);
      f.col(a) += fa;
      f.col(b) -= fa;
    }
    return;
  }
  // each link's force on its end i, then every particle sums its links' in link order
  // (+ at end i, - at end j: the serial scatter's order and bits)
#pragma omp parallel for schedule(static)
  for (Index k = 0; k < n; ++k)
    link_force_.col(k) = spring_force_on_i(x.col(s.i[k]), x.col(s.j[k]), v.col(s.i[k]), v.col(s.j[k]),
                                           s.rest_length_m[k], s.stiffness_N_per_m[k], s.damping_N_s_per_m[k], compression_[static_cast<std::size_t>(k)]);
  const Index* begin = by_particle_.begin.data();
  const Index* entry = by_particle_.entry.data();
#pragma omp parallel for schedule(static)
  for (Index p = 0; p < model.num_particles; ++p)
    for (Index e = begin[p]; e < begin[p + 1]; ++e) {
      const Index c = entry[e];
      if (c & 1) f.col(p) -= link_force_.col(c >> 1);
      else f.col(p) += link_force_.col(c >> 1);
    }
}

Real SpringForce::potential_energy(const ClothModel& model, const Matrix3X& x) const {
  const LinkSet& s = model.links[static_cast<size_t>(set_)];
  Real e = 0;
  for (Index k = 0; k < s.size(); ++k)
    e += spring_energy(x.col(s.i[k]), x.col(s.j[k]), s.rest_length_m[k],
                       s.stiffness_N_per_m[k], compression_[static_cast<std::size_t>(k)]);
  return e;
}

void SpringForce::add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X&,
                               Real alpha, Real beta, SystemMatrix& a) const {
  const LinkSet& s = model.links[static_cast<size_t>(set_)];
  const Index n = s.size();
  const Gather& g = a.link_gather[static_cast<size_t>(set_)];
  std::vector<Mat3>& block = a.link_block;
  DRAPE_CHECK(static_cast<Index>(block.size()) >= n);
  if (!gather_in_parallel(4 * n)) {  // the serial scatter: the same bits
    const Index* slots = a.link_slots[static_cast<size_t>(set_)].data();
    Mat3 kb, cb;
    for (Index k = 0; k < n; ++k) {
      spring_jacobian(x.col(s.i[k]), x.col(s.j[k]), s.rest_length_m[k], s.stiffness_N_per_m[k],
                      s.damping_N_s_per_m[k], kb, cb, compression_[static_cast<std::size_t>(k)]);
      a.add_pair(slots + 4 * k, alpha * kb + beta * cb);
    }
    return;
  }
  // each link's block alpha K + beta C, then every slot sums its links' in link order:
  // + at (i,i) and (j,j), - at (i,j) and (j,i) (add_pair's order and bits)
#pragma omp parallel for schedule(static)
  for (Index k = 0; k < n; ++k) {
    Mat3 kb, cb;
    spring_jacobian(x.col(s.i[k]), x.col(s.j[k]), s.rest_length_m[k], s.stiffness_N_per_m[k],
                    s.damping_N_s_per_m[k], kb, cb, compression_[static_cast<std::size_t>(k)]);
    block[static_cast<size_t>(k)] = alpha * kb + beta * cb;
  }
  const Index* begin = g.begin.data();
  const Index* entry = g.entry.data();
#pragma omp parallel for schedule(static)
  for (Index slot = 0; slot < g.targets(); ++slot)
    for (Index e = begin[slot]; e < begin[slot + 1]; ++e) {
      const Index c = entry[e], role = c & 3;
      if (role == 1 || role == 2) a.matrix.block(slot) -= block[static_cast<size_t>(c >> 2)];
      else a.matrix.block(slot) += block[static_cast<size_t>(c >> 2)];
    }
}

void add_spring_forces(const ClothModel& model, ForceSet& forces) {
  for (size_t k = 0; k < model.links.size(); ++k)
    forces.add(std::make_unique<SpringForce>(model, static_cast<Index>(k), model.links[k].family));
  if (model.hinges.size() > 0) forces.add(std::make_unique<BendForce>(model));
  if (model.membranes.size() > 0) forces.add(std::make_unique<MembraneForce>());
}

}  // namespace drape
