#include "sim/forces/bend_force.h"

#include "sim/forces/bend_kernel.h"
#include "sim/linalg/system_matrix.h"

namespace drape {

BendForce::BendForce(const ClothModel& model) {
  const HingeSet& h = model.hinges;
  std::vector<Index> target(3 * static_cast<std::size_t>(h.size()));
  for (Index k = 0; k < h.size(); ++k) {
    target[3 * size_t(k)] = h.a[k];
    target[3 * size_t(k) + 1] = h.m[k];
    target[3 * size_t(k) + 2] = h.b[k];
  }
  by_particle_ = Gather::build(target, model.num_particles);
  hinge_force_.setZero(3, 3 * h.size());
}

void BendForce::add_force(const ClothModel& model, const Matrix3X& x, const Matrix3X&,
                          Matrix3X& f) const {
  const HingeSet& h = model.hinges;
  const Index n = h.size();
  DRAPE_CHECK(by_particle_.targets() == model.num_particles && hinge_force_.cols() == 3 * n);
  if (!gather_in_parallel(3 * n)) {  // the serial scatter: the same bits
    Vec3 fa, fm, fb;
    for (Index k = 0; k < n; ++k) {
      hinge_forces(x.col(h.a[k]), x.col(h.m[k]), x.col(h.b[k]), h.stiffness_N_m[k], fa, fm, fb);
      f.col(h.a[k]) += fa;
      f.col(h.m[k]) += fm;
      f.col(h.b[k]) += fb;
    }
    return;
  }
  // each hinge's three forces, then every particle sums its hinges' in hinge order (the
  // serial scatter's order and bits)
#pragma omp parallel for schedule(static)
  for (Index k = 0; k < n; ++k) {
    Vec3 fa, fm, fb;
    hinge_forces(x.col(h.a[k]), x.col(h.m[k]), x.col(h.b[k]), h.stiffness_N_m[k], fa, fm, fb);
    hinge_force_.col(3 * k) = fa;
    hinge_force_.col(3 * k + 1) = fm;
    hinge_force_.col(3 * k + 2) = fb;
  }
  const Index* begin = by_particle_.begin.data();
  const Index* entry = by_particle_.entry.data();
#pragma omp parallel for schedule(static)
  for (Index p = 0; p < model.num_particles; ++p)
    for (Index e = begin[p]; e < begin[p + 1]; ++e) f.col(p) += hinge_force_.col(entry[e]);
}

Real BendForce::potential_energy(const ClothModel& model, const Matrix3X& x) const {
  return bending_energy(model, x);
}

void BendForce::add_jacobian(const ClothModel& model, const Matrix3X& x, const Matrix3X&,
                             Real alpha, Real, SystemMatrix& a) const {
  if (!a.hinges_in_matrix) return;  // the bending acts explicitly
  const HingeSet& h = model.hinges;
  const Index n = h.size();
  DRAPE_CHECK(static_cast<Index>(a.hinge_product.size()) == 3 * n);
  if (!gather_in_parallel(9 * n)) {  // the serial scatter: the same bits
    Mat3 qaa, qab, qbb;
    for (Index k = 0; k < n; ++k) {
      hinge_products(x.col(h.a[k]), x.col(h.m[k]), x.col(h.b[k]), qaa, qab, qbb);
      const Index* slots = a.hinge_slots.data() + 9 * k;
      for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q)
          a.matrix.block(slots[3 * p + q]) += alpha * hinge_block(h.stiffness_N_m[k], qaa, qab, qbb, p, q);
    }
    return;
  }
  // each hinge's projector products, then every slot sums its hinges' blocks
  // alpha k J_p J_q in hinge order (the serial loop's order and bits)
  Mat3* q3 = a.hinge_product.data();
#pragma omp parallel for schedule(static)
  for (Index k = 0; k < n; ++k)
    hinge_products(x.col(h.a[k]), x.col(h.m[k]), x.col(h.b[k]), q3[3 * k], q3[3 * k + 1], q3[3 * k + 2]);
  const Gather& g = a.hinge_gather;
  const Index* begin = g.begin.data();
  const Index* entry = g.entry.data();
#pragma omp parallel for schedule(static)
  for (Index slot = 0; slot < g.targets(); ++slot)
    for (Index e = begin[slot]; e < begin[slot + 1]; ++e) {
      const Index c = entry[e], k = c / 9, pq = c % 9;
      a.matrix.block(slot) +=
          alpha * hinge_block(h.stiffness_N_m[k], q3[3 * k], q3[3 * k + 1], q3[3 * k + 2], int(pq / 3), int(pq % 3));
    }
}

Real bending_energy(const ClothModel& model, const Matrix3X& x) {
  const HingeSet& h = model.hinges;
  Real e = 0;
  for (Index k = 0; k < h.size(); ++k)
    e += hinge_energy(x.col(h.a[k]), x.col(h.m[k]), x.col(h.b[k]), h.stiffness_N_m[k]);
  return e;
}

}  // namespace drape
